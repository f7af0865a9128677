/* The reference surface of an alignment: neighbour links, normals and a
 * grid for nearest-point queries. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "align-private.h"
#include "scan-private.h"
#include "surface-lanes.h"

/* The range quantum's readings are counted this many at a time. */
#define QUANTUM_BLOCK 32

/* lm__range_quantum() of the valid readings r[0..valid-1]. */
static double quantum_of(const double *r, size_t valid)
{
	static const double q[] = { 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001 };
	size_t k;

	if (valid < 10)
		return 0.0;
	/* "Most": well above the half of the readings that a quantum of
	 * half the size would put on its even multiples by chance. The
	 * coarsest quantum that most readings are on; each given up as soon
	 * as the readings left cannot make it most (a scan that has none
	 * reads only part of its readings per quantum), a block at a time:
	 * the answer is whether most are on, whatever the order they are
	 * counted in. */
	for (k = 0; k < sizeof(q) / sizeof(q[0]); k++) {
		size_t on = 0, seen = 0;

		while (seen < valid &&
		       (double)(on + (valid - seen)) >= 0.6 * (double)valid) {
			size_t nb = valid - seen < QUANTUM_BLOCK ? valid - seen : QUANTUM_BLOCK;

			on += lm__quantum_count(r + seen, nb, q[k]);
			seen += nb;
		}
		if ((double)on >= 0.6 * (double)valid)
			return q[k];
	}
	return 0.0;
}

double lm__range_quantum(const lm_scan *scan)
{
	double r[LM_SCAN_MAX_RAYS];
	size_t i, valid = 0;

	if (!scan->range || scan->n > LM_SCAN_MAX_RAYS)
		return 0.0;
	for (i = 0; i < scan->n; i++)
		if (scan->status[i] == LM_RAY_VALID)
			r[valid++] = scan->range[i];
	return quantum_of(r, valid);
}

int lm__surface_build(lm__surface *s, const lm_scan *scan, lm__pool *pool)
{
	const lm_point far = { LM__FAR_M, LM__FAR_M };
	double quantum;
	size_t i, n = 0;
	double *rr, *ray;

	memset(s, 0, sizeof(*s));
	s->pool = pool;
	s->p = malloc(scan->n * sizeof(*s->p));
	s->link = calloc(scan->n, 1);
	s->ray_pt = malloc((scan->n + 2 * LM__RAY_PAD) * sizeof(*s->ray_pt));
	s->ray_xy = malloc((scan->n + 2 * LM__RAY_PAD) * sizeof(*s->ray_xy));
	/* Per point its range and ray, for the links. */
	rr = malloc(2 * scan->n * sizeof(*rr));
	ray = rr ? rr + scan->n : NULL;
	if (s->ray_pt) {
		s->ray_pt += LM__RAY_PAD;
		for (i = 1; i <= LM__RAY_PAD; i++)
			s->ray_pt[-(long)i] = s->ray_pt[scan->n - 1 + i] = -1;
	}
	if (s->ray_xy) {
		s->ray_xy += LM__RAY_PAD;
		for (i = 1; i <= LM__RAY_PAD; i++)
			s->ray_xy[-(long)i] = s->ray_xy[scan->n - 1 + i] = far;
	}
	if (!s->p || !s->link || !s->ray_pt || !s->ray_xy || !rr)
		goto nomem;
	s->nrays = scan->n;
	s->tol_per_m = scan->polar ? scan->step / 8.0 : 0.0;
	s->spacing = scan->polar ? fabs(scan->step) : 0.0;
	s->start_angle = scan->start_angle;
	s->step = scan->step;
	{
		/* Locals: the stores could alias the scan's arrays. */
		const unsigned char *status = scan->status;
		const double *range = scan->range;
		const lm_point *point = scan->point;
		long *ray_pt = s->ray_pt;
		lm_point *ray_xy = s->ray_xy, *p = s->p;
		size_t nr = scan->n;

		for (i = 0; i < nr; i++) {
			ray_pt[i] = -1;
			ray_xy[i] = far;
			if (status[i] != LM_RAY_VALID)
				continue;
			ray_pt[i] = (long)n;
			ray_xy[i] = point[i];
			p[n] = point[i];
			rr[n] = range ? range[i] : 0.0;
			ray[n++] = (double)i;
		}
	}
	s->n = n;
	/* A reading strays by its noise and up to half its quantum (uniform:
	 * σ = q/√12), three sigmas; and across its bearing by a share of the
	 * beam spacing, which grows with the range. rr holds the valid
	 * readings lm__range_quantum() would gather, in its order. */
	quantum = scan->polar && scan->range && scan->n <= LM_SCAN_MAX_RAYS ? quantum_of(rr, n)
									  : 0.0;
	s->tol_m = 3.0 * sqrt(LM__RANGE_NOISE * LM__RANGE_NOISE + quantum * quantum / 12.0);
	lm__surface_links(s->link, &s->p[0].x, rr, ray, n, scan->polar, scan->step);
	free(rr);
	return 0;
nomem:
	free(rr);
	lm__surface_free(s);
	return lm_error_set(LM_ENOMEM, "out of memory");
}

