/* The verified localization: occlusion-robust proposals from the PCA,
 * re-ranked in beam space, then checked by aligning the live scan to the
 * scan simulated at each candidate in the world map. */
#include "config.h"

#include <cblas.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/align.h"
#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/raycast.h"
#include "parallel.h"
#include "pca-field.h"
#include "pca-private.h"

/* Rounds of "replace what looks occluded by the reconstruction". */
#define FILL_ROUNDS 3
/* The refined alignments start from the coarse one's pose, a few
 * centimetres and a degree off at most when the place is right: few
 * hypotheses suffice (a third of the default's time). */
#define FINE_ROTATIONS 2
#define FINE_SHIFTS 1

static int key_down(const void *a, const void *b)
{
	return lm__pca_hit_up(b, a);
}

struct lm_pca_locator {
	const lm_pca *pca;
	lm_pca_locate_options o;
	lm_raycaster *rc;     /* NULL without a world */
	lm__field field;      /* with a world: its likelihood field */
	unsigned slots;       /* parallel workers */
	lm_aligner **coarse;  /* per slot: histogram method */
	lm_aligner **fine;    /* per slot: refined method */
	/* proposals */
	float *dots;          /* m: q · each projected scan */
	size_t *idx;
	double *d2;
	float *coef;          /* proposals × k */
	float *rec;           /* proposals × n */
	float *err;           /* slots × n */
	size_t *order;        /* proposal positions, best re-ranked first */
	lm__pca_hit *ranked;       /* proposals */
	/* candidates */
	size_t nc;
	size_t *cand;         /* positions in the proposal list */
	float *sims;          /* candidates × n */
	lm_pose *pose1;
	double *score1;
	lm__pca_hit *by1;          /* candidates by stage-1 score */
	lm_pose *pose2;       /* of by1[0..refined) */
	double *score2;
	lm__pca_hit *by2;
	unsigned char *polished; /* of pose2: aligned a second time */
	const lm_scan *live;
	const float *live_ranges; /* the live scan, clamped to the PCA's range */
};

static int check_options(const lm_pca_locate_options *o)
{
	if (o->version != LM_PCA_LOCATE_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "locate options version %u, expected %u",
				    o->version, LM_PCA_LOCATE_OPTIONS_VERSION);
	if (o->method != LM_PCA_PLAIN && o->method != LM_PCA_VERIFIED)
		return lm_error_set(LM_EINVAL, "unknown localization method %d",
				    (int)o->method);
	if (!(o->field_weight >= 0.0 && o->field_weight <= 1.0))
		return lm_error_set(LM_EINVAL, "the likelihood field's weight must be in [0, 1]");
	if (!(o->field_sigma_m > 0.0) || !isfinite(o->field_sigma_m))
		return lm_error_set(LM_EINVAL, "the likelihood field's sigma must be > 0 m");
	if (!(o->occlusion_m >= 0.0) || !isfinite(o->occlusion_m))
		return lm_error_set(LM_EINVAL, "the occlusion threshold must be >= 0 m");
	if (o->proposals < 1 || o->proposals > 65536)
		return lm_error_set(LM_EINVAL, "proposals must be 1 to 65536, not %zu",
				    o->proposals);
	if (!(o->trim > 0.0 && o->trim <= 1.0))
		return lm_error_set(LM_EINVAL, "the trimmed share must be in (0, 1], not %g",
				    o->trim);
	if (o->method == LM_PCA_VERIFIED &&
	    (o->candidates < 1 || o->candidates > o->proposals))
		return lm_error_set(LM_EINVAL,
				    "candidates must be 1 to the %zu proposals, not %zu",
				    o->proposals, o->candidates);
	if (o->method == LM_PCA_VERIFIED && (o->refined < 1 || o->refined > o->candidates))
		return lm_error_set(LM_EINVAL,
				    "refined candidates must be 1 to the %zu candidates, not %zu",
				    o->candidates, o->refined);
	if (!(o->dedup_m >= 0.0) || !(o->dedup_deg >= 0.0) || !(o->window_m > 0.0) ||
	    !(o->window_deg > 0.0 && o->window_deg < 90.0))
		return lm_error_set(LM_EINVAL,
				    "deduplication radii must be >= 0, the windows > 0 (rotation below 90 deg)");
	if (o->threads > 256)
		return lm_error_set(LM_EINVAL, "at most 256 threads");
	return 0;
}

