/* A surface's per-point loops, vectorized: the range quantum's test. Every test is a selection and both sides are computed, so
 * that GCC makes them four points at a time on AVX2 and two on the
 * baseline, picked at load time. The values are those of the scalar code
 * they replace, operation for operation: IEEE, no contraction (the AVX2
 * clone has no FMA), each point's sums in their own order. Built without
 * traps or errno (lanes.mk): the lanes whose answer is not taken may
 * divide by zero or take the root of a negative number. */
#include "config.h"

#include <math.h>

#include "surface-lanes.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
	defined(__linux__)
__attribute__((target_clones("avx2", "default"), optimize("O3")))
#endif
static size_t quantum_count(const double *restrict r, size_t n, double q)
{
	size_t i, on = 0;

	for (i = 0; i < n; i++) {
		double u = r[i] / q, f = floor(u + 0.5);

		on += fabs(u - f) < 1e-3;
	}
	return on;
}

size_t lm__quantum_count(const double *r, size_t n, double q)
{
	return quantum_count(r, n, q);
}
