/* The inverse of a symmetric 3 × 3 matrix (an information matrix of
 * x, y and theta), shared by the aligner and the loop closing. */
#ifndef LM_BASE_SYM3_H
#define LM_BASE_SYM3_H

#include <math.h>

/* out = a⁻¹ (row-major, a symmetric), by cofactors. Returns the
 * determinant; when it is 0, tiny or not finite, 0 and out is not
 * written. */
static inline double lm__sym3_inverse(double out[9], const double a[9])
{
	double c00 = a[4] * a[8] - a[5] * a[7], c01 = a[5] * a[6] - a[3] * a[8];
	double c02 = a[3] * a[7] - a[4] * a[6];
	double det = a[0] * c00 + a[1] * c01 + a[2] * c02;

	if (!(fabs(det) > 1e-300) || !isfinite(det))
		return 0.0;
	out[0] = c00 / det;
	out[1] = c01 / det;
	out[2] = c02 / det;
	out[3] = c01 / det;
	out[4] = (a[0] * a[8] - a[2] * a[6]) / det;
	out[5] = (a[2] * a[3] - a[0] * a[5]) / det;
	out[6] = c02 / det;
	out[7] = out[5];
	out[8] = (a[0] * a[4] - a[1] * a[3]) / det;
	return det;
}

#endif
