/* Scan alignment: options, the two methods (the original's histogram
 * method and the refined hypotheses), and the API. The curves they use
 * are in align-curves.c. */
#include "config.h"

#include <math.h>
#include <pthread.h>
#include <sched.h>
#include <stdio.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/xcorr.h"
#include "align-private.h"
#include "histogram-private.h"
#include "parallel.h"
#include "scan-private.h"
#include "sym3.h"
#include "team.h"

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
/* How far least squares brings a hypothesis back towards the estimate,
 * at most (m, deg): the pairing's reach; a few degrees outdoors. */
#define BOUND_REACH_M LM__NEAR_REACH
#define BOUND_REACH_DEG 5.0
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
/* The most starts a sweep turns one start through: every
 * LM__SWEEP_STEP_DEG (2.5°) over a rotation window below 90°, 36 steps
 * either side at most. */
#define SWEEP_MAX 73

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
	if (o->threads > LM_ALIGN_MAX_THREADS)
		return lm_error_set(LM_EINVAL, "threads: 0 (as the processors allow) to %d, not %u",
				    LM_ALIGN_MAX_THREADS, o->threads);
	if (o->method == LM_ALIGN_REFINED &&
	    (o->rotation_hypotheses < 1 || o->rotation_hypotheses > 64 ||
	     o->shift_hypotheses < 1 || o->shift_hypotheses > 16))
		return lm_error_set(LM_EINVAL,
				    "hypotheses: 1..64 rotations and 1..16 shifts per axis");
	return 0;
}

/* Empty slot i: its view freed, or let go of if shared. */
static void drop_view(lm_aligner *a, int i)
{
	if (a->held[i]) {
		memset(&a->view[i], 0, sizeof(a->view[i]));
		lm__made_view_release(a->held[i]);
		a->held[i] = NULL;
	} else {
		lm__view_free(&a->view[i]);
	}
}

