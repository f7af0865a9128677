/* Scan alignment: the curves: angle histograms, the x and y histograms,
 * their correlations against rotation and shift, and their peaks. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/xcorr.h"
#include "align-private.h"
#include "histogram-private.h"
#include "scan-private.h"

/* Refined method: half-width of the running mean taken out of the x/y
 * histograms (m): a little more than the LMS's range noise. */
#define HIGH_PASS_M 0.1

int lm__buf_size(buf *b, size_t n)
{
	if (n > b->cap) {
		double *v = realloc(b->v, n * sizeof(*v));

		if (!v)
			return lm_error_set(LM_ENOMEM, "out of memory");
		b->v = v;
		b->cap = n;
	}
	b->n = n;
	memset(b->v, 0, n * sizeof(*b->v));
	return 0;
}

/* ---------------------------------------------------------- histograms */

typedef struct ang_ctx {
	double *bins;
	size_t n;
	double bin_deg;
	int splat;
} ang_ctx;

static void emit_angle(void *ctx, double deg)
{
	ang_ctx *c = ctx;
	double u = (deg + 90.0) / c->bin_deg;

	if (c->splat) {
		/* Share the vote between the two nearest centres, which keeps the
		 * sub-degree position for the peak interpolation. */
		double f = (double)lm__ifloor(u);
		size_t i = (size_t)((long)f % (long)c->n + (long)c->n) % c->n;

		c->bins[i] += 1.0 - (u - f);
		c->bins[(i + 1) % c->n] += u - f;
	} else {
		long k = lm__ifloor(u + 0.5) % (long)c->n;

		c->bins[(k + (long)c->n) % (long)c->n] += 1.0;
	}
}

int lm__angle_hist(lm_aligner *a, buf *h, const lm_point *p, size_t n,
		   const lm__surface *surf)
{
	int refined = a->o.method == LM_ALIGN_REFINED;
	double tol = refined ? fmax(a->o.line_tolerance_m, surf->tol_m) : 0.0;
	ang_ctx c;
	int rc;

	if ((rc = lm__buf_size(h, a->nang)) < 0)
		return rc;
	c.bins = h->v;
	c.n = a->nang;
	c.bin_deg = a->o.angle_bin_deg;
	c.splat = refined;
	/* The line test's tolerance grows with the scan's noise and range
	 * (when the option asks for one at all). */
	if (refined && a->o.line_tolerance_m == 0.0)
		tol = 0.0;
	return lm__angle_segments(p, n, a->o.k, a->o.max_segment_m, tol,
				  tol > 0.0 ? surf->tol_per_m : 0.0, emit_angle, &c);
}

/* The bins of one coordinate (axis 0 = x, 1 = y) of points: width w,
 * starting at *x0, a multiple of w, one bin before the lowest point;
 * *nb of them. The points of a scan lie within LM_SCAN_RANGE_LIMIT_M of
 * its sensor, but a caller's scan may have been moved anywhere: the size
 * is checked, not assumed. */
static int hist_bins(double *x0, size_t *nb, const lm_point *p, size_t n, int axis,
		     double w)
{
	double lo = INFINITY, hi = -INFINITY, span;
	size_t i;

	for (i = 0; i < n; i++) {
		double v = axis ? p[i].y : p[i].x;

		if (v < lo) lo = v;
		if (v > hi) hi = v;
	}
	span = (hi - lo) / w;
	if (!(span <= LM__MAX_HIST_BINS) || !(fabs(lo / w) < LM__MAX_LAG))
		return lm_error_set(LM_ERANGE,
				    "the scan spans %g m or lies %g m away: too far to align "
				    "in %g m bins", hi - lo, fmax(fabs(lo), fabs(hi)), w);
	*x0 = (floor(lo / w) - 1.0) * w;
	*nb = (size_t)((hi - *x0) / w) + 3;
	return 0;
}

