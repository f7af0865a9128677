/* The scan struct, shared by the modules that walk its arrays in hot
 * loops (histograms, alignment). Not installed. */
#ifndef LM_SCAN_PRIVATE_H
#define LM_SCAN_PRIVATE_H

#include <math.h>

#include "lasmap/scan.h"
#include "slab.h"

struct lm_scan {
	size_t n;
	int polar;
	double start_angle; /* (rad) */
	double step;        /* (rad) */
	double max_range;   /* (m) */
	double *range;      /* raw readings (m) */
	unsigned char *status;
	lm_point *point;    /* current coordinates; NaN when invalid */
	int unplaced;       /* some point is not where its ray and range put
			     * it (moved, or a view's own): only then does
			     * lm_scan_reset_points() change anything */
	lm_pose pose;
	double timestamp;
};

/* lround(u) for |u| < 1e15, inline (libm's is a call): half away from
 * zero. The fraction of |u| above its floor is exact (of u itself, it
 * need not be: u + 1 rounds for u just above -0.5). */
static inline long lm__round_away(double u)
{
	double a = fabs(u);
	long f = (long)a;

	f += a - (double)f >= 0.5;
	return u < 0.0 ? -f : f;
}

/* The cosine and sine of each ray's bearing, as lm_scan_set_range()
 * places its point from them: cs[2i], cs[2i+1] for ray i (2n doubles). A
 * reader of many scans of one geometry computes them once. */
void lm__scan_bearings(double *cs, const lm_scan *s);

/* lm_scan_set_range() with ray i's cosine and sine given (i < n, a polar
 * scan): the same range, status and point, on the scan's arrays
 * (range, status, point) and range limit, which a loop over the rays
 * holds in locals (its stores could alias the scan, so every ray would
 * load them again). */
static inline void lm__ray_put(double *range, unsigned char *status, lm_point *point,
			       double max_range, size_t i, double r, const double *cs)
{
	range[i] = r;
	if (r > 0.0 && r < max_range) {
		status[i] = LM_RAY_VALID;
		point[i].x = r * cs[2 * i];
		point[i].y = r * cs[2 * i + 1];
		return;
	}
	status[i] = isnan(r) || r <= 0.0 ? LM_RAY_NO_ECHO : LM_RAY_OUT_OF_RANGE;
	point[i].x = NAN;
	point[i].y = NAN;
}

/* Whether the points may differ from where their rays put them. */
static inline int lm__scan_unplaced(const lm_scan *s)
{
	return s->unplaced;
}

/* lm_scan_new_view() of the valid points of scans[0..n_scans-1], each
 * placed at poses[i] (x + c·px - s·py, y + s·px + c·py, c and s the
 * cosine and sine of its angle), in the order of the scans and of their
 * rays: the same view, made without gathering the points first. */
int lm__scan_new_view_of(lm_scan **out, const lm_scan *const *scans, const lm_pose *poses,
			 size_t n_scans, const lm_pose *pose, size_t rays,
			 double start_angle, double step, double max_range);

/* lm_scan_copy() of src into slab: NULL when out of memory. The copy is
 * the slab's (lm__slab_unwind(), lm__slab_free()), never lm_scan_free()'s. */
lm_scan *lm__scan_copy_in(lm__slab *slab, const lm_scan *src);

#endif
