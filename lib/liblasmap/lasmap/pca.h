/**
 * @file lasmap/pca.h
 * @brief Absolute localization by principal components of a scan set
 *        ("eigenscans", sections 3.2, 4.2 and 6.2.1 of the original).
 *
 * A PCA is built from a scan set simulated over a dense grid of poses:
 * each scan is one row of N ranges; the mean scan and the N × N
 * covariance of the rows are computed, the covariance is decomposed with
 * LAPACK's `ssyevd` (single precision, as the original's `ssyev`), and the
 * eigenvectors with the largest eigenvalues are kept as the rows of the
 * "feature vector" (K × N): the fewest that hold a given share of the
 * variance, or a fixed number. Every scan of the set is then projected:
 * column j of the "final data" (K × M) is feature_vector × (scan j − mean).
 *
 * To localize a live scan it is projected the same way and compared with
 * every projected scan by Euclidean distance; the nearest give the
 * candidate poses (lm_pca_localize(), the original's method). The
 * verified method (lm_pca_locator) checks many of those candidates by
 * simulating the scan each would see in the world map and aligning the
 * live scan to it, scores each by that alignment and by how near the
 * live scan's points land to the map's obstacles (a likelihood field),
 * and reports the refined pose of the best.
 *
 * Rays without echo: a range that is +inf, NaN, not positive or not below
 * the PCA's maximum range counts as exactly that range, when building
 * and when localizing alike (an LMS reports "no echo" at its range
 * limit, and a wall beyond the limit looks the same). The PCA's maximum
 * range is the set's, capped at lm_pca_options.max_range_m (12 m).
 *
 * The covariance is computed with BLAS level 3 (`ssyrk`) on blocks of
 * scans streamed from the file, each block centred on the first block's
 * mean and its product accumulated in double precision, so that sets of
 * millions of scans keep single-precision accuracy; the set is streamed
 * twice (once for the covariance, once to project), so a set larger
 * than memory works (a text set, slow to parse, is kept in memory
 * between the passes when it fits). Each block is read on a thread of its own while
 * BLAS works on the previous one: leave that thread a processor
 * (lm_pca_blas_threads() with one less than the processors).
 *
 * File format: docs/formats.md, "PCA file". All poses REP-103 (m, m,
 * rad, counter-clockwise), in the world frame of the set.
 */
#ifndef LASMAP_PCA_H
#define LASMAP_PCA_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"

LM_BEGIN_DECL

/** Opaque PCA of a scan set. */
typedef struct lm_pca lm_pca;

/**
 * Progress of a long computation: @p fraction in [0, 1] of the phase
 * named @p phase ("covariance", "eigenvectors", "projection").
 */
typedef void (*lm_pca_progress_fn)(void *ctx, double fraction,
				   const char *phase);

/** How a PCA is built. Initialise with LM_PCA_OPTIONS_INIT. */
typedef struct lm_pca_options {
	unsigned int version; /**< LM_PCA_OPTIONS_VERSION */
	/** Keep the fewest eigenvectors whose eigenvalues hold at least
	 *  this share of the variance, in (0, 1]: 0.99, the original's. */
	double variance;
	/** Keep exactly this many eigenvectors instead (1..N); 0 = use
	 *  the variance rule. */
	size_t eigens;
	/** Readings beyond this range, like rays without echo, count as
	 *  this range in the PCA (m): 12; 0 = the set's maximum range. A
	 *  scanner of 80 m sees far through doors and windows that the map
	 *  of a building does not know: its long readings, never seen
	 *  alike twice, would outweigh the rest of the scan. The PCA
	 *  records it as its maximum range (lm_pca_geometry()). */
	double max_range_m;
	/** Scans per BLAS block: 1024 (some 1.5 MB at 361 rays, still in the
	 *  cache when BLAS reads what the reader prepared). */
	size_t block_scans;
	/** The covariance and the projection take one pass each over the
	 *  set. A text set (slow to parse) is kept in memory between them
	 *  if it takes at most this many bytes (1 GiB); a binary set is
	 *  read twice, which costs less than filling fresh memory with it
	 *  (docs/BENCHMARKS.md). 0 = always read twice. */
	size_t cache_bytes;
	/** The world map the set was simulated in, recorded in the PCA for
	 *  the verified localization (lm_pca_set_world()); NULL = the
	 *  world the set records, if any (lm_pca_build() on a set file:
	 *  recorded as the set's absolute path), else none. */
	const char *world_path;
	/** Called now and then; NULL = silent. */
	lm_pca_progress_fn progress;
	void *progress_ctx;
	/** Threads that read, prepare and multiply a binary set's blocks,
	 *  each with BLAS on its own thread: 0 = one per processor (at most
	 *  LM_PCA_MAX_THREADS). Other sets are read on one thread beside
	 *  BLAS. Set BLAS to one thread (lm_pca_blas_threads()) when this
	 *  is more than 1, or the threads share the cores twice over. */
	unsigned int threads;
} lm_pca_options;