/* Histogram of one coordinate of points over hist_bins()'s bins; linear
 * splatting when `splat`; each point weighted by wt[i] when wt is
 * given. */
static int coord_hist(buf *h, double *x0, const lm_point *p, const double *wt,
		      size_t n, int axis, double w, int splat)
{
	size_t i, nb;
	int rc;

	if ((rc = hist_bins(x0, &nb, p, n, axis, w)) < 0 ||
	    (rc = lm__buf_size(h, nb)) < 0)
		return rc;
	for (i = 0; i < n; i++) {
		double u = ((axis ? p[i].y : p[i].x) - *x0) / w;
		double g = wt ? wt[i] : 1.0;

		/* u lies in [1, nb - 2) by construction; rounding cannot
		 * take it out, but an index is never trusted unchecked. */
		if (!(u >= 0.5 && u < (double)(nb - 1)))
			continue;
		if (splat) {
			double f = (double)lm__ifloor(u - 0.5);
			size_t k = (size_t)f;
			double t = u - 0.5 - f;

			h->v[k] += g * (1.0 - t);
			h->v[k + 1] += g * t;
		} else {
			h->v[(size_t)u] += g;
		}
	}
	return 0;
}

/* The refined search's histograms are never cleared whole: an outdoor
 * scan spans 160 m, 16,000 bins of 1 cm, of which its points fill at
 * most two per point, and the search draws seven rotations' worth. A
 * buffer with n == 0 is all zero (the search leaves it so); one drawn to
 * be shown is cleared once. Made ready for nb bins, still n == 0. */
static int clean_buf(buf *h, size_t nb)
{
	if (h->n != 0) {
		memset(h->v, 0, h->cap * sizeof(*h->v));
		h->n = 0;
	}
	if (nb > h->cap) {
		double *v = realloc(h->v, nb * sizeof(*v));

		if (!v)
			return lm_error_set(LM_ENOMEM, "out of memory");
		memset(v + h->cap, 0, (nb - h->cap) * sizeof(*v));
		h->v = v;
		h->cap = nb;
	}
	return 0;
}

/* The bin a splatted vote of coordinate v falls in (its second goes to
 * the next), as coord_hist() puts it, or -1 when outside. */
static long splat_bin(double v, double x0, double w, size_t nb, double *t)
{
	double u = (v - x0) / w, f;

	if (!(u >= 0.5 && u < (double)(nb - 1)))
		return -1;
	f = (double)lm__ifloor(u - 0.5);
	*t = u - 0.5 - f;
	return (long)f;
}

/* coord_hist() with splatting into a clean buffer (clean_buf()): the
 * same votes in the same order, so the same doubles. With kb, each
 * point's first bin (or -1) into kb[i], for touched_blocks() and
 * unsplat() to read rather than work out again. */
static int coord_hist_clean(buf *h, double *x0, const lm_point *p, const double *wt,
			    size_t n, int axis, double w, long *kb)
{
	size_t i, nb;
	int rc;

	if ((rc = hist_bins(x0, &nb, p, n, axis, w)) < 0 || (rc = clean_buf(h, nb)) < 0)
		return rc;
	for (i = 0; i < n; i++) {
		double g = wt ? wt[i] : 1.0, t;
		long k = splat_bin(axis ? p[i].y : p[i].x, *x0, w, nb, &t);

		if (kb)
			kb[i] = k;
		if (k < 0)
			continue;
		h->v[k] += g * (1.0 - t);
		h->v[k + 1] += g * t;
	}
	h->n = nb;
	return 0;
}

/* The first bin of point i's vote: kb[i] when given, else worked out. */
static inline long vote_bin(const long *kb, size_t i, const lm_point *p, int axis, double x0,
			    double w, size_t nb)
{
	double t;

	return kb ? kb[i] : splat_bin(axis ? p[i].y : p[i].x, x0, w, nb, &t);
}

