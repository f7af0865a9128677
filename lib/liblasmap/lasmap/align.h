/**
 * @file lasmap/align.h
 * @brief Scan alignment by histogram cross-correlation (chapter 4.1 of
 *        the original), and a refined, hypothesis-checking variant.
 *
 * Given a reference scan, a current scan and an estimate of the current
 * scan's pose in the reference frame, find that pose. The histogram
 * method is the original's: the rotation is the peak of the circular
 * cross-correlation of the two angle histograms within a window around
 * the estimate; both scans are then turned so that the reference's main
 * direction lies on the x axis, and the shifts along x and y are the
 * peaks of the linear cross-correlations of their x and y histograms;
 * rotate first, then translate.
 *
 * The refined method (the default) first refines a given estimate by
 * point-to-line least squares, pairing each point with what the other
 * scanner saw along its bearing; when that scores 0.5 or more it is the
 * answer. Otherwise, or with no estimate, it keeps several rotation hypotheses (the
 * strongest local maxima of the angle correlation and the estimate
 * itself) and several shift peaks, refines each with sub-bin peak
 * interpolation and point-to-line least squares with outlier rejection,
 * and keeps the one with the best score (below). It stops early when
 * least squares from two starts (the estimate, or a hypothesis) ends in
 * one place that the scans pin down (by the information there) to
 * within match_distance_m and angle_bin_deg, once some answer scores
 * above 0.
 *
 * The score, for both methods, is a two-way visibility score, not the
 * one-way overlap of lm_align_overlap(). Each scan's points are placed in
 * the other's frame and compared with what the other scanner saw along
 * their bearing. A point within d = match_distance_m of the other's surface
 * lands, weighing (1 - e²/d²)² at distance e (1 on the surface, 0 at d); a
 * point nearer to the other scanner than what that scanner saw there, by
 * more than d, is a conflict (it saw through the point); a point beyond
 * what it saw is hidden and not counted, and so is a point outside its
 * field of view. Then
 *
 *     score = (landings(cur) + landings(ref) - 3 conflicts) / N,
 *
 * with N the current scan's valid points plus the reference points the
 * current scanner could judge (landed, seen but missed, or conflicting),
 * clamped to [0, 1]. 1 means both scans lie exactly on each other with
 * nothing seen through; a pose that makes either scanner see through the
 * other's walls loses three landings per such point. (Point scans have no
 * bearings: their points count as landed or missed, never conflicting.)
 * On the README's pair it is 0.932 where the overlap is 0.914.
 *
 * All poses are REP-103 (m, m, rad, counter-clockwise).
 */
#ifndef LASMAP_ALIGN_H
#define LASMAP_ALIGN_H

#include "lasmap/common.h"
#include "lasmap/scan.h"

LM_BEGIN_DECL

/** Which alignment to run. */
typedef enum lm_align_method {
	LM_ALIGN_HISTOGRAM = 0, /**< the original's pure histogram method */
	LM_ALIGN_REFINED = 1    /**< hypotheses, refinement, overlap choice */
} lm_align_method;

