/* Bounded-shift cross-correlation. */
#include "config.h"

#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/xcorr.h"
#include "align-private.h"
#include "lm-hot.h"

/* The inner loop of both correlations: out[0..m-1] += a * b[0..m-1].
 * GCC on x86-64 builds it for AVX2 and for the baseline and picks one at
 * load time; the loop is written plainly so that it vectorizes. */
LM_LANES
static void axpy(double *restrict out, double a, const double *restrict b, size_t m)
{
	size_t j;

	for (j = 0; j < m; j++)
		out[j] += a * b[j];
}

/* Whether v[0..7] are all zero (either sign). */
static inline int all_zero8(const double *v)
{
	return (v[0] == 0.0) & (v[1] == 0.0) & (v[2] == 0.0) & (v[3] == 0.0) &
	       (v[4] == 0.0) & (v[5] == 0.0) & (v[6] == 0.0) & (v[7] == 0.0);
}

int lm_xcorr_circular(double *out, const double *a, const double *b, size_t n,
		      int shift_min, int shift_max)
{
	size_t m, i;

	if (!out || !a || !b || n == 0 || shift_max < shift_min)
		return lm_error_set(LM_EINVAL, "bad cross-correlation arguments");
	m = (size_t)((long)shift_max - shift_min + 1);
	memset(out, 0, m * sizeof(*out));
	/* As in the linear case, walk a's non-zero bins; b's index (i + j)
	 * mod n runs through contiguous stretches between wraps. */
	for (i = 0; i < n; i++) {
		long start = ((long)i + shift_min) % (long)n;
		size_t done = 0;

		if (a[i] == 0.0)
			continue;
		if (start < 0)
			start += (long)n;
		while (done < m) {
			size_t len = n - (size_t)start;

			if (len > m - done)
				len = m - done;
			axpy(out + done, a[i], b + start, len);
			done += len;
			start = 0;
		}
	}
	return 0;
}

int lm_xcorr_linear(double *out, const double *a, size_t na, const double *b,
		    size_t nb, int shift_min, int shift_max)
{
	size_t m, i;

	if (!out || !a || !b || shift_max < shift_min)
		return lm_error_set(LM_EINVAL, "bad cross-correlation arguments");
	m = (size_t)((long)shift_max - shift_min + 1);
	memset(out, 0, m * sizeof(*out));
	/* Histograms of scans are sparse: loop over the non-zero bins of a and
	 * add a[i] times a contiguous slice of b to the output. */
	for (i = 0; i < na; i++) {
		long lo, hi;
		double ai;

		/* Empty stretches (an outdoor scan's 160 m hold a few hundred
		 * points) are passed over eight bins at a time. */
		while (i + 8 <= na && all_zero8(a + i))
			i += 8;
		if (i >= na)
			break;
		if ((ai = a[i]) == 0.0)
			continue;
		lo = shift_min;
		hi = shift_max;
		if ((long)i + lo < 0)
			lo = -(long)i;
		if ((long)i + hi > (long)nb - 1)
			hi = (long)nb - 1 - (long)i;
		if (lo <= hi)
			axpy(out + (lo - shift_min), ai, b + ((long)i + lo),
			     (size_t)(hi - lo + 1));
	}
	return 0;
}

void lm__xcorr_linear_listed(double *out, const size_t *ai, const double *av, size_t na,
			     const double *b, size_t nb, const unsigned char *blk,
			     const unsigned int *next, int shift_min, int shift_max)
{
	size_t m = (size_t)((long)shift_max - shift_min + 1), i;

	memset(out, 0, m * sizeof(*out));
	for (i = 0; i < na; i++) {
		long lo = shift_min, hi = shift_max, at = (long)ai[i];
		size_t s, e;

		if ((long)at + lo < 0)
			lo = -at;
		if (at + hi > (long)nb - 1)
			hi = (long)nb - 1 - at;
		if (lo > hi)
			continue;
		/* b's stretches of empty blocks add nothing (a product with a
		 * zero adds +0 to a sum that is never -0): passed over. */
		s = (size_t)(at + lo);
		e = (size_t)(at + hi) + 1;
		while (s < e) {
			size_t k = s >> 3, t = (size_t)next[k] << 3;

			if (t > e)
				t = e;
			if (blk[k])
				axpy(out + ((long)s - at - shift_min), av[i], b + s, t - s);
			s = t;
		}
	}
}

double lm_xcorr_peak_offset(const double *c, size_t n, size_t i)
{
	double l, m, r, den;

	if (i == 0 || i + 1 >= n)
		return 0.0;
	l = c[i - 1];
	m = c[i];
	r = c[i + 1];
	den = l - 2.0 * m + r;
	if (den >= 0.0)
		return 0.0;
	{
		double off = 0.5 * (l - r) / den;

		if (off > 0.5) off = 0.5;
		if (off < -0.5) off = -0.5;
		return off;
	}
}
