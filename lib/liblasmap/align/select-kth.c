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

/* The residuals' ranks are a coin toss for the processor's branch
 * predictor, which Hoare's selection paid on every comparison. Here each
 * pass copies the range's values below the pivot to one buffer and those
 * above it to another, every value to both, the ends moved by the
 * comparisons: no branch on the data, and the values equal to the pivot
 * counted, not moved. The k-th smallest is one value whatever the
 * method. */
double lm__select_kth(double *v, size_t n, size_t k, double *s1, double *s2)
{
	double *bufs[3] = { v, s1, s2 };
	unsigned src = 0;
	size_t i, j;

	while (n >= SORT_BELOW) {
		const double *x = bufs[src];
		double *lo = bufs[(src + 1) % 3], *hi = bufs[(src + 2) % 3];
		double p = median3(x[0], x[n / 2], x[n - 1]);
		size_t a = 0, b = 0;

		for (i = 0; i < n; i++) {
			double y = x[i];

			lo[a] = y;
			hi[b] = y;
			a += y < p;
			b += y > p;
		}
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