/** Alignment options. Initialise with LM_ALIGN_OPTIONS_INIT. */
typedef struct lm_align_options {
	unsigned int version;     /**< LM_ALIGN_OPTIONS_VERSION */
	lm_align_method method;   /**< default LM_ALIGN_REFINED: the more accurate */
	/** Angle histogram: segment from point i to point i+k. 10, the
	 *  original's SMOOTH; 4..10 work (section 4.1.2). */
	unsigned int k;
	/** Angle histogram bin width (deg): 1, the original's. */
	double angle_bin_deg;
	/** Rotation search half-width around the estimate (deg): 60, the
	 *  original's crosscorrelation() range. Must stay below 90: the angle
	 *  histogram repeats every 180°. */
	double window_deg;
	/** x/y histogram bin width (m): 0.01, one canvas pixel. */
	double xy_bin_m;
	/** Shift search half-width around the estimate (m): 1, the original's
	 *  x/y_crosscorrelation(…, 100) in centimetres. */
	double window_m;
	/** Apply lm_scan_projection_filter() at the estimate first (0/1):
	 *  0, because a poor estimate makes it drop good points. */
	int projection_filter;
	/** Segments of the angle histogram longer than this are skipped as
	 *  gaps between surfaces (m); 0 = keep all (the original). Default 0
	 *  for the histogram method; the refined method uses line_tolerance_m
	 *  instead. */
	double max_segment_m;
	/** Refined method: a segment i..i+k counts in the angle histogram only
	 *  if the points between lie within this distance of it (m), i.e. it
	 *  lies on a surface. 0.03 (three times the LMS's noise). 0 = off. */
	double line_tolerance_m;
	/** Histogram method: width of the estimate's support when choosing
	 *  among local maxima of the angle correlation (deg): each peak's
	 *  height is weighted by exp(-d²/2σ²), d its distance to the estimate.
	 *  30: the seed's example (peaks at -58° and 33°) goes to the one on
	 *  the estimate's side. */
	double estimate_sigma_deg;
	/** Refined method: rotation peaks kept as hypotheses, besides the
	 *  estimate: 6. */
	unsigned int rotation_hypotheses;
	/** Refined method: shift peaks kept per axis: 3. */
	unsigned int shift_hypotheses;
	/** A current point "lands on" the reference when it is within this
	 *  distance of the reference's surface (m): 0.1. */
	double match_distance_m;
	/** Refined method: least-squares iterations at most: 20 (a good
	 *  hypothesis settles in about 13). */
	unsigned int max_iterations;
	/* Version 2: */
	/** Threads one alignment may use, the caller's among them: the
	 *  refined method's hypotheses are refined and the sweeps' starts
	 *  fitted on all of them, the search's decisions taken in the same
	 *  order, so that the answer is the same whatever the number.
	 *  1..LM_ALIGN_MAX_THREADS, or 0: 2 when two or more processors are
	 *  online, else 1. Default 0. The helper threads start with the
	 *  first search and sleep between alignments; one aligner still
	 *  serves one call at a time. */
	unsigned int threads;
} lm_align_options;

/** The most threads an aligner takes (lm_align_options.threads). */
#define LM_ALIGN_MAX_THREADS 16

#define LM_ALIGN_OPTIONS_VERSION 2
#define LM_ALIGN_OPTIONS_INIT \
	{ LM_ALIGN_OPTIONS_VERSION, LM_ALIGN_REFINED, 10, 1.0, 60.0, 0.01, \
	  1.0, 0, 0.0, 0.03, 30.0, 6, 3, 0.1, 20, 0 }

/** The farthest motion estimate the aligner takes (m): far beyond any
 *  two scans that can overlap (LM_SCAN_RANGE_LIMIT_M each), small enough
 *  that its shift in histogram bins fits an int. */
#define LM_ALIGN_MAX_ESTIMATE_M 1e5

/** What an alignment found. */
typedef struct lm_align_result {
	lm_pose pose;          /**< the current scan's pose in the reference frame */
	double score;          /**< two-way visibility score in [0, 1] (see the overview); not lm_align_overlap() */
	size_t matched;        /**< current points within match_distance_m of the reference: matched / points is lm_align_overlap() */
	size_t points;         /**< valid current points considered */
	double main_direction; /**< the reference's main direction (rad) */
	double rotation_peak;  /**< rotation of the chosen angle-correlation peak (rad) */
	unsigned int hypotheses; /**< hypotheses refined (0 for the histogram method) */
	unsigned int iterations; /**< least-squares iterations of the chosen one */
	/** Refined method: information (inverse covariance) of pose, row-major
	 *  3×3 over (x, y, theta) in the reference frame, in 1/m², 1/(m·rad),
	 *  1/rad²: the point-to-line constraints at the result, each with the
	 *  residual spread (at least 1 cm) as its noise. Small along what the
	 *  scans do not pin down, such as a corridor's length. All zero for the
	 *  histogram method. */
	double information[9];
} lm_align_result;

