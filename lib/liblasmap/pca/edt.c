/* Exact Euclidean distance transform: the lower envelope of parabolas
 * (Felzenszwalb and Huttenlocher), down the columns, then along the rows. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "edt.h"
#include "lasmap/errors.h"

/* One dimension: d[i] = min_q (i - q)^2 + f[q]. v and z are scratch of
 * n and n + 1 entries. */
static void edt_1d(const double *f, double *d, size_t n, size_t *v, double *z)
{
	size_t k = 0, q, first;

	/* Sites with an infinite cost never win; start at the first finite. */
	for (first = 0; first < n && isinf(f[first]); first++)
		;
	if (first == n) {
		for (q = 0; q < n; q++)
			d[q] = INFINITY;
		return;
	}
	v[0] = first;
	z[0] = -INFINITY;
	z[1] = INFINITY;
	for (q = first + 1; q < n; q++) {
		double s;

		if (isinf(f[q]))
			continue;
		/* z[0] is -inf, so this stops at k = 0 at the latest. */
		for (;;) {
			double p = (double)v[k];

			s = ((f[q] + (double)q * (double)q) - (f[v[k]] + p * p)) /
			    (2.0 * (double)q - 2.0 * p);
			if (s > z[k])
				break;
			k--;
		}
		k++;
		v[k] = q;
		z[k] = s;
		z[k + 1] = INFINITY;
	}
	k = 0;
	for (q = 0; q < n; q++) {
		double dq;

		while (z[k + 1] < (double)q)
			k++;
		dq = (double)q - (double)v[k];
		d[q] = dq * dq + f[v[k]];
	}
}

int lm__edt_squared(double *out, const unsigned char *occupied, size_t width,
		    size_t height)
{
	size_t n = width > height ? width : height, x, y;
	double *f = calloc(n, sizeof(double)), *d = malloc(n * sizeof(double));
	double *z = malloc((n + 1) * sizeof(double));
	size_t *v = malloc(n * sizeof(size_t));

	if (!f || !d || !z || !v) {
		free(f);
		free(d);
		free(z);
		free(v);
		return lm_error_set(LM_ENOMEM, "distance transform: out of memory");
	}
	for (x = 0; x < width; x++) {
		for (y = 0; y < height; y++)
			f[y] = occupied[y * width + x] ? 0.0 : INFINITY;
		edt_1d(f, d, height, v, z);
		for (y = 0; y < height; y++)
			out[y * width + x] = d[y];
	}
	for (y = 0; y < height; y++) {
		double *row = out + y * width;

		for (x = 0; x < width; x++)
			f[x] = row[x];
		edt_1d(f, row, width, v, z);
	}
	free(f);
	free(d);
	free(z);
	free(v);
	return 0;
}
