/**
 * @file lasmap/mapper.h
 * @brief Incremental mapping: add scans as the robot drives, get the
 *        corrected poses and the map.
 *
 * Each scan added is aligned to the previous one (or to a view of the
 * last scans' map), starting from the odometry's motion or, without
 * odometry, from the previous motion (the robot goes on as it went) and
 * from no motion, searched about, whichever fits better; when neither
 * fits, from the other motions a robot makes (the last two motions, only
 * their drive, only their turn). A poor fit is tried again by least
 * squares from every few degrees of the rotation window. The alignment's
 * correction is blended with the odometry by their information, so that
 * the odometry decides only along what the scans leave free (a
 * corridor's length). A step whose alignment is rejected (score below
 * min_score, too far from the odometry) takes the odometry with its
 * information; without odometry (refined method), the least-squares fit
 * from the motions above and from no motion, turned through the rotation
 * window, whose points land best, the free-space conflicts aside
 * (outdoors the true pose often has some), with next to no information;
 * unless the odometry's (or the previous motion's) pose contradicts the
 * scans and the alignment's does not, when the alignment is taken. An
 * answer farther from its start than the shift window reaches is none. With loop closing on, places seen before become robust
 * edges of a pose graph whose optimum becomes the trajectory, as it goes
 * and at lm_mapper_finish(). The places are looked up in a grid over the
 * poses, within the loop radius grown by the chain's drift, from
 * keyframes (scans that moved 0.3 of the loop radius or turned 20° from
 * the last that searched); each is aligned by least squares from the
 * predicted pose, with the whole hypothesis search after it only where
 * the drift is large. The alignments run in a thread beside the chain
 * (loop_thread) and are
 * applied a fixed number of scans later, so the trajectory is the same
 * whether the thread ran or not, fast or slow. The callback and every
 * change to the poses happen in the caller's thread.
 *
 * The mapper never prints; lm_mapper_options.progress reports what it
 * does. All poses are REP-103 (m, m, rad), the first scan at the origin.
 */
#ifndef LASMAP_MAPPER_H
#define LASMAP_MAPPER_H

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lasmap/align.h"
#include "lasmap/map.h"
#include "lasmap/trajectory.h"

LM_BEGIN_DECL

/** What a step is aligned to. */
typedef enum lm_mapper_mode {
	LM_MAPPER_CHAIN = 0, /**< the previous scan (the more accurate with loop closing) */
	LM_MAPPER_MAP = 1    /**< a view of the last `window` accepted scans' map */
} lm_mapper_mode;

/** What the mapper is doing, for lm_mapper_progress_cb. */
typedef enum lm_mapper_stage {
	LM_MAPPER_STAGE_STEP = 0, /**< a scan was added and its step decided */
	LM_MAPPER_STAGE_LOOPS = 1 /**< loop closing moved the trajectory */
} lm_mapper_stage;

/** Counts so far (lm_mapper_get_stats()). */
typedef struct lm_mapper_stats {
	size_t scans;         /**< scans added */
	size_t aligned;       /**< steps taken from an alignment */
	size_t rejected;      /**< steps whose alignment was rejected */
	size_t failed;        /**< steps whose every alignment returned an error */
	size_t retried;       /**< zero estimate: steps searched again, wider */
	size_t loops;         /**< loop edges kept by the last optimization */
	size_t loop_outliers; /**< loop edges it discarded */
} lm_mapper_stats;

/**
 * Progress callback: called after each step and after each loop closing.
 * @param stage what happened
 * @param stats the counts after it
 * @param payload lm_mapper_options.payload
 */
typedef void (*lm_mapper_progress_cb)(lm_mapper_stage stage,
				      const lm_mapper_stats *stats, void *payload);

