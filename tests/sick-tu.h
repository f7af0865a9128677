/* Helpers of the SICK driver tests: an emulator on a pty in a test
 * directory, options, and the scan an analytic room gives. */
#ifndef LM_SICK_TU_H
#define LM_SICK_TU_H

#include <lasmap.h>

#include "lm-sick-emu.h"
#include "lm-sick.h"

/* An emulator powered on at @p baud (streaming if asked), looking at the
 * default room from @p pose, reachable through a link under tu_tmp(). */
lm_sick_emu *stu_emu(long baud, int streaming, const lm_pose *pose);

/* Driver options for a rate and variant, with short timeouts. */
lm_sick_options stu_options(long baud, int fov_deg, int res_cdeg, lm_sick_units u);

/* A true distance @p r (m; +inf: nothing) as the scanner reports it in
 * format @p f: *status and the range the driver must decode. */
double stu_quantize(double r, const lm_sick_format *f, lm_ray_status *status);

/* The reading of the default room along sensor bearing @p bearing from
 * @p pose (see stu_quantize()). */
double stu_room_reading(const lm_pose *pose, double bearing,
			const lm_sick_format *f, lm_ray_status *status);

/* The true distance along world direction @p angle from (@p x, @p y). */
typedef double (*stu_distance_fn)(void *payload, double x, double y, double angle,
				  double max_range);

/* Assert that @p s is exactly what @p dist gives from @p pose, beam by
 * beam, quantised as the scanner does. */
void stu_assert_scan(const lm_scan *s, const lm_pose *pose, const lm_sick_format *f,
		     stu_distance_fn dist, void *payload);

/* Assert that @p s is exactly the default room seen from @p pose. */
void stu_assert_room_scan(const lm_scan *s, const lm_pose *pose,
			  const lm_sick_format *f);

/* The driver on emulator @p e, initialised or the test fails. */
lm_sick *stu_open(lm_sick_emu *e, const lm_sick_options *o);

/* The next scan within 2 s, or the test fails. */
lm_scan *stu_read(lm_sick *s);

/* Monotonic time (s). */
double stu_now(void);

#endif
