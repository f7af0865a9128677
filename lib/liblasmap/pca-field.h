/* The world seen as a likelihood field: for every cell, the distance to
 * the nearest obstacle. A live scan scores a pose by how close its
 * points land to obstacles there. Unlike aligning with a scan simulated
 * in the map, it does not punish readings that pass where the map has an
 * obstacle: a real building's map holds chairs, doors and people seen
 * once, and a real scan sees through and past them. Not installed. */
#ifndef LM_PCA_FIELD_H
#define LM_PCA_FIELD_H

#include "lasmap/pose.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"

typedef struct lm__field {
	float *dist_m;  /* width × height, bottom row first; capped */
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

#endif