/** Mapper options. Initialise with LM_MAPPER_OPTIONS_INIT. */
typedef struct lm_mapper_options {
	unsigned int version;    /**< LM_MAPPER_OPTIONS_VERSION */
	/** The alignment of each step: LM_ALIGN_OPTIONS_INIT. */
	lm_align_options align;
	/** Start each alignment from the odometry's motion (1) or from no
	 *  estimate (0, the GUI's empty dialog): 1. Without odometry given
	 *  to lm_mapper_add() the estimate is zero whatever this says. */
	int use_odometry;
	/** What a step is aligned to: LM_MAPPER_CHAIN. */
	lm_mapper_mode mode;
	/** Scans in the map mode's local map: 10. */
	unsigned int window;
	/** Alignments scoring below this are rejected (0..1): 0.1. */
	double min_score;
	/** With odometry, alignments departing from it by more than these
	 *  are rejected, and the chain's search looks no farther (but for
	 *  least squares' reach) (m, deg): 0.5, 20. */
	double max_deviation_m, max_deviation_deg;
	/** The odometry's noise per step (m, deg), which decides along what
	 *  the scans do not pin down: 0.1, 5. */
	double odometry_sigma_m, odometry_sigma_deg;
	/** Loop closing (0/1): 1. */
	int loop_closure;
	/** How far apart the trajectory may put two views of one place (m): 3. */
	double loop_radius_m;
	/** Solve the pose graph at most every this many scans when new loop
	 *  edges came; 0 = a schedule that grows with the run (every 25
	 *  scans, or every twentieth of the run so far), so that all the
	 *  solves together cost time linear in the scans: 0. */
	unsigned int loop_every;
	/** Called as the mapper works; NULL = none. */
	lm_mapper_progress_cb progress;
	void *payload;           /**< handed to progress */
	/** Loop alignments tried per keyframe at most, against places seen
	 *  at different times (1..8): 2. */
	unsigned int loop_tries;
	/** Loop alignments in a worker thread beside the chain (1), in the
	 *  caller's thread (0), or in a thread when more than one processor
	 *  is online (-1): -1. The trajectory is the same either way. */
	int loop_thread;
} lm_mapper_options;

#define LM_MAPPER_OPTIONS_VERSION 1
#define LM_MAPPER_OPTIONS_INIT \
	{ LM_MAPPER_OPTIONS_VERSION, LM_ALIGN_OPTIONS_INIT, 1, LM_MAPPER_CHAIN, 10, \
	  0.1, 0.5, 20.0, 0.1, 5.0, 1, 3.0, 0, NULL, NULL, 2, -1 }

/** Opaque incremental mapper. */
typedef struct lm_mapper lm_mapper;

/**
 * A mapper with no scan yet.
 * @param out receives the mapper
 * @param options NULL for the defaults
 * @return 0, LM_EINVAL (an option out of range, named in the detail) or LM_ENOMEM
 */
LM_EXTERN(int) lm_mapper_new(lm_mapper **out, const lm_mapper_options *options);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_mapper_free(lm_mapper *m);

/**
 * Add the next scan (copied; its timestamp is kept) with the odometry's
 * pose when it was taken, align it and place it.
 * @param odometry the odometry's pose (any frame: only differences
 *        between consecutive scans are used), or NULL when there is none
 * @return 0; LM_EINVAL (no scan, non-finite odometry); LM_ENOMEM. A scan
 *         that cannot be aligned is not an error: its step is taken from
 *         the odometry and counted in lm_mapper_stats.
 */
LM_EXTERN(int) lm_mapper_add(lm_mapper *m, const lm_scan *scan,
			     const lm_pose *odometry);

/** What a mapper's alignment makes of a scan alone (its view), made
 *  ahead: see lm_mapper_view_new(). */
typedef struct lm_mapper_view lm_mapper_view;

/**
 * Make ahead what aligning @p scan needs of it alone, on any thread (it
 * touches no mapper), e.g. the thread that reads the scans while the
 * mapper works on the ones before: lm_mapper_add_with_view() then does
 * not make it on the mapper's thread.
 * @return 0 or LM_ENOMEM (LM_EINVAL: no scan)
 */
LM_EXTERN(int) lm_mapper_view_new(lm_mapper_view **out, const lm_scan *scan);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_mapper_view_free(lm_mapper_view *view);

/**
 * Work the mapper queued for its loop worker (a loop search), one piece
 * of it done now on the caller's thread, the thread that adds the scans
 * (between adds: e.g. while it waits for the next scan), so that no core
 * idles. The answers are the same whoever computes them.
 * @return 1 when a piece was done, 0 when none was waiting (or no mapper,
 *         or no loop worker)
 */
LM_EXTERN(int) lm_mapper_help(lm_mapper *m);

/** Steps aligned ahead: see lm_mapper_ahead_new(). */
typedef struct lm_mapper_ahead lm_mapper_ahead;