/** The curves an alignment computes, for plotting. */
typedef enum lm_align_curve {
	LM_CURVE_ANGLE_HIST_REF = 0, /**< angle histogram of ref (x: deg) */
	LM_CURVE_ANGLE_HIST_CUR,     /**< angle histogram of cur (x: deg) */
	LM_CURVE_ANGLE_XCORR,        /**< angle correlation against rotation (x: deg) */
	LM_CURVE_X_HIST_REF,         /**< x histogram of ref, main direction on x (x: m) */
	LM_CURVE_X_HIST_CUR,         /**< x histogram of cur after the rotation (x: m) */
	LM_CURVE_Y_HIST_REF,         /**< y histogram of ref (x: m) */
	LM_CURVE_Y_HIST_CUR,         /**< y histogram of cur (x: m) */
	LM_CURVE_X_XCORR,            /**< x correlation against shift (x: m) */
	LM_CURVE_Y_XCORR,            /**< y correlation against shift (x: m) */
	LM_CURVE_COUNT
} lm_align_curve;

/** A sampled curve: value i is at abscissa x0 + i·dx. Borrowed. */
typedef struct lm_curve {
	const double *values;
	size_t n;
	double x0;
	double dx;
} lm_curve;

/** Opaque, reusable alignment workspace; keeps the curves of its last run. */
typedef struct lm_aligner lm_aligner;

/**
 * A workspace for repeated alignments with one set of options.
 * @param out receives the aligner
 * @param options NULL for the defaults
 * @return 0, LM_EINVAL (an option out of range, named in the detail) or LM_ENOMEM
 */
LM_EXTERN(int) lm_aligner_new(lm_aligner **out, const lm_align_options *options);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_aligner_free(lm_aligner *a);

/**
 * Align @p cur to @p ref.
 * @param out receives the result, only on success
 * @param ref reference scan (its current points)
 * @param cur current scan (its current points)
 * @param estimate the current scan's pose in the reference frame as far
 *        as known, finite and within LM_ALIGN_MAX_ESTIMATE_M of the
 *        origin (LM_EINVAL otherwise); NULL = none (the GUI's empty
 *        dialog): searched around zero. The refined method first refines
 *        a given estimate by least squares and takes that when it scores
 *        at least 0.5 (an estimate such as odometry's is usually that
 *        good); only otherwise, or with no estimate, does it search the
 *        histogram hypotheses, the refined estimate among them.
 * @return 0; LM_EEMPTY when a scan has too few valid points or no angle
 *         segments; LM_ENOTFOUND when no hypothesis overlaps at all;
 *         LM_ERANGE when a scan's points spread too wide for the x/y
 *         histograms (over 4 M bins: 41 km in the default 1 cm bins;
 *         never for scans as read, which lie within
 *         LM_SCAN_RANGE_LIMIT_M of their sensor)
 */
LM_EXTERN(int) lm_aligner_run(lm_aligner *a, lm_align_result *out,
			      const lm_scan *ref, const lm_scan *cur,
			      const lm_pose *estimate);

/**
 * One curve of the last successful run. The refined method's x/y curves
 * are drawn on the first request after a run (no alignment needs them),
 * so this call writes to the aligner: not concurrently with another call
 * on the same aligner.
 * @return 0, LM_ENOTFOUND before any run, or LM_ENOMEM drawing them
 */
LM_EXTERN(int) lm_aligner_curve(lm_curve *out, const lm_aligner *a,
				lm_align_curve which);

/** One-shot alignment: lm_aligner_new(), run, free. */
LM_EXTERN(int) lm_align(lm_align_result *out, const lm_scan *ref,
			const lm_scan *cur, const lm_pose *estimate,
			const lm_align_options *options);

/**
 * The overlap of @p cur placed at @p pose on @p ref: the share of cur's
 * valid points within @p match_distance_m of ref's surface (its polyline
 * of consecutive valid points).
 * @param out receives the share in [0, 1]
 * @return 0, or LM_EEMPTY when cur has no valid point
 */
LM_EXTERN(int) lm_align_overlap(double *out, const lm_scan *ref,
				const lm_scan *cur, const lm_pose *pose,
				double match_distance_m);

LM_END_DECL

#endif
