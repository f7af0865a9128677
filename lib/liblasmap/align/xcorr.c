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

/* out[0..m-1] += a0 * b0[..] + a1 * b1[..] (+ ... + a7 * b7[..]), added
 * left to right: for each element the additions of axpy() one row after
 * the other, in one pass over out (an outdoor scan's histogram lists a
 * few hundred bins, mostly in runs: each row was a pass of its own). */
LM_LANES
static void axpy2(double *restrict out, double a0, const double *b0, double a1,
		  const double *b1, size_t m)
{
	size_t j;

	for (j = 0; j < m; j++)
		out[j] = out[j] + a0 * b0[j] + a1 * b1[j];
}

LM_LANES
static void axpy4(double *restrict out, const double *a, const double *b0, const double *b1,
		  const double *b2, const double *b3, size_t m)
{
	size_t j;

	for (j = 0; j < m; j++)
		out[j] = out[j] + a[0] * b0[j] + a[1] * b1[j] + a[2] * b2[j] + a[3] * b3[j];
}

LM_LANES
static void axpy8(double *restrict out, const double *a, const double *const *b, size_t m)
{
	const double *b0 = b[0], *b1 = b[1], *b2 = b[2], *b3 = b[3];
	const double *b4 = b[4], *b5 = b[5], *b6 = b[6], *b7 = b[7];
	size_t j;

	for (j = 0; j < m; j++)
		out[j] = out[j] + a[0] * b0[j] + a[1] * b1[j] + a[2] * b2[j] + a[3] * b3[j] +
			 a[4] * b4[j] + a[5] * b5[j] + a[6] * b6[j] + a[7] * b7[j];
}

/* Up to eight listed bins at most this far apart are taken together
 * (axpy2(), axpy4(), axpy8()): a group computes, for each empty
 * stretch of b its first bin passes over, the last GROUP_SPAN lags at
 * most, which its later bins' slices reach past the stretch. */
#define GROUP_SPAN 24

/* Rows av[0..r-1] (r = 1, 2, 4 or 8) of bins at[0..r-1] over lags [j0, j1)
 * of out, b read from base = at[0] + shift_min on. */
static void rows(double *out, const double *av, const long *at, size_t r, const double *b,
		 long base, size_t j0, size_t j1)
{
	const double *p = b + base + (long)j0;

	if (r == 1)
		axpy(out + j0, av[0], p, j1 - j0);
	else if (r == 2)
		axpy2(out + j0, av[0], p, av[1], p + (at[1] - at[0]), j1 - j0);
	else if (r == 4)
		axpy4(out + j0, av, p, p + (at[1] - at[0]), p + (at[2] - at[0]), p + (at[3] - at[0]),
		      j1 - j0);
	else {
		const double *bk[8];
		size_t k;

		for (k = 0; k < 8; k++)
			bk[k] = p + (at[k] - at[0]);
		axpy8(out + j0, av, bk, j1 - j0);
	}
}

void lm__xcorr_linear_listed(double *out, const size_t *ai, const double *av, size_t na,
			     const double *b, size_t nb, const unsigned char *blk,
			     const unsigned int *next, int shift_min, int shift_max)
{
	size_t m = (size_t)((long)shift_max - shift_min + 1), i, r;

	memset(out, 0, m * sizeof(*out));
	for (i = 0; i < na; i += r) {
		long lo = shift_min, hi = shift_max, at[8], span;
		size_t s, e, q;

		at[0] = (long)ai[i];
		/* Bins close together, whose slices of b lie inside it, in
		 * one pass: every lag's sum the same additions in the same
		 * order. */
		for (r = 8; r > 1; r /= 2) {
			if (i + r > na || (long)ai[i + r - 1] - at[0] > GROUP_SPAN ||
			    at[0] + lo < 0 || (long)ai[i + r - 1] + hi > (long)nb - 1)
				continue;
			for (q = 1; q < r; q++)
				at[q] = (long)ai[i + q];
			break;
		}
		span = at[r - 1] - at[0];
		if (r == 1) {
			if (at[0] + lo < 0)
				lo = -at[0];
			if (at[0] + hi > (long)nb - 1)
				hi = (long)nb - 1 - at[0];
			if (lo > hi)
				continue;
		}
		/* b's stretches of empty blocks add nothing (a product with a
		 * zero adds +0 to a sum that is never -0): passed over, those
		 * of the first bin's slice, but for the last lags of each,
		 * where the later bins' slices already reach past it. */
		s = (size_t)(at[0] + lo);
		e = (size_t)(at[0] + hi) + 1;
		while (s < e) {
			size_t k = s >> 3, t = (size_t)next[k] << 3, j0, j1;

			if (t > e)
				t = e;
			j1 = t - (size_t)(at[0] + shift_min);
			j0 = blk[k] || t - s <= (size_t)span ? s - (size_t)(at[0] + shift_min)
							      : j1 - (size_t)span;
			if (j0 < j1)
				rows(out, av + i, at, r, b, at[0] + shift_min, j0, j1);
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
