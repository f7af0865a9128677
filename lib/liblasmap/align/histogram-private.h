/* Internal helpers of the histogram module. Not installed. */
#ifndef LM_HISTOGRAM_PRIVATE_H
#define LM_HISTOGRAM_PRIVATE_H

#include "lasmap/common.h"

int lm__angle_segments(const lm_point *p, size_t n, unsigned int k,
		       double max_seg, double line_tol, double tol_per_m,
		       void (*emit)(void *ctx, double deg), void *ctx);

#endif
