/* The likelihood field of the verified PCA localization. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "edt.h"
#include "lasmap/errors.h"
#include "pca-field.h"

/* Beyond this the field is flat: such a point is simply not on an
 * obstacle, however far. */
#define FIELD_CAP_M 1.0

int lm__field_build(lm__field *f, const lm_world *w)
{
	size_t width = lm_world_width(w), height = lm_world_height(w), i, n;
	unsigned char *occ;
	double *d2, res = lm_world_resolution(w);
	int rc;

	n = width * height;
	f->like = NULL;
	f->like8 = NULL;
	f->free = malloc(n);
	occ = malloc(n);
	d2 = malloc(n * sizeof(*d2));
	f->dist_m = malloc(n * sizeof(*f->dist_m));
	if (!occ || !d2 || !f->dist_m || !f->free) {
		free(occ);
		free(d2);
		lm__field_free(f);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (i = 0; i < n; i++) {
		lm_cell c = lm_world_cell(w, (long)(i % width), (long)(i / width));

		occ[i] = c == LM_CELL_OCCUPIED;
		f->free[i] = c == LM_CELL_FREE;
	}
	rc = lm__edt_squared(d2, occ, width, height);
	if (rc == 0)
		for (i = 0; i < n; i++) {
			double d = sqrt(d2[i]) * res;

			f->dist_m[i] = (float)(d < FIELD_CAP_M ? d : FIELD_CAP_M);
		}
	free(occ);
	free(d2);
	if (rc < 0) {
		lm__field_free(f);
		return rc;
	}
	f->width = width;
	f->height = height;
	f->resolution = res;
	f->origin = lm_world_origin(w);
	return 0;
}

void lm__field_free(lm__field *f)
{
	free(f->dist_m);
	free(f->like);
	free(f->like8);
	free(f->free);
	f->dist_m = NULL;
	f->like = NULL;
	f->like8 = NULL;
	f->free = NULL;
}

double lm__field_open_at(const lm__field *f, double gx, double gy, double c,
			 double s, double from_m, double to_m)
{
	double t = from_m, cell = 1.0 / f->resolution;

	while (t < to_m) {
		double x = gx + t * c * cell, y = gy + t * s * cell, d;

		if (!(x >= 0.0 && y >= 0.0 && x < (double)f->width && y < (double)f->height))
			return INFINITY; /* off the map: unknown, not open */
		d = f->dist_m[(size_t)y * f->width + (size_t)x];
		if (d >= LM__FIELD_OPEN_M)
			return t;
		/* The distance grows by at most the way travelled. */
		t += fmax(LM__FIELD_OPEN_M - d, f->resolution);
	}
	return INFINITY;
}

int lm__field_crossed(const lm__field *f, double gx, double gy, double c,
		      double s, double from_m, double to_m)
{
	return isfinite(lm__field_open_at(f, gx, gy, c, s, from_m, to_m));
}

double lm__field_like(const lm__field *f, const lm_scanset_info *g,
		      const float *ranges, const lm_pose *pose, double sigma_m)
{
	double k = -0.5 / (sigma_m * sigma_m);
	lm_pose inv = lm_pose_inverse(&f->origin), at = lm_pose_compose(&inv, pose);
	double sum = 0.0, cell = 1.0 / f->resolution, half = 0.5 * f->resolution;
	double c0 = cos(at.theta + g->start_angle), s0 = sin(at.theta + g->start_angle);
	double cs = cos(g->step), ss = sin(g->step), c = c0, s = s0, t;
	size_t i, valid = 0;

	for (i = 0; i < g->rays; i++) {
		double r = ranges[i], x, y;

		if (r > 0.0 && r < g->max_range) {
			valid++;
			/* Bilinear between cell centres: the climb needs a
			 * field that changes with every step, not by cells. */
			x = (at.x + r * c) * cell - 0.5;
			y = (at.y + r * s) * cell - 0.5;
			if (x >= 0.0 && y >= 0.0 && x < (double)f->width - 1.0 &&
			    y < (double)f->height - 1.0) {
				size_t ix = (size_t)x, iy = (size_t)y, o = iy * f->width + ix;
				double fx = x - (double)ix, fy = y - (double)iy;
				const float *L = f->dist_m;
				double d = (1.0 - fy) * ((1.0 - fx) * L[o] + fx * L[o + 1]) +
					   fy * ((1.0 - fx) * L[o + f->width] +
						 fx * L[o + f->width + 1]);

				/* To the cell's face, not its centre: a ray that
				 * stops on an occupied cell's edge has hit it, so
				 * the climb does not pull an exact pose half a
				 * cell into the wall. */
				d = d > half ? d - half : 0.0;
				sum += exp(k * d * d);
			}
		}
		/* The next ray's direction by rotation, not a cos and a sin. */
		t = c * cs - s * ss;
		s = s * cs + c * ss;
		c = t;
	}
	return valid ? sum / (double)valid : 0.0;
}

int lm__field_set_sigma(lm__field *f, double sigma_m)
{
	size_t i, n = f->width * f->height;
	double k = -0.5 / (sigma_m * sigma_m);

	free(f->like);
	free(f->like8);
	f->like = malloc(n * sizeof(*f->like));
	f->like8 = malloc(n);
	if (!f->like || !f->like8)
		return lm_error_set(LM_ENOMEM, "out of memory");
	for (i = 0; i < n; i++) {
		f->like[i] = (float)exp(k * (double)f->dist_m[i] * (double)f->dist_m[i]);
		f->like8[i] = (uint8_t)floor(255.0 * (double)f->like[i] + 0.5);
	}
	return 0;
}

double lm__field_fit(const lm__field *f, const lm_scanset_info *g,
		     const float *ranges, const float *expected,
		     const lm_pose *pose, double tol_m, double penalty)
{
	lm_pose inv = lm_pose_inverse(&f->origin), at = lm_pose_compose(&inv, pose);
	double sum = 0.0, cell = 1.0 / f->resolution, cap = g->max_range;
	size_t i, valid = 0;

	for (i = 0; i < g->rays; i++) {
		double r = ranges[i], a, x, y, cr, sr, rc;

		if (!(r > 0.0) || !isfinite(r))
			continue;
		a = at.theta + g->start_angle + (double)i * g->step;
		cr = cos(a);
		sr = sin(a);
		rc = r < cap ? r : cap;
		if (penalty > 0.0 && (double)expected[i] < rc - tol_m &&
		    lm__field_crossed(f, at.x * cell, at.y * cell, cr, sr, expected[i],
				      rc - tol_m)) {
			sum -= penalty;
			if (r < cap)
				valid++;
			continue;
		}
		if (r >= cap)
			continue; /* seen free up to the cap: only the ray's term */
		valid++;
		x = (at.x + r * cr) * cell;
		y = (at.y + r * sr) * cell;
		if (!(x >= 0.0 && y >= 0.0 && x < (double)f->width && y < (double)f->height))
			continue;
		sum += f->like[(size_t)y * f->width + (size_t)x];
	}
	return valid ? sum / (double)valid : 0.0;
}

double lm__field_score(const lm__field *f, const lm_scanset_info *g,
		       const float *ranges, const lm_pose *pose, double sigma_m)
{
	/* The scanner's pose in the grid's frame. */
	lm_pose inv = lm_pose_inverse(&f->origin), at = lm_pose_compose(&inv, pose);
	double k = -0.5 / (sigma_m * sigma_m), sum = 0.0, cell = 1.0 / f->resolution;
	size_t i, valid = 0;

	for (i = 0; i < g->rays; i++) {
		double r = ranges[i], a, x, y, d;
		long ix, iy;

		if (!(r > 0.0 && r < g->max_range))
			continue;
		valid++;
		a = at.theta + g->start_angle + (double)i * g->step;
		x = (at.x + r * cos(a)) * cell;
		y = (at.y + r * sin(a)) * cell;
		/* Off the grid (or not a number): no obstacle to land on. The
		 * test comes before the conversion, which would overflow. */
		if (!(x >= 0.0 && y >= 0.0 && x < (double)f->width && y < (double)f->height))
			continue;
		ix = (long)x;
		iy = (long)y;
		d = f->dist_m[(size_t)iy * f->width + (size_t)ix];
		sum += exp(k * d * d);
	}
	return valid ? sum / (double)valid : 0.0;
}
