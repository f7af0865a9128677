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
	occ = malloc(n);
	d2 = malloc(n * sizeof(*d2));
	f->dist_m = malloc(n * sizeof(*f->dist_m));
	if (!occ || !d2 || !f->dist_m) {
		free(occ);
		free(d2);
		lm__field_free(f);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (i = 0; i < n; i++)
		occ[i] = lm_world_cell(w, (long)(i % width), (long)(i / width)) ==
			 LM_CELL_OCCUPIED;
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
	f->dist_m = NULL;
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