/** The most threads lm_pca_options.threads may ask for. */
#define LM_PCA_MAX_THREADS 64

#define LM_PCA_OPTIONS_VERSION 1
#define LM_PCA_OPTIONS_INIT \
	{ LM_PCA_OPTIONS_VERSION, 0.99, 0, 12.0, 1024, (size_t)1 << 30, NULL, NULL, NULL, 0 }

/** Times of the phases of the last build (s). */
typedef struct lm_pca_timing {
	/** Reading, decoding, clamping and centring the blocks (both
	 *  passes), summed over the threads that do it. */
	double read_s;
	double covariance_s; /**< pass 1, wall time: ssyrk and the double sums */
	double eigen_s;      /**< ssyevd and sorting */
	double projection_s; /**< pass 2, wall time: projecting every scan (sgemm) */
} lm_pca_timing;

/** The phase times of the build that made @p pca (zero after a load). */
LM_EXTERN(lm_pca_timing) lm_pca_build_timing(const lm_pca *pca);

/**
 * Build the PCA of a scan set file (binary or text, see lasmap/scanset.h).
 * @param out receives the PCA (free with lm_pca_free())
 * @param set_path the scan set: at least 2 scans
 * @param options NULL for the defaults
 * @return 0; LM_EINVAL (bad option); the reader's LM_EIO, LM_EFORMAT or
 *         LM_ECORRUPT (the detail names file and scan); LM_EEMPTY (fewer
 *         than 2 scans, or scans that do not vary); LM_EEXTERNAL (ssyevd
 *         failed); LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_build(lm_pca **out, const char *set_path,
			    const lm_pca_options *options);

/** As lm_pca_build(), from a reader positioned anywhere (it is rewound). */
LM_EXTERN(int) lm_pca_build_reader(lm_pca **out, lm_scanset_reader *reader,
				   const lm_pca_options *options);

/**
 * As lm_pca_build(), from @p count scans in memory.
 * @param ranges count × geometry->rays ranges, scan after scan (m)
 * @param poses count poses, or NULL (all zero)
 * @param geometry rays, start angle, step and maximum range of the scans
 *        (its count is ignored)
 */
LM_EXTERN(int) lm_pca_build_rows(lm_pca **out, const float *ranges,
				 const lm_pose *poses, size_t count,
				 const lm_scanset_info *geometry,
				 const lm_pca_options *options);

/** Free a PCA; NULL is ignored. */
LM_EXTERN(void) lm_pca_free(lm_pca *pca);

/**
 * Save to @p path (replaced atomically), in the format of
 * docs/formats.md: little-endian whatever the host, with checksums.
 * @return 0 or LM_EIO
 */
LM_EXTERN(int) lm_pca_save(const lm_pca *pca, const char *path);

/**
 * Load a PCA file. Everything is checked before use: the magic and
 * version, the header's checksum, sizes that agree with the header and
 * with the file's length, each section's name, length and checksum,
 * finite values and decreasing eigenvalues.
 * @return 0; LM_EIO (cannot read); LM_EFORMAT (not a PCA file, truncated,
 *         bad header); LM_EUNSUPPORTED (a later version); LM_ECORRUPT (a
 *         checksum or a value is wrong). The detail names the file and
 *         the byte offset: "env.pca: offset 4160: final_data: checksum
 *         mismatch".
 */
LM_EXTERN(int) lm_pca_load(lm_pca **out, const char *path);

/* ---------------------------------------------------------- accessors */