/* Zero what coord_hist_clean() put into h: clean again. */
static void unsplat(buf *h, double x0, const lm_point *p, size_t n, int axis, double w,
		    const long *kb)
{
	size_t i;

	for (i = 0; i < n; i++) {
		long k = vote_bin(kb, i, p, axis, x0, w, h->n);

		if (k >= 0)
			h->v[k] = h->v[k + 1] = 0.0;
	}
	h->n = 0;
}

/* ------------------------------------------------------------- peaks */


/* Local maxima of c (abscissa x0 + i·dx), strongest first, at most max;
 * of equal ones the first first (as the stable sort of all of them that
 * it replaces: the few strongest kept in order as they come, not every
 * maximum of a 281-lag curve sorted). */
size_t lm__local_maxima(peak *out, size_t max, const double *c, size_t n,
			   double x0, double dx, int subbin)
{
	size_t i, m = 0;

	if (max == 0)
		return 0;
	for (i = 0; i < n; i++) {
		int up = i == 0 || c[i] > c[i - 1];
		int down = i + 1 == n || c[i] >= c[i + 1];
		size_t j;

		if (!(c[i] > 0.0 && up && down) || (m == max && !(c[i] > out[max - 1].value)))
			continue;
		j = m < max ? m++ : max - 1;
		for (; j > 0 && c[i] > out[j - 1].value; j--)
			out[j] = out[j - 1];
		out[j].x = x0 + ((double)i + (subbin ? lm_xcorr_peak_offset(c, n, i) : 0.0)) * dx;
		out[j].value = c[i];
	}
	return m;
}

/* --------------------------------------------------------- rotation */

/* Fill a->rot with the correlation against rotation θ in
 * [est - W, est + W] (deg): θ = rot_x0 + i·bin. */
int lm__rotation_curve(lm_aligner *a, double est_deg)
{
	double bin = a->o.angle_bin_deg;
	long jlo = (long)floor((-est_deg - a->o.window_deg) / bin);
	long jhi = (long)ceil((-est_deg + a->o.window_deg) / bin);
	size_t n = (size_t)(jhi - jlo + 1), i;
	double *raw;
	int rc;

	if ((rc = lm__buf_size(&a->rot, n)) < 0)
		return rc;
	raw = malloc(n * sizeof(*raw));
	if (!raw)
		return lm_error_set(LM_ENOMEM, "out of memory");
	/* c(j) peaks at j = -θ/bin: a turn of +θ moves every wall by -θ. */
	lm_xcorr_circular(raw, a->ang_ref.v, a->ang_cur.v, a->nang, (int)jlo, (int)jhi);
	for (i = 0; i < n; i++)
		a->rot.v[i] = raw[n - 1 - i];
	a->rot_x0 = -(double)jhi * bin;
	free(raw);
	return 0;
}

/* Main direction of ref (deg, [-90, 90)): its angle histogram's peak. */
double lm__main_direction(const lm_aligner *a)
{
	const double *h = a->ang_ref.v;
	size_t n = a->nang, i, best = 0;
	double off = 0.0;

	for (i = 1; i < n; i++)
		if (h[i] > h[best])
			best = i;
	if (a->o.method == LM_ALIGN_REFINED) {
		double c3[3] = { h[(best + n - 1) % n], h[best], h[(best + 1) % n] };

		off = lm_xcorr_peak_offset(c3, 3, 1);
	}
	return -90.0 + ((double)best + off) * a->o.angle_bin_deg;
}

/* ------------------------------------------------------------ shifts */

static void rotate_points(lm_point *out, const lm_point *in, size_t n, double th)
{
	double c = cos(th), s = sin(th);
	size_t i;

	for (i = 0; i < n; i++) {
		out[i].x = c * in[i].x - s * in[i].y;
		out[i].y = s * in[i].x + c * in[i].y;
	}
}

/* Subtract the running mean over ±half bins: what stays are the sharp
 * peaks that surfaces across the axis make, not the broad spread of
 * everything else, whose correlation only says "the views overlap". The
 * ends use the part of the window that exists. */
