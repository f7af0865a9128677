/**
 * @file lasmap/histogram.h
 * @brief Histograms, linear and circular, and the angle histogram of a scan.
 *
 * A linear histogram has n bins of equal width over [min, max). A circular
 * histogram (figure 6.4 of the original) has n bins *centred* on
 * min + i·w (w = (max - min)/n) and wraps with period max - min, so that
 * over [-90°, 90°) the values -90° and +90° fall in the same bin.
 */
#ifndef LASMAP_HISTOGRAM_H
#define LASMAP_HISTOGRAM_H

#include "lasmap/common.h"
#include "lasmap/scan.h"

LM_BEGIN_DECL

/** Opaque histogram. */
typedef struct lm_hist lm_hist;

/**
 * A linear histogram of @p n bins over [@p min, @p max).
 * @return 0, LM_EINVAL (n = 0, max <= min) or LM_ENOMEM
 */
LM_EXTERN(int) lm_hist_new(lm_hist **out, size_t n, double min, double max);

/**
 * A circular histogram of @p n bins centred on min + i·(max-min)/n,
 * with period max - min.
 */
LM_EXTERN(int) lm_hist_new_circular(lm_hist **out, size_t n, double min,
				    double max);

/** Free; NULL is ignored. */
LM_EXTERN(void) lm_hist_free(lm_hist *h);

/** Set every bin to zero. */
LM_EXTERN(void) lm_hist_reset(lm_hist *h);

/**
 * Add @p weight to the bin holding @p x.
 * @return 0; LM_ERANGE if a linear histogram does not cover @p x (or @p x
 *         is not finite), leaving the histogram unchanged
 */
LM_EXTERN(int) lm_hist_accumulate(lm_hist *h, double x, double weight);

/** Number of bins. */
LM_EXTERN(size_t) lm_hist_size(const lm_hist *h);
/** 1 for a circular histogram. */
LM_EXTERN(int) lm_hist_is_circular(const lm_hist *h);
/** The bin values (n of them), borrowed. */
LM_EXTERN(const double *) lm_hist_bins(const lm_hist *h);
/** Value of bin @p i (0 outside). */
LM_EXTERN(double) lm_hist_get(const lm_hist *h, size_t i);
/** Bin width. */
LM_EXTERN(double) lm_hist_width(const lm_hist *h);
/** Centre of bin @p i: min + (i + 0.5)·w (linear) or min + i·w (circular). */
LM_EXTERN(double) lm_hist_bin_center(const lm_hist *h, size_t i);
/** Sum of all bins. */
LM_EXTERN(double) lm_hist_sum(const lm_hist *h);
/** Index of the largest bin (the lowest index on ties). */
LM_EXTERN(size_t) lm_hist_max_bin(const lm_hist *h);
/**
 * Mean of the distribution: the weighted mean of the bin centres; for a
 * circular histogram the circular mean, in [min, max). NaN when empty.
 */
LM_EXTERN(double) lm_hist_mean(const lm_hist *h);

/**
 * Fill @p h with the angle histogram of a scan's current points: for every
 * valid point i, the direction of the segment to the k-th following valid
 * point, folded to [-90°, 90°) and accumulated in degrees. Segments longer
 * than @p max_segment_m (m; 0 = no limit) span a gap between surfaces and
 * are skipped. @p h is reset first; it should be circular over [-90, 90).
 * @return number of segments accumulated, or LM_EINVAL
 */
LM_EXTERN(int) lm_hist_angles(lm_hist *h, const lm_scan *s, unsigned int k,
			      double max_segment_m);

LM_END_DECL

#endif
