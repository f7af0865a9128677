/* Scan storage, geometry and the original's visibility filters. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "scan-private.h"
#include "fast-math.h"
#include "scan-view.h"

static int scan_alloc(lm_scan **out, size_t n)
{
	lm_scan *s;

	if (n == 0 || n > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EINVAL, "a scan holds 1 to %d rays, not %zu",
				    LM_SCAN_MAX_RAYS, n);
	s = calloc(1, sizeof(*s));
	if (!s)
		return lm_error_set(LM_ENOMEM, "out of memory");
	s->range = malloc(n * sizeof(*s->range));
	s->status = malloc(n);
	s->point = malloc(n * sizeof(*s->point));
	if (!s->range || !s->status || !s->point) {
		lm_scan_free(s);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	s->n = n;
	*out = s;
	return 0;
}

static void nan_point(lm_point *p)
{
	p->x = NAN;
	p->y = NAN;
}

int lm_scan_new(lm_scan **out, size_t n, double start_angle, double step,
		double max_range)
{
	lm_scan *s;
	size_t i;
	int rc;

	if (!out || !(step > 0.0) || !isfinite(step) || !isfinite(start_angle) ||
	    !(max_range > 0.0) || !isfinite(max_range))
		return lm_error_set(LM_EINVAL,
				    "scan geometry needs a positive step and maximum range");
	if ((rc = scan_alloc(&s, n)) < 0)
		return rc;
	s->polar = 1;
	s->start_angle = start_angle;
	s->step = step;
	s->max_range = fmin(max_range, LM_SCAN_RANGE_LIMIT_M);
	for (i = 0; i < n; i++) {
		s->range[i] = 0.0;
		s->status[i] = LM_RAY_NO_ECHO;
		nan_point(&s->point[i]);
	}
	*out = s;
	return 0;
}

int lm_scan_new_points(lm_scan **out, const lm_point *points, size_t n)
{
	lm_scan *s;
	double maxr = 0.0;
	size_t i;
	int rc;

	if (!out || !points)
		return lm_error_set(LM_EINVAL, "no points given");
	for (i = 0; i < n; i++)
		if (!isfinite(points[i].x) || !isfinite(points[i].y))
			return lm_error_set(LM_EINVAL, "point %zu is not finite", i);
		else if (!(hypot(points[i].x, points[i].y) <= LM_SCAN_RANGE_LIMIT_M))
			return lm_error_set(LM_EINVAL,
					    "point %zu lies beyond the %g m a scan can hold",
					    i, LM_SCAN_RANGE_LIMIT_M);
	if ((rc = scan_alloc(&s, n)) < 0)
		return rc;
	for (i = 0; i < n; i++) {
		s->point[i] = points[i];
		s->range[i] = hypot(points[i].x, points[i].y);
		s->status[i] = LM_RAY_VALID;
		if (s->range[i] > maxr)
			maxr = s->range[i];
	}
	/* Every point is a measurement, so the nominal limit lies beyond all. */
	s->max_range = maxr > 0.0 ? nextafter(maxr, INFINITY) : 1.0;
	*out = s;
	return 0;
}

/* Bearing a (rad) as a fractional ray index of a view's rays (a full
 * turn brought into [start, start + 2π)). *near: whether u lies within
 * margin of where its ray changes (between two rays, or where the turn
 * wraps), so that a bearing that far off could give another ray. */
static inline double ray_of(double a, double start_angle, double step, double span,
			    double margin, int *near)
{
	double u = (a - start_angle) / step;

	*near = 0;
	if (span >= 2.0 * M_PI - 1e-9) {
		double turn = 2.0 * M_PI / step;

		/* fmod() is u itself within a turn: no call then. */
		if (!(fabs(u) < turn))
			u = fmod(u, turn);
		if (u < -0.5)
			u += turn;
		*near = fabs(u) <= margin || fabs(u - turn) <= margin;
	}
	if (!(fabs(u) < 1e15)) {
		*near = 1;
	} else {
		*near |= fabs(u - (double)lm__ifloor(u) - 0.5) <= margin;
	}
	return u;
}

/* A view's points are placed VIEW_BLOCK at a time (on the stack). */
#define VIEW_BLOCK 256