int lm_aligner_new(lm_aligner **out, const lm_align_options *options)
{
	static const lm_align_options defaults = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *a;
	int rc, i;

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
	a->nthreads = options->threads ? options->threads : lm__online_cpus() >= 2 ? 2 : 1;
	a->nang = (size_t)floor(180.0 / options->angle_bin_deg + 0.5);
	for (i = 0; i < LM__VIEW_SLOTS; i++)
		a->view_hist_n[i] = -1;
	a->info_least = -INFINITY;
	a->bound_m = INFINITY;
	a->bound_deg = INFINITY;
	a->pr = malloc(3 * LM_SCAN_MAX_RAYS * sizeof(*a->pr));
	if (!a->pr) {
		free(a);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	a->pc = a->pr + LM_SCAN_MAX_RAYS;
	a->tmp = a->pc + LM_SCAN_MAX_RAYS;
	a->sh.rr = a->tmp;
	*out = a;
	return 0;
}

void lm_aligner_free(lm_aligner *a)
{
	int i;

	if (!a)
		return;
	lm__team_free(a->team);
	free(a->ang_ref.v);
	free(a->ang_cur.v);
	free(a->rot.v);
	lm__shifts_free(&a->sh);
	lm__shift_ref_free(a->shref);
	free(a->shref);
	if (a->team_sh) {
		for (i = 0; i + 1 < (int)a->nthreads; i++) {
			lm__shifts_free(&a->team_sh[i]);
			free(a->team_sh[i].rr);
		}
		free(a->team_sh);
	}
	free(a->pr);
	for (i = 0; i < LM__VIEW_SLOTS; i++) {
		drop_view(a, i);
		lm__pool_free(&a->pool[i]);
		free(a->view_hist[i].v);
	}
	free(a);
}


/* The helpers of an aligner of several threads, started on first need;
 * NULL when it runs on the caller's alone (or they could not start: the
 * same answers, later). */
static lm__team *team_of(lm_aligner *a)
{
	unsigned i, nh = a->nthreads - 1;

	if (a->nthreads < 2 || a->team || a->team_failed)
		return a->team;
	a->team_failed = 1;
	if (!(a->team_sh = calloc(nh, sizeof(*a->team_sh))))
		return NULL;
	for (i = 0; i < nh; i++)
		if (!(a->team_sh[i].rr = malloc(LM_SCAN_MAX_RAYS * sizeof(*a->team_sh[i].rr))))
			return NULL; /* freed with the aligner */
	if (lm__team_new(&a->team, nh) < 0)
		return NULL;
	a->team_failed = 0;
	return a->team;
}

/* Slot's x/y curves: the aligner's own on the caller's thread. */
static lm__shifts *shifts_of(lm_aligner *a, unsigned slot)
{
	return slot ? &a->team_sh[slot - 1] : &a->sh;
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
	if ((rc = lm__shift_curves(a, &a->sh, LM_DEG2RAD(th_deg), mu, est, NULL, NULL)) < 0)
		return rc;
	if (lm__best_shift(&a->sh.cx, a->sh.cx_x0, a->o.xy_bin_m, &tx) < 0 ||
	    lm__best_shift(&a->sh.cy, a->sh.cy_x0, a->o.xy_bin_m, &ty) < 0)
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
static int pinned(double I[9], const lm_aligner *a, const lm__surface *s, const lm_pose *p)
{
	double C[9], half, big;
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

/* One of the search's candidates: refined on whichever thread is free
 * (cand_item()), then taken in the search's order (take()). */
typedef struct cand {
	size_t h;            /* its hypothesis */
	lm_pose end;         /* where least squares from it ended */
	unsigned int it;
	size_t matched, m0;
	double score;        /* at end */
	double before;       /* at the hypothesis itself */
	int done;
} cand;

/* The search's refinements: the candidates are refined ahead, more than
 * one at a time, and taken strictly in order, each decision (the best so
 * far, the stop when two starts agree) as if they had been refined one
 * by one. Those past the stop are thrown away. */
typedef struct search {
	lm_aligner *a;
	const lm__view *vr, *vc;
	const hyp *hy;
	cand c[REFINE_CANDIDATES];
	size_t n;
	int trusted;
	size_t est_at;
	lm_pose local;
	unsigned int local_it;
	double local_score;
	size_t local_matched;
	atomic_int stop;     /* nothing more is taken */
	pthread_mutex_t mu;  /* over what follows */
	size_t next;         /* the next candidate to take */
	lm_pose ends[REFINE_CANDIDATES + 1]; /* where least squares ended so far */
	size_t nends;
	double best_score;
	lm_align_result *res;
	/* The information last computed for the pin test, and where: the
	 * answer's, when the search ended there. */
	double info[9];
	lm_pose info_at;
	int have_info;
} search;

/* Candidate k into the answer, the candidates before it taken. */
static void take(search *s, size_t k)
{
	const cand *c = &s->c[k];
	const hyp *h = &s->hy[c->h];
	lm_align_result *res = s->res;
	lm_pose p = c->end;
	unsigned int it = c->it;
	size_t matched = c->matched, j;
	double score = c->score;
	int agreed = 0;

	for (j = 0; j < s->nends && !agreed; j++)
		agreed = near_pose(&s->ends[j], &p);
	s->ends[s->nends++] = p;
	/* Least squares can slide along a corridor; keep the histogram's own
	 * answer when it was the better one. */
	if (c->before > score) {
		score = c->before;
		matched = c->m0;
		p = h->pose;
		it = 0;
	}
	res->hypotheses++;
	if (score > s->best_score) {
		s->best_score = score;
		res->pose = p;
		res->matched = matched;
		res->iterations = it;
		res->rotation_peak = LM_DEG2RAD(h->rot_deg);
	}
	/* Least squares from two starts (the estimate, a stronger
	 * hypothesis) ended in one place the scans pin down, and the best
	 * answer so far lands more than it contradicts: the weaker
	 * hypotheses left rarely beat that (outdoors, where right fits score
	 * below LOCAL_ACCEPT, half the search). */
	if (agreed && s->best_score > 0.0) {
		s->have_info = 1;
		s->info_at = p;
		if (pinned(s->info, s->a, &s->vr->surf, &p))
			atomic_store(&s->stop, 1);
	}
}

static void cand_item(void *ctx, size_t k, unsigned slot)
{
	search *s = ctx;
	cand *c = &s->c[k];
	const hyp *h = &s->hy[c->h];
	double d = s->a->o.match_distance_m;

	(void)slot;
	if (atomic_load(&s->stop))
		return;
	if (s->trusted && c->h == s->est_at) {
		/* The estimate again: least squares from it is the local
		 * answer, already fitted and scored. */
		c->end = s->local;
		c->it = s->local_it;
		c->score = s->local_score;
		c->matched = s->local_matched;
	} else {
		lm_pose p = h->pose;

		c->it = lm__refine_unless(&s->vr->surf, s->a->pc, s->a->nc, &p, LM__NEAR_REACH,
					  s->a->o.max_iterations, &s->stop);
		if (atomic_load(&s->stop))
			return; /* not needed: cut short */
		p.theta = lm_angle_wrap(p.theta);
		c->score = lm__consistency(s->vr, s->vc, &p, d, 1, &c->matched);
		c->end = p;
	}
	if (!s->trusted && c->h == s->est_at) {
		/* The estimate itself: scored already, as the local answer. */
		c->before = s->local_score;
		c->m0 = s->local_matched;
	} else {
		c->before = lm__consistency(s->vr, s->vc, &h->pose, d, 1, &c->m0);
	}
	/* Whoever finishes takes what is ready, in order. */
	pthread_mutex_lock(&s->mu);
	c->done = 1;
	while (!atomic_load(&s->stop) && s->next < s->n && s->c[s->next].done)
		take(s, s->next++);
	pthread_mutex_unlock(&s->mu);
}

/* The search's screening: the estimate's (item 0) and each rotation
 * hypothesis's shift peaks (items 1..), each on whichever thread is free
 * with that thread's x/y curves, into blocks of hy[] put in order
 * afterwards. */
typedef struct screened {
	size_t n;            /* hypotheses in its block */
	int rc;
	char msg[200];       /* the failure's detail, from its thread */
} screened;

typedef struct screen_ctx {
	lm_aligner *a;
	const lm__view *vr, *vc;
	const peak *rots;
	double mu;
	const lm_pose *est;
	int bounded;         /* hypotheses beyond the bound left out */
	hyp *hy;
	screened *out;
} screen_ctx;

/* Where rotation item i's block starts in hy[]. */
static size_t block_of(const screen_ctx *c, size_t i)
{
	size_t S = c->a->o.shift_hypotheses;

	return 1 + (i - 1) * S * S;
}

/* Whether pose is farther from the estimate than the caller takes,
 * least squares' reach beyond. */
static int beyond(const lm_aligner *a, const lm_pose *est, const lm_pose *pose)
{
	lm_pose d = lm_pose_between(est, pose);

	return hypot(d.x, d.y) > a->bound_m + BOUND_REACH_M;
}

static void screen_item(void *ctx, size_t i, unsigned slot)
{
	screen_ctx *c = ctx;
	lm_aligner *a = c->a;
	double scr_d = 2.0 * a->o.match_distance_m;
	unsigned int S = a->o.shift_hypotheses;
	lm__shifts *sh = shifts_of(a, slot);
	peak px[16], py[16];
	hyp *h;
	double th;
	size_t nx, ny, j, k;

	if (i == 0) {
		h = &c->hy[0];
		h->pose = *c->est;
		h->rot_deg = LM_RAD2DEG(lm_angle_wrap(c->est->theta));
		h->screen = lm__consistency(c->vr, c->vc, c->est, scr_d, SCREEN_STRIDE, NULL);
		c->out[0].n = 1;
		c->out[0].rc = 0;
		return;
	}
	th = LM_DEG2RAD(c->rots[i - 1].x);
	c->out[i].n = 0;
	c->out[i].rc = lm__shift_curves_ref(a, sh, a->shref, th, c->mu, c->est,
					    c->vc->surf.normal);
	if (c->out[i].rc < 0) {
		snprintf(c->out[i].msg, sizeof(c->out[i].msg), "%s", lm_error_detail());
		return;
	}
	nx = lm__local_maxima(px, S, sh->cx.v, sh->cx.n, sh->cx_x0, a->o.xy_bin_m, 1);
	ny = lm__local_maxima(py, S, sh->cy.v, sh->cy.n, sh->cy_x0, a->o.xy_bin_m, 1);
	h = &c->hy[block_of(c, i)];
	for (j = 0; j < nx; j++)
		for (k = 0; k < ny; k++) {
			h->pose = lm__pose_from(th, c->mu, px[j].x, py[k].x);
			if (c->bounded && beyond(a, c->est, &h->pose))
				continue;
			h->rot_deg = c->rots[i - 1].x;
			h->screen = lm__consistency(c->vr, c->vc, &h->pose, scr_d, SCREEN_STRIDE,
						    NULL);
			h++;
		}
	c->out[i].n = (size_t)(h - &c->hy[block_of(c, i)]);
}

/* The screening's buffers for nrot rotations, and the reference's side
 * of its shift curves (the same for every rotation): 0, or LM_ENOMEM
 * with nothing kept. */
static int screen_alloc(screen_ctx *sc, size_t nrot)
{
	lm_aligner *a = sc->a;
	size_t S = a->o.shift_hypotheses;
	int rc;

	if (!a->shref && !(a->shref = calloc(1, sizeof(*a->shref))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	sc->hy = malloc((nrot * (S * S + 1) + 1) * sizeof(*sc->hy));
	sc->out = malloc((nrot + 1) * sizeof(*sc->out));
	if (!sc->hy || !sc->out) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto fail;
	}
	if ((rc = lm__shift_ref_make(a->shref, a, sc->mu, sc->vr->surf.normal)) < 0)
		goto fail;
	return 0;
fail:
	lm__shift_ref_clear(a->shref, a);
	free(sc->hy);
	free(sc->out);
	return rc;
}

/* The screening's buffers given back (hy stays: the search's). */
static void screen_done(screen_ctx *sc)
{
	lm__shift_ref_clear(sc->a->shref, sc->a);
	free(sc->out);
	sc->out = NULL;
}

/* Least squares from the estimate, and its score (from the estimate
 * itself when there is none to trust). */
typedef struct local_fit {
	lm_pose pose;
	unsigned int it;
	double score;
	size_t matched;
} local_fit;

static void fit_local(const lm_aligner *a, const lm__view *vr, const lm__view *vc,
		      const lm_pose *est, int trusted, local_fit *out)
{
	int gave_up = 0;

	out->pose = *est;
	out->it = 0; /* no estimate: it is only one hypothesis */
	if (trusted && a->local_only && a->floor_share > 0.0)
		out->it = lm__refine_floor(&vr->surf, a->pc, a->nc, &out->pose, LM__NEAR_REACH,
					   a->o.max_iterations, a->floor_at,
					   a->floor_share * (double)a->nc, &gave_up);
	else if (trusted)
		out->it = lm__refine(&vr->surf, a->pc, a->nc, &out->pose, LM__NEAR_REACH,
				     a->o.max_iterations);
	if (trusted)
		out->pose.theta = lm_angle_wrap(out->pose.theta);
	if (gave_up) {
		out->score = 0.0;
		out->matched = 0;
		return;
	}
	out->score = lm__consistency(vr, vc, &out->pose, a->o.match_distance_m, 1,
				     &out->matched);
}

/* Whether least squares from the estimate is the answer, no search. */
static int local_answers(const lm_aligner *a, const local_fit *l, int trusted)
{
	return trusted && (l->score >= LOCAL_ACCEPT || a->local_only);
}

/* The local fit (item 0) beside the search's set-up and screening (item
 * 1), for when the search is likely. The set-up (the angle curves, the
 * rotation hypotheses, the current scan's normals, the reference's side
 * of the shift curves) is done once, by whichever thread comes to it
 * first: the helper while the caller fits, or the caller itself when the
 * helper is late. Then both claim the screening's items from one
 * counter; once the local fit is the answer no more are started (what
 * was started is thrown away). A full aligner's set-up is done either
 * way, so that the answer's rotation peak does not depend on which
 * thread was first; a lean one's answer has none (as when the search was
 * not likely), and its set-up stops or is skipped once the local fit
 * answered: the caller need not wait for it. */
typedef struct ahead_ctx {
	screen_ctx *sc;
	lm__view *vc;        /* sc's, to be given its normals */
	const lm_pose *est;
	double *mu_deg;
	peak *rots;
	size_t nrot;
	local_fit local;
	atomic_int answered;
	atomic_int setup;    /* 0 not started, 1 under way, 2 done */
	int lean;
	int allocated;       /* screen_alloc() done: screen_done() to come */
	int setup_rc;
	char setup_msg[200]; /* the failure's detail, from its thread */
	atomic_size_t next;  /* the next screening item */
} ahead_ctx;

static int angle_curves(lm_aligner *a, const lm_pose *est, double *mu_deg);
static size_t rotation_hypotheses(const lm_aligner *a, peak rots[65], double est_deg,
				  int bounded);

static void ahead_setup(ahead_ctx *c)
{
	screen_ctx *sc = c->sc;
	lm_aligner *a = sc->a;
	int rc = angle_curves(a, c->est, c->mu_deg);

	if (rc == 0 && !isnan(*c->mu_deg)) {
		c->nrot = rotation_hypotheses(a, c->rots,
					      LM_RAD2DEG(lm_angle_wrap(c->est->theta)), sc->bounded);
		sc->mu = LM_DEG2RAD(*c->mu_deg);
	}
	if (rc == 0 && !(c->lean && atomic_load(&c->answered)) &&
	    (rc = lm__surface_normals(&c->vc->surf)) == 0 && (rc = screen_alloc(sc, c->nrot)) == 0)
		c->allocated = 1;
	c->setup_rc = rc;
	if (rc < 0)
		snprintf(c->setup_msg, sizeof(c->setup_msg), "%s", lm_error_detail());
	atomic_store(&c->setup, 2);
}

/* The set-up, done here or waited for (it is under way on the other
 * thread: some tens of microseconds); then the screening's items until
 * none is left or the local fit answered. */
static void ahead_screen(ahead_ctx *c, unsigned slot)
{
	int idle = 0;
	size_t i;

	if (c->lean && atomic_load(&c->answered))
		return;
	if (atomic_compare_exchange_strong(&c->setup, &idle, 1))
		ahead_setup(c);
	else
		while (atomic_load(&c->setup) != 2)
			sched_yield();
	if (!c->allocated)
		return;
	while (!atomic_load(&c->answered) && (i = atomic_fetch_add(&c->next, 1)) <= c->nrot)
		screen_item(c->sc, i, slot);
}

static void ahead_item(void *ctx, size_t i, unsigned slot)
{
	ahead_ctx *c = ctx;

	if (i == 0) {
		fit_local(c->sc->a, c->sc->vr, c->sc->vc, c->est, 1, &c->local);
		if (local_answers(c->sc->a, &c->local, 1)) {
			atomic_store(&c->answered, 1);
			return;
		}
	}
	ahead_screen(c, slot);
}

/* The search's rotation hypotheses, from the angle correlation: its
 * strongest peaks, and the estimate's rotation; how many. */
static size_t rotation_hypotheses(const lm_aligner *a, peak rots[65], double est_deg,
				  int bounded)
{
	size_t nrot, i;
	int have_est = 0;

	nrot = lm__local_maxima(rots, a->o.rotation_hypotheses, a->rot.v, a->rot.n,
			    a->rot_x0, a->o.angle_bin_deg, 1);
	/* A peak a tenth of the strongest is noise, not a wall direction. */
	while (nrot > 1 && rots[nrot - 1].value < WEAK_PEAK * rots[0].value)
		nrot--;
	if (bounded) {
		size_t kept = 0;

		/* Turned beyond what the caller takes: not worth screening. */
		for (i = 0; i < nrot; i++)
			if (fabs(rots[i].x - est_deg) <= a->bound_deg + BOUND_REACH_DEG)
				rots[kept++] = rots[i];
		nrot = kept;
	}
	for (i = 0; i < nrot; i++)
		if (fabs(rots[i].x - est_deg) < a->o.angle_bin_deg)
			have_est = 1;
	if (!have_est) {
		rots[nrot].x = est_deg;
		rots[nrot].value = 0.0;
		nrot++;
	}
	return nrot;
}

static int run_refined(lm_aligner *a, lm_align_result *res, const lm_pose *est,
		       int trusted, double *mu_deg, lm__view *vr, lm__view *vc)
{
	peak rots[65];
	hyp *hy;
	size_t nrot = 0, nh = 0, i, j, est_at;
	double est_deg = LM_RAD2DEG(lm_angle_wrap(est->theta));
	double best_score = -INFINITY;
	int rc, ahead, allocated = 0;
	screen_ctx sc;
	local_fit lf;

	lm_pose local;
	unsigned int local_it;
	double local_score;
	size_t local_matched;

	/* Normals serve least squares (the reference's) and weigh the shift
	 * histograms (both; a lean run's current ones when it screens). */
	if ((rc = lm__surface_normals(&vr->surf)) < 0 ||
	    (!a->lean && (rc = lm__surface_normals(&vc->surf)) < 0))
		return rc;
	sc.a = a;
	sc.vr = vr;
	sc.vc = vc;
	sc.rots = rots;
	sc.est = est;
	/* Only a run from an estimate is bounded; the bound is the caller's. */
	sc.bounded = trusted && (isfinite(a->bound_m) || isfinite(a->bound_deg));
	sc.hy = NULL;
	sc.out = NULL;
	/* The search is likely when the last local fit was not the answer
	 * (outdoors, runs of them): then it is screened beside the local fit,
	 * on another thread, rather than after it. Either way the same
	 * answer. */
	ahead = trusted && !a->local_only && a->searched_last && team_of(a);
	/* The angle curves serve the search (and the answer's peak, unless
	 * the caller reads none): made beside the local fit when the search
	 * is likely, else only once the local fit was not the answer. */
	if (!ahead && (!trusted || !a->lean) && (rc = angle_curves(a, est, mu_deg)) < 0)
		return rc;
	if (!ahead && !isnan(*mu_deg)) {
		nrot = rotation_hypotheses(a, rots, est_deg, sc.bounded);
		sc.mu = LM_DEG2RAD(*mu_deg);
	}
	if (ahead) {
		ahead_ctx ac;

		ac.sc = &sc;
		ac.vc = vc;
		ac.est = est;
		ac.mu_deg = mu_deg;
		ac.rots = rots;
		ac.nrot = 0;
		ac.lean = a->lean;
		ac.allocated = 0;
		ac.setup_rc = 0;
		atomic_init(&ac.answered, 0);
		atomic_init(&ac.setup, 0);
		atomic_init(&ac.next, 0);
		lm__team_for(team_of(a), 2, ahead_item, &ac);
		lf = ac.local;
		if (a->lean && local_answers(a, &lf, trusted)) {
			/* What the set-up made, if anything, is not the
			 * answer's: as when the search was not likely. */
			*mu_deg = NAN;
		} else if (ac.setup_rc < 0) {
			return lm_error_set(ac.setup_rc, "%s", ac.setup_msg);
		}
		nrot = ac.nrot;
		allocated = ac.allocated;
	} else {
		fit_local(a, vr, vc, est, trusted, &lf);
	}
	local = lf.pose;
	local_it = lf.it;
	local_score = lf.score;
	local_matched = lf.matched;
	if (trusted)
		a->searched_last = !local_answers(a, &lf, trusted);
	if (local_answers(a, &lf, trusted)) {
		if (allocated)
			screen_done(&sc);
		free(sc.hy);
		res->pose = local;
		res->score = local_score;
		res->matched = local_matched;
		res->iterations = local_it;
		res->hypotheses = 1;
		res->rotation_peak = isnan(*mu_deg) ? NAN : nearest_peak(a, local.theta);
		return 0;
	}
	if (isnan(*mu_deg)) {
		if ((rc = angle_curves(a, est, mu_deg)) < 0)
			return rc;
		nrot = rotation_hypotheses(a, rots, est_deg, sc.bounded);
		sc.mu = LM_DEG2RAD(*mu_deg);
	}
	if (!ahead && ((rc = lm__surface_normals(&vc->surf)) < 0 ||
		       (rc = screen_alloc(&sc, nrot)) < 0))
		return rc;
	hy = sc.hy;
	/* The estimate itself, and each rotation's shift peaks. */
	{
		if (!ahead)
			lm__team_for(team_of(a), nrot + 1, screen_item, &sc);
		/* In the order of the rotations, as if screened one by one. */
		nh = 1;
		for (i = 1; i <= nrot; i++) {
			if (sc.out[i].rc < 0) {
				rc = lm_error_set(sc.out[i].rc, "%s", sc.out[i].msg);
				screen_done(&sc);
				goto out;
			}
			memmove(&hy[nh], &hy[block_of(&sc, i)], sc.out[i].n * sizeof(*hy));
			nh += sc.out[i].n;
		}
		screen_done(&sc);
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
	{
		search sr;

		memset(&sr, 0, sizeof(sr));
		/* The candidates: the best-screened hypotheses, none near a
		 * stronger one. */
		for (i = 0; i < nh && sr.n < REFINE_CANDIDATES; i++) {
			for (j = 0; j < i; j++)
				if (near_pose(&hy[j].pose, &hy[i].pose))
					break;
			if (j == i)
				sr.c[sr.n++].h = i;
		}
		sr.a = a;
		sr.vr = vr;
		sr.vc = vc;
		sr.hy = hy;
		sr.trusted = trusted;
		sr.est_at = est_at;
		sr.local = local;
		sr.local_it = local_it;
		sr.local_score = local_score;
		sr.local_matched = local_matched;
		atomic_init(&sr.stop, 0);
		if (pthread_mutex_init(&sr.mu, NULL) != 0) {
			rc = lm_error_set(LM_ENOMEM, "cannot make a mutex");
			goto out;
		}
		if (trusted)
			sr.ends[sr.nends++] = local;
		sr.best_score = best_score;
		sr.res = res;
		lm__team_for(team_of(a), sr.n, cand_item, &sr);
		pthread_mutex_destroy(&sr.mu);
		best_score = sr.best_score;
		/* The same function of the same pose: the same doubles. */
		if (sr.have_info && same_pose(&sr.info_at, &res->pose)) {
			memcpy(res->information, sr.info, sizeof(sr.info));
			a->info_ready = 1;
		}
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
 * statuses, word by word. */
#define FNV_PRIME 1099511628211ULL

static inline unsigned long long fnv_word(unsigned long long h, double x)
{
	unsigned long long w;

	memcpy(&w, &x, sizeof(w));
	return (h ^ w) * FNV_PRIME;
}

/* The rays of s into h: ray i's status, reading (with_range) and point
 * into lane i % KEY_LANES, the lanes into h at the end. One FNV chain is
 * a multiply's latency per word; four chains side by side run four
 * times as fast (a key is made for every scan two or three times). */
#define KEY_LANES 4

static inline __attribute__((always_inline)) unsigned long long
key_ray(unsigned long long h, const unsigned char *st, const double *rg, const lm_point *pt,
	size_t i, int with_range)
{
	h = (h ^ st[i]) * FNV_PRIME;
	if (with_range)
		h = fnv_word(h, rg[i]);
	return fnv_word(fnv_word(h, pt[i].x), pt[i].y);
}

static inline __attribute__((always_inline)) unsigned long long
key_rays(unsigned long long h, const lm_scan *s, int with_range)
{
	const unsigned char *st = s->status;
	const double *rg = s->range;
	const lm_point *pt = s->point;
	unsigned long long h0 = (h ^ 1u) * FNV_PRIME, h1 = (h ^ 2u) * FNV_PRIME;
	unsigned long long h2 = (h ^ 3u) * FNV_PRIME, h3 = (h ^ 4u) * FNV_PRIME;
	size_t i, n = s->n;

	for (i = 0; i + KEY_LANES <= n; i += KEY_LANES) {
		h0 = key_ray(h0, st, rg, pt, i, with_range);
		h1 = key_ray(h1, st, rg, pt, i + 1, with_range);
		h2 = key_ray(h2, st, rg, pt, i + 2, with_range);
		h3 = key_ray(h3, st, rg, pt, i + 3, with_range);
	}
	if (i < n)
		h0 = key_ray(h0, st, rg, pt, i++, with_range);
	if (i < n)
		h1 = key_ray(h1, st, rg, pt, i++, with_range);
	if (i < n)
		h2 = key_ray(h2, st, rg, pt, i++, with_range);
	h = (h ^ h0) * FNV_PRIME;
	h = (h ^ h1) * FNV_PRIME;
	h = (h ^ h2) * FNV_PRIME;
	return (h ^ h3) * FNV_PRIME;
}

unsigned long long lm__scan_key(const lm_scan *s)
{
	unsigned long long h = 1469598103934665603ULL, w;

	w = (unsigned long long)s->n * 2u + (unsigned long long)(s->polar != 0);
	h = (h ^ w) * FNV_PRIME;
	h = fnv_word(fnv_word(h, s->start_angle), s->step);
	return s->range ? key_rays(h, s, 1) : key_rays(h, s, 0);
}

static int find_view(const lm_aligner *a, unsigned long long k, int not)
{
	int i;

	for (i = 0; i < LM__VIEW_SLOTS; i++)
		if (i != not && a->keyed[i] && a->key[i] == k)
			return i;
	return -1;
}

/* The slot to make a view in, other than not: an empty one, else the
 * one made first. (Not the least recently run: a chain that skips a
 * scan at two steps running would lose scan i-2 to it.) */
static int victim(const lm_aligner *a, int not)
{
	int i, v = -1;

	for (i = 0; i < LM__VIEW_SLOTS; i++)
		if (i != not && (v < 0 || (a->keyed[i] ? a->used[i] : 0) <
						  (a->keyed[v] ? a->used[v] : 0)))
			v = i;
	return v;
}

/* No slot's view serves again (they were of filtered copies). */
static void unkey_views(lm_aligner *a)
{
	int i;

	for (i = 0; i < LM__VIEW_SLOTS; i++)
		a->keyed[i] = 0;
}

/* Slot `i` made the view of `scan`, unless it already is. */
static int load_view(lm_aligner *a, int i, const lm_scan *scan, unsigned long long k)
{
	int rc;

	if (a->keyed[i] && a->key[i] == k) {
		a->view[i].scan = scan; /* the same content; maybe another copy */
		return 0;
	}
	drop_view(a, i);
	a->keyed[i] = 0;
	a->view_hist_n[i] = -1;
	if (a->offer && a->offer->key == k) {
		lm__made_view_give(a->offer, scan, &a->view[i], &a->pool[i]);
		a->offer = NULL;
	} else if (a->lend && a->lend->key == k) {
		lm__made_view_lend(a->lend, scan, &a->view[i]);
		a->held[i] = a->lend;
	} else if ((rc = lm__view_build(&a->view[i], scan, &a->pool[i])) < 0) {
		return rc;
	} else {
		a->views_made++;
	}
	if (a->o.method == LM_ALIGN_HISTOGRAM) {
		/* The original's score: a fixed match distance. */
		a->view[i].surf.tol_per_m = 0.0;
	}
	a->key[i] = k;
	a->keyed[i] = 1;
	a->used[i] = ++a->uses;
	return 0;
}

void lm__aligner_offer(lm_aligner *a, lm__made_view *mv)
{
	a->offer = mv;
}

int lm__aligner_share(lm__made_view **out, lm_aligner *a, unsigned long long k)
{
	int i = find_view(a, k, -1), rc;
	lm__made_view *mv;
	lm__view *v;

	if (i < 0 || (!a->held[i] && (a->o.method != LM_ALIGN_REFINED || a->view[i].surf.near)))
		return LM_ENOTFOUND; /* the caller builds its own: no message */
	if (a->held[i]) {
		atomic_fetch_add_explicit(&a->held[i]->refs, 1, memory_order_relaxed);
		*out = a->held[i];
		return 0;
	}
	v = &a->view[i];
	/* Nobody writes a shared view: its one lazy part made now, aside. */
	if (!v->surf.normal && !v->surf.normal_ahead) {
		if ((rc = lm__surface_normals(&v->surf)) < 0)
			return rc;
		v->surf.normal_ahead = v->surf.normal;
		v->surf.normal = NULL;
	}
	if (!(mv = calloc(1, sizeof(*mv))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	mv->key = k;
	mv->view = *v;
	mv->view.surf.pool = NULL;
	atomic_init(&mv->refs, 2); /* the slot's and the caller's */
	a->held[i] = mv;
	*out = mv;
	return 0;
}

void lm__aligner_lend(lm_aligner *a, lm__made_view *mv)
{
	a->lend = mv;
}

/* The views of ref and cur, reusing the last run's where they match;
 * their keys (lm__scan_key()) from kref, kcur where given. */
static int get_views(lm_aligner *a, const lm_scan *ref, const lm_scan *cur,
		     const unsigned long long *kref, const unsigned long long *kcur)
{
	unsigned long long kr = kref ? *kref : lm__scan_key(ref);
	unsigned long long kc = kcur ? *kcur : lm__scan_key(cur);
	int ir = find_view(a, kr, -1), ic, rc;

	ic = kc == kr && ir >= 0 ? ir : find_view(a, kc, ir);
	if (ir < 0)
		ir = victim(a, ic);
	if (ic < 0)
		ic = kc == kr ? ir : victim(a, ir);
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

void lm__aligner_lean(lm_aligner *a, int on)
{
	a->lean = on;
}

void lm__aligner_info_least(lm_aligner *a, double least)
{
	a->info_least = least;
}

void lm__aligner_bound(lm_aligner *a, double max_m, double max_deg)
{
	a->bound_m = max_m;
	a->bound_deg = max_deg;
}

void lm__aligner_fit_floor(lm_aligner *a, unsigned int at, double share)
{
	a->floor_at = at;
	a->floor_share = share;
}

/* The angle histograms of the run's two views, their correlation about
 * the estimate's rotation and the reference's main direction (*mu_deg). */
static int angle_curves(lm_aligner *a, const lm_pose *est, double *mu_deg)
{
	int n1 = view_angle_hist(a, &a->ang_ref, a->vref, a->pr, a->nr);
	int n2 = n1 < 0 ? n1 : view_angle_hist(a, &a->ang_cur, a->vcur, a->pc, a->nc);
	int rc;

	if ((rc = n1 < 0 ? n1 : n2) < 0)
		return rc;
	/* Without surfaces (foliage, a far and sparse view) the refined
	 * method still refines the estimate point to point, and its
	 * information says what that pinned down. */
	if ((n1 == 0 || n2 == 0) && a->o.method == LM_ALIGN_HISTOGRAM)
		return lm_error_set(LM_EEMPTY, "no surface segments in the scans");
	if ((rc = lm__rotation_curve(a, LM_RAD2DEG(lm_angle_wrap(est->theta)))) < 0)
		return rc;
	*mu_deg = lm__main_direction(a);
	return 0;
}

/* The projection filter's copies of ref and cur, filtered about the
 * estimate, into *rf and *cf (freed by the caller whatever the answer). */
static int filtered(lm_scan **rf, lm_scan **cf, const lm_scan *ref, const lm_scan *cur,
		    const lm_pose *estimate)
{
	int rc;

	if (!ref->polar || !cur->polar)
		return lm_error_set(LM_EINVAL, "the projection filter needs polar scans");
	if ((rc = lm_scan_copy(rf, ref)) < 0 || (rc = lm_scan_copy(cf, cur)) < 0)
		return rc;
	lm_scan_projection_filter(*rf, *cf, estimate, 0.3);
	return 0;
}

int lm_aligner_run(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		   const lm_scan *cur, const lm_pose *estimate)
{
	return lm__aligner_run_keyed(a, out, ref, NULL, cur, NULL, estimate);
}

int lm__aligner_run_keyed(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
			  const unsigned long long *kref, const lm_scan *cur,
			  const unsigned long long *kcur, const lm_pose *estimate)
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
	a->info_ready = 0;
	memset(&res, 0, sizeof(res));
	if (a->o.projection_filter) {
		if ((rc = filtered(&rf, &cf, ref, cur, estimate)) < 0)
			goto out;
		ref = rf;
		cur = cf;
		kref = kcur = NULL; /* the copies' keys are their own */
	}
	a->nr = valid_points(a->pr, ref);
	a->nc = valid_points(a->pc, cur);
	if (a->nr < a->o.k + 2 || a->nc < a->o.k + 2) {
		rc = lm_error_set(LM_EEMPTY, "too few valid points to align (%zu and %zu)",
				  a->nr, a->nc);
		goto out;
	}
	if ((rc = get_views(a, ref, cur, kref, kcur)) < 0)
		goto out;
	vr = &a->view[a->vref];
	vc = &a->view[a->vcur];
	mu_deg = NAN;
	if (a->o.method == LM_ALIGN_HISTOGRAM) {
		if ((rc = angle_curves(a, estimate, &mu_deg)) == 0)
			rc = run_histogram(a, &res, estimate, mu_deg);
	} else {
		rc = run_refined(a, &res, estimate, trusted, &mu_deg, vr, vc);
	}
	if (rc < 0)
		goto out;
	res.main_direction = LM_DEG2RAD(mu_deg);
	res.points = a->nc;
	if (a->o.method == LM_ALIGN_HISTOGRAM)
		res.score = lm__consistency(vr, vc, &res.pose, a->o.match_distance_m, 1,
					    &res.matched);
	if (res.score < 0.0)
		res.score = 0.0;
	if (res.score < a->info_least)
		memset(res.information, 0, sizeof(res.information)); /* even the search's */
	else if (a->o.method != LM_ALIGN_HISTOGRAM && !a->info_ready)
		lm__information(res.information, &vr->surf, a->pc, a->nc, &res.pose);
	/* A lean run answered by its local fit made no curves to show. */
	a->have_curves = !isnan(mu_deg);
	a->shifts_drawn = a->o.method == LM_ALIGN_HISTOGRAM;
	a->win_th = res.rotation_peak;
	a->win_mu = LM_DEG2RAD(mu_deg);
	a->win_est = *estimate;
	*out = res;
out:
	if (rf) {
		/* The filtered copies go: their views cannot serve again. */
		unkey_views(a);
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
	if ((rc = get_views(a, ref, cur, NULL, NULL)) < 0)
		return rc;
	if ((rc = lm__surface_normals(&a->view[a->vref].surf)) < 0 ||
	    (rc = lm__surface_normals(&a->view[a->vcur].surf)) < 0)
		return rc;
	return 0;
}

int lm__aligner_information(double out[9], lm_aligner *a, const lm_scan *ref,
			    const lm_scan *cur, const lm_pose *estimate, const lm_pose *pose)
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	lm_scan *rf = NULL, *cf = NULL;
	double info[9] = { 0 };
	int rc = 0;

	if (!out || !a || !ref || !cur || !pose)
		return lm_error_set(LM_EINVAL, "no information, aligner, scans or pose given");
	if (a->o.method == LM_ALIGN_HISTOGRAM)
		goto done; /* its runs leave the information zero */
	if (a->o.projection_filter) {
		/* The run's filtered copies. */
		if ((rc = filtered(&rf, &cf, ref, cur, estimate ? estimate : &zero)) < 0)
			goto out;
		ref = rf;
		cur = cf;
	}
	if ((rc = sweep_views(a, ref, cur)) < 0)
		goto out;
	lm__information(info, &a->view[a->vref].surf, a->pc, a->nc, pose);
done:
	memcpy(out, info, sizeof(info));
out:
	if (rf)
		unkey_views(a);
	lm_scan_free(rf);
	lm_scan_free(cf);
	return rc;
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

/* A start turned by k sweep steps. */
static lm_pose turned(const lm_pose *p, long k)
{
	lm_pose q = *p;

	q.theta += LM_DEG2RAD((double)k * LM__SWEEP_STEP_DEG);
	return q;
}

/* The landing sweep's fits, each start turned by each step: independent,
 * on whichever thread is free; the best taken in order afterwards. */
typedef struct land_fit {
	lm_pose p;
	double land;
	int far;             /* beyond reach of its start */
} land_fit;

typedef struct land_ctx {
	lm_aligner *a;
	const lm__view *vr, *vc;
	const lm_pose *starts;
	long nk;
	double reach_m;
	land_fit *fit;
} land_ctx;

static void land_item(void *ctx, size_t i, unsigned slot)
{
	land_ctx *c = ctx;
	size_t per = (size_t)(2 * c->nk + 1);
	const lm_pose *start = &c->starts[i / per];
	land_fit *f = &c->fit[i];
	lm_pose p = turned(start, (long)(i % per) - c->nk);

	(void)slot;
	lm__refine(&c->vr->surf, c->a->pc, c->a->nc, &p, LM__NEAR_REACH, c->a->o.max_iterations);
	p.theta = lm_angle_wrap(p.theta);
	f->p = p;
	f->far = hypot(p.x - start->x, p.y - start->y) > c->reach_m;
	if (!f->far)
		f->land = lm__landing(c->vr, c->vc, &p, c->a->o.match_distance_m);
}

int lm__aligner_land_sweep(lm_aligner *a, lm_pose *out, double *landing, const lm_scan *ref,
			   const lm_scan *cur, const lm_pose *starts, size_t n, double reach_m)
{
	land_ctx c;
	size_t i, nfit;
	int rc;

	if (!out || !landing || !a || !ref || !cur || (n && !starts))
		return lm_error_set(LM_EINVAL, "no pose, landing, aligner, scans or starts given");
	if ((rc = sweep_views(a, ref, cur)) < 0)
		return rc;
	c.a = a;
	c.vr = &a->view[a->vref];
	c.vc = &a->view[a->vcur];
	c.starts = starts;
	c.nk = (long)floor(a->o.window_deg / LM__SWEEP_STEP_DEG);
	c.reach_m = reach_m;
	nfit = n * (size_t)(2 * c.nk + 1);
	if (!(c.fit = malloc((nfit ? nfit : 1) * sizeof(*c.fit))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	lm__team_for(team_of(a), nfit, land_item, &c);
	*landing = -1.0;
	for (i = 0; i < nfit; i++)
		if (!c.fit[i].far && c.fit[i].land > *landing) {
			*landing = c.fit[i].land;
			*out = c.fit[i].p;
		}
	free(c.fit);
	return 0;
}

/* The rotation sweep's fits: the coarse fit of each turned start, then
 * the full fits of the best; each part's fits independent, on whichever
 * thread is free, and ranked in order afterwards. */
typedef struct sweep_ctx {
	lm_aligner *a;
	const lm__view *vr, *vc;
	lm_pose est;
	long nk;
	size_t nsub;
	double coarse[SWEEP_MAX];
	ranked top;
	lm_pose end[FINE_STARTS];
	unsigned int it[FINE_STARTS];
	size_t matched[FINE_STARTS];
	double score[FINE_STARTS];
} sweep_ctx;

static void coarse_item(void *ctx, size_t i, unsigned slot)
{
	sweep_ctx *c = ctx;

	(void)slot;
	c->coarse[i] = coarse_fit(c->a, c->vr, c->vc, c->nsub, turned(&c->est, (long)i - c->nk));
}

static void fine_item(void *ctx, size_t j, unsigned slot)
{
	sweep_ctx *c = ctx;
	lm_pose p = c->top.start[j];

	(void)slot;
	c->it[j] = lm__refine(&c->vr->surf, c->a->pc, c->a->nc, &p, LM__NEAR_REACH,
			      c->a->o.max_iterations);
	p.theta = lm_angle_wrap(p.theta);
	c->score[j] = lm__consistency(c->vr, c->vc, &p, c->a->o.match_distance_m, 1,
				      &c->matched[j]);
	c->end[j] = p;
}

int lm__aligner_sweep(lm_aligner *a, lm_align_result *out, const lm_scan *ref,
		      const lm_scan *cur, const lm_pose *estimate, double half_deg)
{
	lm_align_result res;
	sweep_ctx *c;
	double best = -INFINITY;
	size_t j, ns;
	int rc;

	if (!a || !out || !ref || !cur || !estimate)
		return lm_error_set(LM_EINVAL, "no aligner, result, scans or estimate given");
	if (a->o.method != LM_ALIGN_REFINED || a->o.projection_filter)
		return lm_error_set(LM_EINVAL, "the sweep is for the refined method, unfiltered");
	if (!isfinite(estimate->x) || !isfinite(estimate->y) || !isfinite(estimate->theta))
		return lm_error_set(LM_EINVAL, "the estimate is not finite");
	if (!(half_deg >= 0.0))
		return lm_error_set(LM_EINVAL, "the sweep's half-width must be 0° or more");
	if ((rc = sweep_views(a, ref, cur)) < 0)
		return rc;
	if (!(c = malloc(sizeof(*c))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	c->a = a;
	c->vr = &a->view[a->vref];
	c->vc = &a->view[a->vcur];
	c->est = *estimate;
	c->nk = (long)floor(fmin(half_deg, a->o.window_deg) / LM__SWEEP_STEP_DEG);
	c->nsub = coarse_points(a);
	ns = (size_t)(2 * c->nk + 1);
	lm__team_for(team_of(a), ns, coarse_item, c);
	c->top.n = 0;
	for (j = 0; j < ns; j++) {
		lm_pose p = turned(estimate, (long)j - c->nk);

		rank_start(&c->top, &p, c->coarse[j]);
	}
	lm__team_for(team_of(a), c->top.n, fine_item, c);
	memset(&res, 0, sizeof(res));
	for (j = 0; j < c->top.n; j++)
		if (c->score[j] > best) {
			best = c->score[j];
			res.pose = c->end[j];
			res.matched = c->matched[j];
			res.iterations = c->it[j];
		}
	res.score = best > 0.0 ? best : 0.0;
	res.hypotheses = (unsigned int)ns;
	res.rotation_peak = res.pose.theta;
	res.points = a->nc;
	lm__information(res.information, &c->vr->surf, a->pc, a->nc, &res.pose);
	free(c);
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
		return lm_error_set(LM_ENOTFOUND, a->lean ? "the last alignment made no curves "
					   "(a lean aligner's local fit)" : "no alignment has run yet");
	if (which >= LM_CURVE_X_HIST_REF && !a->shifts_drawn) {
		/* Drawn now, from what the run kept: the points, the views'
		 * normals and the answer. The aligner is the caller's, not
		 * const memory; drawing changes no result. */
		lm_aligner *w = (lm_aligner *)a;
		int rc = lm__shift_curves(w, &w->sh, a->win_th, a->win_mu, &a->win_est,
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
	case LM_CURVE_X_HIST_REF: b = &a->sh.hx_ref; x0 = a->sh.hx_ref_x0; break;
	case LM_CURVE_X_HIST_CUR: b = &a->sh.hx_cur; x0 = a->sh.hx_cur_x0; break;
	case LM_CURVE_Y_HIST_REF: b = &a->sh.hy_ref; x0 = a->sh.hy_ref_x0; break;
	case LM_CURVE_Y_HIST_CUR: b = &a->sh.hy_cur; x0 = a->sh.hy_cur_x0; break;
	case LM_CURVE_X_XCORR: b = &a->sh.cx; x0 = a->sh.cx_x0; break;
	default: b = &a->sh.cy; x0 = a->sh.cy_x0; break;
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