void lm_pca_locator_free(lm_pca_locator *l)
{
	unsigned i;

	if (!l)
		return;
	for (i = 0; i < l->slots; i++) {
		if (l->coarse)
			lm_aligner_free(l->coarse[i]);
		if (l->fine)
			lm_aligner_free(l->fine[i]);
	}
	free(l->coarse);
	free(l->fine);
	lm_raycaster_free(l->rc);
	lm__field_free(&l->field);
	free(l->dots);
	free(l->idx);
	free(l->d2);
	free(l->coef);
	free(l->rec);
	free(l->err);
	free(l->ranked);
	free(l->order);
	free(l->cand);
	free(l->sims);
	free(l->pose1);
	free(l->score1);
	free(l->by1);
	free(l->pose2);
	free(l->score2);
	free(l->by2);
	free(l->polished);
	free(l);
}

static int make_aligners(lm_pca_locator *l)
{
	lm_align_options a = LM_ALIGN_OPTIONS_INIT;
	unsigned i;
	int rc;

	/* The candidate is near: narrow windows around a zero estimate. */
	a.window_m = l->o.window_m;
	a.window_deg = l->o.window_deg;
	l->coarse = calloc(l->slots, sizeof(*l->coarse));
	l->fine = calloc(l->slots, sizeof(*l->fine));
	if (!l->coarse || !l->fine)
		return lm_error_set(LM_ENOMEM, "out of memory");
	for (i = 0; i < l->slots; i++) {
		a.method = LM_ALIGN_HISTOGRAM;
		if ((rc = lm_aligner_new(&l->coarse[i], &a)) < 0)
			return rc;
		a.method = LM_ALIGN_REFINED;
		a.rotation_hypotheses = FINE_ROTATIONS;
		a.shift_hypotheses = FINE_SHIFTS;
		if ((rc = lm_aligner_new(&l->fine[i], &a)) < 0)
			return rc;
	}
	return 0;
}