/* The rays of a view being made, and its points of one block. */
typedef struct view_rays {
	lm_scan *s;
	size_t rays;
	double start_angle, step, span, margin;
	int turn; /* a full turn: the rays found a block at a time */
	lm_pose pose, inv;
	double ic, isn; /* inv's cosine and sine */
	double xy[2 * VIEW_BLOCK], r[VIEW_BLOCK], a[VIEW_BLOCK], ray[VIEW_BLOCK];
} view_rays;

/* A view from pose of rays rays from start_angle by step. */
static int view_start(view_rays *v, const lm_pose *pose, size_t rays, double start_angle,
		      double step, double max_range)
{
	int rc = lm_scan_new(&v->s, rays, start_angle, step, max_range);

	if (rc < 0)
		return rc;
	v->pose = *pose;
	v->inv = lm_pose_inverse(pose);
	v->ic = cos(v->inv.theta);
	v->isn = sin(v->inv.theta);
	v->rays = rays;
	v->start_angle = start_angle;
	v->step = step;
	v->span = step * (double)rays;
	v->turn = v->span >= 2.0 * M_PI - 1e-9;
	v->margin = 2.0 * LM__ATAN2_ERR / fabs(step) + 1e-9;
	return 0;
}

/* The block's nb points (xy, r, a placed) each onto its ray, the nearest
 * kept, the first of equals: a point within (1 mm, max_range) of the
 * viewpoint on the ray nearest its bearing. */
static void view_take(view_rays *v, size_t nb)
{
	/* Locals: the stores into the scan could alias v. */
	lm_scan *s = v->s;
	const double *ray = v->ray, *xy = v->xy, *ra = v->r;
	double *range = s->range;
	unsigned char *status = s->status;
	lm_point *point = s->point;
	const long rays = (long)v->rays;
	const int turn = v->turn;
	size_t i;

	/* A full turn's rays (a loop view's) are found for the whole block
	 * at once, but where a point needs deciding here. */
	if (turn)
		lm__view_rays(v->ray, v->a, v->r, nb, v->start_angle, v->step, v->margin,
			      v->rays, s->max_range);
	for (i = 0; i < nb; i++) {
		double r = ra[i], u, kr = turn ? ray[i] : -2.0;
		long k;
		int near;

		if (kr >= 0.0) {
			k = (long)kr;
		} else if (kr > -2.0) {
			continue; /* no ray, or not within range */
		} else {
			if (!(r > 1e-3 && r < s->max_range))
				continue;
			/* The ray nearest the bearing, as libm's atan2 gives it:
			 * the fast one decides but where the bearing lies so near
			 * the middle between two rays that its error could tip
			 * it. */
			u = ray_of(v->a[i], v->start_angle, v->step, v->span, v->margin, &near);
			if (near)
				u = ray_of(atan2(xy[2 * i + 1], xy[2 * i]), v->start_angle, v->step,
					   v->span, v->margin, &near);
			k = fabs(u) < 1e15 ? lm__round_away(u) : -1; /* else no ray of ours */
			if (k == rays && turn)
				k = 0;
			if (k < 0 || k >= rays)
				continue;
		}
		if (status[k] == LM_RAY_VALID && range[k] <= r)
			continue;
		range[k] = r;
		status[k] = LM_RAY_VALID;
		point[k].x = xy[2 * i];
		point[k].y = xy[2 * i + 1];
	}
}

static void view_done(lm_scan **out, view_rays *v)
{
	v->s->unplaced = 1; /* the points keep their own bearings */
	v->s->pose = v->pose;
	*out = v->s;
}

int lm_scan_new_view(lm_scan **out, const lm_point *points, size_t n,
		     const lm_pose *pose, size_t rays, double start_angle,
		     double step, double max_range)
{
	view_rays v;
	size_t i0;
	int rc;

	if (!pose || (n && !points))
		return lm_error_set(LM_EINVAL, "no pose or points given");
	if ((rc = view_start(&v, pose, rays, start_angle, step, max_range)) < 0)
		return rc;
	for (i0 = 0; i0 < n; i0 += VIEW_BLOCK) {
		size_t nb = n - i0 < VIEW_BLOCK ? n - i0 : VIEW_BLOCK;

		lm__view_points(v.xy, v.r, v.a, points + i0, nb, &v.inv, v.ic, v.isn);
		view_take(&v, nb);
	}
	view_done(out, &v);
	return 0;
}