static void high_pass(double *v, size_t n, size_t half)
{
	double stack_cs[512], *cs = n < 512 ? stack_cs : malloc((n + 1) * sizeof(*cs));
	double width = (double)(2 * half + 1);
	size_t i, a, b;

	if (!cs)
		return;
	cs[0] = 0.0;
	for (i = 0; i < n; i++)
		cs[i + 1] = cs[i] + v[i];
	/* The same quotients as one loop over lo = max(i - half, 0), hi =
	 * min(i + half + 1, n), in three stretches: the middle one, where
	 * the window is whole, without a test per bin. */
	a = half < n ? half + 1 : n;
	b = n > half + 1 ? n - half - 1 : 0;
	if (b < a)
		b = a;
	for (i = 0; i < a; i++) {
		size_t lo = i > half ? i - half : 0, hi = i + half + 1 < n ? i + half + 1 : n;

		v[i] -= (cs[hi] - cs[lo]) / (double)(hi - lo);
	}
	for (i = a; i < b; i++)
		v[i] -= (cs[i + half + 1] - cs[i - half]) / width;
	for (i = b; i < n; i++) {
		size_t lo = i > half ? i - half : 0, hi = i + half + 1 < n ? i + half + 1 : n;

		v[i] -= (cs[hi] - cs[lo]) / (double)(hi - lo);
	}
	if (cs != stack_cs)
		free(cs);
}

/* What one axis's correlation reads: the two histograms, densely; or,
 * in the search, the reference's non-zero bins listed and the current
 * histogram's occupied blocks (lm__xcorr_linear_listed()). */
typedef struct xc_in {
	const buf *hr, *hc;
	const size_t *ai;
	const double *av;
	size_t na;
	const unsigned char *blk;
	const unsigned int *next;
} xc_in;

/* The lags of a curve kept on the stack. */
#define STACK_LAGS 1024

/* Shift curve of one axis from its histograms (origins x0r, x0c):
 * correlation against the shift t (m) of cur onto ref, for t in
 * [t_est - W, t_est + W]; t = c_x0 + i·bin. */
static int curve_of(const lm_aligner *a, lm__shifts *sh, int axis, const xc_in *x,
		    double x0r, double x0c, double t_est)
{
	int splat = a->o.method == LM_ALIGN_REFINED;
	double w = a->o.xy_bin_m;
	buf *cv = axis ? &sh->cy : &sh->cx;
	double *cv0 = axis ? &sh->cy_x0 : &sh->cx_x0;
	double base;
	long jlo, jhi, mlo, mhi;
	size_t n, i, half;
	double stack_raw[STACK_LAGS], *raw;
	int rc;

	/* ref(x) = cur(x - t): c(j) peaks at j = (r0 - c0 - t)/w. */
	base = (x0r - x0c) / w;
	{
		double lo = floor(base - (t_est + a->o.window_m) / w + 1e-9);
		double hi = ceil(base - (t_est - a->o.window_m) / w - 1e-9);

		/* The lags are ints: an estimate far off the scans is refused
		 * before it overflows them. */
		if (!(fabs(lo) < LM__MAX_LAG && fabs(hi) < LM__MAX_LAG))
			return lm_error_set(LM_ERANGE,
					    "the scans and the estimate lie too far apart "
					    "to align in %g m bins", w);
		jlo = (long)lo;
		jhi = (long)hi;
	}
	n = (size_t)(jhi - jlo + 1);
	if ((rc = lm__buf_size(cv, n)) < 0)
		return rc;
	/* The refined method correlates high-passed histograms. Filtering
	 * commutes with correlation, so correlate the sparse raw histograms
	 * over a margin and high-pass the curve twice instead. */
	half = splat ? (size_t)(HIGH_PASS_M / w + 0.5) : 0;
	/* The search's curves (241 lags and the margin, by default) on the
	 * stack: seven rotations' worth a search. */
	raw = n + 4 * half <= STACK_LAGS ? stack_raw : malloc((n + 4 * half) * sizeof(*raw));
	if (!raw)
		return lm_error_set(LM_ENOMEM, "out of memory");
	mlo = jlo - 2 * (long)half;
	mhi = jhi + 2 * (long)half;
	if (x->ai)
		lm__xcorr_linear_listed(raw, x->ai, x->av, x->na, x->hc->v, x->hc->n, x->blk,
					x->next, (int)mlo, (int)mhi);
	else
		lm_xcorr_linear(raw, x->hr->v, x->hr->n, x->hc->v, x->hc->n, (int)mlo, (int)mhi);
	if (half) {
		high_pass(raw, n + 4 * half, half);
		high_pass(raw, n + 4 * half, half);
	}
	for (i = 0; i < n; i++)
		cv->v[i] = raw[n - 1 - i + 2 * half];
	*cv0 = x0r - x0c - (double)jhi * w;
	if (raw != stack_raw)
		free(raw);
	return 0;
}

