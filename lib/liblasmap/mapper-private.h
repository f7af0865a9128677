/* Internals of the incremental mapper: its state, the ways of aligning
 * one step (mapper.c) and loop closing (mapper-loops.c). Not installed. */
#ifndef LM_MAPPER_PRIVATE_H
#define LM_MAPPER_PRIVATE_H

#include "lasmap/mapper.h"

/* An alignment's least-squares information counts each point as an
 * independent measurement; neighbouring points of a scan are anything but
 * (same surface, same calibration), so it is discounted before it meets
 * the odometry's. */
#define LM__INFO_DISCOUNT 1.0
/* With no estimate, an alignment scoring below this is tried again from
 * the previous step's motion and with a wider shift window. */
#define LM__RETRY_SCORE 0.5
#define LM__RETRY_WINDOW_M 2.0
/* Loop closing: a scan is compared with scans at least LOOP_GAP steps
 * older that the trajectory puts within the loop radius, against a local
 * map of LOOP_SPAN scans either side, with wide windows (drift); a match
 * scoring LOOP_SCORE or more becomes a robust edge of the pose graph. */
#define LM__LOOP_GAP 30
#define LM__LOOP_SPAN 2
#define LM__LOOP_SCORE 0.7
#define LM__LOOP_WINDOW_M 2.0
#define LM__LOOP_WINDOW_DEG 45.0
#define LM__LOOP_ROUNDS 2

/* One way of aligning scan i: its motion from scan i-1, with the score
 * and the information of the alignment (in the frame the motion is
 * corrected in: scan i-1's for chain, the predicted pose's for map). */
typedef struct lm__attempt {
	int rc;
	double score;
	lm_pose motion;     /* from scan i-1 */
	lm_pose correction; /* est⁻¹ ⊕ motion: what the alignment changed */
	double info[9];     /* over the correction's parameters */
} lm__attempt;

struct lm_mapper {
	lm_mapper_options o;
	lm_aligner *al, *wide, *loop;
	lm_map *map;            /* the scans (sensor frame) at their poses */
	size_t n, cap;
	lm_stamped_pose *traj;
	lm_pose *odom;          /* the odometry given with each scan */
	unsigned char *has_odom;
	size_t *good, ngood;    /* accepted scans: the map mode's local map */
	lm_pose *step;          /* step[i]: the motion from scan i-1 to i */
	double (*step_info)[9]; /* its information, over its parameters */
	lm_pose last_motion;
	size_t since_loops;     /* scans added since loops were last closed */
	lm_mapper_stats st;
};

/* Information over parameters p given over parameters q, where
 * δq = D δp, D = diag(R(angle), 1): Dᵀ Ω D. */
void lm__reframe_info(double out[9], const double in[9], double angle);

/* A view from pose at of the map's scans idx[0..n-1]. */
int lm__local_view(lm_scan **out, const lm_map *map, const size_t *idx,
		   size_t nidx, const lm_pose *at, double max_range);

/* Loop closing over every scan so far (mapper-loops.c); the trajectory
 * and the map move to the graph's optimum. 0 or LM_ENOMEM. */
int lm__mapper_close_loops(lm_mapper *m);

#endif