/** N: the dimension of the scans and of the covariance (pca_mat_dim). */
LM_EXTERN(size_t) lm_pca_dim(const lm_pca *pca);
/** K: eigenvectors kept (num_eigens). */
LM_EXTERN(size_t) lm_pca_eigens(const lm_pca *pca);
/** M: scans of the set (num_muestras). */
LM_EXTERN(size_t) lm_pca_count(const lm_pca *pca);
/** The scan geometry (rays = N, count = M, start angle, step, max range). */
LM_EXTERN(const lm_scanset_info *) lm_pca_geometry(const lm_pca *pca);
/** The N eigenvalues of the covariance, decreasing (m²). */
LM_EXTERN(const float *) lm_pca_eigenvalues(const lm_pca *pca);
/** The share of the variance the K kept eigenvalues hold, in [0, 1]. */
LM_EXTERN(double) lm_pca_variance_held(const lm_pca *pca);
/** The mean scan: N ranges (m). */
LM_EXTERN(const float *) lm_pca_mean(const lm_pca *pca);
/** The feature vector: K rows of N, row 0 the principal eigenvector. */
LM_EXTERN(const float *) lm_pca_feature_vector(const lm_pca *pca);
/** The final data: the K × M matrix whose column j is scan j projected,
 *  stored column by column: scan j's K coordinates start at j·K. */
LM_EXTERN(const float *) lm_pca_final_data(const lm_pca *pca);
/** The M poses of the set's scans. */
LM_EXTERN(const lm_pose *) lm_pca_poses(const lm_pca *pca);

/**
 * The covariance the PCA was built from (N × N, row-major, m²); only for
 * a PCA built in this process (files do not keep it).
 * @return 0, or LM_ENOTFOUND for a loaded PCA
 */
LM_EXTERN(int) lm_pca_covariance(double *out, const lm_pca *pca);

/**
 * The world map recorded with the PCA.
 * @param path receives the path as recorded (borrowed), or NULL if none
 * @param checksum receives lm_pca_world_checksum() of it (may be NULL)
 * @return 0, or LM_ENOTFOUND when no world is recorded
 */
LM_EXTERN(int) lm_pca_world(const lm_pca *pca, const char **path,
			    uint32_t *checksum);

/**
 * Record the world map the set was simulated in: its path and the
 * checksum of its grid, computed by loading it.
 * @return 0, the world loader's status, or LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_set_world(lm_pca *pca, const char *world_path);

/* ------------------------------------------------------- the method */

/**
 * The variance rule: the fewest leading values of @p eigenvalues
 * (decreasing; negative round-off counts as 0) whose sum holds at least
 * @p variance of the total, in (0, 1].
 * @return the count (1..n), or 0 for bad arguments or a zero total
 */
LM_EXTERN(size_t) lm_pca_eigens_for_variance(const float *eigenvalues,
					     size_t n, double variance);

/**
 * Ranges as the PCA sees them: the no-echo rule of the file comment
 * applied to @p n = N ranges.
 */
LM_EXTERN(void) lm_pca_clamp(const lm_pca *pca, float *out,
			     const float *ranges);

/**
 * Whether scans of @p rays rays, from @p start_angle every @p step (rad),
 * are what the PCA was built from (to within a thousandth of a step; the
 * maximum range may differ: ranges are clamped to the PCA's).
 * @return 0, or LM_EMISMATCH with a detail saying what differs
 */
LM_EXTERN(int) lm_pca_check_geometry(const lm_pca *pca, size_t rays,
				     double start_angle, double step);

/**
 * The ranges of a polar scan in the PCA's geometry: valid rays give
 * their reading, the others the maximum range. A scan of one ray fewer
 * than the PCA, the others where the PCA's are, is taken as the PCA's
 * with the last ray missing (no echo): CARMEN logs keep 180 of the
 * LMS's 181 readings.
 * @param out N ranges (m)
 * @return 0, or LM_EMISMATCH when the scan's rays, start angle or step
 *         differ from the set's (the detail says which)
 */
LM_EXTERN(int) lm_pca_scan_ranges(float *out, const lm_pca *pca,
				  const lm_scan *scan);

/**
 * Project N ranges (no-echo rule applied): out = feature_vector ×
 * (ranges − mean).
 * @param out K coordinates
 */
LM_EXTERN(void) lm_pca_project(const lm_pca *pca, float *out,
			       const float *ranges);

