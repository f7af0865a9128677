/* What the parts of lasmap-map share: its settings, the log's scans, the
 * mapper's state, and the steps and loops it computes. */
#ifndef LM_MAP_TOOL_H
#define LM_MAP_TOOL_H

#include <lasmap.h>

enum mode { MODE_AUTO, MODE_CHAIN, MODE_MAP };
enum laser { LASER_AUTO, LASER_FRONT, LASER_REAR, LASER_ROBOT };

typedef struct settings {
	const char *log, *trajectory, *pgm, *eps, *yaml, *save_map;
	lm_map_convention convention;
	double resolution_m;
	int odometry;
	lm_align_options align;
	enum mode mode;
	unsigned int window;
	double min_score;
	double max_dev_m, max_dev_deg;
	double odo_sigma_m, odo_sigma_deg;
	enum laser laser;
	double max_range_m;
	int quiet;
	int loops;
	double loop_radius_m;
} settings;

#define DEFAULT_WINDOW 10
#define DEFAULT_MIN_SCORE 0.1
#define DEFAULT_MAX_DEV_M 0.5
#define DEFAULT_MAX_DEV_DEG 20.0
#define DEFAULT_ODO_SIGMA_M 0.1
#define DEFAULT_ODO_SIGMA_DEG 5.0
/* An alignment's least-squares information counts each point as an
 * independent measurement; neighbouring points of a scan are anything but
 * (same surface, same calibration), so it is discounted before it meets
 * the odometry's. */
#define INFO_DISCOUNT 100.0
/* With no estimate, an alignment scoring below this is tried again from
 * the previous step's motion and with a wider shift window. */
#define RETRY_SCORE 0.5
#define RETRY_WINDOW_M 2.0
/* Loop closing: a scan is compared with scans at least LOOP_GAP steps
 * older that the trajectory puts within the loop radius, against a local
 * map of LOOP_SPAN scans either side, with wide windows (drift); a match
 * scoring LOOP_SCORE or more becomes a robust edge of the pose graph. */
#define DEFAULT_LOOP_RADIUS_M 3.0
#define LOOP_GAP 30
#define LOOP_SPAN 2
#define LOOP_SCORE 0.7
#define LOOP_WINDOW_M 2.0
#define LOOP_WINDOW_DEG 45.0
#define LOOP_ROUNDS 2

/* The scans of the log with their odometry and times. */
typedef struct logscans {
	lm_scan **scan;
	lm_pose *odom;
	size_t n, cap;
} logscans;

/* One way of aligning scan i: its motion from scan i-1, with the score
 * and the information of the alignment (in the frame the motion is
 * corrected in: scan i-1's for chain, the predicted pose's for map). */
typedef struct attempt {
	int rc;
	double score;
	lm_pose motion;     /* from scan i-1 */
	lm_pose correction; /* est⁻¹ ⊕ motion: what the alignment changed */
	double info[9];     /* over the correction's parameters */
} attempt;

typedef struct mapper {
	const settings *st;
	logscans *ls;
	lm_aligner *al, *wide;
	lm_map *map;
	lm_stamped_pose *traj;
	size_t *good, ngood;   /* accepted scans: the map mode's local map */
	lm_pose *step;         /* step[i]: the motion from scan i-1 to i */
	double (*step_info)[9];/* its information, over its parameters */
} mapper;

/* Information over parameters p given over parameters q, where
 * δq = D δp, D = diag(R(angle), 1): Dᵀ Ω D. */
void map_reframe_info(double out[9], const double in[9], double angle);

/* A view from pose at of the map's scans idx[0..n-1]. */
int map_local_view(lm_scan **out, const lm_map *map, const size_t *idx,
		   size_t nidx, const lm_pose *at, double max_range);

/* The ways of aligning one step, and what to make of them (map-steps.c). */
void map_try_align(mapper *m, size_t i, enum mode mode, const lm_pose *est,
		   lm_aligner *al, attempt *out);
void map_try_skip(mapper *m, size_t i, const lm_pose *est, attempt *out);
int map_acceptable(const mapper *m, const attempt *a, const lm_pose *est);
lm_pose map_fuse_odometry(const mapper *m, const attempt *a, const lm_pose *est,
			  double info_out[9]);
void map_fallback_info(const mapper *m, double info[9]);

/* Loop closing (map-loops.c): returns the loop edges kept. */
size_t map_close_loops(mapper *m, lm_aligner *al, size_t *outliers);

#endif
