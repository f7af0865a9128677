/* The ray caster and its fan helpers, shared with the LMS model. Not
 * installed. */
#ifndef LM_RAYCAST_PRIVATE_H
#define LM_RAYCAST_PRIVATE_H

#include <stdint.h>

#include "lasmap/raycast.h"
#include "lasmap/scan.h"

/* Codes of the padded grid, one byte per cell. Other values c are the
 * safe jump from anywhere in the cell (its gap to the nearest square that
 * stops a jump), rounded down to jump[c] cells: eighths of a cell up to 8
 * cells, then steps of 3 % (so a long jump loses at most 3 %). */
#define LM__CELL_OCC 255u  /* stops the ray */
#define LM__CELL_EXIT 254u /* the ring around the map: no echo */
#define LM__JUMP_CODES 254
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
	uint8_t *cell;        /* (width + 2) x (height + 2), a ring of exits */
	double jump[LM__JUMP_CODES]; /* jump length of each code (cells) */
	unsigned jump_min;    /* the first code worth a jump (>= 1 cell) */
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

/* Cast n rays from one world point along world bearings (rad) into
 * out[0 .. n-1] (m, +inf = no echo); the point must be finite. */
void lm__raycast_bearings(const lm_raycaster *rc, double x, double y,
			  const double *bearing, size_t n, double max_range,
			  double *out);

#endif
