/* Scan alignment: rotation from the angle histograms, shifts from the x
 * and y histograms, and the refined method's hypotheses. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/xcorr.h"
#include "align-private.h"
#include "histogram-private.h"
#include "scan-private.h"

/* Refined hypotheses screened by a quick overlap, then refined. */
#define REFINE_CANDIDATES 5
/* Screening scores every second point: ranking needs less than scoring. */
#define SCREEN_STRIDE 2
/* Refined method: half-width of the running mean taken out of the x/y
 * histograms (m): a little more than the LMS's range noise. */
#define HIGH_PASS_M 0.1
/* Refined method: rotation peaks weaker than this share of the strongest
 * are not tried. */
#define WEAK_PEAK 0.1

typedef struct buf {
	double *v;
	size_t n, cap;
} buf;

struct lm_aligner {
	lm_align_options o;
	size_t nang;               /* angle bins over 180° */
	buf ang_ref, ang_cur;
	buf rot;                   /* correlation against rotation */
	double rot_x0;             /* rotation of rot.v[0] (deg) */
	buf hx_ref, hx_cur, hy_ref, hy_cur, cx, cy;
	double hx_ref_x0, hx_cur_x0, hy_ref_x0, hy_cur_x0; /* (m) */
	double cx_x0, cy_x0;       /* shift of c*.v[0] (m) */
	lm_point *pr, *pc, *tmp;   /* valid points of ref, cur; scratch */
	size_t nr, nc;
	int have_curves;
};

static int buf_size(buf *b, size_t n)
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

static int check_options(const lm_align_options *o)
{
	double nb;

	if (o->version != LM_ALIGN_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "alignment options version %u, expected %u",
				    o->version, LM_ALIGN_OPTIONS_VERSION);
	if (o->method != LM_ALIGN_HISTOGRAM && o->method != LM_ALIGN_REFINED)
		return lm_error_set(LM_EINVAL, "unknown alignment method %d", (int)o->method);
	if (o->k < 1 || o->k > 100)
		return lm_error_set(LM_EINVAL, "k must be 1..100, not %u", o->k);
	nb = 180.0 / o->angle_bin_deg;
	if (!(o->angle_bin_deg >= 0.05 && o->angle_bin_deg <= 10.0) ||
	    fabs(nb - floor(nb + 0.5)) > 1e-9)
		return lm_error_set(LM_EINVAL,
				    "the angle bin (%g°) must divide 180° (0.05° to 10°)",
				    o->angle_bin_deg);
	if (!(o->window_deg >= 0.0 && o->window_deg < 90.0))
		return lm_error_set(LM_EINVAL,
				    "the rotation window must be 0 to 90° (not %g°): "
				    "the angle histogram repeats every 180°",
				    o->window_deg);
	if (!(o->xy_bin_m >= 0.001 && o->xy_bin_m <= 1.0))
		return lm_error_set(LM_EINVAL, "the x/y bin must be 0.001 to 1 m, not %g",
				    o->xy_bin_m);
	if (!(o->window_m >= 0.0 && o->window_m <= 50.0) ||
	    o->window_m / o->xy_bin_m > 1e6)
		return lm_error_set(LM_EINVAL, "the shift window must be 0 to 50 m, not %g",
				    o->window_m);
	if (!(o->max_segment_m >= 0.0) || !(o->line_tolerance_m >= 0.0) ||
	    !(o->estimate_sigma_deg > 0.0) || !(o->match_distance_m > 0.0))
		return lm_error_set(LM_EINVAL,
				    "segment, tolerance, sigma and match distances must be positive");
	if (o->method == LM_ALIGN_REFINED &&
	    (o->rotation_hypotheses < 1 || o->rotation_hypotheses > 64 ||
	     o->shift_hypotheses < 1 || o->shift_hypotheses > 16))
		return lm_error_set(LM_EINVAL,
				    "hypotheses: 1..64 rotations and 1..16 shifts per axis");
	return 0;
}

