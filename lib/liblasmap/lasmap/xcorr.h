/**
 * @file lasmap/xcorr.h
 * @brief Discrete cross-correlation over a bounded range of shifts.
 *
 * c(j) = Σ_i a(i) · b(i + j), for j in [shift_min, shift_max]: if @p b is
 * @p a moved s bins up (b(i + s) = a(i)), c peaks at j = s.
 */
#ifndef LASMAP_XCORR_H
#define LASMAP_XCORR_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/**
 * Circular cross-correlation of two sequences of length @p n (indices of
 * @p b taken modulo n).
 * @param out receives shift_max - shift_min + 1 values, out[j - shift_min]
 * @return 0, or LM_EINVAL (n = 0, shift_max < shift_min)
 */
LM_EXTERN(int) lm_xcorr_circular(double *out, const double *a,
				 const double *b, size_t n, int shift_min,
				 int shift_max);

/**
 * Linear cross-correlation: terms where i + j falls outside @p b count 0.
 * @param out receives shift_max - shift_min + 1 values, out[j - shift_min]
 */
LM_EXTERN(int) lm_xcorr_linear(double *out, const double *a, size_t na,
			       const double *b, size_t nb, int shift_min,
			       int shift_max);

/**
 * Sub-bin position of a peak: the vertex of the parabola through
 * c[i-1], c[i], c[i+1], as an offset in (-0.5, 0.5) from i; 0 at the ends
 * or on a flat top.
 */
LM_EXTERN(double) lm_xcorr_peak_offset(const double *c, size_t n, size_t i);

LM_END_DECL

#endif
