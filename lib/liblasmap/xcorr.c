/* Bounded-shift cross-correlation. */
#include "config.h"

#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/xcorr.h"

int lm_xcorr_circular(double *out, const double *a, const double *b, size_t n,
		      int shift_min, int shift_max)
{
	int j;

	if (!out || !a || !b || n == 0 || shift_max < shift_min)
		return lm_error_set(LM_EINVAL, "bad cross-correlation arguments");
	for (j = shift_min; j <= shift_max; j++) {
		long off = j % (long)n;
		size_t i, s;
		double c = 0.0;

		if (off < 0)
			off += (long)n;
		s = (size_t)off;
		/* Split the sum at the wrap so the inner loops stay contiguous. */
		for (i = 0; i + s < n; i++)
			c += a[i] * b[i + s];
		for (; i < n; i++)
			c += a[i] * b[i + s - n];
		out[j - shift_min] = c;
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
		long lo, hi, j;
		double ai = a[i];

		if (ai == 0.0)
			continue;
		lo = shift_min;
		hi = shift_max;
		if ((long)i + lo < 0)
			lo = -(long)i;
		if ((long)i + hi > (long)nb - 1)
			hi = (long)nb - 1 - (long)i;
		for (j = lo; j <= hi; j++)
			out[j - shift_min] += ai * b[(long)i + j];
	}
	return 0;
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
