/* Scan alignment: options, the two methods (the original's histogram
 * method and the refined hypotheses), and the API. The curves they use
 * are in align-curves.c. */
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
#include "sym3.h"

/* Refined hypotheses screened by a quick overlap, then refined. */
#define REFINE_CANDIDATES 5
/* Screening scores every second point: ranking needs less than scoring. */
#define SCREEN_STRIDE 2
/* Refined method: rotation peaks weaker than this share of the strongest
 * are not tried. */
#define WEAK_PEAK 0.1
/* Refined method: least squares from the estimate alone is the answer
 * when it puts at least this score's worth of the scans on each other
 * (half their points landing, nothing seen through): the estimate was
 * good, as odometry's usually is, and the hypotheses are searched only
 * when it was not. */
#define LOCAL_ACCEPT 0.5
/* Coarse to fine, for the rotation sweep's starts: least squares from
 * each first on every COARSE_STRIDE-th current point for
 * COARSE_ITERATIONS iterations, ranked by the consistency over every
 * COARSE_SCORE_STRIDE-th point, and in full only from the best
 * FINE_STARTS starts: the coarse fit only has to tell the starts that
 * lead somewhere from those that slide off or turn away. (On a quarter
 * of the points the ranking missed Freiburg steps the full sweep
 * aligned.) */
#define COARSE_STRIDE 2
#define COARSE_ITERATIONS 6
#define COARSE_SCORE_STRIDE 4
#define FINE_STARTS 2

/* Every COARSE_STRIDE-th current point into a->tmp; how many. */
static size_t coarse_points(lm_aligner *a)
{
	size_t i, n = 0;

	for (i = 0; i < a->nc; i += COARSE_STRIDE)
		a->tmp[n++] = a->pc[i];
	return n;
}

/* The coarse fit of the start p: its consistency. */
static double coarse_fit(lm_aligner *a, const lm__view *vr, const lm__view *vc, size_t n,
			 lm_pose p)
{
	lm__refine(&vr->surf, a->tmp, n, &p, LM__NEAR_REACH, COARSE_ITERATIONS);
	p.theta = lm_angle_wrap(p.theta);
	return lm__consistency(vr, vc, &p, a->o.match_distance_m, COARSE_SCORE_STRIDE, NULL);
}

/* The best starts so far by their coarse fit, best first. */
typedef struct ranked {
	lm_pose start[FINE_STARTS];
	double fit[FINE_STARTS];
	size_t n;
} ranked;

