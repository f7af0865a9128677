/* Linear and circular (centred, wrapping) histograms. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/histogram.h"
#include "align-private.h"
#include "histogram-private.h"
#include "scan-private.h"

struct lm_hist {
	size_t n;
	int circular;
	double min, max, width;
	double *bin;
};

static int hist_new(lm_hist **out, size_t n, double min, double max,
		    int circular)
{
	lm_hist *h;

	if (!out || n == 0 || !(max > min) || !isfinite(min) || !isfinite(max))
		return lm_error_set(LM_EINVAL,
				    "a histogram needs bins and a range with max > min");
	h = malloc(sizeof(*h));
	if (!h)
		return lm_error_set(LM_ENOMEM, "out of memory");
	h->bin = calloc(n, sizeof(*h->bin));
	if (!h->bin) {
		free(h);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	h->n = n;
	h->circular = circular;
	h->min = min;
	h->max = max;
	h->width = (max - min) / (double)n;
	*out = h;
	return 0;
}

int lm_hist_new(lm_hist **out, size_t n, double min, double max)
{
	return hist_new(out, n, min, max, 0);
}

int lm_hist_new_circular(lm_hist **out, size_t n, double min, double max)
{
	return hist_new(out, n, min, max, 1);
}

void lm_hist_free(lm_hist *h)
{
	if (!h)
		return;
	free(h->bin);
	free(h);
}

void lm_hist_reset(lm_hist *h)
{
	memset(h->bin, 0, h->n * sizeof(*h->bin));
}

/* Bin of x, or -1 when a linear histogram does not cover it. */
static long bin_of(const lm_hist *h, double x)
{
	double u = (x - h->min) / h->width;

	if (h->circular) {
		double k = floor(u + 0.5);
		double m = fmod(k, (double)h->n);

		if (m < 0)
			m += (double)h->n;
		return (long)m;
	}
	if (!(u >= 0.0) || u >= (double)h->n)
		return -1;
	return (long)u;
}

int lm_hist_accumulate(lm_hist *h, double x, double weight)
{
	long b;

	if (!isfinite(x))
		return LM_ERANGE;
	b = bin_of(h, x);
	if (b < 0)
		return LM_ERANGE;
	h->bin[b] += weight;
	return 0;
}

size_t lm_hist_size(const lm_hist *h) { return h->n; }
int lm_hist_is_circular(const lm_hist *h) { return h->circular; }
const double *lm_hist_bins(const lm_hist *h) { return h->bin; }
double lm_hist_width(const lm_hist *h) { return h->width; }

double lm_hist_get(const lm_hist *h, size_t i)
{
	return i < h->n ? h->bin[i] : 0.0;
}

double lm_hist_bin_center(const lm_hist *h, size_t i)
{
	return h->min + ((double)i + (h->circular ? 0.0 : 0.5)) * h->width;
}

double lm_hist_sum(const lm_hist *h)
{
	double s = 0.0;
	size_t i;

	for (i = 0; i < h->n; i++)
		s += h->bin[i];
	return s;
}

size_t lm_hist_max_bin(const lm_hist *h)
{
	size_t i, best = 0;

	for (i = 1; i < h->n; i++)
		if (h->bin[i] > h->bin[best])
			best = i;
	return best;
}

double lm_hist_mean(const lm_hist *h)
{
	double sw = 0.0, sx = 0.0, sy = 0.0;
	size_t i;

	if (!h->circular) {
		for (i = 0; i < h->n; i++) {
			sw += h->bin[i];
			sx += h->bin[i] * lm_hist_bin_center(h, i);
		}
		return sw > 0.0 ? sx / sw : NAN;
	}
	for (i = 0; i < h->n; i++) {
		double a = 2.0 * M_PI * (double)i / (double)h->n;

		sw += h->bin[i];
		sx += h->bin[i] * cos(a);
		sy += h->bin[i] * sin(a);
	}
	if (!(sw > 0.0) || (sx == 0.0 && sy == 0.0))
		return NAN;
	{
		double a = atan2(sy, sx);
		double period = h->max - h->min;
		double v;

		if (a < 0.0)
			a += 2.0 * M_PI;
		v = h->min + a / (2.0 * M_PI) * period;
		return v >= h->max ? v - period : v;
	}
}

/* Walk the angle segments of a point sequence: for every point i the
 * segment to point i+k, skipping gaps longer than max_seg and, when
 * line_tol > 0, segments whose inner points stray from them (not one
 * surface); emit each direction folded to [-90°, 90°). */
int lm__angle_segments(const lm_point *p, size_t n, unsigned int k,
		       double max_seg, double line_tol, double tol_per_m,
		       void (*emit)(void *ctx, double deg), void *ctx)
{
	double lim2 = max_seg > 0.0 ? max_seg * max_seg : INFINITY;
	size_t i;
	int count = 0;

	for (i = 0; i + k < n; i++) {
		const lm_point *a = &p[i], *b = &p[i + k];
		double dx = b->x - a->x, dy = b->y - a->y, l2 = dx * dx + dy * dy;
		double deg;

		if (l2 > lim2 || l2 == 0.0)
			continue;
		if (line_tol > 0.0) {
			double inv = 1.0 / sqrt(l2), tol = line_tol;
			size_t j;

			if (tol_per_m > 0.0) {
				double ra = a->x * a->x + a->y * a->y, rb = b->x * b->x + b->y * b->y;

				/* fmax() of finite values, without libm's call. */
				tol += tol_per_m * sqrt(ra >= rb ? ra : rb);
			}
			for (j = i + 1; j < i + k; j++)
				if (fabs((p[j].x - a->x) * dy - (p[j].y - a->y) * dx) * inv >
				    tol)
					break;
			if (j < i + k)
				continue;
		}
		deg = LM_RAD2DEG(lm__atan2(dy, dx));
		/* A line's direction is defined modulo 180°. */
		if (deg >= 90.0)
			deg -= 180.0;
		else if (deg < -90.0)
			deg += 180.0;
		emit(ctx, deg);
		count++;
	}
	return count;
}

static void emit_into_hist(void *ctx, double deg)
{
	lm_hist_accumulate(ctx, deg, 1.0);
}

int lm_hist_angles(lm_hist *h, const lm_scan *s, unsigned int k,
		   double max_segment_m)
{
	lm_point pts[LM_SCAN_MAX_RAYS];
	size_t nv = 0, i;

	if (!h || !s || k == 0)
		return lm_error_set(LM_EINVAL, "angle histogram needs k >= 1");
	lm_hist_reset(h);
	for (i = 0; i < s->n; i++)
		if (s->status[i] == LM_RAY_VALID)
			pts[nv++] = s->point[i];
	return lm__angle_segments(pts, nv, k, max_segment_m, 0.0, 0.0, emit_into_hist, h);
}