int lm__scan_new_view_of(lm_scan **out, const lm_scan *const *scans, const lm_pose *poses,
			 size_t n_scans, const lm_pose *pose, size_t rays,
			 double start_angle, double step, double max_range)
{
	view_rays v;
	size_t i, j0;
	int rc;

	if (!pose || (n_scans && (!scans || !poses)))
		return lm_error_set(LM_EINVAL, "no pose or scans given");
	if ((rc = view_start(&v, pose, rays, start_angle, step, max_range)) < 0)
		return rc;
	for (i = 0; i < n_scans; i++) {
		const lm_scan *s = scans[i];
		double c = cos(poses[i].theta), sn = sin(poses[i].theta);

		/* Every ray of the scan, in order; those without a point are
		 * taken by no ray of the view. */
		for (j0 = 0; j0 < s->n; j0 += VIEW_BLOCK) {
			size_t nb = s->n - j0 < VIEW_BLOCK ? s->n - j0 : VIEW_BLOCK;

			lm__view_scan_points(v.xy, v.r, v.a, s->point + j0, s->status + j0, nb,
					     &poses[i], c, sn, &v.inv, v.ic, v.isn);
			view_take(&v, nb);
		}
	}
	view_done(out, &v);
	return 0;
}

/* src's geometry, rays and points into s, of src's size. */
static void copy_into(lm_scan *s, const lm_scan *src)
{
	s->n = src->n;
	s->polar = src->polar;
	s->start_angle = src->start_angle;
	s->step = src->step;
	s->max_range = src->max_range;
	s->pose = src->pose;
	s->timestamp = src->timestamp;
	memcpy(s->range, src->range, src->n * sizeof(*s->range));
	memcpy(s->status, src->status, src->n);
	memcpy(s->point, src->point, src->n * sizeof(*s->point));
	s->unplaced = src->unplaced;
}

int lm_scan_copy(lm_scan **out, const lm_scan *src)
{
	lm_scan *s;
	int rc;

	if (!out || !src)
		return lm_error_set(LM_EINVAL, "no scan given");
	if ((rc = scan_alloc(&s, src->n)) < 0)
		return rc;
	copy_into(s, src);
	*out = s;
	return 0;
}

lm_scan *lm__scan_copy_in(lm__slab *slab, const lm_scan *src)
{
	/* The struct, then the arrays, each on its own 16 bytes. */
	size_t head = (sizeof(lm_scan) + 15) / 16 * 16;
	size_t ranges = (src->n * sizeof(double) + 15) / 16 * 16;
	size_t status = (src->n + 15) / 16 * 16;
	unsigned char *p = lm__slab_alloc(slab, head + ranges + status +
					  src->n * sizeof(lm_point));
	lm_scan *s;

	if (!p)
		return NULL;
	s = (lm_scan *)p;
	s->range = (double *)(p + head);
	s->status = p + head + ranges;
	s->point = (lm_point *)(p + head + ranges + status);
	copy_into(s, src);
	return s;
}

void lm_scan_free(lm_scan *s)
{
	if (!s)
		return;
	free(s->range);
	free(s->status);
	free(s->point);
	free(s);
}

size_t lm_scan_size(const lm_scan *s) { return s->n; }
int lm_scan_is_polar(const lm_scan *s) { return s->polar; }
double lm_scan_start_angle(const lm_scan *s) { return s->polar ? s->start_angle : 0.0; }
double lm_scan_step(const lm_scan *s) { return s->polar ? s->step : 0.0; }
double lm_scan_max_range(const lm_scan *s) { return s->max_range; }
lm_pose lm_scan_pose(const lm_scan *s) { return s->pose; }
void lm_scan_set_pose(lm_scan *s, const lm_pose *p) { s->pose = *p; }
double lm_scan_timestamp(const lm_scan *s) { return s->timestamp; }
void lm_scan_set_timestamp(lm_scan *s, double t) { s->timestamp = t; }

size_t lm_scan_valid_count(const lm_scan *s)
{
	size_t i, n = 0;

	for (i = 0; i < s->n; i++)
		n += s->status[i] == LM_RAY_VALID;
	return n;
}

double lm_scan_angle(const lm_scan *s, size_t i)
{
	if (i >= s->n)
		return NAN;
	if (s->polar)
		return s->start_angle + (double)i * s->step;
	return atan2(s->point[i].y, s->point[i].x);
}

static double bearing(const lm_scan *s, size_t i)
{
	return s->start_angle + (double)i * s->step;
}

