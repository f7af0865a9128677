/* The ray caster and its fan helpers, shared with the LMS model. Not
 * installed. */
#ifndef LM_RAYCAST_PRIVATE_H
#define LM_RAYCAST_PRIVATE_H

#include <stdint.h>

#include "lasmap/raycast.h"
#include "lasmap/scan.h"

/* Codes of the padded grid. Other values are the safe jump from anywhere
 * in the cell (its gap to the nearest occupied square), in 1/LM__JUMP_UNIT
 * cells. */
#define LM__CELL_OCC 0xFFFFu  /* stops the ray */
#define LM__CELL_EXIT 0xFFFEu /* the ring around the map: no echo */
#define LM__JUMP_MAX 0xFFFDu
#define LM__JUMP_UNIT 16.0
/* Kept between a jump's landing point and any occupied cell (cells), so
 * that rounding in the landing point can never put it inside one. */
#define LM__JUMP_SLACK (1.0 / 64.0)

/* Most rays in one fan (a scan). */
#define LM__FAN_MAX LM_SCAN_MAX_RAYS

struct lm_raycaster {
	size_t width, height; /* the map's cells */
	size_t wp;            /* row length of the padded grid (width + 2) */
	double resolution;    /* (m per cell) */
	lm_pose origin;
	double cos_o, sin_o;
	int accelerate;
	unsigned threads;
	uint16_t *cell;       /* (width + 2) x (height + 2), a ring of exits */
};

/* The sensor-frame directions of a fan of rays. */
typedef struct lm__fan {
	size_t rays;
	double max_range; /* (m) */
	double *cs;       /* cos, sin of each ray's angle */
} lm__fan;

int lm__fan_init(lm__fan *fan, size_t rays, double start_angle, double step,
		 double max_range);
void lm__fan_free(lm__fan *fan);

/* Trace n rays from one origin (padded-grid cell units) along the unit
 * directions dir[2k], dir[2k+1] (grid frame), no farther than tmax cells;
 * out[k] receives the distance in cells or +inf. With jump = 0 every cell
 * is visited; the results are the same either way. */
void lm__trace_rays(const lm_raycaster *rc, double ox, double oy,
		    const double *dir, size_t n, double tmax, int jump,
		    double *out);

/* Cast the fan from one pose into out[0 .. rays-1] (m, +inf = no echo). */
void lm__raycast_fan(const lm_raycaster *rc, const lm__fan *fan,
		     const lm_pose *pose, double *out);

#endif