int lm_pca_locator_new(lm_pca_locator **out, const lm_pca *pca,
		       const lm_world *world, const lm_pca_locate_options *o)
{
	static const lm_pca_locate_options defaults = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_raycast_options ro = LM_RAYCAST_OPTIONS_INIT;
	lm_pca_locator *l;
	size_t r, n, v;
	int rc;

	if (!out || !pca)
		return lm_error_set(LM_EINVAL, "no output or PCA given");
	if (!o)
		o = &defaults;
	if ((rc = check_options(o)) < 0)
		return rc;
	if (o->method == LM_PCA_VERIFIED && !world)
		return lm_error_set(LM_EINVAL, "the verified method needs the world map");
	if (world && o->check_world && pca->world_path) {
		uint32_t crc = lm_pca_world_checksum(world);

		if (crc != pca->world_crc)
			return lm_error_set(LM_EMISMATCH,
					    "the world map is not the one the PCA was built in (%s): checksum %08x, recorded %08x",
					    pca->world_path, (unsigned)crc,
					    (unsigned)pca->world_crc);
	}
	l = calloc(1, sizeof(*l));
	if (!l)
		return lm_error_set(LM_ENOMEM, "out of memory");
	l->pca = pca;
	l->o = *o;
	l->slots = o->threads ? o->threads : lm__online_cpus();
	r = o->proposals < pca->m ? o->proposals : pca->m;
	v = o->candidates < r ? o->candidates : r;
	n = pca->n;
	l->dots = malloc(pca->m * sizeof(*l->dots));
	l->idx = malloc(r * sizeof(*l->idx));
	l->d2 = malloc(r * sizeof(*l->d2));
	l->coef = malloc(r * pca->k * sizeof(*l->coef));
	l->rec = malloc(r * n * sizeof(*l->rec));
	l->err = malloc(l->slots * n * sizeof(*l->err));
	l->ranked = malloc(r * sizeof(*l->ranked));
	l->order = malloc(r * sizeof(*l->order));
	l->cand = malloc(v * sizeof(*l->cand));
	l->sims = malloc(v * n * sizeof(*l->sims));
	l->pose1 = malloc(v * sizeof(*l->pose1));
	l->score1 = malloc(v * sizeof(*l->score1));
	l->by1 = malloc(v * sizeof(*l->by1));
	l->pose2 = malloc(v * sizeof(*l->pose2));
	l->score2 = malloc(v * sizeof(*l->score2));
	l->by2 = malloc(v * sizeof(*l->by2));
	l->polished = malloc(v);
	if (!l->dots || !l->idx || !l->d2 || !l->coef || !l->rec || !l->err || !l->ranked ||
	    !l->order || !l->cand || !l->sims || !l->pose1 || !l->score1 ||
	    !l->by1 || !l->pose2 || !l->score2 || !l->by2 || !l->polished) {
		lm_pca_locator_free(l);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	ro.threads = l->slots;
	if (world && ((rc = lm_raycaster_new(&l->rc, world, &ro)) < 0 ||
		      (rc = lm__field_build(&l->field, world)) < 0 ||
		      (rc = make_aligners(l)) < 0)) {
		lm_pca_locator_free(l);
		return rc;
	}
	*out = l;
	return 0;
}

/* ------------------------------------------------------ proposals */

/* The scan with what looks occluded replaced by the reconstruction. */
static void fill_occluded(const lm_pca_locator *l, float *x, const float *x0,
			  float *q)
{
	const lm_pca *p = l->pca;
	float rec[LM_SCAN_MAX_RAYS];
	float occ = (float)l->o.occlusion_m;
	/* A ray without echo, or beyond the PCA's range, says little in a
	 * real building (glass, an open door, a far hall): filled too. */
	float cap = (float)p->geom.max_range;
	int round;
	size_t j;

	memcpy(x, x0, p->n * sizeof(*x));
	for (round = 0; round < FILL_ROUNDS; round++) {
		lm_pca_project(p, q, x);
		memcpy(rec, p->mean, p->n * sizeof(*rec));
		/* rec = mean + feature^T q */
		cblas_sgemv(CblasRowMajor, CblasTrans, (int)p->k, (int)p->n, 1.0f,
			    p->feature, (int)p->n, q, 1, 1.0f, rec, 1);
		for (j = 0; j < p->n; j++)
			x[j] = x0[j] < rec[j] - occ || x0[j] >= cap ? rec[j] : x0[j];
	}
}

/* Sum of the `keep` smallest of e[0..n) (quickselect, reorders e). */
static double smallest_sum(float *e, size_t n, size_t keep)
{
	long lo = 0, hi = (long)n - 1, kth = (long)keep - 1, i;
	double s = 0.0;

	if (keep > n)
		keep = n;
	while (lo < hi && keep < n) {
		float pivot = e[lo + (hi - lo) / 2];
		long a = lo, b = hi;

		while (a <= b) {
			while (e[a] < pivot)
				a++;
			while (e[b] > pivot)
				b--;
			if (a <= b) {
				float t = e[a];

				e[a++] = e[b];
				e[b--] = t;
			}
		}
		/* [lo, b] <= pivot <= [a, hi]; between them, the pivot */
		if (kth <= b)
			hi = b;
		else if (kth >= a)
			lo = a;
		else
			break;
	}
	for (i = 0; i < (long)keep; i++)
		s += e[i];
	return s;
}

/* Order the proposals by the trimmed beam-space distance of the live
 * scan x0 to their reconstructions. */
static void rerank(lm_pca_locator *l, size_t np, const float *x0)
{
	const lm_pca *p = l->pca;
	size_t a, j, keep = (size_t)ceil(l->o.trim * (double)p->n);

	for (a = 0; a < np; a++)
		l->order[a] = a;
	if (l->o.trim >= 1.0)
		return;
	for (a = 0; a < np; a++)
		memcpy(l->coef + a * p->k, p->final_data + l->idx[a] * p->k,
		       p->k * sizeof(*l->coef));
	/* rec (np × n) = coef (np × k) · feature (k × n) */
	cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)np, (int)p->n,
		    (int)p->k, 1.0f, l->coef, (int)p->k, p->feature, (int)p->n,
		    0.0f, l->rec, (int)p->n);
	for (a = 0; a < np; a++) {
		float *e = l->err;

		for (j = 0; j < p->n; j++) {
			float d = x0[j] - (l->rec[a * p->n + j] + p->mean[j]);

			e[j] = d * d;
		}
		l->ranked[a].key = smallest_sum(e, p->n, keep);
		l->ranked[a].pos = a;
	}
	qsort(l->ranked, np, sizeof(*l->ranked), lm__pca_hit_up);
	for (a = 0; a < np; a++)
		l->order[a] = l->ranked[a].pos;
}

