/* The world seen as a likelihood field: for every cell, the distance to
 * the nearest obstacle. A live scan scores a pose by how close its
 * points land to obstacles there. Unlike aligning with a scan simulated
 * in the map, it does not punish readings that pass where the map has an
 * obstacle: a real building's map holds chairs, doors and people seen
 * once, and a real scan sees through and past them. Not installed. */
#ifndef LM_PCA_FIELD_H
#define LM_PCA_FIELD_H

#include <stdint.h>

#include "lasmap/pose.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"

typedef struct lm__field {
	float *dist_m;  /* width × height, bottom row first; capped */
	float *like;    /* exp(-d² / 2σ²) of dist_m: lm__field_set_sigma() */
	uint8_t *like8; /* the same in 255ths: a quarter of the memory for
			 * the grid's many look-ups */
	unsigned char *free; /* 1 where the cell is seen free */
	size_t width, height;
	double resolution;
	lm_pose origin;
} lm__field;

/* 0 or LM_ENOMEM. */
int lm__field_build(lm__field *f, const lm_world *w);
void lm__field_free(lm__field *f);

/* Mean over the valid rays (finite, below the maximum range) of
 * exp(-d² / 2σ²), d the distance from the ray's end, seen from `pose`,
 * to the nearest obstacle: in [0, 1], 0 when no ray is valid. */
double lm__field_score(const lm__field *f, const lm_scanset_info *g,
		       const float *ranges, const lm_pose *pose, double sigma_m);

/* The clearance that tells open space: a ray counts against a pose
 * only if, after meeting an obstacle, it reaches a point this far from
 * every obstacle before its reading. A ray that only runs along or
 * inside a real map's thick, ragged walls up to its reading does not:
 * such a map's walls are bands several cells wide, which rays at a
 * shallow angle enter long before their reading. */
#define LM__FIELD_OPEN_M 0.2

/* Whether the ray from grid-frame cell coordinates (gx, gy), direction
 * (c, s), passes a point at least LM__FIELD_OPEN_M from any obstacle
 * between from_m and to_m (m along the ray). */
int lm__field_crossed(const lm__field *f, double gx, double gy, double c,
		      double s, double from_m, double to_m);

/* Where the march of lm__field_crossed() from from_m first stands in
 * open space (m along the ray), or +inf if it does not before to_m:
 * lm__field_crossed(..., from_m, t) is 1 exactly when the result is
 * below t, for every t <= to_m (the march's steps do not depend on
 * where it ends), so a table of these answers the test in O(1). */
double lm__field_open_at(const lm__field *f, double gx, double gy, double c,
			 double s, double from_m, double to_m);

/* lm__field_score() with the distance interpolated between cell
 * centres (bilinear), for a climb that must feel every step. */
double lm__field_like(const lm__field *f, const lm_scanset_info *g,
		      const float *ranges, const lm_pose *pose, double sigma_m);

/* Fill f->like and f->like8 for sigma_m: 0 or LM_ENOMEM. */
int lm__field_set_sigma(lm__field *f, double sigma_m);

/* The fit with negative information, which the verified and the
 * exhaustive methods score poses by: as lm__field_score() (needs
 * f->like), except that a ray whose expected range (`expected`, cast in
 * the map from `pose`) is shorter by more than tol_m than its reading
 * (capped at g->max_range) and which crossed into open space beyond
 * (lm__field_crossed()) passed through an obstacle the scanner saw
 * through: it counts -penalty instead. Rays without a reading (not finite, not
 * positive) count for nothing; the mean is over the rays below the
 * maximum range. Not clamped: in [-penalty·rays/valid, 1]. */
double lm__field_fit(const lm__field *f, const lm_scanset_info *g,
		     const float *ranges, const float *expected,
		     const lm_pose *pose, double tol_m, double penalty);

#endif
