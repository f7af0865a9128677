#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "scene.h"
#include "test-util.h"

static void add_poly(tu_scene *s, const double *xy, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++) {
		tu_segment *g = &s->seg[s->nseg++];

		g->x0 = xy[2 * i];
		g->y0 = xy[2 * i + 1];
		g->x1 = xy[2 * ((i + 1) % n)];
		g->y1 = xy[2 * ((i + 1) % n) + 1];
	}
}

static void add_box(tu_scene *s, double cx, double cy, double w, double h,
		    double rot)
{
	double xy[8], c = cos(rot), sn = sin(rot);
	double px[4] = { -w / 2, w / 2, w / 2, -w / 2 };
	double py[4] = { -h / 2, -h / 2, h / 2, h / 2 };
	int i;

	for (i = 0; i < 4; i++) {
		xy[2 * i] = cx + c * px[i] - sn * py[i];
		xy[2 * i + 1] = cy + sn * px[i] + c * py[i];
	}
	add_poly(s, xy, 4);
}

static void add_pillar(tu_scene *s, double cx, double cy, double r)
{
	double xy[2 * 16];
	int i;

	for (i = 0; i < 16; i++) {
		xy[2 * i] = cx + r * cos(2 * M_PI * i / 16);
		xy[2 * i + 1] = cy + r * sin(2 * M_PI * i / 16);
	}
	add_poly(s, xy, 16);
}

void tu_scene_room(tu_scene *s)
{
	/* Outer wall counter-clockwise, with a door recess in the top wall. */
	static const double outer[] = {
		0, 0, 7, 0, 7, 5, 4.2, 5, 4.2, 5.6, 3.3, 5.6, 3.3, 5, 0, 5,
	};

	memset(s, 0, sizeof(*s));
	s->name = "room";
	add_poly(s, outer, sizeof(outer) / sizeof(outer[0]) / 2);
	s->outer_end = s->nseg;
	add_box(s, 0.4, 2.5, 0.6, 1.6, 0.0);     /* cabinet on the left wall */
	add_box(s, 5.2, 1.5, 1.2, 0.8, 0.3);     /* a table turned a little */
	add_pillar(s, 2.5, 3.6, 0.2);
	s->box.xmin = 0;
	s->box.ymin = 0;
	s->box.xmax = 7;
	s->box.ymax = 5;
}

void tu_scene_corridor(tu_scene *s)
{
	/* A corridor along x from 0 to 14, 2 m wide (y in [0, 2]), with door
	 * recesses 0.3 m deep and a T junction at x = 12..14 going up. */
	static const double outer[] = {
		0, 0, 2.0, 0, 2.0, -0.3, 2.9, -0.3, 2.9, 0, 7.0, 0, 7.0, -0.3,
		7.9, -0.3, 7.9, 0, 14, 0, 14, 6, 12, 6, 12, 2, 9.5, 2, 9.5, 2.3,
		8.6, 2.3, 8.6, 2, 4.5, 2, 4.5, 2.3, 3.6, 2.3, 3.6, 2, 0, 2,
	};

	memset(s, 0, sizeof(*s));
	s->name = "corridor";
	add_poly(s, outer, sizeof(outer) / sizeof(outer[0]) / 2);
	s->outer_end = s->nseg;
	add_box(s, 13.0, 4.5, 0.5, 0.5, 0.0);    /* a bin in the junction */
	s->box.xmin = 0;
	s->box.ymin = 0;
	s->box.xmax = 14;
	s->box.ymax = 2;
}

