/* The simulated LMS's working state, shared by lms-model.c and
 * lms-turn.c. Not installed. */
#ifndef LM_LMS_PRIVATE_H
#define LM_LMS_PRIVATE_H

#include "lasmap/lms-model.h"
#include "raycast-private.h"

typedef struct lm__lms_sim {
	const lm_lms_model *m;
	const lm_raycaster *rc;
	lm__fan fan;         /* the beams' bearings in the sensor frame */
	double quantum;      /* (m) */
	const lm_pose *poses;
	uint64_t first;
	float *ranges;
} lm__lms_sim;

/* Check the model and set up its beams (free s->fan with lm__fan_free). */
int lm__lms_sim_init(lm__lms_sim *s, const lm_lms_model *m,
		     const lm_raycaster *rc);

/* The readings of scan `index` from the exact distances of its beams. */
void lm__lms_readings(const lm__lms_sim *s, const double *exact,
		      uint64_t index, float *out);

#endif