/** A candidate pose. */
typedef struct lm_pca_candidate {
	lm_pose pose;    /**< world pose (m, m, rad) */
	double distance; /**< Euclidean distance in eigenspace (m) */
	/** Verified method: how well the live scan fits the world seen
	 *  from pose, in [0, 1] (lm_pca_locate_options.field_weight); the
	 *  plain method: -1. */
	double score;
	size_t index;    /**< the set's scan that proposed it */
} lm_pca_candidate;

/**
 * The original's localization: project @p ranges and return the @p k
 * scans of the set nearest in eigenspace, nearest first.
 * @param out room for @p k candidates
 * @param k how many (>= 1)
 * @param ranges N ranges (m; +inf for no echo)
 * @return the number of candidates written (min(k, M)), or LM_EINVAL
 */
LM_EXTERN(int) lm_pca_localize(lm_pca_candidate *out, size_t k,
			       const lm_pca *pca, const float *ranges);

/**
 * lm_pca_localize() for @p n scans at once, with level-3 BLAS (sgemm) on
 * blocks of 256 queries, the blocks spread over one thread per
 * processor (best with one BLAS thread, lm_pca_blas_threads()).
 * @param out room for n × k candidates: those of scan 0 first
 * @param ranges n × N ranges, scan after scan
 * @return min(k, M) (the candidates written per scan), LM_EINVAL or
 *         LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_localize_batch(lm_pca_candidate *out, size_t k,
				     const lm_pca *pca, const float *ranges,
				     size_t n);

/**
 * The threads of the BLAS library (a process-wide setting of OpenBLAS):
 * set them to @p threads first if it is > 0. The verified localization
 * aligns candidates on threads of its own and does small BLAS calls, so
 * one BLAS thread serves it best; the build gains from several.
 * liblasmap opens BLAS on first use: a count set before is kept for
 * then, and returned as it is (asking, @p threads <= 0, opens BLAS).
 * @return the number of threads, or LM_EUNSUPPORTED if the BLAS library
 *         has no such control, LM_EEXTERNAL if it cannot be opened
 */
LM_EXTERN(int) lm_pca_blas_threads(int threads);

/* ------------------------------------------- the verified method */

/** How lm_pca_locate() localizes. */
typedef enum lm_pca_method {
	LM_PCA_PLAIN = 0,    /**< eigenspace neighbours only (no world needed) */
	LM_PCA_VERIFIED = 1, /**< neighbours checked by alignment in the world */
	/** The reference, slow (seconds per query in a building): every
	 *  free pose of a grid (exhaustive_step_m × exhaustive_step_deg) is
	 *  scored by the same fit as the verified method's, and the
	 *  `exhaustive_keep` best are aligned and refined as the verified
	 *  method's candidates are. Needs a world, not the PCA's scans. */
	LM_PCA_EXHAUSTIVE = 2
} lm_pca_method;

