/**
 * @file lasmap/tracker.h
 * @brief Global localization over a sequence of scans: a multi-hypothesis
 *        tracker seeded by the PCA and kept honest by the odometry.
 *
 * The tracker takes one scan and the odometry step since the previous
 * scan at a time, so that a live client (the GUI's Localize, a lasmapd
 * client) and a batch tool (`lasmap-pca track`) use it alike. It keeps a
 * handful of pose hypotheses, each with a log-weight:
 *
 * - every hypothesis is moved by the odometry step, then aligned to the
 *   world map by a local search on the likelihood field (where the scan's
 *   points land against the map's obstacles), penalised by how far the
 *   search had to move it from where the odometry put it;
 * - it is then scored by a likelihood that also uses the negative
 *   information: a beam whose ray crosses an occupied cell well before
 *   its measured range (the scanner saw through where the map holds a
 *   wall) counts against the pose, which the likelihood field alone
 *   cannot tell in a cluttered real building;
 * - the PCA proposes new hypotheses: every scan while the tracker is not
 *   localized, or when the leader's fit drops (a kidnapping), and every
 *   few scans otherwise, so that a few PCA-seeded hypotheses are always
 *   alive; a newcomer enters a fixed margin below the leader, so that it
 *   must out-score the leader over a few scans to replace it;
 * - hypotheses at the same place are merged, the weakest pruned.
 *
 * The answer is the leader's pose with a state: localized (its share of
 * the weight is high and it explains the scan), ambiguous (other places
 * explain the scans about as well) or lost (nothing explains the scan).
 * Why hypotheses and not particles: docs/tracker.md.
 *
 * All poses REP-103 (m, m, rad, counter-clockwise) in the world frame of
 * the PCA; odometry steps in the robot's frame at the previous scan.
 *
 * A tracker is one thread's work: it starts no threads, and its PCA
 * queries are small BLAS calls, best with lm_pca_blas_threads(1). Use
 * one tracker per thread.
 */
#ifndef LASMAP_TRACKER_H
#define LASMAP_TRACKER_H

#include "lasmap/common.h"
#include "lasmap/pca.h"
#include "lasmap/scan.h"
#include "lasmap/world.h"

LM_BEGIN_DECL

/** What the tracker knows. */
typedef enum lm_tracker_state {
	LM_TRACKER_LOST = 0,      /**< no hypothesis explains the scans */
	LM_TRACKER_AMBIGUOUS = 1, /**< several places explain them alike */
	LM_TRACKER_LOCALIZED = 2  /**< one place does */
} lm_tracker_state;

/** The name of a state: "lost", "ambiguous", "localized". */
LM_EXTERN(const char *) lm_tracker_state_name(lm_tracker_state s);

/** How the tracker works. Initialise with LM_TRACKER_OPTIONS_INIT. */
typedef struct lm_tracker_options {
	unsigned int version;   /**< LM_TRACKER_OPTIONS_VERSION */
	/** Hypotheses kept at most: 24. */
	size_t hypotheses;
	/** PCA candidates turned into hypotheses when not localized (or
	 *  after a drop of the fit): 10. */
	size_t seeds;
	/** ...and, when localized, every `seed_every` scans: 2 (the ones
	 *  kept alive to notice a kidnapping). */
	size_t keep_seeds;
	size_t seed_every;      /**< 8 */
	/** Eigenspace neighbours the PCA proposes per query: 512. */
	size_t proposals;
	/** Beams used per scan, spread evenly over the scan: 90. */
	size_t beams;
	/** Beams farther than this are not used (m): 40. */
	double max_range_m;
	/** Likelihood field: a beam's end d metres from the nearest
	 *  obstacle has likelihood exp(−d² / 2 sigma²) + `floor`: 0.1 m. */
	double sigma_m;
	double floor;           /**< 0.1 */
	/** Negative information: a beam whose ray meets an occupied cell
	 *  more than this before its measured range is contradicted (m):
	 *  0.3 (the walls of a map drawn from scans are thick). 0 = off (the
	 *  likelihood field alone). */
	double through_m;
	/** A contradicted beam's likelihood: 0.05 (below `floor`, not far:
	 *  a pose where the beams meet nothing at all must not beat the
	 *  true pose whose map has a few obstacles too many). */
	double through_likelihood;
	/** How many independent beams a scan is worth: the scan's mean log
	 *  likelihood times this is its evidence (beams of one scan are not
	 *  independent: neighbours see the same wall): 12. */
	double evidence;
	/** Odometry noise (standard deviations): a fixed part per step and
	 *  parts proportional to the step's translation and rotation.
	 *  0.05 m + 0.2 × translation; 2 deg + 0.2 × rotation +
	 *  3 deg per metre. */
	double odom_m;
	double odom_trans;
	double odom_deg;
	double odom_rot;
	double odom_deg_per_m;
	/** A PCA newcomer enters this much log-weight below the leader (20)
	 *  and, after a drop of the fit, this much (15). */
	double entry;
	double entry_lost;
	/** Hypotheses more than this below the leader are dropped: 25. */
	double prune;
	/** One scan lowers a hypothesis by at most this against the scan's
	 *  best: 10 (a place followed for long survives a bad scan). */
	double max_drop;
	/** Localized when the leader's place holds at least this share of
	 *  the weight: 0.95. */
	double localized_share;
	/** ...and has been followed over at least this many odometry steps
	 *  (a single scan can fit a wrong place): 3. */
	size_t min_age;
	/** Lost when the leader's fit (share of its beams explained)
	 *  falls below this: 0.3. A drop below `drop_fit` (0.4) for
	 *  `drop_scans` scans in a row (2) re-seeds as when not localized. */
	double lost_fit;
	double drop_fit;
	size_t drop_scans;
	/** Places closer than these are one (m, deg): 0.25, 5. */
	double merge_m;
	double merge_deg;
	/** Refuse a world whose checksum differs from the one the PCA
	 *  records (1, the default); 0 = accept any. */
	int check_world;
} lm_tracker_options;