/* ------------------------------------------------------ candidates */

static int same_place(const lm_pose *a, const lm_pose *b, double m, double deg)
{
	return hypot(a->x - b->x, a->y - b->y) <= m + 1e-9 &&
	       fabs(lm_angle_wrap(a->theta - b->theta)) <= LM_DEG2RAD(deg) + 1e-9;
}

static size_t pick_candidates(lm_pca_locator *l, size_t np, size_t want)
{
	const lm_pca *p = l->pca;
	size_t a, b, n = 0;

	for (a = 0; a < np && n < want; a++) {
		const lm_pose *g = &p->poses[l->idx[l->order[a]]];

		for (b = 0; b < n; b++)
			if (same_place(g, &p->poses[l->idx[l->cand[b]]], l->o.dedup_m,
				       l->o.dedup_deg))
				break;
		if (b == n)
			l->cand[n++] = l->order[a];
	}
	return n;
}

static int polar_scan(lm_scan **out, const lm_scanset_info *g, const float *r)
{
	lm_scan *s;
	size_t i;
	int rc;

	if ((rc = lm_scan_new(&s, g->rays, g->start_angle, g->step, g->max_range)) < 0)
		return rc;
	for (i = 0; i < g->rays; i++)
		lm_scan_set_range(s, i, r[i]);
	*out = s;
	return 0;
}

/* Align the live scan to the world seen from `at`: the candidate's pose
 * corrected by the alignment, and its score (0 when it fails). */
static double align_at(const lm_pca_locator *l, lm_aligner *a, const lm_pose *at,
		       const float *sim, lm_pose *out)
{
	const lm_scanset_info *g = &l->pca->geom;
	float own[LM_SCAN_MAX_RAYS];
	lm_align_result res;
	lm_scan *ref;

	if (!sim) {
		if (lm_raycast_fans(l->rc, at, 1, g->rays, g->start_angle, g->step,
				    g->max_range, own) < 0)
			return 0.0;
		sim = own;
	}
	*out = *at;
	if (polar_scan(&ref, g, sim) < 0)
		return 0.0;
	if (lm_aligner_run(a, &res, ref, l->live, NULL) < 0) {
		lm_scan_free(ref);
		return 0.0;
	}
	lm_scan_free(ref);
	*out = lm_pose_compose(at, &res.pose);
	return l->o.field_weight *
		       lm__field_score(&l->field, g, l->live_ranges, out, l->o.field_sigma_m) +
	       (1.0 - l->o.field_weight) * res.score;
}

