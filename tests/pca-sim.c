/* Poses and occlusions for the PCA scan sets (see pca-sim.h). */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pca-sim.h"
#include "test-util.h"

static int free_at(const lm_world *w, double x, double y, double clearance)
{
	long ix, iy;

	if (lm_world_locate(w, x, y, &ix, &iy) < 0 ||
	    lm_world_cell(w, ix, iy) != LM_CELL_FREE)
		return 0;
	return lm_world_clearance(w, x, y, clearance) >= clearance;
}

size_t tu_grid_poses(const lm_world *w, double step, double heading_deg,
		     double clearance, lm_pose **out)
{
	lm_bbox b = lm_world_bbox(w);
	long i0 = (long)ceil(b.xmin / step), i1 = (long)floor(b.xmax / step);
	long j0 = (long)ceil(b.ymin / step), j1 = (long)floor(b.ymax / step);
	size_t nh = (size_t)floor(360.0 / heading_deg + 0.5), n = 0, cap = 0, h;
	lm_pose *p = NULL;
	long i, j;

	for (j = j0; j <= j1; j++)
		for (i = i0; i <= i1; i++) {
			double x = (double)i * step, y = (double)j * step;

			if (!free_at(w, x, y, clearance))
				continue;
			if (n + nh > cap) {
				cap = (n + nh) * 2;
				p = realloc(p, cap * sizeof(*p));
				if (!p)
					abort();
			}
			for (h = 0; h < nh; h++) {
				p[n].x = x;
				p[n].y = y;
				p[n].theta = lm_angle_wrap(LM_DEG2RAD((double)h * heading_deg));
				n++;
			}
		}
	*out = p;
	return n;
}

lm_pose tu_free_pose(const lm_world *w, double clearance)
{
	lm_bbox b = lm_world_bbox(w);
	lm_pose p;

	do {
		p.x = tu_uniform(b.xmin, b.xmax);
		p.y = tu_uniform(b.ymin, b.ymax);
	} while (!free_at(w, p.x, p.y, clearance));
	p.theta = tu_uniform(-M_PI, M_PI);
	return p;
}

lm_pose tu_between_pose(const lm_world *w, double step, double clearance)
{
	for (;;) {
		lm_pose p = tu_free_pose(w, clearance);
		double x0 = floor(p.x / step) * step, y0 = floor(p.y / step) * step;

		if (free_at(w, x0, y0, clearance) && free_at(w, x0 + step, y0, clearance) &&
		    free_at(w, x0, y0 + step, clearance) &&
		    free_at(w, x0 + step, y0 + step, clearance))
			return p;
	}
}

size_t tu_occlude(float *r, size_t n, double share, double near_m, double far_m)
{
	size_t want = (size_t)floor(share * (double)n + 0.5), done = 0, tries = 0;
	unsigned char *hit = calloc(n, 1);

	if (!hit)
		abort();
	while (done < want && tries++ < 1000) {
		size_t width = (size_t)tu_uniform(6.0, 19.0), start, i;
		double d = tu_uniform(near_m, far_m);

		if (width > want - done)
			width = want - done;
		if (width > n)
			width = n;
		start = (size_t)tu_uniform(0.0, (double)(n - width + 1));
		for (i = start; i < start + width; i++)
			if (hit[i])
				break;
		if (i < start + width)
			continue;
		for (i = start; i < start + width; i++) {
			double v = d + tu_gauss(0.01);

			hit[i] = 1;
			if (!(r[i] <= v))
				r[i] = (float)v;
		}
		done += width;
	}
	free(hit);
	return done;
}