static void place_ray(lm_scan *s, size_t i)
{
	double a;

	if (s->status[i] != LM_RAY_VALID) {
		nan_point(&s->point[i]);
		return;
	}
	a = bearing(s, i);
	s->point[i].x = s->range[i] * cos(a);
	s->point[i].y = s->range[i] * sin(a);
}

void lm__scan_bearings(double *cs, const lm_scan *s)
{
	size_t i;

	for (i = 0; i < s->n; i++) {
		double a = bearing(s, i);

		cs[2 * i] = cos(a);
		cs[2 * i + 1] = sin(a);
	}
}

int lm_scan_set_range(lm_scan *s, size_t i, double r)
{
	if (!s || i >= s->n || !s->polar)
		return lm_error_set(LM_EINVAL, "no polar ray %zu", i);
	s->range[i] = r;
	if (isnan(r) || r <= 0.0)
		s->status[i] = LM_RAY_NO_ECHO;
	else if (r >= s->max_range)
		s->status[i] = LM_RAY_OUT_OF_RANGE;
	else
		s->status[i] = LM_RAY_VALID;
	place_ray(s, i);
	return 0;
}

int lm_scan_set_ranges(lm_scan *s, const double *r, size_t n)
{
	size_t i;

	if (!s || !r || n != s->n || !s->polar)
		return lm_error_set(LM_EINVAL, "expected %zu polar readings, got %zu",
				    s ? s->n : 0, n);
	for (i = 0; i < n; i++)
		lm_scan_set_range(s, i, r[i]);
	return 0;
}

int lm_scan_invalidate(lm_scan *s, size_t i, lm_ray_status why)
{
	if (!s || i >= s->n || why == LM_RAY_VALID || why > LM_RAY_FILTERED)
		return lm_error_set(LM_EINVAL, "cannot invalidate ray %zu", i);
	s->status[i] = (unsigned char)why;
	nan_point(&s->point[i]);
	return 0;
}

double lm_scan_range(const lm_scan *s, size_t i)
{
	return i < s->n ? s->range[i] : NAN;
}

lm_ray_status lm_scan_status(const lm_scan *s, size_t i)
{
	return i < s->n ? (lm_ray_status)s->status[i] : LM_RAY_FILTERED;
}

lm_point lm_scan_point(const lm_scan *s, size_t i)
{
	lm_point p = { NAN, NAN };

	return i < s->n ? s->point[i] : p;
}

void lm_scan_rotate(lm_scan *s, double angle)
{
	lm_pose p = { 0.0, 0.0, angle };

	lm_scan_transform(s, &p);
}

void lm_scan_translate(lm_scan *s, double dx, double dy)
{
	size_t i;

	for (i = 0; i < s->n; i++) {
		s->point[i].x += dx;
		s->point[i].y += dy;
	}
	s->unplaced = 1;
}

void lm_scan_transform(lm_scan *s, const lm_pose *p)
{
	double c = cos(p->theta), sn = sin(p->theta);
	size_t i;

	for (i = 0; i < s->n; i++) {
		double x = s->point[i].x, y = s->point[i].y;

		s->point[i].x = p->x + c * x - sn * y;
		s->point[i].y = p->y + sn * x + c * y;
	}
	s->unplaced = 1;
}

void lm_scan_reset_points(lm_scan *s)
{
	size_t i;

	if (!s->polar) {
		/* Points are the measurement of a point scan: rebuild them from
		 * range and bearing is impossible once moved, so keep them. */
		return;
	}
	for (i = 0; i < s->n; i++)
		place_ray(s, i);
	s->unplaced = 0;
}

int lm_scan_bbox(lm_bbox *out, const lm_scan *s)
{
	lm_bbox b = { INFINITY, INFINITY, -INFINITY, -INFINITY };
	size_t i, n = 0;

	for (i = 0; i < s->n; i++) {
		const lm_point *p = &s->point[i];

		if (s->status[i] != LM_RAY_VALID)
			continue;
		n++;
		if (p->x < b.xmin) b.xmin = p->x;
		if (p->x > b.xmax) b.xmax = p->x;
		if (p->y < b.ymin) b.ymin = p->y;
		if (p->y > b.ymax) b.ymax = p->y;
	}
	if (n == 0)
		return lm_error_set(LM_EEMPTY, "the scan has no valid point");
	*out = b;
	return 0;
}