/* Shift curve of one axis with both histograms drawn and kept (the
 * original's method, lm_aligner_curve() after a run). */
static int shift_curve_dense(const lm_aligner *a, lm__shifts *sh, int axis,
			     const lm_point *r, const double *wr, size_t nr,
			     const lm_point *c, const double *wc, size_t nc, double t_est)
{
	int splat = a->o.method == LM_ALIGN_REFINED;
	double w = a->o.xy_bin_m;
	buf *hr = axis ? &sh->hy_ref : &sh->hx_ref, *hc = axis ? &sh->hy_cur : &sh->hx_cur;
	double *r0 = axis ? &sh->hy_ref_x0 : &sh->hx_ref_x0;
	double *c0 = axis ? &sh->hy_cur_x0 : &sh->hx_cur_x0;
	xc_in x = { hr, hc, NULL, NULL, 0, NULL, NULL };
	int rc;

	if ((rc = coord_hist(hr, r0, r, wr, nr, axis, w, splat)) < 0 ||
	    (rc = coord_hist(hc, c0, c, wc, nc, axis, w, splat)) < 0)
		return rc;
	return curve_of(a, sh, axis, &x, *r0, *c0, t_est);
}

/* Runs of empty blocks shorter than this between occupied ones are
 * multiplied through rather than passed over: a product with zero costs
 * less than another slice. */
#define MIN_GAP_BLOCKS 4

/* The blocks of 8 bins of a histogram of nb bins (origin x0, w wide)
 * that the splatted votes of points p went to, into blk[] (grown to
 * *cap); *out the block count. 0 or LM_ENOMEM. */
static int touched_blocks(size_t *out, unsigned char **blk, size_t *cap, size_t nb, double x0,
			  double w, const lm_point *p, size_t n, int axis, const long *kb)
{
	size_t nbk = (nb + 7) >> 3, i;
	unsigned char *b = *blk;

	if (nbk > *cap) {
		if (!(b = realloc(*blk, nbk)))
			return lm_error_set(LM_ENOMEM, "out of memory");
		*blk = b;
		*cap = nbk;
	}
	*out = nbk;
	memset(b, 0, nbk);
	for (i = 0; i < n; i++) {
		long v = vote_bin(kb, i, p, axis, x0, w, nb);

		if (v >= 0)
			b[v >> 3] = b[(v + 1) >> 3] = 1;
	}
	return 0;
}

/* The blocks of the current histogram h (drawn from points p) that hold
 * its votes, short gaps between them bridged (MIN_GAP_BLOCKS), and the
 * ends of their runs (and of the empty runs), into sh: the bridging and
 * the runs' ends in one pass over the blocks. */