/**
 * An aligner of steps ahead, for a mapper of these options, to be used on
 * one thread (the one that reads the scans): lm_mapper_ahead_view() makes
 * each scan's view and, with odometry, aligns its step from the scan
 * before it there, as the mapper's first try of that step would (the
 * chain's mode, from the odometry). lm_mapper_add_with_view() then takes
 * that answer instead of aligning again: the same answer, the mapper's
 * thread spared the work. Its alignments use the options' threads, or
 * the caller's alone when that is 0 (the default): the thread it runs on
 * is one of the mapper's several, and a helper's speculative screening
 * would take the core they need.
 * @return 0, LM_ENOMEM or LM_EINVAL (bad options)
 */
LM_EXTERN(int) lm_mapper_ahead_new(lm_mapper_ahead **out, const lm_mapper_options *options);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_mapper_ahead_free(lm_mapper_ahead *ahead);

/**
 * lm_mapper_view_new() of @p scan, with its step from the scan this
 * ahead was given before aligned when both came with odometry (NULL:
 * none). The scans must be given in the order they will be added.
 * @return 0 or LM_ENOMEM (LM_EINVAL: no ahead or scan; the odometry not
 *         finite). An alignment that fails is not kept: the mapper
 *         aligns that step itself.
 */
LM_EXTERN(int) lm_mapper_ahead_view(lm_mapper_view **out, lm_mapper_ahead *ahead,
				    const lm_scan *scan, const lm_pose *odometry);

/**
 * lm_mapper_ahead_view() in two parts, for two threads: this makes the
 * view and notes the step (the scans in the order they will be added,
 * on one thread), lm_mapper_ahead_step() aligns it. A step noted and not
 * aligned is the mapper's to align.
 * @return as lm_mapper_ahead_view()
 */
LM_EXTERN(int) lm_mapper_ahead_read(lm_mapper_view **out, lm_mapper_ahead *ahead,
				    const lm_scan *scan, const lm_pose *odometry);

/** Whether @p view has a step noted and not yet aligned. */
LM_EXTERN(int) lm_mapper_view_pending(const lm_mapper_view *view);

/**
 * Align the step noted in @p view (nothing when none is) with the
 * ahead's aligner number @p aligner (0 or 1): two threads may align
 * steps at once, each with its own number, each step by one of them.
 * Which aligner aligns a step does not change its answer.
 * @return 0, or LM_EINVAL (no ahead or view, no such aligner)
 */
LM_EXTERN(int) lm_mapper_ahead_step(lm_mapper_ahead *ahead, lm_mapper_view *view,
				    unsigned int aligner);

/**
 * lm_mapper_add() with what lm_mapper_view_new() made of the scan; the
 * view is taken over (freed, used or not). Only a matter of time: the
 * mapper is left as lm_mapper_add() would leave it, also with a view of
 * another scan, or NULL.
 */
LM_EXTERN(int) lm_mapper_add_with_view(lm_mapper *m, const lm_scan *scan,
				       const lm_pose *odometry, lm_mapper_view *view);

/**
 * Apply the loop searches still pending (when loop closing is on) and
 * leave the trajectory at the graph's optimum. Scans may still be added
 * afterwards.
 * @return 0, or LM_ENOMEM
 */
LM_EXTERN(int) lm_mapper_finish(lm_mapper *m);

/** Scans added. */
LM_EXTERN(size_t) lm_mapper_size(const lm_mapper *m);

/**
 * The corrected pose of scan @p i (0 = the first scan, at the origin).
 * @return 0, or LM_EINVAL for an index out of range
 */
LM_EXTERN(int) lm_mapper_pose(lm_pose *out, const lm_mapper *m, size_t i);

/**
 * The whole trajectory: the scans' timestamps and corrected poses.
 * @param out receives n = lm_mapper_size() poses
 * @param max room in out
 * @return 0, or LM_EINVAL when max is too small
 */
LM_EXTERN(int) lm_mapper_trajectory(lm_stamped_pose *out, size_t max,
				    const lm_mapper *m);

/** The map: every scan added at its corrected pose. Borrowed; valid
 *  until the next call that changes the mapper. */
LM_EXTERN(const lm_map *) lm_mapper_map(const lm_mapper *m);

/** The counts so far. */
LM_EXTERN(void) lm_mapper_get_stats(lm_mapper_stats *out, const lm_mapper *m);

LM_END_DECL

#endif