void tu_scene_clutter(tu_scene *s, unsigned long long seed)
{
	/* A hall whose corners are cut at odd angles. */
	static const double outer[] = {
		0, 0, 8, 0, 9, 1.5, 9, 8, 1.2, 8, 0, 6.5,
	};
	int placed = 0, tries = 0;

	memset(s, 0, sizeof(*s));
	s->name = "clutter";
	add_poly(s, outer, sizeof(outer) / sizeof(outer[0]) / 2);
	s->outer_end = s->nseg;
	s->box.xmin = 0;
	s->box.ymin = 0;
	s->box.xmax = 9;
	s->box.ymax = 8;
	tu_seed(seed);
	while (placed < 12 && tries++ < 1000) {
		double x = tu_uniform(1.0, 8.0), y = tu_uniform(1.0, 7.0);

		if (!tu_scene_is_free(s, x, y, 0.9))
			continue;
		if (placed % 3 == 2)
			add_pillar(s, x, y, tu_uniform(0.1, 0.3));
		else
			add_box(s, x, y, tu_uniform(0.3, 1.0), tu_uniform(0.3, 0.8),
				tu_uniform(0, M_PI));
		placed++;
	}
}

/* Signed crossing test of a horizontal ray to +x from (x, y). */
static int crosses(const tu_segment *g, double x, double y)
{
	if ((g->y0 > y) == (g->y1 > y))
		return 0;
	return x < g->x0 + (y - g->y0) * (g->x1 - g->x0) / (g->y1 - g->y0);
}

static double seg_dist(const tu_segment *g, double x, double y)
{
	double vx = g->x1 - g->x0, vy = g->y1 - g->y0;
	double t = ((x - g->x0) * vx + (y - g->y0) * vy) / (vx * vx + vy * vy);

	if (t < 0) t = 0;
	if (t > 1) t = 1;
	return hypot(x - g->x0 - t * vx, y - g->y0 - t * vy);
}

int tu_scene_is_free(const tu_scene *s, double x, double y, double margin)
{
	size_t i;
	int inside_outer = 0, inside_obst = 0;

	for (i = 0; i < s->nseg; i++) {
		if (seg_dist(&s->seg[i], x, y) < margin)
			return 0;
		if (crosses(&s->seg[i], x, y)) {
			if (i < s->outer_end)
				inside_outer ^= 1;
			else
				inside_obst ^= 1;
		}
	}
	return inside_outer && !inside_obst;
}

static double cast(const tu_scene *s, double ox, double oy, double dx, double dy)
{
	double best = INFINITY;
	size_t i;

	for (i = 0; i < s->nseg; i++) {
		const tu_segment *g = &s->seg[i];
		double ex = g->x1 - g->x0, ey = g->y1 - g->y0;
		double den = dx * ey - dy * ex;
		double t, u;

		if (fabs(den) < 1e-15)
			continue;
		t = ((g->x0 - ox) * ey - (g->y0 - oy) * ex) / den;
		u = ((g->x0 - ox) * dy - (g->y0 - oy) * dx) / den;
		if (t > 1e-9 && u >= 0.0 && u <= 1.0 && t < best)
			best = t;
	}
	return best;
}

lm_scan *tu_scene_scan(const tu_scene *s, const lm_pose *pose, size_t n,
		       double fov_deg, double max_range, double sigma)
{
	double step = LM_DEG2RAD(fov_deg) / (double)(n - 1);
	double start = -LM_DEG2RAD(fov_deg) / 2.0;
	lm_scan *sc = NULL;
	size_t i;

	if (lm_scan_new(&sc, n, start, step, max_range) != 0)
		abort();
	for (i = 0; i < n; i++) {
		double a = pose->theta + start + (double)i * step;
		double r = cast(s, pose->x, pose->y, cos(a), sin(a));

		if (isfinite(r) && r < max_range) {
			r += tu_gauss(sigma);
			r = floor(r * 1000.0 + 0.5) / 1000.0;
		}
		lm_scan_set_range(sc, i, isfinite(r) ? r : max_range);
	}
	lm_scan_set_pose(sc, pose);
	return sc;
}

lm_pose tu_scene_random_pose(const tu_scene *s, double margin)
{
	lm_pose p;

	do {
		p.x = tu_uniform(s->box.xmin, s->box.xmax);
		p.y = tu_uniform(s->box.ymin, s->box.ymax);
	} while (!tu_scene_is_free(s, p.x, p.y, margin));
	p.theta = tu_uniform(-M_PI, M_PI);
	return p;
}
