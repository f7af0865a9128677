/**
 * @file lasmap/trajectory.h
 * @brief Trajectories (timestamped poses) and their evaluation against
 *        ground-truth relations.
 *
 * A trajectory file has one `timestamp x y theta` per line (s, m, m, rad).
 * A relations file (Kümmerle et al. 2009, "On measuring the accuracy of
 * SLAM algorithms") has one `t1 t2 dx dy dz droll dpitch dyaw` per line:
 * the motion from the pose at t1 to the pose at t2 in the frame of t1.
 */
#ifndef LASMAP_TRAJECTORY_H
#define LASMAP_TRAJECTORY_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** A pose at a time. */
typedef struct lm_stamped_pose {
	double t;     /**< (s) */
	lm_pose pose; /**< (m, m, rad) */
} lm_stamped_pose;

/** A ground-truth relative motion. */
typedef struct lm_relation {
	double t1, t2; /**< (s) */
	lm_pose delta; /**< the pose at t2 in the frame of the pose at t1 */
} lm_relation;

/**
 * Write a trajectory, replacing @p path atomically; '.' decimals.
 */
LM_EXTERN(int) lm_trajectory_save(const lm_stamped_pose *poses, size_t n,
				  const char *path);

/**
 * Read a trajectory (plain or gzip). Blank and '#' lines are skipped;
 * anything else must be four finite numbers, else LM_EFORMAT names the
 * line.
 * @param out receives a malloc'd array (free() it)
 * @param n receives its length
 */
LM_EXTERN(int) lm_trajectory_load(lm_stamped_pose **out, size_t *n,
				  const char *path);

/**
 * Read a relations file: eight numbers per line (the 3-D fields dz,
 * droll, dpitch are read and ignored).
 * @param out receives a malloc'd array (free() it)
 */
LM_EXTERN(int) lm_relations_load(lm_relation **out, size_t *n,
				 const char *path);

/**
 * Write relations ("t1 t2 dx dy 0 0 0 dyaw" per line), replacing @p path
 * atomically; '.' decimals.
 */
LM_EXTERN(int) lm_relations_save(const lm_relation *rel, size_t n, const char *path);

/**
 * Check that a trajectory can be looked up by time: at least one pose,
 * finite fields, times strictly increasing.
 * @return 0; LM_EINVAL (no array); LM_EEMPTY (no pose); LM_EFORMAT
 *         naming the first pose (1 = first) whose time is not after the
 *         previous one's, or whose fields are not finite
 */
LM_EXTERN(int) lm_trajectory_check(const lm_stamped_pose *poses, size_t n);

/** How lm_trajectory_pose_at() finds a pose. LM_TRAJECTORY_AT_OPTIONS_INIT. */
typedef struct lm_trajectory_at_options {
	unsigned int version; /**< LM_TRAJECTORY_AT_OPTIONS_VERSION */
	/** A pose this close in time is taken as it is (s): 0.001 (the
	 *  files' microseconds, rounded). */
	double match_s;
	/** Otherwise the pose is interpolated between the poses before and
	 *  after, when they are at most this far apart (s): 0.5; 0 = never. */
	double max_gap_s;
} lm_trajectory_at_options;

#define LM_TRAJECTORY_AT_OPTIONS_VERSION 1
#define LM_TRAJECTORY_AT_OPTIONS_INIT { LM_TRAJECTORY_AT_OPTIONS_VERSION, 0.001, 0.5 }

/** How lm_trajectory_pose_at() found its pose. */
typedef enum lm_trajectory_at_kind {
	LM_TRAJECTORY_AT_MATCHED = 0,     /**< a pose within match_s */
	LM_TRAJECTORY_AT_INTERPOLATED = 1 /**< between two poses within max_gap_s */
} lm_trajectory_at_kind;

/**
 * The pose of a trajectory at time @p t_s: the nearest pose within
 * match_s, else the linear interpolation (the heading by the shorter
 * turn) between the poses before and after when they are within
 * max_gap_s of each other.
 * @param out receives the pose
 * @param kind receives how it was found; NULL = not wanted
 * @param poses a trajectory that passes lm_trajectory_check()
 * @param options NULL for the defaults
 * @return 0; LM_ENOTFOUND when the time is outside the trajectory or in
 *         a wider gap (out untouched); LM_EINVAL (bad options, no array,
 *         non-finite time)
 */
LM_EXTERN(int) lm_trajectory_pose_at(lm_pose *out, lm_trajectory_at_kind *kind,
				     const lm_stamped_pose *poses, size_t n, double t_s,
				     const lm_trajectory_at_options *options);

/** The relation metric over a trajectory. */
typedef struct lm_relation_stats {
	size_t total;      /**< relations given */
	size_t matched;    /**< relations whose two times found a pose */
	double trans_mean; /**< mean translational error (m) */
	double trans_std;  /**< its standard deviation (m) */
	double rot_mean;   /**< mean absolute rotational error (rad) */
	double rot_std;    /**< its standard deviation (rad) */
	double trans_max;  /**< the largest translational error (m) */
	double rot_max;    /**< the largest rotational error (rad) */
} lm_relation_stats;

/**
 * For every relation whose times both match a pose of the trajectory
 * (the nearest pose in time, within @p max_dt_s), compare the estimated
 * relative motion with the relation: the translational error is the
 * length of the difference of the two relative translations, the
 * rotational error the absolute wrapped difference of the angles.
 * @param poses the trajectory, in any order
 * @param max_dt_s the matching tolerance (s), e.g. 0.001
 * @return 0, or LM_EEMPTY when no relation matches (out untouched)
 */
LM_EXTERN(int) lm_relations_evaluate(lm_relation_stats *out,
				     const lm_stamped_pose *poses, size_t n,
				     const lm_relation *rel, size_t nrel,
				     double max_dt_s);

LM_END_DECL

#endif