static int mark_blocks(lm__shifts *sh, const buf *h, double x0, const lm_point *p, size_t n,
		       int axis, double w, const long *kb)
{
	size_t nbk = 0, i, k, g;
	unsigned char *b;
	int rc = touched_blocks(&nbk, &sh->blk, &sh->blk_cap, h->n, x0, w, p, n, axis, kb);

	if (rc < 0)
		return rc;
	if (nbk > sh->next_cap) {
		unsigned int *nx = realloc(sh->next, nbk * sizeof(*nx));

		if (!nx)
			return lm_error_set(LM_ENOMEM, "out of memory");
		sh->next = nx;
		sh->next_cap = nbk;
	}
	b = sh->blk;
	for (k = 0; k < nbk;) {
		size_t s0 = k;

		if (!b[k]) {
			while (k < nbk && !b[k])
				k++;
		} else {
			for (;;) {
				while (k < nbk && b[k])
					k++;
				for (g = k; g < nbk && !b[g] && g - k < MIN_GAP_BLOCKS; g++)
					;
				if (!(g < nbk && b[g]))
					break;
				memset(b + k, 1, g - k);
				k = g;
			}
		}
		for (i = s0; i < k; i++)
			sh->next[i] = (unsigned int)k;
	}
	return 0;
}

/* Shift curve of one axis in the search: the current histogram drawn
 * into a clean buffer and cleaned again, the reference's from r. */
static int shift_curve_ref(const lm_aligner *a, lm__shifts *sh, int axis,
			   const lm__shift_ref *r, const lm_point *c, const double *wc,
			   size_t nc, double t_est)
{
	double w = a->o.xy_bin_m, x0c;
	buf *hc = axis ? &sh->hy_cur : &sh->hx_cur;
	int rc;

	if (r->rc[axis] < 0)
		return lm_error_set(r->rc[axis], "%s", r->msg[axis]);
	long kb[LM_SCAN_MAX_RAYS];

	if (nc > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EINVAL, "more points than a scan has rays");
	if ((rc = coord_hist_clean(hc, &x0c, c, wc, nc, axis, w, kb)) < 0)
		return rc;
	if ((rc = mark_blocks(sh, hc, x0c, c, nc, axis, w, kb)) == 0) {
		xc_in x = { &r->h[axis], hc, r->nz[axis], r->nzv[axis], r->nnz[axis],
			    sh->blk, sh->next };

		rc = curve_of(a, sh, axis, &x, r->x0[axis], x0c, t_est);
	}
	unsplat(hc, x0c, c, nc, axis, w, kb);
	return rc;
}

/* Weight of a point in the histogram of one axis: how squarely its
 * surface faces that axis. A wall parallel to the axis spreads evenly
 * over it and only buries the peaks of the walls across it. */
static void axis_weights(double *w, const lm_point *normal, size_t n, double th,
			 int axis)
{
	double c = cos(th), s = sin(th);
	size_t i;

	for (i = 0; i < n; i++) {
		double nx = normal[i].x, ny = normal[i].y, v;

		if (nx == 0.0 && ny == 0.0) {
			w[i] = 0.25; /* an isolated point: some evidence */
			continue;
		}
		v = axis ? s * nx + c * ny : c * nx - s * ny;
		w[i] = v * v;
	}
}

void lm__shifts_free(lm__shifts *sh)
{
	free(sh->hx_ref.v);
	free(sh->hx_cur.v);
	free(sh->hy_ref.v);
	free(sh->hy_cur.v);
	free(sh->cx.v);
	free(sh->cy.v);
	free(sh->blk);
	free(sh->next);
}

/* The rotation-independent part of lm__shift_curves(): the estimate's
 * shift in the main-direction frame. */
static void est_shift(double *tx, double *ty, const lm_pose *est, double mu)
{
	double cm = cos(-mu), sm = sin(-mu);

	*tx = cm * est->x - sm * est->y;
	*ty = sm * est->x + cm * est->y;
}

/* The non-zero bins of r's histogram of one axis, ascending: the ones
 * lm_xcorr_linear() would multiply, looked for only in the blocks its
 * votes went to. */
