/* Visibility-aware overlap: a pose is good when each scan's points land
 * on the other's surfaces and none falls where the other saw free space. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "align-private.h"
#include "scan-private.h"

/* How many landings one free-space conflict cancels. */
#define CONFLICT_WEIGHT 3.0

/* Readings give bearings only if the points were not moved: each valid
 * point lies at its reading's range, within half a step of its ray's
 * bearing (a virtual scan's rays keep the map's points, which are that
 * close). Moving transforms every point alike, so a sample of rays tells. */
static int in_sensor_frame(const lm_scan *s)
{
	size_t i, stride = s->n / 16 + 1;

	if (!s->polar)
		return 0;
	for (i = 0; i < s->n; i += stride) {
		double a = s->start_angle + (double)i * s->step;
		const lm_point *p = &s->point[i];
		double r, off;

		if (s->status[i] != LM_RAY_VALID)
			continue;
		r = sqrt(p->x * p->x + p->y * p->y);
		off = fabs(remainder(atan2(p->y, p->x) - a, 2.0 * M_PI));
		if (fabs(r - s->range[i]) > 1e-9 * (1.0 + s->range[i]) ||
		    off > 0.5 * s->step + 1e-9)
			return 0;
	}
	return 1;
}

/* The span of each run of linked points, for each of its points. */
static void object_widths(float *w, const lm__surface *s)
{
	size_t i = 0, j, k;

	while (i < s->n) {
		double dx, dy, span;

		for (j = i; j + 1 < s->n && s->link[j]; j++)
			;
		dx = s->p[j].x - s->p[i].x;
		dy = s->p[j].y - s->p[i].y;
		span = sqrt(dx * dx + dy * dy);
		for (k = i; k <= j; k++)
			w[k] = (float)span;
		i = j + 1;
	}
}

/* What the check reads of each ray (lm__ray_rec), in one table, so that
 * a point's rays are one index and their segments need no tests.
 *
 * A point is checked against the points of the two rays k, k + 1 that
 * bracket its bearing, the surface segments that reach into the bracket
 * from either side (from rays k - 1, k, k + 1), and the readings of the
 * two rays (lo <= hi). Those say nothing unless both rays hold a point
 * (outside the field of view, dazzle, filtered, and no echo: glass and
 * dark surfaces return none at any range, so an empty ray is no proof
 * of free space); using both means a point on a surface seen at a
 * grazing angle between them is neither free space nor hidden. */
static lm__ray_rec *view_rays(const lm_scan *scan, const lm__surface *s)
{
	const lm__ray_rec none = { LM__FAR_M, LM__FAR_M, NAN, NAN, 1.0, -INFINITY, NAN, 0.0 };
	const long n = (long)scan->n, pad = LM__RAY_PAD;
	lm__ray_rec *r = malloc((size_t)(n + 2 * pad) * sizeof(*r));
	long j;

	if (!r)
		return NULL;
	r += pad;
	for (j = 1; j <= pad; j++)
		r[-j] = r[n - 1 + j] = none;
	for (j = 0; j < n; j++) {
		lm__ray_rec *q = &r[j];
		long i = s->ray_pt[j];

		if (i < 0) {
			*q = none; /* no point, so no segment nor bracket */
			continue;
		}
		q->x = s->p[i].x;
		q->y = s->p[i].y;
		if (s->link[i]) {
			q->vx = s->p[i + 1].x - s->p[i].x;
			q->vy = s->p[i + 1].y - s->p[i].y;
			q->l2 = q->vx * q->vx + q->vy * q->vy;
		} else {
			q->vx = q->vy = NAN;
			q->l2 = 1.0;
		}
		if (j + 1 < n && s->ray_pt[j + 1] >= 0) {
			/* The comparisons of the scalar code this replaced,
			 * in its order (the same doubles). */
			double a = scan->range[j], b = scan->range[j + 1], lo = INFINITY,
			       hi = -INFINITY;

			if (a < lo) lo = a;
			if (a > hi) hi = a;
			if (b < lo) lo = b;
			if (b > hi) hi = b;
			q->lo = lo;
			q->hi = hi;
		} else {
			q->lo = -INFINITY;
			q->hi = NAN;
		}
		q->unused = 0.0;
	}
	return r;
}

