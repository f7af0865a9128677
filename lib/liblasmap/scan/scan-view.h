/* The per-point part of a view (lm_scan_new_view()), built apart with
 * the flags that let it vectorize (scan/view.mk). Not installed. */
#ifndef LM_SCAN_VIEW_H
#define LM_SCAN_VIEW_H

#include <stddef.h>

#include "lasmap/pose.h"
#include "lasmap/scan.h"

/* Points p[0..n-1] in the frame of which inv is the inverse pose, its
 * cosine and sine c and sn: their coordinates (x, y interleaved), ranges
 * and bearings by lm__atan2(), the same doubles as computed one point at
 * a time in that order. */
void lm__view_points(double *xy, double *r, double *a, const lm_point *p, size_t n,
		     const lm_pose *inv, double c, double sn);

/* The rays of bearings a[0..n-1] on a full turn of rays from start by
 * step (lm_scan_new_view()'s ray_of() and rounding, the same doubles):
 * ray[i] is the ray, -1 for none (also where the range r[i] is not
 * within (1 mm, max_range)), or -2 where the caller must decide the point
 * itself (a bearing within margin rays of where its ray changes, or
 * beyond a turn from start). */
void lm__view_rays(double *ray, const double *a, const double *r, size_t n, double start,
		   double step, double margin, size_t rays, double max_range);

/* Points p[0..n-1] of a scan with ray status[], placed at pose at (its
 * cosine and sine c, sn), then as lm__view_points() in the frame of
 * inverse pose inv (ic, isn): the doubles of the two transforms made one
 * after the other; the range NaN where status[i] is not LM_RAY_VALID. */
void lm__view_scan_points(double *xy, double *r, double *a, const lm_point *p,
			  const unsigned char *status, size_t n, const lm_pose *at,
			  double c, double sn, const lm_pose *inv, double ic, double isn);

#endif
