/* The k-th smallest of a refinement's residuals, for its robust scale. */
#include "config.h"

#include "align-private.h"

/* Ranges this short are sorted outright. */
#define SORT_BELOW 12

static inline double median3(double a, double b, double c)
{
	double lo = a < b ? a : b, hi = a < b ? b : a;

	return c < lo ? lo : (c > hi ? hi : c);
}

size_t lm__split_scalar(double *lo, double *hi, const double *x, size_t n, double p,
			size_t *nhi)
{
	size_t i, a = 0, b = 0;

	for (i = 0; i < n; i++) {
		double y = x[i];

		lo[a] = y;
		hi[b] = y;
		a += y < p;
		b += y > p;
	}
	*nhi = b;
	return a;
}

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#include <immintrin.h>
#define SPLIT_LANES 1

/* lm__split_scalar() four values a step: each vector's values below p
 * (above p) moved to the front, in order, and stored at the end of lo
 * (hi). A store writes four values at lo[a] with a <= i, so never past
 * x's n, and what lies past the count is overwritten or never read. */
__attribute__((target("avx2")))
static size_t split_avx2(double *lo, double *hi, const double *x, size_t n, double p,
			 size_t *nhi)
{
	const __m256d vp = _mm256_set1_pd(p);
	size_t i, a = 0, b = 0;

	for (i = 0; i + 4 <= n; i += 4) {
		__m256d v = _mm256_loadu_pd(x + i);
		int ml = _mm256_movemask_pd(_mm256_cmp_pd(v, vp, _CMP_LT_OQ));
		int mh = _mm256_movemask_pd(_mm256_cmp_pd(v, vp, _CMP_GT_OQ));
		__m256i v8 = _mm256_castpd_si256(v);

		_mm256_storeu_si256((__m256i *)(lo + a),
				    _mm256_permutevar8x32_epi32(
					    v8, _mm256_load_si256((const __m256i *)lm__lanes_keep[ml])));
		_mm256_storeu_si256((__m256i *)(hi + b),
				    _mm256_permutevar8x32_epi32(
					    v8, _mm256_load_si256((const __m256i *)lm__lanes_keep[mh])));
		a += lm__lanes_kept[ml];
		b += lm__lanes_kept[mh];
	}
	/* the last few values */
	a += lm__split_scalar(lo + a, hi + b, x + i, n - i, p, nhi);
	*nhi += b;
	return a;
}
#endif

size_t lm__split(double *lo, double *hi, const double *x, size_t n, double p, size_t *nhi)
{
#ifdef SPLIT_LANES
	if (__builtin_cpu_supports("avx2"))
		return split_avx2(lo, hi, x, n, p, nhi);
#endif
	return lm__split_scalar(lo, hi, x, n, p, nhi);
}

/* The residuals' ranks are a coin toss for the processor's branch
 * predictor, which Hoare's selection paid on every comparison. Here each
 * pass copies the range's values below the pivot to one buffer and those
 * above it to another (lm__split()), the values equal to the pivot
 * counted, not moved: no branch on the data. The k-th smallest is one
 * value whatever the method. */
double lm__select_kth(double *v, size_t n, size_t k, double *s1, double *s2)
{
	double *bufs[3] = { v, s1, s2 };
	unsigned src = 0;
	size_t i, j;

	while (n >= SORT_BELOW) {
		const double *x = bufs[src];
		double *lo = bufs[(src + 1) % 3], *hi = bufs[(src + 2) % 3];
		double p = median3(x[0], x[n / 2], x[n - 1]);
		size_t a, b;

		a = lm__split(lo, hi, x, n, p, &b);
		if (k < a) {
			n = a;
			src = (src + 1) % 3;
		} else if (k >= n - b) {
			k -= n - b;
			n = b;
			src = (src + 2) % 3;
		} else {
			return p;
		}
	}
	{
		double *x = bufs[src];

		for (i = 1; i < n; i++) {
			double y = x[i];

			for (j = i; j > 0 && x[j - 1] > y; j--)
				x[j] = x[j - 1];
			x[j] = y;
		}
		return x[k];
	}
}
