/* Synthetic indoor scenes made of closed polygons, and exact analytic
 * ray casting into them, for the alignment tests. Polygon 0 is the
 * outer boundary (free inside); the others are obstacles (free outside). */
#ifndef LM_TEST_SCENE_H
#define LM_TEST_SCENE_H

#include <lasmap.h>

typedef struct tu_segment {
	double x0, y0, x1, y1;
} tu_segment;

typedef struct tu_scene {
	tu_segment seg[512];
	size_t nseg;
	size_t outer_end;   /* segments [0, outer_end) are the boundary */
	lm_bbox box;        /* where free poses are drawn from */
	const char *name;
} tu_scene;

/* A 7 m × 5 m room with a door recess, a cabinet, a table and a round
 * pillar. */
void tu_scene_room(tu_scene *s);
/* A 2 m wide, 14 m corridor with door recesses and a T junction. */
void tu_scene_corridor(tu_scene *s);
/* A 9 m × 8 m hall with slanted walls and random boxes and pillars. */
void tu_scene_clutter(tu_scene *s, unsigned long long seed);

/* 1 if (x, y) is free space at least margin (m) from every surface. */
int tu_scene_is_free(const tu_scene *s, double x, double y, double margin);

/* A scan from pose: n rays over fov_deg (beam 0 on the right), ranges
 * with Gaussian noise sigma (m), quantised to 1 mm; rays beyond
 * max_range are out of range. */
lm_scan *tu_scene_scan(const tu_scene *s, const lm_pose *pose, size_t n,
		       double fov_deg, double max_range, double sigma);

/* A random free pose (uniform in the scene's box, any heading). */
lm_pose tu_scene_random_pose(const tu_scene *s, double margin);

#endif