static int list_nonzero(lm__shift_ref *r, int axis)
{
	const double *v = r->h[axis].v;
	size_t nb = r->h[axis].n, m = 0, k, i, nbk = 0;
	int rc = touched_blocks(&nbk, &r->blk, &r->blk_cap, nb, r->x0[axis], r->w_m, r->rr, r->n,
				axis, NULL);

	if (rc < 0)
		return rc;
	if (r->nz_cap[axis] < 2 * r->n + 16) {
		size_t cap = 2 * r->n + 16;
		size_t *ix = realloc(r->nz[axis], cap * sizeof(*ix));
		double *iv;

		if (!ix)
			return lm_error_set(LM_ENOMEM, "out of memory");
		r->nz[axis] = ix;
		if (!(iv = realloc(r->nzv[axis], cap * sizeof(*iv))))
			return lm_error_set(LM_ENOMEM, "out of memory");
		r->nzv[axis] = iv;
		r->nz_cap[axis] = cap;
	}
	for (k = 0; k < nbk; k++) {
		size_t end = 8 * k + 8 < nb ? 8 * k + 8 : nb;

		if (!r->blk[k])
			continue;
		/* At most two bins a point: the list cannot overflow, but an
		 * index is never trusted unchecked. */
		for (i = 8 * k; i < end && m < r->nz_cap[axis]; i++)
			if (v[i] != 0.0) {
				r->nz[axis][m] = i;
				r->nzv[axis][m++] = v[i];
			}
	}
	r->nnz[axis] = m;
	return 0;
}

