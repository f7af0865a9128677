#include "config.h"

#include <math.h>
#include <stdio.h>
#include <time.h>

#include "sick-tu.h"
#include "test-util.h"

double stu_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

lm_sick_emu *stu_emu(long baud, int streaming, const lm_pose *pose)
{
	lm_sick_emu_options o = LM_SICK_EMU_OPTIONS_INIT;
	static int serial;
	char name[64];
	lm_sick_emu *e = NULL;

	snprintf(name, sizeof(name), "lms%d", serial++);
	o.power_on_baud = baud;
	o.streaming = streaming;
	o.link_path = tu_tmp(name);
	if (pose)
		o.pose = *pose;
	ck_assert_msg(lm_sick_emu_start(&e, &o) == 0, "emulator: %s", lm_error_detail());
	return e;
}

lm_sick *stu_open(lm_sick_emu *e, const lm_sick_options *o)
{
	lm_sick *s = NULL;

	ck_assert_msg(lm_sick_open(&s, lm_sick_emu_path(e), o) == 0, "%s", lm_error_detail());
	return s;
}

lm_scan *stu_read(lm_sick *s)
{
	lm_scan *scan = NULL;

	ck_assert_msg(lm_sick_read_scan(&scan, s, 2000) == 0, "%s", lm_error_detail());
	return scan;
}

lm_sick_options stu_options(long baud, int fov_deg, int res_cdeg, lm_sick_units u)
{
	lm_sick_options o = LM_SICK_OPTIONS_INIT;

	o.baud = baud;
	o.fov_deg = fov_deg;
	o.res_cdeg = res_cdeg;
	o.units = u;
	o.settle_ms = 20;
	return o;
}

double stu_quantize(double r, const lm_sick_format *f, lm_ray_status *status)
{
	double per_m = f->unit == LM_SICK_UNIT_MM ? 1000.0 : 100.0;
	long counts;

	/* 0x1FF7 and above are the reserved codes of 13-bit words. */
	if (!(r * per_m < 0x1FF7 + 0.5)) {
		*status = LM_RAY_OUT_OF_RANGE;
		return 0x1FF7 / per_m;
	}
	counts = lround(r * per_m);
	if (counts >= 0x1FF7) {
		*status = LM_RAY_OUT_OF_RANGE;
		return 0x1FF7 / per_m;
	}
	if (counts <= 0) {
		*status = LM_RAY_NO_ECHO;
		return 0.0;
	}
	*status = LM_RAY_VALID;
	return (double)counts / per_m;
}

/* Written apart from the emulator's room: walls at x = ±4 m, y = ±3 m. */
static double room_distance(void *payload, double x, double y, double a, double maxr)
{
	double c = cos(a), s = sin(a);
	double tx = c > 0 ? (4.0 - x) / c : c < 0 ? (-4.0 - x) / c : INFINITY;
	double ty = s > 0 ? (3.0 - y) / s : s < 0 ? (-3.0 - y) / s : INFINITY;

	(void)payload;
	(void)maxr;
	return tx < ty ? tx : ty;
}

double stu_room_reading(const lm_pose *pose, double bearing,
			const lm_sick_format *f, lm_ray_status *status)
{
	return stu_quantize(room_distance(NULL, pose->x, pose->y, pose->theta + bearing, 0),
			    f, status);
}

void stu_assert_scan(const lm_scan *s, const lm_pose *pose, const lm_sick_format *f,
		     stu_distance_fn dist, void *payload)
{
	size_t n = lm_scan_size(s), i;
	double first = f->fov_deg == 180 ? -90.0 : -50.0;

	ck_assert_uint_eq(n, lm_sick_variant_values(f->fov_deg, f->res_cdeg));
	ck_assert_double_eq_tol(lm_scan_start_angle(s), LM_DEG2RAD(first), 1e-12);
	ck_assert_double_eq_tol(lm_scan_step(s), LM_DEG2RAD(f->res_cdeg / 100.0), 1e-12);
	for (i = 0; i < n; i++) {
		lm_ray_status st;
		double r = stu_quantize(dist(payload, pose->x, pose->y,
					     pose->theta + lm_scan_angle(s, i),
					     lm_scan_max_range(s)), f, &st);

		ck_assert_msg(lm_scan_status(s, i) == st, "beam %zu: status %d, expected %d",
			      i, (int)lm_scan_status(s, i), (int)st);
		ck_assert_msg(lm_scan_range(s, i) == r, "beam %zu: %.6f m, expected %.6f m",
			      i, lm_scan_range(s, i), r);
	}
}

void stu_assert_room_scan(const lm_scan *s, const lm_pose *pose, const lm_sick_format *f)
{
	stu_assert_scan(s, pose, f, room_distance, NULL);
}
