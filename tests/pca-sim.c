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
	lm_world_grid_options go = LM_WORLD_GRID_OPTIONS_INIT;
	size_t nh = (size_t)floor(360.0 / heading_deg + 0.5), npts = 0, n = 0, i, h;
	lm_point *pts = NULL;
	lm_pose *p;

	go.step_m = step;
	go.margin_m = clearance;
	if (lm_world_grid(&pts, &npts, w, &go) < 0 ||
	    !(p = malloc((npts * nh ? npts * nh : 1) * sizeof(*p))))
		abort();
	for (i = 0; i < npts; i++)
		for (h = 0; h < nh; h++) {
			p[n].x = pts[i].x;
			p[n].y = pts[i].y;
			p[n].theta = lm_angle_wrap(LM_DEG2RAD((double)h * heading_deg));
			n++;
		}
	free(pts);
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