#define LM_TRACKER_OPTIONS_VERSION 1
#define LM_TRACKER_OPTIONS_INIT \
	{ LM_TRACKER_OPTIONS_VERSION, 24, 10, 2, 8, 512, 90, 40.0, 0.1, 0.1, \
	  0.3, 0.05, 12.0, 0.05, 0.2, 2.0, 0.2, 3.0, 20.0, 15.0, 25.0, 10.0, 0.95, 3, \
	  0.3, 0.4, 2, 0.25, 5.0, 1 }

/** The answer for one scan. */
typedef struct lm_tracker_estimate {
	lm_pose pose;           /**< the leader's pose */
	lm_tracker_state state;
	/** The leader place's share of the weight, in [0, 1]. */
	double share;
	/** The leader's fit: the share of its beams the map explains. */
	double fit;
	size_t hypotheses;      /**< hypotheses alive */
	/** Scans since the leader was seeded. */
	size_t age;
} lm_tracker_estimate;

/** Opaque tracker. */
typedef struct lm_tracker lm_tracker;

/**
 * A tracker. The PCA and the world are borrowed and must outlive it.
 * @param out receives the tracker (free with lm_tracker_free())
 * @param pca the PCA that proposes places
 * @param world the map the PCA's set was simulated in
 * @param options NULL for the defaults
 * @return 0; LM_EINVAL (a bad option, no PCA or world); LM_EMISMATCH
 *         (the world's checksum is not the one the PCA records); LM_ENOMEM
 */
LM_EXTERN(int) lm_tracker_new(lm_tracker **out, const lm_pca *pca,
			      const lm_world *world,
			      const lm_tracker_options *options);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_tracker_free(lm_tracker *t);

/**
 * One scan and the odometry step since the previous one.
 * @param out receives the estimate
 * @param scan a polar scan in the PCA's geometry (lm_pca_scan_ranges())
 * @param step the odometry motion since the previous scan, in the robot's
 *        frame at the previous scan; NULL = unknown (the first scan, or
 *        odometry lost: the hypotheses are dropped and the PCA re-seeds)
 * @return 0; LM_EINVAL; LM_EMISMATCH (the scan's geometry); LM_ENOMEM
 */
LM_EXTERN(int) lm_tracker_add(lm_tracker *t, lm_tracker_estimate *out,
			      const lm_scan *scan, const lm_pose *step);

/**
 * As lm_tracker_add(), with the scan as N ranges in the PCA's geometry
 * (m; +inf, NaN or not positive for no echo).
 */
LM_EXTERN(int) lm_tracker_add_ranges(lm_tracker *t, lm_tracker_estimate *out,
				     const float *ranges, const lm_pose *step);

/** Forget everything: the next scan starts from an unknown pose. */
LM_EXTERN(void) lm_tracker_reset(lm_tracker *t);

LM_END_DECL

#endif