typedef struct work {
	lm_pca_locator *l;
	size_t chunk;
} work;

static void stage1(void *ctx, size_t begin, size_t end)
{
	work *w = ctx;
	lm_pca_locator *l = w->l;
	lm_aligner *a = l->coarse[begin / w->chunk];
	size_t c;

	for (c = begin; c < end; c++) {
		const lm_pose *g = &l->pca->poses[l->idx[l->cand[c]]];

		l->score1[c] = align_at(l, a, g, l->sims + c * l->pca->n, &l->pose1[c]);
	}
}

static void stage2(void *ctx, size_t begin, size_t end)
{
	work *w = ctx;
	lm_pca_locator *l = w->l;
	lm_aligner *a = l->fine[begin / w->chunk];
	size_t c;

	for (c = begin; c < end; c++) {
		size_t i = l->by1[c].pos;

		l->score2[c] = align_at(l, a, &l->pose1[i], NULL, &l->pose2[c]);
	}
}

static void run_parallel(lm_pca_locator *l, size_t n, lm__range_fn fn)
{
	work w;

	w.l = l;
	w.chunk = (n + l->slots - 1) / l->slots;
	if (w.chunk == 0)
		w.chunk = 1;
	/* One chunk per slot, so that each worker owns its aligners. */
	lm__parallel_for(n, w.chunk, l->slots, fn, &w);
}

static int add_unique(lm_pca_candidate *out, size_t n, const lm_pca_candidate *c,
		      const lm_pca_locate_options *o)
{
	size_t i;

	for (i = 0; i < n; i++)
		if (same_place(&out[i].pose, &c->pose, o->dedup_m, o->dedup_deg))
			return 0;
	out[n] = *c;
	return 1;
}

static lm_pca_candidate result(const lm_pca_locator *l, size_t c, lm_pose pose,
			       double score)
{
	lm_pca_candidate cd;
	size_t at = l->cand[c];

	cd.pose = pose;
	cd.pose.theta = lm_angle_wrap(pose.theta);
	cd.distance = sqrt(l->d2[at]);
	cd.score = score;
	cd.index = l->idx[at];
	return cd;
}

static int verify(lm_pca_locator *l, lm_pca_candidate *out, size_t k,
		  const float *ranges, size_t np)
{
	const lm_pca *p = l->pca;
	const lm_scanset_info *g = &p->geom;
	lm_pose *poses = l->pose2; /* scratch until stage 2 */
	size_t nc, c, s, n = 0;
	lm_scan *live;
	int rc;

	nc = pick_candidates(l, np, l->o.candidates);
	for (c = 0; c < nc; c++)
		poses[c] = p->poses[l->idx[l->cand[c]]];
	if ((rc = lm_raycast_fans(l->rc, poses, nc, g->rays, g->start_angle, g->step,
				  g->max_range, l->sims)) < 0)
		return rc;
	if ((rc = polar_scan(&live, g, ranges)) < 0)
		return rc;
	l->live = live;
	l->live_ranges = ranges;
	run_parallel(l, nc, stage1);
	for (c = 0; c < nc; c++) {
		l->by1[c].key = l->score1[c];
		l->by1[c].pos = c;
	}
	qsort(l->by1, nc, sizeof(*l->by1), key_down);
	s = l->o.refined < nc ? l->o.refined : nc;
	run_parallel(l, s, stage2);
	for (c = 0; c < s; c++) {
		l->by2[c].key = l->score2[c];
		l->by2[c].pos = c;
	}
	qsort(l->by2, s, sizeof(*l->by2), key_down);
	/* The leader once more, from the world seen at its refined pose,
	 * which is nearly the live scan's view; until the leader is one so
	 * polished (its score may fall below the runner-up's). */
	memset(l->polished, 0, s);
	while (s > 0 && !l->polished[l->by2[0].pos]) {
		lm_pose better;
		double sc;

		c = l->by2[0].pos;
		sc = align_at(l, l->fine[0], &l->pose2[c], NULL, &better);
		if (sc > 0.0) {
			l->pose2[c] = better;
			l->score2[c] = sc;
			l->by2[0].key = sc;
		}
		l->polished[c] = 1;
		qsort(l->by2, s, sizeof(*l->by2), key_down);
	}
	lm_scan_free(live);
	l->live = NULL;
	/* All by score: the refined ones by their final score (by1 order
	 * position c < s is stage-2 entry c), the others by the coarse one. */
	for (c = 0; c < nc; c++) {
		l->by2[c].key = c < s ? l->score2[c] : l->score1[l->by1[c].pos];
		l->by2[c].pos = c;
	}
	qsort(l->by2, nc, sizeof(*l->by2), key_down);
	for (c = 0; c < nc && n < k; c++) {
		size_t at = l->by2[c].pos, i = l->by1[at].pos;
		lm_pca_candidate cd = at < s ? result(l, i, l->pose2[at], l->score2[at])
					     : result(l, i, l->pose1[i], l->score1[i]);

		n += (size_t)add_unique(out, n, &cd, &l->o);
	}
	return (int)n;
}