int lm__view_build(lm__view *v, const lm_scan *scan, lm__pool *pool)
{
	size_t i;
	int rc;

	memset(v, 0, sizeof(*v));
	v->scan = scan;
	v->polar = in_sensor_frame(scan);
	v->pts = malloc(scan->n * sizeof(*v->pts));
	if (!v->pts)
		return lm_error_set(LM_ENOMEM, "out of memory");
	for (i = 0; i < scan->n; i++)
		if (scan->status[i] == LM_RAY_VALID)
			v->pts[v->npts++] = scan->point[i];
	rc = lm__surface_build(&v->surf, scan, pool);
	v->surf.projective = v->polar;
	if (rc == 0 && !(v->width = malloc((v->npts ? v->npts : 1) * sizeof(*v->width))))
		rc = lm_error_set(LM_ENOMEM, "out of memory");
	if (rc == 0 && v->polar && !(v->rays = view_rays(scan, &v->surf)))
		rc = lm_error_set(LM_ENOMEM, "out of memory");
	if (rc < 0 ||
	    (!v->polar && (rc = lm__surface_prepare(&v->surf)) < 0)) {
		lm__surface_free(&v->surf);
		free(v->pts);
		free(v->width);
		if (v->rays)
			free(v->rays - LM__RAY_PAD);
		v->pts = NULL;
		v->width = NULL;
		v->rays = NULL;
		return rc;
	}
	/* The surface holds the same points in the same order. */
	object_widths(v->width, &v->surf);
	return rc;
}

void lm__view_free(lm__view *v)
{
	lm__surface_free(&v->surf);
	free(v->pts);
	free(v->width);
	if (v->rays)
		free(v->rays - LM__RAY_PAD);
	memset(v, 0, sizeof(*v));
}

void lm__view_check_lanes(const lm__view *v, const lm_point *pts, const float *width,
			  size_t n, size_t stride, const lm_pose *pose, double d,
			  lm__check *out, int lanes)
{
	const lm_scan *s = v->scan;
	double c = cos(pose->theta), sn = sin(pose->theta);
	/* Locals: the counts out holds could alias the scan's and the
	 * surface's. */
	const lm__surface surf = v->surf;
	const double per_m = surf.tol_per_m, top = (double)s->n - 0.5, step = s->step;
	lm__placed blk;
	lm__check acc;
	size_t base;

	memset(&acc, 0, sizeof(acc));
	for (base = 0; base < n; base += LM__PLACE_BLOCK * stride) {
		size_t t, cnt = (n - base + stride - 1) / stride;

		if (cnt > LM__PLACE_BLOCK)
			cnt = LM__PLACE_BLOCK;
		lm__place(&blk, &surf, pts + base, cnt, stride, pose, c, sn);
		/* A polar view: each point against what the scanner saw along
		 * its bearing (align-view-lanes.c). */
		if (v->polar) {
			lm__view_block(&acc, v->rays, &blk, cnt, width ? width + base : NULL, stride,
				       d, per_m, top, step, lanes);
			continue;
		}
		for (t = 0; t < cnt; t++) {
			lm_point q = { blk.x[t], blk.y[t] };
			/* Far points are spread wider by the beam: the match
			 * distance grows with the range as the surface
			 * tolerance does. */
			double dd = d + per_m * blk.rho[t];
			double e = lm__surface_distance(&surf, q, dd + LM__GAP_REACH), e2 = e * e;

			acc.comparable++;
			if (e2 <= dd * dd) {
				/* Biweight: 1 on the surface, 0 at d, smooth between. */
				double w = 1.0 - e2 / (dd * dd);

				acc.matched++;
				acc.closeness += w * w;
			}
		}
	}
	*out = acc;
}

void lm__view_check(const lm__view *v, const lm_point *pts, const float *width,
		    size_t n, size_t stride, const lm_pose *pose, double d,
		    lm__check *out)
{
	lm__view_check_lanes(v, pts, width, n, stride, pose, d, out, 1);
}

double lm__consistency(const lm__view *ref, const lm__view *cur,
		       const lm_pose *pose, double d, size_t stride,
		       size_t *matched)
{
	lm_pose inv = lm_pose_inverse(pose);
	lm__check a, b;
	double den;

	lm__view_check(ref, cur->pts, cur->width, cur->npts, stride, pose, d, &a);
	lm__view_check(cur, ref->pts, ref->width, ref->npts, stride, &inv, d, &b);
	if (matched)
		*matched = a.matched;
	/* Every current point should land on the reference; of the
	 * reference's points, those the current scanner could have seen.
	 * (A reference can be a 360° view of a map, most of it behind the
	 * current scanner.) */
	den = (double)((cur->npts + stride - 1) / stride + b.comparable + b.conflicts);
	if (!(den > 0.0))
		return 0.0;
	/* Seeing through a surface is impossible, so a conflict weighs more
	 * than a landing: a pose that slides two views of a corridor onto
	 * each other (more overlap, a few conflicts) must lose to the true
	 * one. */
	return (a.closeness + b.closeness -
		CONFLICT_WEIGHT * (double)(a.conflicts + b.conflicts)) / den;
}

double lm__landing(const lm__view *ref, const lm__view *cur, const lm_pose *pose, double d)
{
	lm_pose inv = lm_pose_inverse(pose);
	lm__check a, b;
	double den;

	lm__view_check(ref, cur->pts, cur->width, cur->npts, 1, pose, d, &a);
	lm__view_check(cur, ref->pts, ref->width, ref->npts, 1, &inv, d, &b);
	den = (double)(cur->npts + b.comparable + b.conflicts);
	return den > 0.0 ? (a.closeness + b.closeness) / den : 0.0;
}