int lm__shift_ref_make(lm__shift_ref *r, const lm_aligner *a, double mu, const lm_point *nr)
{
	int axis, rc;

	if ((!r->rr && !(r->rr = malloc(LM_SCAN_MAX_RAYS * sizeof(*r->rr)))) ||
	    (!r->w && !(r->w = malloc(2 * LM_SCAN_MAX_RAYS * sizeof(*r->w)))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	r->n = a->nr;
	r->w_m = a->o.xy_bin_m;
	r->weighted = nr != NULL;
	rotate_points(r->rr, a->pr, a->nr, -mu);
	if (nr) {
		axis_weights(r->w, nr, a->nr, -mu, 0);
		axis_weights(r->w + a->nr, nr, a->nr, -mu, 1);
	}
	for (axis = 0; axis < 2; axis++) {
		r->rc[axis] = coord_hist_clean(&r->h[axis], &r->x0[axis], r->rr,
					       nr ? r->w + (size_t)axis * a->nr : NULL, a->nr,
					       axis, a->o.xy_bin_m, NULL);
		if (r->rc[axis] < 0) {
			/* Said by each rotation's curve, as when it was drawn
			 * there. */
			snprintf(r->msg[axis], sizeof(r->msg[axis]), "%s", lm_error_detail());
			continue;
		}
		r->made[axis] = 1;
		if ((rc = list_nonzero(r, axis)) < 0)
			return rc;
	}
	return 0;
}

void lm__shift_ref_clear(lm__shift_ref *r, const lm_aligner *a)
{
	int axis;

	for (axis = 0; axis < 2; axis++)
		if (r->made[axis]) {
			unsplat(&r->h[axis], r->x0[axis], r->rr, r->n, axis, a->o.xy_bin_m, NULL);
			r->made[axis] = 0;
		}
}

void lm__shift_ref_free(lm__shift_ref *r)
{
	int axis;

	if (!r)
		return;
	for (axis = 0; axis < 2; axis++) {
		free(r->h[axis].v);
		free(r->nz[axis]);
		free(r->nzv[axis]);
	}
	free(r->rr);
	free(r->w);
	free(r->blk);
}

int lm__shift_curves_ref(const lm_aligner *a, lm__shifts *sh, const lm__shift_ref *r,
			 double th, double mu, const lm_pose *est, const lm_point *nc)
{
	/* A scan's points and their weights on the stack (a->pc holds
	 * LM_SCAN_MAX_RAYS at most). */
	lm_point cc[LM_SCAN_MAX_RAYS];
	double wv[2 * LM_SCAN_MAX_RAYS], *w = r->weighted && nc ? wv : NULL;
	double tx, ty;
	int rc;

	if (a->nc > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EINVAL, "more points than a scan has rays");
	est_shift(&tx, &ty, est, mu);
	rotate_points(cc, a->pc, a->nc, th - mu);
	if (w) {
		axis_weights(w, nc, a->nc, th - mu, 0);
		axis_weights(w + a->nc, nc, a->nc, th - mu, 1);
	}
	if ((rc = shift_curve_ref(a, sh, 0, r, cc, w, a->nc, tx)) == 0)
		rc = shift_curve_ref(a, sh, 1, r, cc, w ? w + a->nc : NULL, a->nc, ty);
	return rc;
}

/* Both shift curves for rotation th (rad) and main direction mu (rad).
 * Shifts are in the main-direction frame. With normals (refined method)
 * the points are weighted per axis. */
int lm__shift_curves(const lm_aligner *a, lm__shifts *sh, double th, double mu,
		     const lm_pose *est, const lm_point *nr, const lm_point *nc)
{
	lm_point *rr = sh->rr, *cc;
	double tx, ty;
	double *w = NULL;
	int rc;

	if (a->o.method == LM_ALIGN_REFINED && !a->have_curves) {
		/* The search's way (clean buffers), for one rotation. */
		lm__shift_ref r;

		memset(&r, 0, sizeof(r));
		rc = lm__shift_ref_make(&r, a, mu, nr && nc ? nr : NULL);
		if (rc == 0)
			rc = lm__shift_curves_ref(a, sh, &r, th, mu, est, nc);
		lm__shift_ref_clear(&r, a);
		lm__shift_ref_free(&r);
		return rc;
	}
	est_shift(&tx, &ty, est, mu);
	cc = malloc(a->nc * sizeof(*cc));
	if (nr && nc)
		w = malloc(2 * (a->nr + a->nc) * sizeof(*w));
	if (!cc || (nr && nc && !w)) {
		free(cc);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	rotate_points(rr, a->pr, a->nr, -mu);
	rotate_points(cc, a->pc, a->nc, th - mu);
	if (w) {
		double *wrx = w, *wry = w + a->nr, *wcx = w + 2 * a->nr;
		double *wcy = wcx + a->nc;

		axis_weights(wrx, nr, a->nr, -mu, 0);
		axis_weights(wry, nr, a->nr, -mu, 1);
		axis_weights(wcx, nc, a->nc, th - mu, 0);
		axis_weights(wcy, nc, a->nc, th - mu, 1);
		if ((rc = shift_curve_dense(a, sh, 0, rr, wrx, a->nr, cc, wcx, a->nc, tx)) == 0)
			rc = shift_curve_dense(a, sh, 1, rr, wry, a->nr, cc, wcy, a->nc, ty);
	} else if ((rc = shift_curve_dense(a, sh, 0, rr, NULL, a->nr, cc, NULL, a->nc, tx)) ==
		   0) {
		rc = shift_curve_dense(a, sh, 1, rr, NULL, a->nr, cc, NULL, a->nc, ty);
	}
	free(w);
	free(cc);
	return rc;
}

/* The strongest shift peak (m) of a curve. */
int lm__best_shift(const buf *cv, double x0, double w, double *t)
{
	peak p;

	if (lm__local_maxima(&p, 1, cv->v, cv->n, x0, w, 0) == 0)
		return LM_ENOTFOUND;
	*t = p.x;
	return 0;
}

lm_pose lm__pose_from(double th, double mu, double tx, double ty)
{
	lm_pose p;

	p.x = cos(mu) * tx - sin(mu) * ty;
	p.y = sin(mu) * tx + cos(mu) * ty;
	p.theta = lm_angle_wrap(th);
	return p;
}