/** Options of lm_pca_locator. Initialise with LM_PCA_LOCATE_OPTIONS_INIT. */
typedef struct lm_pca_locate_options {
	unsigned int version;  /**< LM_PCA_LOCATE_OPTIONS_VERSION */
	lm_pca_method method;  /**< LM_PCA_VERIFIED, the more reliable */
	/** People near the robot: a ray shorter by more than this than the
	 *  PCA's reconstruction of the scan is taken as occluded and
	 *  replaced by the reconstruction before projecting (three rounds),
	 *  and so is a ray without echo or at the PCA's maximum range
	 *  (m): 0.3. 0 = project the scan as it is (the original). */
	double occlusion_m;
	/** Eigenspace neighbours proposed: 4096. */
	size_t proposals;
	/** The proposals are re-ranked by a trimmed distance in beam space
	 *  to their reconstructions: the mean of the smallest `trim` share
	 *  of the squared range differences: 0.8. 1 = keep the eigenspace
	 *  order (the original). The verified method on a PCA whose set
	 *  lies on a grid of whole angular steps (lasmap-sim grid's) skips
	 *  it: it re-ranks the proposals by the likelihood field at their
	 *  grid poses instead, which orders them anew. */
	double trim;
	/** Verified method: distinct poses verified, best re-ranked first:
	 *  128 (with the rays' term, 64 found 96.0 % of the office world's
	 *  queries and 128 97.5 %; of every fifth real Intel scan 98.4 %
	 *  and 97.8 %: docs/BENCHMARKS.md, pca-ray2). Poses within dedup_m
	 *  and dedup_deg of a better one are the same place for the
	 *  alignment and are skipped. */
	size_t candidates;
	double dedup_m;        /**< 0.5 (m), the grid step of the default grid */
	double dedup_deg;      /**< 3 (deg) */
	/** Verified method: each candidate is checked by aligning the live
	 *  scan (histogram method) to the scan simulated at the candidate;
	 *  the `refined` best of those are aligned again with the refined
	 *  method from the pose found, and the leader once more from the
	 *  world simulated at its refined pose (until the leader is such a
	 *  twice-aligned one): 4. The first three candidates of the
	 *  re-ranking are refined too, from the pose it gave them, whatever
	 *  their first alignment scored (started a third of a metre off, the
	 *  histogram method can slide to a worse fit: docs/BENCHMARKS.md,
	 *  pca-all910). */
	size_t refined;
	/** Verified method: a candidate's score is
	 *  field_weight × the fit + (1 − field_weight) × the alignment's
	 *  score: 0.7 (1 finds more real Intel scans, 76 % against 70 % of
	 *  every fifth, but fewer simulated office ones, 83 % against 96 %;
	 *  docs/BENCHMARKS.md). The fit: the mean over the live scan's rays of
	 *  exp(−d² / 2 field_sigma_m²), d the distance from the ray's end,
	 *  seen from the candidate, to the world's nearest obstacle (a
	 *  likelihood field), except that a ray which, cast in the world
	 *  from the candidate, meets an obstacle more than ray_tolerance_m
	 *  before its reading counts −ray_penalty instead: free space the
	 *  scanner saw through cannot hold a wall. The field forgives what
	 *  the alignment with a simulated scan punishes (real scans see
	 *  past chairs, doors and people that a real building's map holds);
	 *  the rays' term punishes what the field forgives (in a cluttered
	 *  map almost any end point lies near some obstacle). 0 = the
	 *  alignment's score alone. Scores are clamped to [0, 1]. */
	double field_weight;
	double field_sigma_m;  /**< 0.2 (m) */
	double window_m;       /**< alignment shift window (m): 0.75 */
	double window_deg;     /**< alignment rotation window (deg): 10 */
	unsigned int threads;  /**< candidates aligned in parallel; 0 = online CPUs */
	/** Refuse a world whose checksum differs from the one the PCA
	 *  records (1, the default); 0 = accept any. */
	int check_world;
	/* Version 2: */
	/** What a ray through an obstacle costs in the fit (see
	 *  field_weight): 1, the ray-consistency term; 0, the likelihood
	 *  field alone. It needs a map whose walls are as thin as they are
	 *  (a real run's map drawn with lasmap-export --walls occupancy):
	 *  in a map of thick bands (--walls points) the true rays enter
	 *  the band early and the term counts against the truth
	 *  (docs/BENCHMARKS.md, "issue 14" and "pca-ray2"). On the PCA's
	 *  grid it costs one comparison per ray (the open distances are
	 *  marched once per grid ray when the localizer is made). */
	double ray_penalty;
	/** How far before its reading a ray may meet an obstacle of the map
	 *  without counting against the pose (m): 0.1 (a cell or two of a
	 *  real map's thickened walls). */
	double ray_tolerance_m;
	/** Places are distinct when more than distinct_m apart or turned
	 *  by more than distinct_deg (lm_pca_locate_places()): 0.5 m, 10. */
	double distinct_m;
	double distinct_deg;
	/** The answer is ambiguous when the best distinct runner-up scores
	 *  within this of the best: 0.05. */
	double ambiguity_margin;
	/** Exhaustive method: the grid of poses scored (m, deg; the
	 *  heading step a multiple of the scans' angular step): 0.25, 2. */
	double exhaustive_step_m;
	double exhaustive_step_deg;
	/** Exhaustive method: the best grid poses aligned and refined as
	 *  the verified method's candidates: 512. */
	size_t exhaustive_keep;
	/* Version 3: */
	/** Verified method: more proposals from a sweep of the PCA's own
	 *  grid by the likelihood field alone (every third scan of the set,
	 *  which is every third heading of a grid of whole degrees, scored
	 *  with at most 24 of the live scan's rays): the best `sweep` of
	 *  those join the eigenspace's proposals before the re-ranking.
	 *  The eigenspace misses the true place when the scan holds what
	 *  the map does not (people, doors, clutter); the field misses it
	 *  in clutter; together they miss it less: 256. 0 = none. */
	size_t sweep;
} lm_pca_locate_options;

