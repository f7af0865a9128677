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

/* Consecutive points are one surface when the gap is what a surface seen
 * at up to ~80° incidence leaves between two rays, capped; point scans
 * (no step known) get a fixed gap. */
static double max_gap(const lm_scan *scan, double range)
{
	double g = scan->polar ? 6.0 * range * scan->step : 0.0;

	if (g < 0.2)
		g = 0.2;
	return g > 1.0 ? 1.0 : g;
}

static void fit_normal(lm__surface *s, size_t i)
{
	double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0;
	size_t lo = i, hi = i, j, m;

	while (lo > 0 && i - lo < 2 && s->link[lo - 1])
		lo--;
	while (hi + 1 < s->n && hi - i < 2 && s->link[hi])
		hi++;
	m = hi - lo + 1;
	if (m < 2) {
		s->normal[i].x = s->normal[i].y = 0.0;
		return;
	}
	for (j = lo; j <= hi; j++) {
		mx += s->p[j].x;
		my += s->p[j].y;
	}
	mx /= (double)m;
	my /= (double)m;
	for (j = lo; j <= hi; j++) {
		double dx = s->p[j].x - mx, dy = s->p[j].y - my;

		sxx += dx * dx;
		sxy += dx * dy;
		syy += dy * dy;
	}
	{
		/* Direction of the principal axis; the normal is across it. */
		double a = 0.5 * atan2(2.0 * sxy, sxx - syy);

		s->normal[i].x = -sin(a);
		s->normal[i].y = cos(a);
	}
}

int lm__surface_build(lm__surface *s, const lm_scan *scan)
{
	size_t i, n = 0, *ray;
	double xmin = INFINITY, ymin = INFINITY, xmax = -INFINITY, ymax = -INFINITY;

	memset(s, 0, sizeof(*s));
	s->p = malloc(scan->n * sizeof(*s->p));
	s->normal = malloc(scan->n * sizeof(*s->normal));
	s->link = calloc(scan->n, 1);
	ray = malloc(scan->n * sizeof(*ray));
	if (!s->p || !s->normal || !s->link || !ray)
		goto nomem;
	for (i = 0; i < scan->n; i++) {
		const lm_point *p = &scan->point[i];

		if (scan->status[i] != LM_RAY_VALID)
			continue;
		s->p[n] = *p;
		ray[n++] = i;
		if (p->x < xmin) xmin = p->x;
		if (p->x > xmax) xmax = p->x;
		if (p->y < ymin) ymin = p->y;
		if (p->y > ymax) ymax = p->y;
	}
	s->n = n;
	if (n == 0) {
		free(ray);
		return 0;
	}
	for (i = 0; i + 1 < n; i++) {
		double dx = s->p[i + 1].x - s->p[i].x, dy = s->p[i + 1].y - s->p[i].y;
		double g = max_gap(scan, scan->range[ray[i]]);

		/* One missing ray between them is tolerated, not more. */
		s->link[i] = (!scan->polar || ray[i + 1] - ray[i] <= 2) &&
			     dx * dx + dy * dy <= g * g;
	}
	free(ray);
	ray = NULL;
	for (i = 0; i < n; i++)
		fit_normal(s, i);

	{
		/* 5 cm cells while the map stays under ~1 M cells; coarser for
		 * scans that reach far. */
		double w = xmax - xmin + 2 * LM__NEAR_REACH, h = ymax - ymin + 2 * LM__NEAR_REACH;
		double c = fmax(0.05, sqrt(w * h / 1e6));
		long reach = (long)ceil(LM__NEAR_REACH / c), cx, cy;
		float *best;
		size_t ncell;

		s->cell = c;
		s->x0 = xmin - LM__NEAR_REACH;
		s->y0 = ymin - LM__NEAR_REACH;
		s->nx = (long)ceil(w / c) + 1;
		s->ny = (long)ceil(h / c) + 1;
		ncell = (size_t)s->nx * (size_t)s->ny;
		s->near = malloc(ncell * sizeof(*s->near));
		best = malloc(ncell * sizeof(*best));
		if (!s->near || !best) {
			free(best);
			goto nomem;
		}
		memset(s->near, 0xff, ncell * sizeof(*s->near));
		for (i = 0; i < ncell; i++)
			best[i] = INFINITY;
		for (i = 0; i < n; i++) {
			long px = (long)floor((s->p[i].x - s->x0) / s->cell);
			long py = (long)floor((s->p[i].y - s->y0) / s->cell);

			for (cy = py - reach; cy <= py + reach; cy++) {
				double yc = s->y0 + ((double)cy + 0.5) * s->cell - s->p[i].y;

				if (cy < 0 || cy >= s->ny)
					continue;
				for (cx = px - reach; cx <= px + reach; cx++) {
					double xc = s->x0 + ((double)cx + 0.5) * s->cell - s->p[i].x;
					float d2 = (float)(xc * xc + yc * yc);
					size_t k = (size_t)cy * (size_t)s->nx + (size_t)cx;

					if (cx < 0 || cx >= s->nx || d2 >= best[k])
						continue;
					best[k] = d2;
					s->near[k] = (int)i;
				}
			}
		}
		free(best);
	}
	return 0;
nomem:
	free(ray);
	lm__surface_free(s);
	return lm_error_set(LM_ENOMEM, "out of memory");
}

void lm__surface_free(lm__surface *s)
{
	free(s->p);
	free(s->normal);
	free(s->link);
	free(s->near);
	memset(s, 0, sizeof(*s));
}

long lm__surface_nearest(const lm__surface *s, lm_point q, double r, double *d2)
{
	double u = (q.x - s->x0) / s->cell, v = (q.y - s->y0) / s->cell, dx, dy, d;
	long cx, cy;
	int i;

	if (!(u >= 0.0 && v >= 0.0 && u < (double)s->nx && v < (double)s->ny))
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

static double segment_distance(lm_point a, lm_point b, lm_point q)
{
	double vx = b.x - a.x, vy = b.y - a.y, wx = q.x - a.x, wy = q.y - a.y;
	double l2 = vx * vx + vy * vy, t = l2 > 0 ? (wx * vx + wy * vy) / l2 : 0;

	if (t < 0) t = 0;
	if (t > 1) t = 1;
	wx -= t * vx;
	wy -= t * vy;
	return sqrt(wx * wx + wy * wy);
}

double lm__surface_distance(const lm__surface *s, lm_point q, double r)
{
	double d2, d;
	long i = lm__surface_nearest(s, q, r, &d2);

	if (i < 0)
		return INFINITY;
	d = sqrt(d2);
	if (i > 0 && s->link[i - 1])
		d = fmin(d, segment_distance(s->p[i - 1], s->p[i], q));
	if ((size_t)i + 1 < s->n && s->link[i])
		d = fmin(d, segment_distance(s->p[i], s->p[i + 1], q));
	return d;
}

double lm__surface_overlap(const lm__surface *s, const lm_point *pts, size_t n,
			   const lm_pose *pose, double d, size_t *matched)
{
	double c = cos(pose->theta), sn = sin(pose->theta);
	/* The nearest point can be up to half a grazing gap away from where
	 * the surface is within d. */
	double r = d + LM__GAP_REACH;
	size_t i, m = 0;

	for (i = 0; i < n; i++) {
		lm_point q = { pose->x + c * pts[i].x - sn * pts[i].y,
			       pose->y + sn * pts[i].x + c * pts[i].y };

		if (lm__surface_distance(s, q, r) <= d)
			m++;
	}
	if (matched)
		*matched = m;
	return n ? (double)m / (double)n : 0.0;
}