/* The normal of each point from its linked neighbours: two either side,
 * more (up to five) while they span less than a few noise widths, where
 * quantized readings would tilt the fit; none where they do not lie on a
 * line to within the reading's tolerance (clutter, foliage): there the
 * point is matched point to point. The fit itself is
 * lm__normals_fit()'s; here the arrays it reads. */
int lm__surface_normals(lm__surface *s)
{
	const size_t pad = LM__NORMAL_PAD, n = s->n;
	lm__normal_in in;
	double *w, *x, *y, *a, *b, *fx, *fy, *lx, *ly;
	size_t i, first, last;

	if (s->normal || n == 0)
		return 0;
	if (s->normal_ahead) {
		s->normal = s->normal_ahead;
		s->normal_ahead = NULL;
		return 0;
	}
	s->normal = malloc(n * sizeof(*s->normal));
	w = malloc((8 * n + 4 * pad) * sizeof(*w));
	if (!s->normal || !w) {
		free(s->normal);
		free(w);
		s->normal = NULL;
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	x = w + pad;
	y = x + n + 2 * pad;
	a = y + n + pad;
	b = a + n;
	fx = b + n;
	fy = fx + n;
	lx = fy + n;
	ly = lx + n;
	for (i = 1; i <= pad; i++)
		x[-(long)i] = y[-(long)i] = x[n - 1 + i] = y[n - 1 + i] = 0.0;
	/* Run by run of linked points: a normal's neighbours are its run's.
	 * (Locals: the stores could alias the surface's points.) */
	for (first = 0; first < n; first = last + 1) {
		const lm_point *p = s->p;
		const unsigned char *link = s->link;
		lm_point f, l;

		for (last = first; last + 1 < n && link[last]; last++)
			;
		f = p[first];
		l = p[last];
		for (i = first; i <= last; i++) {
			x[i] = p[i].x;
			y[i] = p[i].y;
			a[i] = (double)(i - first);
			b[i] = (double)(last - i);
			fx[i] = f.x;
			fy[i] = f.y;
			lx[i] = l.x;
			ly[i] = l.y;
		}
	}
	in.x = x;
	in.y = y;
	in.a = a;
	in.b = b;
	in.fx = fx;
	in.fy = fy;
	in.lx = lx;
	in.ly = ly;
	in.n = n;
	in.tol_m = s->tol_m;
	in.tol_per_m = s->tol_per_m;
	in.span2 = 16.0 * s->tol_m * s->tol_m;
	lm__normals_fit(&s->normal[0].x, &in);
	free(w);
	return 0;
}

int lm__surface_prepare(lm__surface *s)
{
	double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;
	double w, h, c;
	long reach, cx, cy;
	float *best;
	size_t i, ncell;
	int rc;

	if (s->near || s->n == 0)
		return 0;
	if ((rc = lm__surface_normals(s)) < 0)
		return rc;
	for (i = 0; i < s->n; i++) {
		if (s->p[i].x < xmin) xmin = s->p[i].x;
		if (s->p[i].x > xmax) xmax = s->p[i].x;
		if (s->p[i].y < ymin) ymin = s->p[i].y;
		if (s->p[i].y > ymax) ymax = s->p[i].y;
	}
	/* 6 cm cells while the map stays under 250,000 cells (1 MB); coarser
	 * for scans that reach far. */
	w = xmax - xmin + 2 * LM__NEAR_REACH;
	h = ymax - ymin + 2 * LM__NEAR_REACH;
	c = fmax(0.06, sqrt(w * h / 2.5e5));
	reach = (long)ceil(LM__NEAR_REACH / c);
	s->cell = c;
	s->x0 = xmin - LM__NEAR_REACH;
	s->y0 = ymin - LM__NEAR_REACH;
	s->nx = (long)ceil(w / c) + 1;
	s->ny = (long)ceil(h / c) + 1;
	ncell = (size_t)s->nx * (size_t)s->ny;
	if (s->pool && s->pool->cap < ncell) {
		lm__pool_free(s->pool);
		s->pool->near = malloc(ncell * sizeof(*s->pool->near));
		s->pool->best = malloc(ncell * sizeof(*s->pool->best));
		if (!s->pool->near || !s->pool->best)
			lm__pool_free(s->pool);
		else
			s->pool->cap = ncell;
	}
	if (s->pool) {
		s->near = s->pool->near;
		best = s->pool->best;
	} else {
		s->near = malloc(ncell * sizeof(*s->near));
		best = malloc(ncell * sizeof(*best));
	}
	if (!s->near || !best) {
		if (!s->pool) {
			free(best);
			free(s->near);
		}
		s->near = NULL;
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	memset(s->near, 0xff, ncell * sizeof(*s->near));
	for (i = 0; i < ncell; i++)
		best[i] = INFINITY;
	for (i = 0; i < s->n; i++) {
		long px = (long)floor((s->p[i].x - s->x0) / c);
		long py = (long)floor((s->p[i].y - s->y0) / c);
		long x0 = px - reach < 0 ? 0 : px - reach;
		long x1 = px + reach >= s->nx ? s->nx - 1 : px + reach;

		for (cy = py - reach; cy <= py + reach; cy++) {
			double yc = s->y0 + ((double)cy + 0.5) * c - s->p[i].y;
			float *brow;
			int *nrow;

			if (cy < 0 || cy >= s->ny)
				continue;
			brow = best + (size_t)cy * (size_t)s->nx;
			nrow = s->near + (size_t)cy * (size_t)s->nx;
			for (cx = x0; cx <= x1; cx++) {
				double xc = s->x0 + ((double)cx + 0.5) * c - s->p[i].x;
				float d2 = (float)(xc * xc + yc * yc);

				if (d2 < brow[cx]) {
					brow[cx] = d2;
					nrow[cx] = (int)i;
				}
			}
		}
	}
	if (!s->pool)
		free(best);
	return 0;
}

void lm__pool_free(lm__pool *p)
{
	free(p->near);
	free(p->best);
	memset(p, 0, sizeof(*p));
}

void lm__surface_free(lm__surface *s)
{
	free(s->p);
	free(s->normal);
	free(s->normal_ahead);
	free(s->link);
	if (s->ray_pt)
		free(s->ray_pt - LM__RAY_PAD);
	if (s->ray_xy)
		free(s->ray_xy - LM__RAY_PAD);
	if (!s->pool)
		free(s->near);
	memset(s, 0, sizeof(*s));
}

long lm__surface_nearest(const lm__surface *s, lm_point q, double r, double *d2)
{
	double u = (q.x - s->x0) / s->cell, v = (q.y - s->y0) / s->cell, dx, dy, d;
	long cx, cy;
	int i;

	if (!s->near || !(u >= 0.0 && v >= 0.0 && u < (double)s->nx && v < (double)s->ny))
		return -1;
	cx = (long)u;
	cy = (long)v;
	i = s->near[cy * s->nx + cx];
	if (i < 0)
		return -1;
	dx = s->p[i].x - q.x;
	dy = s->p[i].y - q.y;
	d = dx * dx + dy * dy;
	if (d > r * r)
		return -1;
	*d2 = d;
	return i;
}

double lm__segment_distance(lm_point a, lm_point b, lm_point q)
{
	return sqrt(lm__segment_distance2(a, b, q));
}

double lm__surface_distance(const lm__surface *s, lm_point q, double r)
{
	double d2, d;
	long i = lm__surface_nearest(s, q, r, &d2);

	if (i < 0)
		return INFINITY;
	d = sqrt(d2);
	if (i > 0 && s->link[i - 1])
		d = fmin(d, lm__segment_distance(s->p[i - 1], s->p[i], q));
	if ((size_t)i + 1 < s->n && s->link[i])
		d = fmin(d, lm__segment_distance(s->p[i], s->p[i + 1], q));
	return d;
}