static void rank_start(ranked *r, const lm_pose *start, double fit)
{
	size_t i = r->n < FINE_STARTS ? r->n++ : FINE_STARTS;

	if (i == FINE_STARTS && !(fit > r->fit[FINE_STARTS - 1]))
		return;
	if (i == FINE_STARTS)
		i = FINE_STARTS - 1;
	while (i > 0 && fit > r->fit[i - 1]) {
		r->start[i] = r->start[i - 1];
		r->fit[i] = r->fit[i - 1];
		i--;
	}
	r->start[i] = *start;
	r->fit[i] = fit;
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
				    "the rotation window must be at least 0° and below 90° (not %g°): "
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
	a->view_hist_n[0] = a->view_hist_n[1] = -1;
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
	lm__view_free(&a->view[0]);
	lm__view_free(&a->view[1]);
	lm__pool_free(&a->pool[0]);
	lm__pool_free(&a->pool[1]);
	free(a->view_hist[0].v);
	free(a->view_hist[1].v);
	free(a);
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

	m = lm__local_maxima(pk, 64, a->rot.v, a->rot.n, a->rot_x0, a->o.angle_bin_deg, 0);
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
	if ((rc = lm__shift_curves(a, LM_DEG2RAD(th_deg), mu, est, NULL, NULL)) < 0)
		return rc;
	if (lm__best_shift(&a->cx, a->cx_x0, a->o.xy_bin_m, &tx) < 0 ||
	    lm__best_shift(&a->cy, a->cy_x0, a->o.xy_bin_m, &ty) < 0)
		return lm_error_set(LM_ENOTFOUND,
				    "the x/y histograms do not overlap within the shift window");
	res->pose = lm__pose_from(LM_DEG2RAD(th_deg), mu, tx, ty);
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

static int same_pose(const lm_pose *a, const lm_pose *b)
{
	return a->x == b->x && a->y == b->y && a->theta == b->theta;
}

static int near_pose(const lm_pose *a, const lm_pose *b)
{
	return fabs(a->x - b->x) < 0.03 && fabs(a->y - b->y) < 0.03 &&
	       fabs(lm_angle_wrap(a->theta - b->theta)) < LM_DEG2RAD(0.5);
}

/* Whether the scans pin pose p down, in every direction (the covariance
 * of its information), more closely than the score tells poses apart
 * (the match distance) and than the rotation hypotheses lie apart (an
 * angle bin): then two starts ending there agree on it. Not along a
 * corridor, where least squares leaves the unconstrained direction where
 * it started, so that nearby starts end together wherever they start. */
static int pinned(const lm_aligner *a, const lm__surface *s, const lm_pose *p)
{
	double I[9], C[9], half, big;
	double dm = a->o.match_distance_m, dr = LM_DEG2RAD(a->o.angle_bin_deg);

	lm__information(I, s, a->pc, a->nc, p);
	if (!(lm__sym3_inverse(C, I) > 0.0))
		return 0;
	/* The largest variance of the shift, in any direction. */
	half = 0.5 * (C[0] - C[4]);
	big = 0.5 * (C[0] + C[4]) + sqrt(half * half + C[1] * C[1]);
	return big <= dm * dm && C[8] <= dr * dr;
}

/* The angle-correlation peak nearest rotation th (rad): the one an answer
 * found by least squares from the estimate stands for. */
static double nearest_peak(const lm_aligner *a, double th)
{
	peak pk[64];
	double deg = LM_RAD2DEG(lm_angle_wrap(th)), best = th, bd = INFINITY;
	size_t m = lm__local_maxima(pk, 64, a->rot.v, a->rot.n, a->rot_x0,
				    a->o.angle_bin_deg, 1), i;

	for (i = 0; i < m; i++) {
		double d = fabs(lm_angle_wrap(LM_DEG2RAD(pk[i].x - deg)));

		if (d < bd) {
			bd = d;
			best = LM_DEG2RAD(pk[i].x);
		}
	}
	return best;
}

static int run_refined(lm_aligner *a, lm_align_result *res, const lm_pose *est,
		       int trusted, double mu_deg, lm__view *vr, lm__view *vc)
{
	peak rots[65], px[16], py[16];
	hyp *hy;
	size_t nrot, nh = 0, cap, i, j, k, est_at;
	double est_deg = LM_RAD2DEG(lm_angle_wrap(est->theta));
	double mu = LM_DEG2RAD(mu_deg), best_score = -INFINITY;
	double scr_d = 2.0 * a->o.match_distance_m;
	unsigned int S = a->o.shift_hypotheses;
	int rc, have_est = 0;

	lm_pose local = *est;
	/* Where least squares ended from each start so far. */
	lm_pose ends[REFINE_CANDIDATES + 2];
	size_t nends = 0;
	unsigned int local_it;
	double local_score;
	size_t local_matched;

	/* Normals weigh the shift histograms and serve least squares. */
	if ((rc = lm__surface_normals(&vr->surf)) < 0 ||
	    (rc = lm__surface_normals(&vc->surf)) < 0)
		return rc;
	if (trusted) {
		local_it = lm__refine(&vr->surf, a->pc, a->nc, &local, LM__NEAR_REACH,
				      a->o.max_iterations);
		local.theta = lm_angle_wrap(local.theta);
	} else {
		local_it = 0; /* no estimate: it is only one hypothesis */
	}
	local_score = lm__consistency(vr, vc, &local, a->o.match_distance_m, 1,
				      &local_matched);
	if (trusted && (local_score >= LOCAL_ACCEPT || a->local_only)) {
		res->pose = local;
		res->score = local_score;
		res->matched = local_matched;
		res->iterations = local_it;
		res->hypotheses = 1;
		res->rotation_peak = nearest_peak(a, local.theta);
		return 0;
	}
	nrot = lm__local_maxima(rots, a->o.rotation_hypotheses, a->rot.v, a->rot.n,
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

		if ((rc = lm__shift_curves(a, th, mu, est, vr->surf.normal,
				       vc->surf.normal)) < 0)
			goto out;
		nx = lm__local_maxima(px, S, a->cx.v, a->cx.n, a->cx_x0, a->o.xy_bin_m, 1);
		ny = lm__local_maxima(py, S, a->cy.v, a->cy.n, a->cy_x0, a->o.xy_bin_m, 1);
		for (j = 0; j < nx; j++)
			for (k = 0; k < ny; k++) {
				hy[nh].pose = lm__pose_from(th, mu, px[j].x, py[k].x);
				hy[nh].rot_deg = rots[i].x;
				hy[nh].screen = lm__consistency(vr, vc, &hy[nh].pose,
								scr_d, SCREEN_STRIDE, NULL);
				nh++;
			}
	}
	qsort(hy, nh, sizeof(*hy), cmp_hyp_desc);
	for (est_at = 0; est_at < nh && !same_pose(&hy[est_at].pose, est); est_at++)
		;
	/* The local answer competes with the hypotheses'. */
	res->hypotheses = 1;
	best_score = local_score;
	res->pose = local;
	res->matched = local_matched;
	res->iterations = local_it;
	res->rotation_peak = nearest_peak(a, local.theta);
	if (trusted)
		ends[nends++] = local;
	for (i = 0; i < nh && res->hypotheses <= REFINE_CANDIDATES; i++) {
		lm_pose p = hy[i].pose;
		unsigned int it;
		size_t matched;
		double score;
		int agreed = 0;

		for (j = 0; j < i; j++)
			if (near_pose(&hy[j].pose, &p))
				break;
		if (j < i)
			continue;
		if (trusted && i == est_at) {
			/* The estimate again: least squares from it is the local
			 * answer, already fitted and scored. */
			p = local;
			it = local_it;
			score = local_score;
			matched = local_matched;
		} else {
			it = lm__refine(&vr->surf, a->pc, a->nc, &p, LM__NEAR_REACH,
					a->o.max_iterations);
			p.theta = lm_angle_wrap(p.theta);
			score = lm__consistency(vr, vc, &p, a->o.match_distance_m, 1, &matched);
		}
		for (j = 0; j < nends && !agreed; j++)
			agreed = near_pose(&ends[j], &p);
		ends[nends++] = p;
		{
			/* Least squares can slide along a corridor; keep the
			 * histogram's own answer when it was the better one. */
			size_t m0;
			double before = lm__consistency(vr, vc, &hy[i].pose,
							a->o.match_distance_m, 1, &m0);

			if (before > score) {
				score = before;
				matched = m0;
				p = hy[i].pose;
				it = 0;
			}
		}
		res->hypotheses++;
		if (score > best_score) {
			best_score = score;
			res->pose = p;
			res->matched = matched;
			res->iterations = it;
			res->rotation_peak = LM_DEG2RAD(hy[i].rot_deg);
		}
		/* Least squares from two starts (the estimate, a stronger
		 * hypothesis) ended in one place the scans pin down, and the
		 * best answer so far lands more than it contradicts: the
		 * weaker hypotheses left rarely beat that (outdoors, where
		 * right fits score below LOCAL_ACCEPT, half the search). */
		if (agreed && best_score > 0.0 && pinned(a, &vr->surf, &p))
			break;
	}
	res->score = best_score;
	rc = 0;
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

/* FNV-1a over what a scan's view is made of: its geometry, readings and
 * statuses. */
static unsigned long long scan_key(const lm_scan *s)
{
	unsigned long long h = 1469598103934665603ULL, w;
	size_t i;

#define MIX(x) do { memcpy(&w, &(x), sizeof(w)); h = (h ^ w) * 1099511628211ULL; } while (0)
	w = (unsigned long long)s->n * 2u + (unsigned long long)(s->polar != 0);
	h = (h ^ w) * 1099511628211ULL;
	MIX(s->start_angle);
	MIX(s->step);
	for (i = 0; i < s->n; i++) {
		h = (h ^ s->status[i]) * 1099511628211ULL;
		if (s->range)
			MIX(s->range[i]);
		MIX(s->point[i].x);
		MIX(s->point[i].y);
	}
#undef MIX
	return h;
}

static int find_view(const lm_aligner *a, unsigned long long k, int not)
{
	int i;

	for (i = 0; i < 2; i++)
		if (i != not && a->keyed[i] && a->key[i] == k)
			return i;
	return -1;
}

/* Slot `i` made the view of `scan`, unless it already is. */
static int load_view(lm_aligner *a, int i, const lm_scan *scan, unsigned long long k)
{
	int rc;

	if (a->keyed[i] && a->key[i] == k) {
		a->view[i].scan = scan; /* the same content; maybe another copy */
		return 0;
	}
	lm__view_free(&a->view[i]);
	a->keyed[i] = 0;
	a->view_hist_n[i] = -1;
	if ((rc = lm__view_build(&a->view[i], scan, &a->pool[i])) < 0)
		return rc;
	if (a->o.method == LM_ALIGN_HISTOGRAM) {
		/* The original's score: a fixed match distance. */
		a->view[i].surf.tol_per_m = 0.0;
	}
	a->key[i] = k;
	a->keyed[i] = 1;
	return 0;
}

/* The views of ref and cur, reusing the last run's where they match. */
static int get_views(lm_aligner *a, const lm_scan *ref, const lm_scan *cur)
{
	unsigned long long kr = scan_key(ref), kc = scan_key(cur);
	int ir = find_view(a, kr, -1), ic, rc;

	ic = kc == kr && ir >= 0 ? ir : find_view(a, kc, ir);
	if (ir < 0)
		ir = ic == 0 ? 1 : 0;
	if (ic < 0)
		ic = kc == kr ? ir : 1 - ir;
	if ((rc = load_view(a, ir, ref, kr)) < 0 ||
	    (ic != ir && (rc = load_view(a, ic, cur, kc)) < 0))
		return rc;
	a->vref = ir;
	a->vcur = ic;
	return 0;
}

/* The angle histogram of view slot i (points p) into h: the one kept
 * with the view, or made and kept. The segment count, or LM_ENOMEM. */
static int view_angle_hist(lm_aligner *a, buf *h, int i, const lm_point *p, size_t n)
{
	buf *kept = &a->view_hist[i];
	int rc;

	if (a->view_hist_n[i] >= 0 && kept->n == a->nang) {
		if ((rc = lm__buf_size(h, a->nang)) < 0)
			return rc;
		memcpy(h->v, kept->v, a->nang * sizeof(*h->v));
		return a->view_hist_n[i];
	}
	if ((rc = lm__angle_hist(a, h, p, n, &a->view[i].surf)) < 0 ||
	    lm__buf_size(kept, a->nang) < 0)
		return rc; /* rc < 0, or not kept: made again next time */
	memcpy(kept->v, h->v, a->nang * sizeof(*h->v));
	a->view_hist_n[i] = rc;
	return rc;
}

void lm__aligner_local_only(lm_aligner *a, int on)
{
	a->local_only = on;
}

int lm_aligner_run(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		   const lm_scan *cur, const lm_pose *estimate)
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	lm_scan *rf = NULL, *cf = NULL;
	lm__view *vr, *vc;
	lm_align_result res;
	double mu_deg;
	int rc, trusted = estimate != NULL;

	if (!a || !out || !ref || !cur)
		return lm_error_set(LM_EINVAL, "no aligner, result or scans given");
	if (!estimate)
		estimate = &zero;
	if (!isfinite(estimate->x) || !isfinite(estimate->y) || !isfinite(estimate->theta))
		return lm_error_set(LM_EINVAL, "the estimate is not finite");
	if (!(hypot(estimate->x, estimate->y) <= LM_ALIGN_MAX_ESTIMATE_M))
		return lm_error_set(LM_EINVAL, "the estimate (%g, %g) m lies beyond %g m",
				    estimate->x, estimate->y, LM_ALIGN_MAX_ESTIMATE_M);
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
	if ((rc = get_views(a, ref, cur)) < 0)
		goto out;
	vr = &a->view[a->vref];
	vc = &a->view[a->vcur];
	{
		int n1 = view_angle_hist(a, &a->ang_ref, a->vref, a->pr, a->nr);
		int n2 = n1 < 0 ? n1 : view_angle_hist(a, &a->ang_cur, a->vcur, a->pc, a->nc);

		if ((rc = n1 < 0 ? n1 : n2) < 0)
			goto out;
		/* Without surfaces (foliage, a far and sparse view) the refined
		 * method still refines the estimate point to point, and its
		 * information says what that pinned down. */
		if ((n1 == 0 || n2 == 0) && a->o.method == LM_ALIGN_HISTOGRAM) {
			rc = lm_error_set(LM_EEMPTY, "no surface segments in the scans");
			goto out;
		}
	}
	if ((rc = lm__rotation_curve(a, LM_RAD2DEG(lm_angle_wrap(estimate->theta)))) < 0)
		goto out;
	mu_deg = lm__main_direction(a);
	if (a->o.method == LM_ALIGN_HISTOGRAM)
		rc = run_histogram(a, &res, estimate, mu_deg);
	else
		rc = run_refined(a, &res, estimate, trusted, mu_deg, vr, vc);
	if (rc < 0)
		goto out;
	res.main_direction = LM_DEG2RAD(mu_deg);
	res.points = a->nc;
	if (a->o.method == LM_ALIGN_HISTOGRAM)
		res.score = lm__consistency(vr, vc, &res.pose, a->o.match_distance_m, 1,
					    &res.matched);
	else
		lm__information(res.information, &vr->surf, a->pc, a->nc, &res.pose);
	if (res.score < 0.0)
		res.score = 0.0;
	a->have_curves = 1;
	a->shifts_drawn = a->o.method == LM_ALIGN_HISTOGRAM;
	a->win_th = res.rotation_peak;
	a->win_mu = LM_DEG2RAD(mu_deg);
	a->win_est = *estimate;
	*out = res;
out:
	if (rf) {
		/* The filtered copies go: their views cannot serve again. */
		a->keyed[0] = a->keyed[1] = 0;
		if (rc < 0)
			a->have_curves = 0;
	}
	lm_scan_free(rf);
	lm_scan_free(cf);
	return rc;
}

/* The points and the views of ref and cur, with normals, outside a run. */
static int sweep_views(lm_aligner *a, const lm_scan *ref, const lm_scan *cur)
{
	int rc;

	a->have_curves = 0;
	a->nr = valid_points(a->pr, ref);
	a->nc = valid_points(a->pc, cur);
	if (a->nr < a->o.k + 2 || a->nc < a->o.k + 2)
		return lm_error_set(LM_EEMPTY, "too few valid points to align (%zu and %zu)",
				    a->nr, a->nc);
	if ((rc = get_views(a, ref, cur)) < 0)
		return rc;
	if ((rc = lm__surface_normals(&a->view[a->vref].surf)) < 0 ||
	    (rc = lm__surface_normals(&a->view[a->vcur].surf)) < 0)
		return rc;
	return 0;
}

int lm__aligner_score(double *out, lm_aligner *a, const lm_scan *ref,
		      const lm_scan *cur, const lm_pose *pose)
{
	int rc;

	if (!out || !a || !ref || !cur || !pose)
		return lm_error_set(LM_EINVAL, "no score, aligner, scans or pose given");
	if ((rc = sweep_views(a, ref, cur)) < 0)
		return rc;
	*out = lm__consistency(&a->view[a->vref], &a->view[a->vcur], pose,
			       a->o.match_distance_m, 1, NULL);
	return 0;
}

int lm__aligner_land_sweep(lm_aligner *a, lm_pose *out, double *landing, const lm_scan *ref,
			   const lm_scan *cur, const lm_pose *starts, size_t n, double reach_m)
{
	const lm__view *vr, *vc;
	long k, nk = (long)floor(a->o.window_deg / LM__SWEEP_STEP_DEG);
	size_t j;
	int rc;

	if (!out || !landing || !a || !ref || !cur || (n && !starts))
		return lm_error_set(LM_EINVAL, "no pose, landing, aligner, scans or starts given");
	if ((rc = sweep_views(a, ref, cur)) < 0)
		return rc;
	vr = &a->view[a->vref];
	vc = &a->view[a->vcur];
	*landing = -1.0;
	for (j = 0; j < n; j++)
		for (k = -nk; k <= nk; k++) {
			lm_pose p = starts[j];
			double land;

			p.theta += LM_DEG2RAD((double)k * LM__SWEEP_STEP_DEG);
			lm__refine(&vr->surf, a->pc, a->nc, &p, LM__NEAR_REACH, a->o.max_iterations);
			p.theta = lm_angle_wrap(p.theta);
			if (hypot(p.x - starts[j].x, p.y - starts[j].y) > reach_m)
				continue;
			land = lm__landing(vr, vc, &p, a->o.match_distance_m);
			if (land > *landing) {
				*landing = land;
				*out = p;
			}
		}
	return 0;
}

int lm__aligner_sweep(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		      const lm_scan *cur, const lm_pose *estimate, double half_deg)
{
	lm_align_result res;
	lm__view *vr, *vc;
	double half, best = -INFINITY;
	ranked top;
	long k, nk;
	size_t j;
	int rc;

	if (!a || !out || !ref || !cur || !estimate)
		return lm_error_set(LM_EINVAL, "no aligner, result, scans or estimate given");
	if (a->o.method != LM_ALIGN_REFINED || a->o.projection_filter)
		return lm_error_set(LM_EINVAL, "the sweep is for the refined method, unfiltered");
	if (!isfinite(estimate->x) || !isfinite(estimate->y) || !isfinite(estimate->theta))
		return lm_error_set(LM_EINVAL, "the estimate is not finite");
	if (!(half_deg >= 0.0))
		return lm_error_set(LM_EINVAL, "the sweep's half-width must be 0° or more");
	half = fmin(half_deg, a->o.window_deg);
	if ((rc = sweep_views(a, ref, cur)) < 0)
		return rc;
	vr = &a->view[a->vref];
	vc = &a->view[a->vcur];
	memset(&res, 0, sizeof(res));
	nk = (long)floor(half / LM__SWEEP_STEP_DEG);
	{
		size_t nsub = coarse_points(a);

		top.n = 0;
		for (k = -nk; k <= nk; k++) {
			lm_pose p = *estimate;

			p.theta += LM_DEG2RAD((double)k * LM__SWEEP_STEP_DEG);
			rank_start(&top, &p, coarse_fit(a, vr, vc, nsub, p));
		}
	}
	for (j = 0; j < top.n; j++) {
		lm_pose p = top.start[j];
		unsigned int it;
		size_t matched;
		double score;

		it = lm__refine(&vr->surf, a->pc, a->nc, &p, LM__NEAR_REACH,
				a->o.max_iterations);
		p.theta = lm_angle_wrap(p.theta);
		score = lm__consistency(vr, vc, &p, a->o.match_distance_m, 1, &matched);
		if (score > best) {
			best = score;
			res.pose = p;
			res.matched = matched;
			res.iterations = it;
		}
	}
	res.score = best > 0.0 ? best : 0.0;
	res.hypotheses = (unsigned int)(2 * nk + 1);
	res.rotation_peak = res.pose.theta;
	res.points = a->nc;
	lm__information(res.information, &vr->surf, a->pc, a->nc, &res.pose);
	*out = res;
	return 0;
}

int lm_aligner_curve(lm_curve *out, const lm_aligner *a, lm_align_curve which)
{
	const buf *b;
	double x0, dx;

	if (!out || !a || which < 0 || which >= LM_CURVE_COUNT)
		return lm_error_set(LM_EINVAL, "no such curve");
	if (!a->have_curves)
		return lm_error_set(LM_ENOTFOUND, "no alignment has run yet");
	if (which >= LM_CURVE_X_HIST_REF && !a->shifts_drawn) {
		/* Drawn now, from what the run kept: the points, the views'
		 * normals and the answer. The aligner is the caller's, not
		 * const memory; drawing changes no result. */
		lm_aligner *w = (lm_aligner *)a;
		int rc = lm__shift_curves(w, a->win_th, a->win_mu, &a->win_est,
					  a->view[a->vref].surf.normal,
					  a->view[a->vcur].surf.normal);

		if (rc < 0)
			return rc;
		w->shifts_drawn = 1;
	}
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
	if ((rc = lm__view_build(&vr, ref, NULL)) < 0)
		return rc;
	if ((rc = lm__view_build(&vc, cur, NULL)) < 0) {
		lm__view_free(&vr);
		return rc;
	}
	if (vc.npts == 0) {
		rc = lm_error_set(LM_EEMPTY, "the current scan has no valid point");
	} else {
		lm__view_check(&vr, vc.pts, vc.width, vc.npts, 1, pose, match_distance_m, &ck);
		*out = (double)ck.matched / (double)vc.npts;
	}
	lm__view_free(&vr);
	lm__view_free(&vc);
	return rc;
}