int lm_pca_locate_at(lm_pca_locator *l, lm_pca_candidate *out,
		     const float *ranges, const lm_pose *guess)
{
	lm_pose first, last;
	lm_scan *live;
	double s1, s2;
	int rc;

	if (!l || !out || !ranges || !guess || !l->rc)
		return lm_error_set(LM_EINVAL, "locate at: no locator with a world, output, ranges or pose");
	if ((rc = polar_scan(&live, &l->pca->geom, ranges)) < 0)
		return rc;
	l->live = live;
	l->live_ranges = ranges;
	s1 = align_at(l, l->fine[0], guess, NULL, &first);
	s2 = s1 > 0.0 ? align_at(l, l->fine[0], &first, NULL, &last) : 0.0;
	lm_scan_free(live);
	l->live = NULL;
	if (!(s1 > 0.0))
		return lm_error_set(LM_ENOTFOUND, "the scan does not align at that pose");
	out->pose = s2 > 0.0 ? last : first;
	out->pose.theta = lm_angle_wrap(out->pose.theta);
	out->score = s2 > 0.0 ? s2 : s1;
	out->distance = -1.0;
	out->index = 0;
	return 0;
}

int lm_pca_locate(lm_pca_locator *l, lm_pca_candidate *out, size_t k,
		  const float *ranges)
{
	const lm_pca *p;
	float x0[LM_SCAN_MAX_RAYS], x[LM_SCAN_MAX_RAYS], q[LM_SCAN_MAX_RAYS];
	size_t np, a, want;
	int got;

	if (!l || !out || !ranges || k < 1)
		return lm_error_set(LM_EINVAL, "locate: no locator, output or ranges, or k = 0");
	p = l->pca;
	lm_pca_clamp(p, x0, ranges);
	if (l->o.occlusion_m > 0.0)
		fill_occluded(l, x, x0, q);
	else
		memcpy(x, x0, p->n * sizeof(*x));
	lm_pca_project(p, q, x);
	want = l->o.proposals < p->m ? l->o.proposals : p->m;
	got = lm__pca_nearest(p, q, want, l->idx, l->d2, l->dots);
	if (got < 0)
		return got;
	np = (size_t)got;
	rerank(l, np, x0);
	if (l->o.method == LM_PCA_VERIFIED)
		return verify(l, out, k, ranges, np);
	for (a = 0; a < np && a < k; a++) {
		size_t at = l->order[a];

		out[a].pose = p->poses[l->idx[at]];
		out[a].distance = sqrt(l->d2[at]);
		out[a].score = -1.0;
		out[a].index = l->idx[at];
	}
	return (int)a;
}