#define LM_PCA_LOCATE_OPTIONS_VERSION 3
#define LM_PCA_LOCATE_OPTIONS_INIT \
	{ LM_PCA_LOCATE_OPTIONS_VERSION, LM_PCA_VERIFIED, 0.3, 4096, 0.8, 128, \
	  0.5, 3.0, 4, 0.7, 0.2, 0.75, 10.0, 0, 1, \
	  1.0, 0.1, 0.5, 10.0, 0.05, 0.25, 2.0, 512, 256 }

/** Opaque localizer: a PCA, the world map and their workspaces. It
 *  serves one query at a time (it spreads each query's candidates over
 *  threads itself): use one localizer per calling thread. */
typedef struct lm_pca_locator lm_pca_locator;

/**
 * A localizer. The PCA and the world are borrowed and must outlive it.
 * @param out receives the localizer (free with lm_pca_locator_free())
 * @param pca the PCA
 * @param world the map the PCA's set was simulated in (required by the
 *        verified method; may be NULL for the plain one)
 * @param options NULL for the defaults
 * @return 0; LM_EINVAL (a bad option, or no world for the verified
 *         method); LM_EMISMATCH (the world's checksum is not the one
 *         the PCA records); LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_locator_new(lm_pca_locator **out, const lm_pca *pca,
				  const lm_world *world,
				  const lm_pca_locate_options *options);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_pca_locator_free(lm_pca_locator *loc);

/**
 * Localize one scan: the @p k best candidates, best first. Verified:
 * ordered by alignment score, poses corrected by the alignment (the
 * `refined` best by the refined method, the others by the histogram
 * method), the same place never twice. Plain: the re-ranked proposals,
 * grid poses.
 * @param out room for @p k candidates
 * @param ranges N ranges (m; +inf for no echo)
 * @return the number written (1..k), or LM_EINVAL, LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_locate(lm_pca_locator *loc, lm_pca_candidate *out,
			     size_t k, const float *ranges);

/** At most this many distinct places in an lm_pca_locate_result. */
#define LM_PCA_PLACES_MAX 8

/** One scan's answer with what the verification could not tell. */
typedef struct lm_pca_locate_result {
	/** The distinct places (lm_pca_locate_options.distinct_m and
	 *  distinct_deg apart), best first; places[0] is the answer. */
	lm_pca_candidate places[LM_PCA_PLACES_MAX];
	size_t count;     /**< places found (1..LM_PCA_PLACES_MAX) */
	/** 1 when places[1] scores within ambiguity_margin of places[0]:
	 *  the world looks alike there, the answer may be either. */
	int ambiguous;
	/** places[0].score − places[1].score (1 with a single place). */
	double margin;
} lm_pca_locate_result;

/**
 * Localize one scan and say whether the answer is ambiguous: the
 * distinct places lm_pca_locate() finds (the best LM_PCA_PLACES_MAX),
 * best first, and the flag. The plain method scores nothing: its places
 * are the first proposals' grid poses, never flagged.
 * @param out receives the result
 * @param ranges N ranges (m; +inf for no echo)
 * @return 0, or LM_EINVAL, LM_ENOMEM
 */
LM_EXTERN(int) lm_pca_locate_places(lm_pca_locator *loc,
				    lm_pca_locate_result *out,
				    const float *ranges);

/**
 * Check one pose: align the scan to the world seen from @p guess, twice
 * (the second time from the refined pose), as the verified method does
 * with its best candidate. Tells, for instance, whether a place the
 * localization found explains the scan as well as another one.
 * @param out receives the refined pose and its score (distance -1,
 *        index 0)
 * @param guess a pose near the scan's (world frame)
 * @return 0; LM_EINVAL (no world, bad arguments); LM_ENOTFOUND when the
 *         scan cannot be aligned there
 */
LM_EXTERN(int) lm_pca_locate_at(lm_pca_locator *loc, lm_pca_candidate *out,
				const float *ranges, const lm_pose *guess);

/**
 * The CRC-32 (zlib's) of a world's grid, as recorded in PCA files:
 * width and height (uint32), resolution and origin x, y, theta
 * (float64), all little-endian, then one byte per cell (lm_cell), row
 * iy = 0 first.
 */
LM_EXTERN(uint32_t) lm_pca_world_checksum(const lm_world *world);

LM_END_DECL

#endif