int lm_scan_trim(lm_scan *s2, const lm_scan *s1)
{
	size_t i, first = s1->n, last = s1->n, nside = 0;
	double ax, ay, nx, ny, side = 0.0;
	int filtered = 0;

	for (i = 0; i < s1->n; i++)
		if (s1->status[i] == LM_RAY_VALID) {
			if (first == s1->n)
				first = i;
			last = i;
		}
	if (first == s1->n || first == last)
		return lm_error_set(LM_EEMPTY, "trimming needs two valid points");
	ax = s1->point[first].x;
	ay = s1->point[first].y;
	nx = -(s1->point[last].y - ay);
	ny = s1->point[last].x - ax;
	/* The visible side is where most of s1 lies. */
	for (i = first + 1; i < last; i++)
		if (s1->status[i] == LM_RAY_VALID) {
			side += (s1->point[i].x - ax) * nx + (s1->point[i].y - ay) * ny;
			nside++;
		}
	if (nside == 0 || side == 0.0)
		return 0;
	for (i = 0; i < s2->n; i++) {
		double d;

		if (s2->status[i] != LM_RAY_VALID)
			continue;
		d = (s2->point[i].x - ax) * nx + (s2->point[i].y - ay) * ny;
		if ((side > 0.0 && d < 0.0) || (side < 0.0 && d > 0.0)) {
			s2->status[i] = LM_RAY_FILTERED;
			nan_point(&s2->point[i]);
			filtered++;
		}
	}
	return filtered;
}

/* Mark the points of `b` that sensor `a` cannot see; `b_in_a` places b's
 * sensor frame in a's. Uses the readings, not the moved points, so both
 * scans must be polar. */
static int filter_unseen(const lm_scan *a, lm_scan *b, const lm_pose *b_in_a,
			 double tol)
{
	double fov_lo = a->start_angle - 0.5 * a->step;
	double fov_hi = a->start_angle + ((double)a->n - 0.5) * a->step;
	size_t i;
	int filtered = 0;

	for (i = 0; i < b->n; i++) {
		double ang, r, ba;
		lm_point q, p;
		long k;
		int seen;

		if (b->status[i] != LM_RAY_VALID)
			continue;
		ba = b->start_angle + (double)i * b->step;
		q.x = b->range[i] * cos(ba);
		q.y = b->range[i] * sin(ba);
		p = lm_pose_apply(b_in_a, q);
		ang = atan2(p.y, p.x);
		r = hypot(p.x, p.y);
		/* Bring the bearing into a's field of view if it wraps. */
		while (ang < fov_lo)
			ang += 2.0 * M_PI;
		while (ang >= fov_lo + 2.0 * M_PI)
			ang -= 2.0 * M_PI;
		seen = ang < fov_hi;
		if (seen) {
			k = lround((ang - a->start_angle) / a->step);
			if (k < 0)
				k = 0;
			if (k >= (long)a->n)
				k = (long)a->n - 1;
			/* An occluded point lies behind a's reading; a ray with no
			 * return saw everything up to its maximum range. */
			if (a->status[k] == LM_RAY_VALID)
				seen = r <= a->range[k] + tol;
			else if (a->status[k] == LM_RAY_OUT_OF_RANGE ||
				 a->status[k] == LM_RAY_NO_ECHO)
				seen = r <= a->max_range + tol;
		}
		if (!seen) {
			b->status[i] = LM_RAY_FILTERED;
			nan_point(&b->point[i]);
			filtered++;
		}
	}
	return filtered;
}

int lm_scan_projection_filter(lm_scan *ref, lm_scan *cur,
			      const lm_pose *estimate, double tol)
{
	lm_pose inv;
	lm_scan *ref0 = NULL, *cur0 = NULL;
	int n1, n2, rc;

	if (!ref || !cur || !estimate || !ref->polar || !cur->polar || !(tol >= 0.0))
		return lm_error_set(LM_EINVAL,
				    "the projection filter needs two polar scans");
	/* Filter each against the other's unfiltered readings. */
	if ((rc = lm_scan_copy(&ref0, ref)) < 0 ||
	    (rc = lm_scan_copy(&cur0, cur)) < 0) {
		lm_scan_free(ref0);
		return rc;
	}
	n1 = filter_unseen(ref0, cur, estimate, tol);
	inv = lm_pose_inverse(estimate);
	n2 = filter_unseen(cur0, ref, &inv, tol);
	lm_scan_free(ref0);
	lm_scan_free(cur0);
	return n1 + n2;
}