int lm_aligner_new(lm_aligner **out, const lm_align_options *options)
{
	static const lm_align_options defaults = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *a;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "no output given");
	if (!options)
		options = &defaults;
	if ((rc = check_options(options)) < 0)
		return rc;
	a = calloc(1, sizeof(*a));
	if (!a)
		return lm_error_set(LM_ENOMEM, "out of memory");
	a->o = *options;
	a->nang = (size_t)floor(180.0 / options->angle_bin_deg + 0.5);
	a->pr = malloc(3 * LM_SCAN_MAX_RAYS * sizeof(*a->pr));
	if (!a->pr) {
		free(a);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	a->pc = a->pr + LM_SCAN_MAX_RAYS;
	a->tmp = a->pc + LM_SCAN_MAX_RAYS;
	*out = a;
	return 0;
}

void lm_aligner_free(lm_aligner *a)
{
	if (!a)
		return;
	free(a->ang_ref.v);
	free(a->ang_cur.v);
	free(a->rot.v);
	free(a->hx_ref.v);
	free(a->hx_cur.v);
	free(a->hy_ref.v);
	free(a->hy_cur.v);
	free(a->cx.v);
	free(a->cy.v);
	free(a->pr);
	free(a);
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

static int angle_hist(lm_aligner *a, buf *h, const lm_point *p, size_t n)
{
	int refined = a->o.method == LM_ALIGN_REFINED;
	ang_ctx c;
	int rc;

	if ((rc = buf_size(h, a->nang)) < 0)
		return rc;
	c.bins = h->v;
	c.n = a->nang;
	c.bin_deg = a->o.angle_bin_deg;
	c.splat = refined;
	return lm__angle_segments(p, n, a->o.k, a->o.max_segment_m,
				  refined ? a->o.line_tolerance_m : 0.0, emit_angle, &c);
}

/* Histogram of one coordinate (axis 0 = x, 1 = y) of points over bins of
 * width w starting at a multiple of w; linear splatting when `splat`;
 * each point weighted by wt[i] when wt is given. */
static int coord_hist(buf *h, double *x0, const lm_point *p, const double *wt,
		      size_t n, int axis, double w, int splat)
{
	double lo = INFINITY, hi = -INFINITY;
	size_t i, nb;
	int rc;

	for (i = 0; i < n; i++) {
		double v = axis ? p[i].y : p[i].x;

		if (v < lo) lo = v;
		if (v > hi) hi = v;
	}
	*x0 = (floor(lo / w) - 1.0) * w;
	nb = (size_t)((hi - *x0) / w) + 3;
	if ((rc = buf_size(h, nb)) < 0)
		return rc;
	for (i = 0; i < n; i++) {
		double u = ((axis ? p[i].y : p[i].x) - *x0) / w;
		double g = wt ? wt[i] : 1.0;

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

/* ------------------------------------------------------------- peaks */

typedef struct peak {
	double x;     /* position (deg or m), with sub-bin offset when refined */
	double value;
} peak;

static int cmp_peak_desc(const void *a, const void *b)
{
	double x = ((const peak *)a)->value, y = ((const peak *)b)->value;

	return (x < y) - (x > y);
}

/* Local maxima of c (abscissa x0 + i·dx), strongest first, at most max. */
static size_t local_maxima(peak *out, size_t max, const double *c, size_t n,
			   double x0, double dx, int subbin)
{
	peak *all;
	size_t i, m = 0;

	if (n == 0)
		return 0;
	all = malloc(n * sizeof(*all));
	if (!all)
		return 0;
	for (i = 0; i < n; i++) {
		int up = i == 0 || c[i] > c[i - 1];
		int down = i + 1 == n || c[i] >= c[i + 1];

		if (c[i] > 0.0 && up && down) {
			double off = subbin ? lm_xcorr_peak_offset(c, n, i) : 0.0;

			all[m].x = x0 + ((double)i + off) * dx;
			all[m].value = c[i];
			m++;
		}
	}
	qsort(all, m, sizeof(*all), cmp_peak_desc);
	if (m > max)
		m = max;
	memcpy(out, all, m * sizeof(*out));
	free(all);
	return m;
}

/* --------------------------------------------------------- rotation */

/* Fill a->rot with the correlation against rotation θ in
 * [est - W, est + W] (deg): θ = rot_x0 + i·bin. */
static int rotation_curve(lm_aligner *a, double est_deg)
{
	double bin = a->o.angle_bin_deg;
	long jlo = (long)floor((-est_deg - a->o.window_deg) / bin);
	long jhi = (long)ceil((-est_deg + a->o.window_deg) / bin);
	size_t n = (size_t)(jhi - jlo + 1), i;
	double *raw;
	int rc;

	if ((rc = buf_size(&a->rot, n)) < 0)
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
static double main_direction(const lm_aligner *a)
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
	double *cs = malloc((n + 1) * sizeof(*cs));
	size_t i;

	if (!cs)
		return;
	cs[0] = 0.0;
	for (i = 0; i < n; i++)
		cs[i + 1] = cs[i] + v[i];
	for (i = 0; i < n; i++) {
		size_t lo = i > half ? i - half : 0;
		size_t hi = i + half + 1 < n ? i + half + 1 : n;

		v[i] -= (cs[hi] - cs[lo]) / (double)(hi - lo);
	}
	free(cs);
}

/* Shift curve of one axis: correlation against the shift t (m) of cur
 * onto ref, for t in [t_est - W, t_est + W]; t = c_x0 + i·bin. */
static int shift_curve(lm_aligner *a, int axis, const lm_point *r,
		       const double *wr, size_t nr, const lm_point *c,
		       const double *wc, size_t nc, double t_est)
{
	int splat = a->o.method == LM_ALIGN_REFINED;
	double w = a->o.xy_bin_m;
	buf *hr = axis ? &a->hy_ref : &a->hx_ref, *hc = axis ? &a->hy_cur : &a->hx_cur;
	buf *cv = axis ? &a->cy : &a->cx;
	double *r0 = axis ? &a->hy_ref_x0 : &a->hx_ref_x0;
	double *c0 = axis ? &a->hy_cur_x0 : &a->hx_cur_x0;
	double *cv0 = axis ? &a->cy_x0 : &a->cx_x0;
	double base;
	long jlo, jhi;
	size_t n, i, half;
	double *raw;
	int rc;

	if ((rc = coord_hist(hr, r0, r, wr, nr, axis, w, splat)) < 0 ||
	    (rc = coord_hist(hc, c0, c, wc, nc, axis, w, splat)) < 0)
		return rc;
	/* ref(x) = cur(x - t): c(j) peaks at j = (r0 - c0 - t)/w. */
	base = (*r0 - *c0) / w;
	jlo = (long)floor(base - (t_est + a->o.window_m) / w + 1e-9);
	jhi = (long)ceil(base - (t_est - a->o.window_m) / w - 1e-9);
	n = (size_t)(jhi - jlo + 1);
	if ((rc = buf_size(cv, n)) < 0)
		return rc;
	/* The refined method correlates high-passed histograms. Filtering
	 * commutes with correlation, so correlate the sparse raw histograms
	 * over a margin and high-pass the curve twice instead. */
	half = splat ? (size_t)(HIGH_PASS_M / w + 0.5) : 0;
	raw = malloc((n + 4 * half) * sizeof(*raw));
	if (!raw)
		return lm_error_set(LM_ENOMEM, "out of memory");
	lm_xcorr_linear(raw, hr->v, hr->n, hc->v, hc->n, (int)(jlo - 2 * (long)half),
			(int)(jhi + 2 * (long)half));
	if (half) {
		high_pass(raw, n + 4 * half, half);
		high_pass(raw, n + 4 * half, half);
	}
	for (i = 0; i < n; i++)
		cv->v[i] = raw[n - 1 - i + 2 * half];
	*cv0 = *r0 - *c0 - (double)jhi * w;
	free(raw);
	return 0;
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

/* Both shift curves for rotation th (rad) and main direction mu (rad).
 * Shifts are in the main-direction frame. With normals (refined method)
 * the points are weighted per axis. */
static int shift_curves(lm_aligner *a, double th, double mu, const lm_pose *est,
			const lm_point *nr, const lm_point *nc)
{
	lm_point *rr = a->tmp, *cc;
	double cm = cos(-mu), sm = sin(-mu);
	double tx = cm * est->x - sm * est->y, ty = sm * est->x + cm * est->y;
	double *w = NULL;
	int rc;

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
		if ((rc = shift_curve(a, 0, rr, wrx, a->nr, cc, wcx, a->nc, tx)) == 0)
			rc = shift_curve(a, 1, rr, wry, a->nr, cc, wcy, a->nc, ty);
	} else if ((rc = shift_curve(a, 0, rr, NULL, a->nr, cc, NULL, a->nc, tx)) == 0) {
		rc = shift_curve(a, 1, rr, NULL, a->nr, cc, NULL, a->nc, ty);
	}
	free(w);
	free(cc);
	return rc;
}

/* The strongest shift peak (m) of a curve. */
static int best_shift(const buf *cv, double x0, double w, double *t)
{
	peak p;

	if (local_maxima(&p, 1, cv->v, cv->n, x0, w, 0) == 0)
		return LM_ENOTFOUND;
	*t = p.x;
	return 0;
}

static lm_pose pose_from(double th, double mu, double tx, double ty)
{
	lm_pose p;

	p.x = cos(mu) * tx - sin(mu) * ty;
	p.y = sin(mu) * tx + cos(mu) * ty;
	p.theta = lm_angle_wrap(th);
	return p;
}

/* ----------------------------------------------------------- methods */

static int run_histogram(lm_aligner *a, lm_align_result *res, const lm_pose *est,
			 double mu_deg)
{
	peak pk[64];
	double est_deg = LM_RAD2DEG(lm_angle_wrap(est->theta));
	double s2 = 2.0 * a->o.estimate_sigma_deg * a->o.estimate_sigma_deg;
	double best = -1.0, th_deg = 0.0, mu = LM_DEG2RAD(mu_deg), tx, ty;
	size_t m, i;
	int rc;

	m = local_maxima(pk, 64, a->rot.v, a->rot.n, a->rot_x0, a->o.angle_bin_deg, 0);
	if (m == 0)
		return lm_error_set(LM_ENOTFOUND, "the angle histograms do not correlate");
	/* Among the peaks, the one the estimate supports. */
	for (i = 0; i < m; i++) {
		double d = pk[i].x - est_deg;
		double v = pk[i].value * exp(-d * d / s2);

		if (v > best) {
			best = v;
			th_deg = pk[i].x;
		}
	}
	if ((rc = shift_curves(a, LM_DEG2RAD(th_deg), mu, est, NULL, NULL)) < 0)
		return rc;
	if (best_shift(&a->cx, a->cx_x0, a->o.xy_bin_m, &tx) < 0 ||
	    best_shift(&a->cy, a->cy_x0, a->o.xy_bin_m, &ty) < 0)
		return lm_error_set(LM_ENOTFOUND,
				    "the x/y histograms do not overlap within the shift window");
	res->pose = pose_from(LM_DEG2RAD(th_deg), mu, tx, ty);
	res->rotation_peak = LM_DEG2RAD(th_deg);
	res->hypotheses = 0;
	res->iterations = 0;
	return 0;
}

typedef struct hyp {
	lm_pose pose;
	double screen;
	double rot_deg;   /* the rotation hypothesis it came from */
} hyp;

static int cmp_hyp_desc(const void *a, const void *b)
{
	double x = ((const hyp *)a)->screen, y = ((const hyp *)b)->screen;

	return (x < y) - (x > y);
}

static int near_pose(const lm_pose *a, const lm_pose *b)
{
	return fabs(a->x - b->x) < 0.03 && fabs(a->y - b->y) < 0.03 &&
	       fabs(lm_angle_wrap(a->theta - b->theta)) < LM_DEG2RAD(0.5);
}

static int run_refined(lm_aligner *a, lm_align_result *res, const lm_pose *est,
		       double mu_deg, lm__view *vr, lm__view *vc)
{
	peak rots[65], px[16], py[16];
	hyp *hy;
	size_t nrot, nh = 0, cap, i, j, k;
	double est_deg = LM_RAD2DEG(lm_angle_wrap(est->theta));
	double mu = LM_DEG2RAD(mu_deg), best_score = -INFINITY;
	double scr_d = 2.0 * a->o.match_distance_m;
	unsigned int S = a->o.shift_hypotheses;
	int rc, have_est = 0;

	/* Normals weigh the shift histograms; the map serves least squares. */
	if ((rc = lm__surface_prepare(&vr->surf)) < 0 ||
	    (rc = lm__surface_prepare(&vc->surf)) < 0)
		return rc;
	nrot = local_maxima(rots, a->o.rotation_hypotheses, a->rot.v, a->rot.n,
			    a->rot_x0, a->o.angle_bin_deg, 1);
	/* A peak a tenth of the strongest is noise, not a wall direction. */
	while (nrot > 1 && rots[nrot - 1].value < WEAK_PEAK * rots[0].value)
		nrot--;
	for (i = 0; i < nrot; i++)
		if (fabs(rots[i].x - est_deg) < a->o.angle_bin_deg)
			have_est = 1;
	if (!have_est) {
		rots[nrot].x = est_deg;
		rots[nrot].value = 0.0;
		nrot++;
	}
	cap = nrot * (S * S + 1) + 1;
	hy = malloc(cap * sizeof(*hy));
	if (!hy)
		return lm_error_set(LM_ENOMEM, "out of memory");
	/* The estimate itself. */
	hy[nh].pose = *est;
	hy[nh].rot_deg = est_deg;
	hy[nh].screen = lm__consistency(vr, vc, est, scr_d, SCREEN_STRIDE, NULL);
	nh++;
	for (i = 0; i < nrot; i++) {
		double th = LM_DEG2RAD(rots[i].x);
		size_t nx, ny;

		if ((rc = shift_curves(a, th, mu, est, vr->surf.normal,
				       vc->surf.normal)) < 0)
			goto out;
		nx = local_maxima(px, S, a->cx.v, a->cx.n, a->cx_x0, a->o.xy_bin_m, 1);
		ny = local_maxima(py, S, a->cy.v, a->cy.n, a->cy_x0, a->o.xy_bin_m, 1);
		for (j = 0; j < nx; j++)
			for (k = 0; k < ny; k++) {
				hy[nh].pose = pose_from(th, mu, px[j].x, py[k].x);
				hy[nh].rot_deg = rots[i].x;
				hy[nh].screen = lm__consistency(vr, vc, &hy[nh].pose,
								scr_d, SCREEN_STRIDE, NULL);
				nh++;
			}
	}
	qsort(hy, nh, sizeof(*hy), cmp_hyp_desc);
	res->hypotheses = 0;
	for (i = 0; i < nh && res->hypotheses < REFINE_CANDIDATES; i++) {
		lm_pose p = hy[i].pose;
		unsigned int it;
		size_t matched;
		double score;

		for (j = 0; j < i; j++)
			if (near_pose(&hy[j].pose, &p))
				break;
		if (j < i)
			continue;
		it = lm__refine(&vr->surf, a->pc, a->nc, &p, LM__NEAR_REACH,
				a->o.max_iterations);
		p.theta = lm_angle_wrap(p.theta);
		score = lm__consistency(vr, vc, &p, a->o.match_distance_m, 1, &matched);
		{
			/* Least squares can slide along a corridor; keep the
			 * histogram's own answer when it was the better one. */
			double before = lm__consistency(vr, vc, &hy[i].pose,
							a->o.match_distance_m, 1, NULL);

			if (before > score) {
				score = before;
				p = hy[i].pose;
				it = 0;
			}
		}
		res->hypotheses++;
		if (score > best_score) {
			best_score = score;
			res->pose = p;
			res->iterations = it;
			res->rotation_peak = LM_DEG2RAD(hy[i].rot_deg);
		}
	}
	rc = res->hypotheses > 0 ? 0 :
		lm_error_set(LM_ENOTFOUND, "no hypothesis puts the scans on each other");
	if (rc == 0)
		rc = shift_curves(a, res->rotation_peak, mu, est, vr->surf.normal,
				  vc->surf.normal); /* the winner's curves */
out:
	free(hy);
	return rc;
}

static size_t valid_points(lm_point *out, const lm_scan *s)
{
	size_t i, n = 0;

	for (i = 0; i < s->n; i++)
		if (s->status[i] == LM_RAY_VALID)
			out[n++] = s->point[i];
	return n;
}

int lm_aligner_run(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		   const lm_scan *cur, const lm_pose *estimate)
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	lm_scan *rf = NULL, *cf = NULL;
	lm__view vr = { 0 }, vc = { 0 };
	lm_align_result res;
	double mu_deg;
	int rc;

	if (!a || !out || !ref || !cur)
		return lm_error_set(LM_EINVAL, "no aligner, result or scans given");
	if (!estimate)
		estimate = &zero;
	if (!isfinite(estimate->x) || !isfinite(estimate->y) || !isfinite(estimate->theta))
		return lm_error_set(LM_EINVAL, "the estimate is not finite");
	a->have_curves = 0;
	memset(&res, 0, sizeof(res));
	if (a->o.projection_filter) {
		if (!ref->polar || !cur->polar)
			return lm_error_set(LM_EINVAL,
					    "the projection filter needs polar scans");
		if ((rc = lm_scan_copy(&rf, ref)) < 0 || (rc = lm_scan_copy(&cf, cur)) < 0)
			goto out;
		lm_scan_projection_filter(rf, cf, estimate, 0.3);
		ref = rf;
		cur = cf;
	}
	a->nr = valid_points(a->pr, ref);
	a->nc = valid_points(a->pc, cur);
	if (a->nr < a->o.k + 2 || a->nc < a->o.k + 2) {
		rc = lm_error_set(LM_EEMPTY, "too few valid points to align (%zu and %zu)",
				  a->nr, a->nc);
		goto out;
	}
	{
		int n1 = angle_hist(a, &a->ang_ref, a->pr, a->nr);
		int n2 = n1 < 0 ? n1 : angle_hist(a, &a->ang_cur, a->pc, a->nc);

		if ((rc = n1 < 0 ? n1 : n2) < 0)
			goto out;
		if (n1 == 0 || n2 == 0) {
			rc = lm_error_set(LM_EEMPTY, "no surface segments in the scans");
			goto out;
		}
	}
	if ((rc = rotation_curve(a, LM_RAD2DEG(lm_angle_wrap(estimate->theta)))) < 0)
		goto out;
	mu_deg = main_direction(a);
	if ((rc = lm__view_build(&vr, ref)) < 0 || (rc = lm__view_build(&vc, cur)) < 0)
		goto out;
	if (a->o.method == LM_ALIGN_HISTOGRAM)
		rc = run_histogram(a, &res, estimate, mu_deg);
	else
		rc = run_refined(a, &res, estimate, mu_deg, &vr, &vc);
	if (rc < 0)
		goto out;
	res.main_direction = LM_DEG2RAD(mu_deg);
	res.points = a->nc;
	res.score = lm__consistency(&vr, &vc, &res.pose, a->o.match_distance_m, 1,
				    &res.matched);
	if (a->o.method == LM_ALIGN_REFINED)
		lm__information(res.information, &vr.surf, a->pc, a->nc, &res.pose);
	if (res.score < 0.0)
		res.score = 0.0;
	a->have_curves = 1;
	*out = res;
out:
	lm__view_free(&vr);
	lm__view_free(&vc);
	lm_scan_free(rf);
	lm_scan_free(cf);
	return rc;
}

int lm_aligner_curve(lm_curve *out, const lm_aligner *a, lm_align_curve which)
{
	const buf *b;
	double x0, dx;

	if (!out || !a || which < 0 || which >= LM_CURVE_COUNT)
		return lm_error_set(LM_EINVAL, "no such curve");
	if (!a->have_curves)
		return lm_error_set(LM_ENOTFOUND, "no alignment has run yet");
	dx = a->o.xy_bin_m;
	switch (which) {
	case LM_CURVE_ANGLE_HIST_REF: b = &a->ang_ref; x0 = -90.0; dx = a->o.angle_bin_deg; break;
	case LM_CURVE_ANGLE_HIST_CUR: b = &a->ang_cur; x0 = -90.0; dx = a->o.angle_bin_deg; break;
	case LM_CURVE_ANGLE_XCORR: b = &a->rot; x0 = a->rot_x0; dx = a->o.angle_bin_deg; break;
	case LM_CURVE_X_HIST_REF: b = &a->hx_ref; x0 = a->hx_ref_x0; break;
	case LM_CURVE_X_HIST_CUR: b = &a->hx_cur; x0 = a->hx_cur_x0; break;
	case LM_CURVE_Y_HIST_REF: b = &a->hy_ref; x0 = a->hy_ref_x0; break;
	case LM_CURVE_Y_HIST_CUR: b = &a->hy_cur; x0 = a->hy_cur_x0; break;
	case LM_CURVE_X_XCORR: b = &a->cx; x0 = a->cx_x0; break;
	default: b = &a->cy; x0 = a->cy_x0; break;
	}
	/* Histogram abscissae are bin centres. */
	if (which >= LM_CURVE_X_HIST_REF && which <= LM_CURVE_Y_HIST_CUR)
		x0 += 0.5 * dx;
	out->values = b->v;
	out->n = b->n;
	out->x0 = x0;
	out->dx = dx;
	return 0;
}

int lm_align(lm_align_result *out, const lm_scan *ref, const lm_scan *cur,
	     const lm_pose *estimate, const lm_align_options *options)
{
	lm_aligner *a;
	int rc;

	if ((rc = lm_aligner_new(&a, options)) < 0)
		return rc;
	rc = lm_aligner_run(a, out, ref, cur, estimate);
	lm_aligner_free(a);
	return rc;
}

int lm_align_overlap(double *out, const lm_scan *ref, const lm_scan *cur,
		     const lm_pose *pose, double match_distance_m)
{
	lm__view vr, vc;
	lm__check ck;
	int rc;

	if (!out || !ref || !cur || !pose || !(match_distance_m > 0.0))
		return lm_error_set(LM_EINVAL, "bad overlap arguments");
	if ((rc = lm__view_build(&vr, ref)) < 0)
		return rc;
	if ((rc = lm__view_build(&vc, cur)) < 0) {
		lm__view_free(&vr);
		return rc;
	}
	if (vc.npts == 0) {
		rc = lm_error_set(LM_EEMPTY, "the current scan has no valid point");
	} else {
		lm__view_check(&vr, vc.pts, vc.npts, 1, pose, match_distance_m, &ck);
		*out = (double)ck.matched / (double)vc.npts;
	}
	lm__view_free(&vr);
	lm__view_free(&vc);
	return rc;
}
