/* The scan likelihood of the tracker: a likelihood field (where the
 * beams end against the map's obstacles) with the negative information
 * of the rays (a beam that passes through an occupied cell well before
 * its end counts against the pose), and a local search on the field.
 * Shared with bench/track-amcl.c, the uniform-cloud baseline, so that
 * both filters score poses alike. Not installed. */
#ifndef LM_TRACK_MODEL_H
#define LM_TRACK_MODEL_H

#include <stddef.h>

#include "lasmap/pose.h"
#include "lasmap/raycast.h"
#include "lasmap/scan.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"

/* Entries of the table of log-likelihoods by distance. */
#define LM__TRACK_TABLE 512

typedef struct lm__track_params {
	double sigma_m;            /* likelihood field's deviation */
	double floor;              /* added to every beam's likelihood */
	double through_m;          /* 0 = no negative information */
	double through_likelihood; /* of a contradicted beam */
} lm__track_params;

typedef struct lm__track_model {
	float *dist_m;          /* width × height, bottom row first, capped */
	size_t width, height;
	double resolution, cap_m;
	double radius_m;        /* the obstacles' drawn radius found */
	lm_pose origin, to_grid; /* the grid's origin and its inverse */
	lm_raycaster *rc;
	lm__track_params p;
	double norm;            /* log(1 + floor): a perfect beam scores 0 */
	double through_ll;      /* log-likelihood of a contradicted beam */
	float table[LM__TRACK_TABLE + 1]; /* log-likelihood by distance */
} lm__track_model;

/* The beams of one scan that a pose is scored by: ranges and sensor
 * frame directions. */
typedef struct lm__track_beams {
	size_t n;
	float r[LM_SCAN_MAX_RAYS];
	float c[LM_SCAN_MAX_RAYS];
	float s[LM_SCAN_MAX_RAYS];
	float a[LM_SCAN_MAX_RAYS]; /* sensor frame angle (rad) */
} lm__track_beams;

/* 0, LM_EINVAL or LM_ENOMEM. One caster thread: the tracker is one
 * thread's work. */
int lm__track_model_init(lm__track_model *m, const lm_world *w,
			 const lm__track_params *p);
void lm__track_model_free(lm__track_model *m);

/* Up to `want` beams spread evenly over the valid rays of `ranges`
 * (finite, > 0, below max_range_m) in geometry g. */
void lm__track_beams_pick(lm__track_beams *b, const float *ranges,
			  const lm_scanset_info *g, size_t want,
			  double max_range_m);

/* Mean log-likelihood of the beams' ends seen from pose (field only): in
 * [log(floor) - norm, 0]; 0 beams: 0. */
double lm__track_field(const lm__track_model *m, const lm__track_beams *b,
		       const lm_pose *pose);

/* As lm__track_field(), with the contradicted beams at through_ll; *fit
 * (may be NULL) receives the share of beams that end within 2 sigma of
 * an obstacle and are not contradicted. */
double lm__track_score(const lm__track_model *m, const lm__track_beams *b,
		       const lm_pose *pose, double *fit);

/* The prior of a local search: a pose and its deviations. */
typedef struct lm__track_prior {
	lm_pose at;
	double sigma_m, sigma_rad;
} lm__track_prior;

/* 0.5 × the squared Mahalanobis distance of pose from the prior, in the
 * prior's frame. */
double lm__track_prior_cost(const lm__track_prior *pr, const lm_pose *pose);

/* Hill climbing from `start` on evidence × lm__track_field() − the
 * prior's cost, from steps of step_m and step_rad halved down to
 * a centimetre. Returns the pose found. */
lm_pose lm__track_refine(const lm__track_model *m, const lm__track_beams *b,
			 const lm_pose *start, const lm__track_prior *pr,
			 double evidence, double step_m, double step_rad);

/* The local search of a hypothesis moved by the odometry: hill climbs
 * from the best two of five headings around the prior's. */
lm_pose lm__track_align(const lm__track_model *m, const lm__track_beams *b,
			const lm__track_prior *pr, double evidence);

#endif
