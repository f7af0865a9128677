/* The verified localization: occlusion-robust proposals from the PCA,
 * re-ranked in beam space, then checked by aligning the live scan to the
 * scan simulated at each candidate in the world map. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/align.h"
#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/raycast.h"
#include "lazy-blas.h"
#include "parallel.h"
#include "pca-field.h"
#include "pca-grid.h"
#include "pca-private.h"

/* Rounds of "replace what looks occluded by the reconstruction". */
#define FILL_ROUNDS 3
/* The refined alignments start from the coarse one's pose, a few
 * centimetres and a degree off at most when the place is right: few
 * hypotheses suffice (a third of the default's time). */
#define FINE_ROTATIONS 2
#define FINE_SHIFTS 1
/* The PCA's proposals are scored at their grid pose turned by up to
 * this many angular steps of the scans either way: the eigenspace's
 * neighbour is often the right place a degree or two off. */
#define TURN_STEPS 2
/* The sweep: every SWEEP_STRIDE-th scan of the set (heading steps of
 * 3 degrees on a grid of whole degrees: within the re-ranking's turns
 * of any heading) with at most SWEEP_RAYS rays. */
#define SWEEP_STRIDE 3
#define SWEEP_RAYS 24
/* The re-ranking of the proposals on the grid reads at most this many
 * of the live scan's rays (evenly spread): it orders them for the
 * verification, which reads all; 96 of the office world's 361 found
 * what all did, at a quarter of the look-ups (docs/BENCHMARKS.md,
 * pca-ray2). */
#define RERANK_RAYS 96
/* ...whose best distinct places beyond the eigenspace's candidates are
 * verified too, a quarter as many. */
#define SWEEP_CANDIDATES(c) ((c) / 4 > 0 ? (c) / 4 : 1)
/* The grid's re-ranking's first LEAD_REFINED candidates are refined
 * from their own pose too, whatever the histogram method made of them:
 * started a third of a metre off along a corridor, it can slide to a
 * worse fit and lose a place that the grid ranked first (a quarter of
 * the misses of all 910 Intel scans; docs/BENCHMARKS.md, pca-all910). */
#define LEAD_REFINED 3
/* The eigenspace search reads the first LEAD_DIMS coordinates of every
 * scan of the set, and all of them only for the few the partial
 * distance leaves in the running (pca-search.c): it is bound by the
 * memory's bandwidth, and Intel's grid's 149 coordinates are 315 MB. */
#define LEAD_DIMS 32
/* The field's climb after the last alignment: first steps and halvings. */
#define CLIMB_STEP_M 0.08
#define CLIMB_STEP_DEG 1.0
#define CLIMB_ROUNDS 4
/* ...and its field's width: narrow, for a sharp peak on a wall's line. */
#define CLIMB_SIGMA_M 0.05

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
	/* the PCA's grid as a table (verified), or the exhaustive grid */
	lm__grid grid;
	int has_grid;
	uint32_t *pos_of;     /* verified: each scan's grid position */
	uint16_t *dir_of;     /* verified: each scan's heading direction */
	double grid_tol_m;    /* the rays' tolerance on the grid */
	/* verified: the grid poses re-ranked in this query, each once */
	uint32_t *stamp, *slot; /* npos × dirs: listed in query `gen`, where */
	uint32_t gen;
	uint32_t *ukey;       /* the poses listed (pos × dirs + heading) */
	float *uval;          /* their fit */
	uint32_t *uat;        /* proposals × turns: their poses' slots */
	size_t sweep;         /* verified: the sweep's proposals */
	size_t sweep_candidates; /* ...and candidates beyond the eigenspace's */
	size_t nprop;         /* room for proposals */
	/* proposals */
	float *dots;          /* m: q · each projected scan */
	lm__pca_lead lead;    /* the leading coordinates, or lead.f NULL */
	size_t *idx;
	double *d2;
	float *coef;          /* proposals × k */
	float *rec;           /* proposals × n */
	float *err;           /* slots × n */
	size_t *order;        /* proposal positions, best re-ranked first */
	lm__pca_hit *ranked;  /* proposals (exhaustive: grid poses kept) */
	lm_pose *ppose;       /* proposals: the pose to verify */
	/* candidates */
	size_t cap;           /* room for candidates */
	size_t nc;
	lm_pose *cpose;       /* candidates: the pose proposed */
	double *cdist;        /* its eigenspace distance (-1: none) */
	size_t *cidx;         /* the set's scan that proposed it */
	float *sims;          /* candidates × n */
	lm_pose *pose1;
	double *score1;
	lm__pca_hit *by1;     /* candidates by stage-1 score */
	lm_pose *start2;      /* of the places refined: where from */
	lm_pose *pose2;
	double *score2;
	size_t *from2;        /* their candidate */
	lm__pca_hit *by2;
	unsigned char *polished; /* of pose2: aligned a second time */
	lm_pca_candidate *all; /* candidates, final, by score */
	const lm_scan *live;
	const float *live_ranges; /* the live scan as given */
};

static int check_options(const lm_pca_locate_options *o)
{
	int world = o->method != LM_PCA_PLAIN;

	if (o->version != LM_PCA_LOCATE_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "locate options version %u, expected %u",
				    o->version, LM_PCA_LOCATE_OPTIONS_VERSION);
	if (o->method != LM_PCA_PLAIN && o->method != LM_PCA_VERIFIED &&
	    o->method != LM_PCA_EXHAUSTIVE)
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
	if (world && (o->candidates < 1 || o->candidates > o->proposals))
		return lm_error_set(LM_EINVAL,
				    "candidates must be 1 to the %zu proposals, not %zu",
				    o->proposals, o->candidates);
	if (world && (o->refined < 1 || o->refined > o->candidates))
		return lm_error_set(LM_EINVAL,
				    "refined candidates must be 1 to the %zu candidates, not %zu",
				    o->candidates, o->refined);
	if (!(o->dedup_m >= 0.0) || !(o->dedup_deg >= 0.0) || !(o->window_m > 0.0) ||
	    !(o->window_deg > 0.0 && o->window_deg < 90.0))
		return lm_error_set(LM_EINVAL,
				    "deduplication radii must be >= 0, the windows > 0 (rotation below 90 deg)");
	if (o->sweep > 65536)
		return lm_error_set(LM_EINVAL, "the sweep's proposals must be 0 to 65536, not %zu",
				    o->sweep);
	if (o->threads > 256)
		return lm_error_set(LM_EINVAL, "at most 256 threads");
	if (!(o->ray_penalty >= 0.0 && o->ray_penalty <= 100.0) ||
	    !(o->ray_tolerance_m >= 0.0 && o->ray_tolerance_m <= 10.0))
		return lm_error_set(LM_EINVAL,
				    "the rays' penalty must be in [0, 100], their tolerance in [0, 10] m");
	if (!(o->distinct_m >= 0.0) || !isfinite(o->distinct_m) ||
	    !(o->distinct_deg >= 0.0 && o->distinct_deg <= 180.0) ||
	    !(o->ambiguity_margin >= 0.0 && o->ambiguity_margin <= 1.0))
		return lm_error_set(LM_EINVAL,
				    "distinct places need radii >= 0 and an ambiguity margin in [0, 1]");
	if (o->method == LM_PCA_EXHAUSTIVE &&
	    (!(o->exhaustive_step_m >= 0.01 && o->exhaustive_step_m <= 10.0) ||
	     !(o->exhaustive_step_deg > 0.0 && o->exhaustive_step_deg <= 90.0) ||
	     o->exhaustive_keep < o->refined || o->exhaustive_keep > 65536))
		return lm_error_set(LM_EINVAL,
				    "exhaustive: a grid step of 0.01 to 10 m and of (0, 90] deg, and %zu to 65536 poses kept",
				    o->refined);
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
	lm__grid_free(&l->grid);
	free(l->pos_of);
	free(l->dir_of);
	free(l->stamp);
	free(l->slot);
	free(l->ukey);
	free(l->uval);
	free(l->uat);
	free(l->dots);
	lm__pca_lead_free(&l->lead);
	free(l->idx);
	free(l->d2);
	free(l->coef);
	free(l->rec);
	free(l->err);
	free(l->ranked);
	free(l->order);
	free(l->ppose);
	free(l->cpose);
	free(l->cdist);
	free(l->cidx);
	free(l->sims);
	free(l->pose1);
	free(l->score1);
	free(l->by1);
	free(l->start2);
	free(l->pose2);
	free(l->score2);
	free(l->from2);
	free(l->by2);
	free(l->polished);
	free(l->all);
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
	/* The candidates are spread over threads already. */
	a.threads = 1;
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

/* The PCA's own grid as a table: its distinct positions (the set is
 * position-major) and each scan's position and heading. A set whose
 * headings are not whole steps of its scans' gets none (0, and the
 * proposals keep their beam-space order). */
static int pca_grid(lm_pca_locator *l)
{
	const lm_pca *p = l->pca;
	double *x = malloc(p->m * sizeof(*x)), *y = malloc(p->m * sizeof(*y));
	double spacing = INFINITY;
	size_t dirs = lm__grid_dirs(p->geom.step), j, np = 0;
	int rc = 0;

	l->pos_of = malloc(p->m * sizeof(*l->pos_of));
	l->dir_of = malloc(p->m * sizeof(*l->dir_of));
	if (!x || !y || !l->pos_of || !l->dir_of) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto done;
	}
	if (!dirs)
		goto done;
	for (j = 0; j < p->m; j++) {
		const lm_pose *g = &p->poses[j];
		double h = lm_angle_wrap(g->theta) / p->geom.step, hr = floor(h + 0.5);

		if (fabs(h - hr) > 1e-3)
			goto done;
		if (np == 0 || g->x != x[np - 1] || g->y != y[np - 1]) {
			if (np > 0)
				spacing = fmin(spacing, hypot(g->x - x[np - 1], g->y - y[np - 1]));
			x[np] = g->x;
			y[np] = g->y;
			np++;
		}
		l->pos_of[j] = (uint32_t)(np - 1);
		l->dir_of[j] = (uint16_t)(((long)hr % (long)dirs + (long)dirs) % (long)dirs);
	}
	if ((rc = lm__grid_build(&l->grid, l->rc, &l->field, &p->geom, x, y, np, l->slots,
				  l->o.ray_penalty > 0.0)) < 0)
		goto done;
	{
		size_t poses = l->grid.npos * l->grid.dirs, listed = l->nprop * (2 * TURN_STEPS + 1);

		if (poses > UINT32_MAX)
			goto done; /* too large a grid to key: no re-ranking */
		l->stamp = calloc(poses, sizeof(*l->stamp));
		l->slot = malloc(poses * sizeof(*l->slot));
		l->ukey = malloc(listed * sizeof(*l->ukey));
		l->uval = malloc(listed * sizeof(*l->uval));
		l->uat = malloc(listed * sizeof(*l->uat));
		if (!l->stamp || !l->slot || !l->ukey || !l->uval || !l->uat) {
			rc = lm_error_set(LM_ENOMEM, "out of memory");
			goto done;
		}
	}
	l->has_grid = 1;
	/* The true pose lies up to half a diagonal from a grid point. */
	l->grid_tol_m = l->o.ray_tolerance_m + (isfinite(spacing) ? spacing * M_SQRT1_2 : 0.0);
done:
	free(x);
	free(y);
	return rc;
}

static int exhaustive_grid(lm_pca_locator *l)
{
	double *x = NULL, *y = NULL;
	long n = lm__grid_free_positions(&l->field, l->o.exhaustive_step_m, 0.2, &x, &y);
	int rc;

	if (n < 0)
		return (int)n;
	if (n == 0) {
		free(x);
		free(y);
		return lm_error_set(LM_EEMPTY, "exhaustive: no free position in the world");
	}
	rc = lm__grid_build(&l->grid, l->rc, &l->field, &l->pca->geom, x, y, (size_t)n,
			    l->slots, l->o.ray_penalty > 0.0);
	free(x);
	free(y);
	if (rc < 0)
		return rc;
	if (!(fabs(l->o.exhaustive_step_deg / LM_RAD2DEG(l->pca->geom.step) -
		   floor(l->o.exhaustive_step_deg / LM_RAD2DEG(l->pca->geom.step) + 0.5)) < 1e-3))
		return lm_error_set(LM_EINVAL,
				    "exhaustive: the heading step must be a multiple of the scans' %g deg",
				    LM_RAD2DEG(l->pca->geom.step));
	l->has_grid = 1;
	l->grid_tol_m = l->o.ray_tolerance_m + l->o.exhaustive_step_m * M_SQRT1_2;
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
	if (o->method != LM_PCA_PLAIN && !world)
		return lm_error_set(LM_EINVAL, "the verified and exhaustive methods need the world map");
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
	l->sweep = o->method == LM_PCA_VERIFIED ? (o->sweep < pca->m ? o->sweep : pca->m) : 0;
	r += l->sweep;
	if (l->sweep) {
		l->sweep_candidates = SWEEP_CANDIDATES(v);
		v += l->sweep_candidates;
	}
	if (o->method == LM_PCA_EXHAUSTIVE) {
		r = o->exhaustive_keep;
		v = r;
	}
	l->cap = v;
	l->nprop = r;
	n = pca->n;
	l->dots = malloc(pca->m * sizeof(*l->dots));
	l->idx = malloc(r * sizeof(*l->idx));
	l->d2 = malloc(r * sizeof(*l->d2));
	l->coef = malloc(r * pca->k * sizeof(*l->coef));
	l->rec = malloc(r * n * sizeof(*l->rec));
	l->err = malloc(l->slots * n * sizeof(*l->err));
	l->ranked = malloc(r * sizeof(*l->ranked));
	l->order = malloc(r * sizeof(*l->order));
	l->ppose = malloc(r * sizeof(*l->ppose));
	l->cpose = malloc(v * sizeof(*l->cpose));
	l->cdist = malloc(v * sizeof(*l->cdist));
	l->cidx = malloc(v * sizeof(*l->cidx));
	l->sims = malloc(v * n * sizeof(*l->sims));
	l->pose1 = malloc(v * sizeof(*l->pose1));
	l->score1 = malloc(v * sizeof(*l->score1));
	l->by1 = malloc(v * sizeof(*l->by1));
	l->start2 = malloc(v * sizeof(*l->start2));
	l->pose2 = malloc(v * sizeof(*l->pose2));
	l->score2 = malloc(v * sizeof(*l->score2));
	l->from2 = malloc(v * sizeof(*l->from2));
	l->by2 = malloc(v * sizeof(*l->by2));
	l->polished = malloc(v);
	l->all = malloc(v * sizeof(*l->all));
	if (!l->dots || !l->idx || !l->d2 || !l->coef || !l->rec || !l->err || !l->ranked ||
	    !l->order || !l->ppose || !l->cpose || !l->cdist || !l->cidx || !l->sims ||
	    !l->pose1 || !l->score1 || !l->by1 || !l->start2 || !l->pose2 || !l->score2 ||
	    !l->from2 || !l->by2 || !l->polished || !l->all) {
		lm_pca_locator_free(l);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	if (o->method != LM_PCA_EXHAUSTIVE && pca->k > 2 * LEAD_DIMS &&
	    (rc = lm__pca_lead_build(&l->lead, pca, LEAD_DIMS)) < 0) {
		lm_pca_locator_free(l);
		return rc;
	}
	ro.threads = l->slots;
	if (world && ((rc = lm_raycaster_new(&l->rc, world, &ro)) < 0 ||
		      (rc = lm__field_build(&l->field, world)) < 0 ||
		      (rc = lm__field_set_sigma(&l->field, o->field_sigma_m)) < 0 ||
		      (rc = make_aligners(l)) < 0 ||
		      (o->method == LM_PCA_VERIFIED && (rc = pca_grid(l)) < 0) ||
		      (o->method == LM_PCA_EXHAUSTIVE && (rc = exhaustive_grid(l)) < 0))) {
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
		lm__blas.sgemv(CblasRowMajor, CblasTrans, (int)p->k, (int)p->n, 1.0f,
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
	lm__blas.sgemm(CblasRowMajor, CblasNoTrans, CblasNoTrans, (int)np, (int)p->n,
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

/* Verified: the proposals scored again by the fit at their grid pose,
 * turned a little either way, each keeping its best turn: the
 * eigenspace finds the places whose scans look alike, the field tells
 * which of them the scan fits. Neighbours in eigenspace are mostly the
 * same position a step or two apart in heading, so each grid pose is
 * scored once (the poses listed first, then scored in parallel). */
typedef struct grid_rank {
	lm_pca_locator *l;
	const lm__grid_query *q;
} grid_rank;

static void grid_rank_range(void *ctx, size_t begin, size_t end)
{
	grid_rank *w = ctx;
	lm_pca_locator *l = w->l;
	size_t u;

	for (u = begin; u < end; u++) {
		uint32_t key = l->ukey[u];

		l->uval[u] = (float)lm__grid_fit(&l->grid, &l->field, w->q, key / l->grid.dirs,
						 key % l->grid.dirs);
	}
}

/* The slot of grid pose `key` in this query's list, listed if new. */
static uint32_t grid_slot(lm_pca_locator *l, uint32_t key, size_t *nu)
{
	if (l->stamp[key] != l->gen) {
		l->stamp[key] = l->gen;
		l->slot[key] = (uint32_t)*nu;
		l->ukey[(*nu)++] = key;
	}
	return l->slot[key];
}

static void grid_rerank(lm_pca_locator *l, size_t np, const float *ranges)
{
	const lm__grid *gr = &l->grid;
	lm__grid_query q, full;
	grid_rank w;
	size_t a, nu = 0, turns = 2 * TURN_STEPS + 1;
	long t;


	lm__grid_query_init(&full, &l->pca->geom, ranges, l->grid_tol_m, l->o.ray_penalty);
	lm__grid_query_thin(&q, &full, RERANK_RAYS, l->pca->geom.max_range);
	if (++l->gen == 0) { /* wrapped: no stamp may look current */
		memset(l->stamp, 0, gr->npos * gr->dirs * sizeof(*l->stamp));
		l->gen = 1;
	}
	for (a = 0; a < np; a++) {
		size_t j = l->idx[a];

		for (t = -TURN_STEPS; t <= TURN_STEPS; t++) {
			size_t h = (size_t)(((long)l->dir_of[j] + t + (long)gr->dirs) %
					    (long)gr->dirs);

			l->uat[a * turns + (size_t)(t + TURN_STEPS)] =
				grid_slot(l, (uint32_t)(l->pos_of[j] * gr->dirs + h), &nu);
		}
	}
	w.l = l;
	w.q = &q;
	lm__parallel_for(nu, 256, l->slots, grid_rank_range, &w);
	for (a = 0; a < np; a++) {
		size_t j = l->idx[a], best_h = l->dir_of[j];
		double best = -INFINITY;

		for (t = 0; t < (long)turns; t++) {
			uint32_t u = l->uat[a * turns + (size_t)t];

			if ((double)l->uval[u] > best) {
				best = (double)l->uval[u];
				best_h = l->ukey[u] % gr->dirs;
			}
		}
		l->ppose[a] = lm__grid_pose(gr, l->pos_of[j], best_h);
		/* Ties (rare) keep the eigenspace's order. */
		l->ranked[a].key = -best;
		l->ranked[a].pos = a;
	}
	qsort(l->ranked, np, sizeof(*l->ranked), lm__pca_hit_up);
	for (a = 0; a < np; a++)
		l->order[a] = l->ranked[a].pos;
}

/* Verified: the sweep's best poses appended to the np proposals. */
static int add_sweep(lm_pca_locator *l, size_t *np, const float *ranges, const float *q)
{
	const lm_pca *p = l->pca;
	lm__grid_query full, thin;
	size_t a, stride = SWEEP_STRIDE < p->m ? SWEEP_STRIDE : 1;
	long got;

	if (l->sweep == 0)
		return 0;
	lm__grid_query_init(&full, &p->geom, ranges, l->grid_tol_m, l->o.ray_penalty);
	lm__grid_query_thin(&thin, &full, SWEEP_RAYS, p->geom.max_range);
	got = lm__grid_sweep(l->idx + *np, l->sweep, &l->grid, &l->field, &thin, l->pos_of,
			     l->dir_of, p->m, stride, l->slots);
	if (got < 0)
		return (int)got;
	for (a = *np; a < *np + (size_t)got; a++) {
		l->d2[a] = lm__pca_distance2(p, q, l->idx[a]);
		l->order[a] = a;
	}
	*np += (size_t)got;
	return 0;
}

/* Exhaustive: every pose of the grid scored from the table; each
 * position offers its best two headings more than distinct_deg apart,
 * the best `exhaustive_keep` of those become the candidates. */
typedef struct exh {
	lm_pca_locator *l;
	const lm__grid_query *q;
	size_t hstep, heads;
	double *best;  /* npos × 2 */
	uint32_t *head; /* npos × 2 */
} exh;

static void exh_range(void *ctx, size_t begin, size_t end)
{
	exh *w = ctx;
	lm_pca_locator *l = w->l;
	const lm__grid *gr = &l->grid;
	double sep = LM_DEG2RAD(l->o.distinct_deg) / gr->step;
	size_t p, h;

	for (p = begin; p < end; p++) {
		double b0 = -INFINITY, b1 = -INFINITY;
		size_t h0 = 0, h1 = 0;

		for (h = 0; h < w->heads; h++) {
			size_t dir = h * w->hstep;
			double f = lm__grid_fit(gr, &l->field, w->q, p, dir), d;

			if (f > b0) {
				d = fabs((double)dir - (double)h0);
				if (fmin(d, (double)gr->dirs - d) > sep) {
					b1 = b0;
					h1 = h0;
				}
				b0 = f;
				h0 = dir;
			} else if (f > b1) {
				d = fabs((double)dir - (double)h0);
				if (fmin(d, (double)gr->dirs - d) > sep) {
					b1 = f;
					h1 = dir;
				}
			}
		}
		w->best[2 * p] = b0;
		w->best[2 * p + 1] = b1;
		w->head[2 * p] = (uint32_t)h0;
		w->head[2 * p + 1] = (uint32_t)h1;
	}
}

static int exhaustive_candidates(lm_pca_locator *l, const float *ranges, size_t *nc)
{
	const lm__grid *gr = &l->grid;
	size_t n = 2 * gr->npos, keep = l->o.exhaustive_keep, i;
	lm__pca_hit *all = malloc(n * sizeof(*all));
	lm__grid_query q;
	exh w;

	w.best = malloc(n * sizeof(*w.best));
	w.head = malloc(n * sizeof(*w.head));
	if (!all || !w.best || !w.head) {
		free(all);
		free(w.best);
		free(w.head);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	lm__grid_query_init(&q, &l->pca->geom, ranges, l->grid_tol_m, l->o.ray_penalty);
	w.l = l;
	w.q = &q;
	w.hstep = (size_t)floor(LM_DEG2RAD(l->o.exhaustive_step_deg) / gr->step + 0.5);
	if (w.hstep < 1)
		w.hstep = 1;
	w.heads = gr->dirs / w.hstep;
	lm__parallel_for(gr->npos, 64, l->slots, exh_range, &w);
	for (i = 0; i < n; i++) {
		all[i].key = -w.best[i];
		all[i].pos = i;
	}
	qsort(all, n, sizeof(*all), lm__pca_hit_up);
	if (keep > n)
		keep = n;
	for (i = 0; i < keep && isfinite(all[i].key); i++) {
		size_t at = all[i].pos;

		l->cpose[i] = lm__grid_pose(gr, at / 2, w.head[at]);
		l->cdist[i] = -1.0;
		l->cidx[i] = 0;
	}
	*nc = i;
	free(all);
	free(w.best);
	free(w.head);
	return 0;
}

/* ------------------------------------------------------ candidates */

static int same_place(const lm_pose *a, const lm_pose *b, double m, double deg)
{
	return hypot(a->x - b->x, a->y - b->y) <= m + 1e-9 &&
	       fabs(lm_angle_wrap(a->theta - b->theta)) <= LM_DEG2RAD(deg) + 1e-9;
}

/* Distinct places: farther than m or turned more than deg. */
static int distinct(const lm_pose *a, const lm_pose *b, double m, double deg)
{
	return !same_place(a, b, m, deg);
}

/* Add to the n candidates up to `want` in all, distinct, from the
 * proposals at positions [from, to) of the np re-ranked ones. */
static size_t pick_candidates(lm_pca_locator *l, size_t n, size_t np, size_t from,
			      size_t to, size_t want)
{
	size_t a, b;

	for (a = 0; a < np && n < want; a++) {
		size_t at = l->order[a];
		const lm_pose *g = &l->ppose[at];

		if (at < from || at >= to)
			continue;
		for (b = 0; b < n; b++)
			if (same_place(g, &l->cpose[b], l->o.dedup_m, l->o.dedup_deg))
				break;
		if (b == n) {
			l->cpose[n] = *g;
			l->cdist[n] = sqrt(l->d2[at]);
			l->cidx[n] = l->idx[at];
			n++;
		}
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

/* The fit of the live scan at `at` (a fan cast there). */
static double fit_at(const lm_pca_locator *l, const lm_pose *at)
{
	const lm_scanset_info *g = &l->pca->geom;
	float expected[LM_SCAN_MAX_RAYS];

	if (lm_raycast_fans(l->rc, at, 1, g->rays, g->start_angle, g->step, g->max_range,
			    expected) < 0)
		return 0.0;
	return lm__field_fit(&l->field, g, l->live_ranges, expected, at,
			     l->o.ray_tolerance_m, l->o.ray_penalty);
}

/* Align the live scan to the world seen from `at`: the candidate's pose
 * corrected by the alignment, and its score (0 when it fails). */
static double align_at(const lm_pca_locator *l, lm_aligner *a, const lm_pose *at,
		       const float *sim, lm_pose *out, double *aligned)
{
	const lm_scanset_info *g = &l->pca->geom;
	float own[LM_SCAN_MAX_RAYS];
	lm_align_result res;
	lm_scan *ref;
	double s;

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
	if (aligned)
		*aligned = res.score;
	s = (l->o.field_weight > 0.0 ? l->o.field_weight * fit_at(l, out) : 0.0) +
	    (1.0 - l->o.field_weight) * res.score;
	/* Clamped above 0, where a failed alignment stays. */
	return s > 1e-9 ? (s < 1.0 ? s : 1.0) : 1e-9;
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

	for (c = begin; c < end; c++)
		l->score1[c] = align_at(l, a, &l->cpose[c], l->sims + c * l->pca->n,
					&l->pose1[c], NULL);
}

static void stage2(void *ctx, size_t begin, size_t end)
{
	work *w = ctx;
	lm_pca_locator *l = w->l;
	lm_aligner *a = l->fine[begin / w->chunk];
	size_t c;

	for (c = begin; c < end; c++)
		l->score2[c] = align_at(l, a, &l->start2[c], NULL, &l->pose2[c], NULL);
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

static lm_pca_candidate result(const lm_pca_locator *l, size_t c, lm_pose pose,
			       double score)
{
	lm_pca_candidate cd;

	cd.pose = pose;
	cd.pose.theta = lm_angle_wrap(pose.theta);
	cd.distance = l->cdist[c];
	cd.score = score;
	cd.index = l->cidx[c];
	return cd;
}

/* The score at a pose moved after its alignment: the fit there, with
 * the alignment's share of `aligned` (its whole score) kept. */
static double rescore(const lm_pca_locator *l, const lm_pose *at, double score,
		      double aligned)
{
	double fw = l->o.field_weight, s;

	if (fw <= 0.0)
		return score;
	s = fw * fit_at(l, at) + (1.0 - fw) * aligned;
	return s > 1e-9 ? (s < 1.0 ? s : 1.0) : 1e-9;
}

/* Climb the likelihood field from `pose`, shrinking the steps. The
 * alignment with a scan simulated in the map is pulled towards the near
 * face of a real map's thick walls (the simulated rays stop there, the
 * real ones end inside); the field, zero all across a wall, is not. */
static lm_pose climb(const lm_pca_locator *l, lm_pose pose)
{
	const lm_scanset_info *g = &l->pca->geom;
	double best = lm__field_like(&l->field, g, l->live_ranges, &pose, CLIMB_SIGMA_M);
	double step = CLIMB_STEP_M, turn = LM_DEG2RAD(CLIMB_STEP_DEG);
	int round, k, moved;

	for (round = 0; round < CLIMB_ROUNDS; round++) {
		do {
			moved = 0;
			for (k = 0; k < 6; k++) {
				lm_pose t = pose;
				double f;

				if (k < 2)
					t.x += k ? -step : step;
				else if (k < 4)
					t.y += k == 3 ? -step : step;
				else
					t.theta += k == 5 ? -turn : turn;
				f = lm__field_like(&l->field, g, l->live_ranges, &t, CLIMB_SIGMA_M);
				if (f > best + 1e-12) {
					best = f;
					pose = t;
					moved = 1;
				}
			}
		} while (moved);
		step *= 0.5;
		turn *= 0.5;
	}
	return pose;
}

/* Align the refined place e of by2 once more from the world seen at its
 * refined pose, which is nearly the live scan's view. */
static void polish(lm_pca_locator *l, size_t e)
{
	size_t c = l->by2[e].pos;
	lm_pose better;
	double sc, al = 0.0;

	sc = align_at(l, l->fine[0], &l->pose2[c], NULL, &better, &al);
	if (sc > 1e-9) {
		lm_pose up = climb(l, better);
		double su = rescore(l, &up, sc, al);

		/* Kept where the whole score agrees. */
		if (su > sc) {
			better = up;
			sc = su;
		}
		l->pose2[c] = better;
		l->score2[c] = sc;
		l->by2[e].key = sc;
	}
	l->polished[c] = 1;
}

/* The first entry of by2[0..s) distinct from the leader, or s. */
static size_t runner_up(const lm_pca_locator *l, size_t s)
{
	size_t e;

	for (e = 1; e < s; e++)
		if (distinct(&l->pose2[l->by2[e].pos], &l->pose2[l->by2[0].pos],
			     l->o.distinct_m, l->o.distinct_deg))
			return e;
	return s;
}

/* Check the nc candidates in l->cpose; l->all receives them by score
 * (the same place once). Returns how many. */
static int verify(lm_pca_locator *l, const float *ranges, size_t nc)
{
	const lm_pca *p = l->pca;
	const lm_scanset_info *g = &p->geom;
	size_t c, s, e, n = 0, b;
	lm_scan *live;
	int rc;

	if ((rc = lm_raycast_fans(l->rc, l->cpose, nc, g->rays, g->start_angle, g->step,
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
	/* Refine the best `refined` distinct places, so that the runner-up
	 * is measured as carefully as the leader. */
	for (c = 0, s = 0; c < nc && s < l->o.refined; c++) {
		size_t i = l->by1[c].pos;

		for (b = 0; b < s; b++)
			if (!distinct(&l->pose1[i], &l->start2[b], l->o.distinct_m,
				      l->o.distinct_deg))
				break;
		if (b == s) {
			l->start2[s] = l->pose1[i];
			l->from2[s++] = i;
		}
	}
	/* ...and the grid's first few from where the grid put them, unless
	 * their alignment already is among those (the room is the
	 * candidates': refined <= candidates, and LEAD_REFINED more). */
	for (c = 0; c < nc && c < LEAD_REFINED && s < l->cap; c++) {
		for (b = 0; b < s; b++)
			if (l->from2[b] == c)
				break;
		if (b == s) {
			l->start2[s] = l->cpose[c];
			l->from2[s++] = c;
		}
	}
	run_parallel(l, s, stage2);
	for (c = 0; c < s; c++) {
		l->by2[c].key = l->score2[c];
		l->by2[c].pos = c;
	}
	qsort(l->by2, s, sizeof(*l->by2), key_down);
	/* Polish the leader and its distinct runner-up, until both are
	 * (a polished score may fall below another's). */
	memset(l->polished, 0, s);
	while (s > 0) {
		if (!l->polished[l->by2[0].pos])
			polish(l, 0);
		else if ((e = runner_up(l, s)) < s && !l->polished[l->by2[e].pos])
			polish(l, e);
		else
			break;
		qsort(l->by2, s, sizeof(*l->by2), key_down);
	}
	lm_scan_free(live);
	l->live = NULL;
	/* All by score: the refined ones by their final score, the others
	 * by the coarse one. */
	{
		lm__pca_hit *tmp = l->by1;
		unsigned char *done = l->polished; /* reused: candidate refined */

		memset(done, 0, nc);
		for (c = 0; c < s; c++) {
			size_t i = l->from2[c];

			l->all[c] = result(l, i, l->pose2[c], l->score2[c]);
		}
		for (c = 0; c < s; c++)
			done[l->from2[c]] = 1;
		n = s;
		for (c = 0; c < nc; c++) {
			size_t i = tmp[c].pos;

			if (!done[i])
				l->all[n++] = result(l, i, l->pose1[i], l->score1[i]);
		}
	}
	for (c = 0; c < n; c++) {
		l->by2[c].key = l->all[c].score;
		l->by2[c].pos = c;
	}
	qsort(l->by2, n, sizeof(*l->by2), key_down);
	{
		lm_pca_candidate *sorted = malloc(n * sizeof(*sorted));
		size_t k = 0;

		if (!sorted)
			return lm_error_set(LM_ENOMEM, "out of memory");
		for (c = 0; c < n; c++) {
			const lm_pca_candidate *cd = &l->all[l->by2[c].pos];

			for (b = 0; b < k; b++)
				if (same_place(&sorted[b].pose, &cd->pose, l->o.dedup_m,
					       l->o.dedup_deg))
					break;
			if (b == k)
				sorted[k++] = *cd;
		}
		memcpy(l->all, sorted, k * sizeof(*sorted));
		free(sorted);
		n = k;
	}
	return (int)n;
}

int lm_pca_locate_at(lm_pca_locator *l, lm_pca_candidate *out,
		     const float *ranges, const lm_pose *guess)
{
	lm_pose first, last;
	lm_scan *live;
	double s1, s2, al = 0.0;
	int rc;

	if (!l || !out || !ranges || !guess || !l->rc)
		return lm_error_set(LM_EINVAL, "locate at: no locator with a world, output, ranges or pose");
	if ((rc = polar_scan(&live, &l->pca->geom, ranges)) < 0)
		return rc;
	l->live = live;
	l->live_ranges = ranges;
	s1 = align_at(l, l->fine[0], guess, NULL, &first, NULL);
	s2 = s1 > 1e-9 ? align_at(l, l->fine[0], &first, NULL, &last, &al) : 0.0;
	if (s2 > 1e-9) {
		lm_pose up = climb(l, last);
		double su = rescore(l, &up, s2, al);

		if (su > s2) {
			last = up;
			s2 = su;
		}
	}
	lm_scan_free(live);
	l->live = NULL;
	if (!(s1 > 1e-9))
		return lm_error_set(LM_ENOTFOUND, "the scan does not align at that pose");
	out->pose = s2 > 1e-9 ? last : first;
	out->pose.theta = lm_angle_wrap(out->pose.theta);
	out->score = s2 > 1e-9 ? s2 : s1;
	out->distance = -1.0;
	out->index = 0;
	return 0;
}

/* Localize into l->all; returns the count. */
static int locate(lm_pca_locator *l, const float *ranges)
{
	const lm_pca *p = l->pca;
	float x0[LM_SCAN_MAX_RAYS], x[LM_SCAN_MAX_RAYS], q[LM_SCAN_MAX_RAYS];
	size_t np, np_pca, a, want, nc = 0;
	int got, rc;

	if (l->o.method == LM_PCA_EXHAUSTIVE) {
		if ((rc = exhaustive_candidates(l, ranges, &nc)) < 0)
			return rc;
		if (nc == 0)
			return lm_error_set(LM_ENOTFOUND, "no pose of the grid fits the scan");
		return verify(l, ranges, nc);
	}
	lm_pca_clamp(p, x0, ranges);
	if (l->o.occlusion_m > 0.0)
		fill_occluded(l, x, x0, q);
	else
		memcpy(x, x0, p->n * sizeof(*x));
	lm_pca_project(p, q, x);
	want = l->o.proposals < p->m ? l->o.proposals : p->m;
	got = lm__pca_nearest(p, l->lead.f ? &l->lead : NULL, q, want, l->idx, l->d2, l->dots,
			      l->slots);
	if (got < 0)
		return got;
	np = np_pca = (size_t)got;
	if (l->o.method == LM_PCA_VERIFIED && l->has_grid) {
		/* The grid's re-ranking orders them anew. */
		for (a = 0; a < np; a++)
			l->order[a] = a;
		if ((rc = add_sweep(l, &np, ranges, q)) < 0)
			return rc;
	} else {
		rerank(l, np, x0);
	}
	for (a = 0; a < np; a++)
		l->ppose[a] = p->poses[l->idx[a]];
	if (l->o.method == LM_PCA_VERIFIED) {
		if (l->has_grid)
			grid_rerank(l, np, ranges);
		/* The eigenspace's candidates first, then the sweep's best
		 * others: the sweep adds places, it does not crowd out the
		 * eigenspace's (in a world of repeated rooms the field alone
		 * likes many). */
		nc = pick_candidates(l, 0, np, 0, np_pca, l->o.candidates);
		nc = pick_candidates(l, nc, np, np_pca, np, nc + l->sweep_candidates);
		return verify(l, ranges, nc);
	}
	for (a = 0; a < np && a < l->cap; a++) {
		size_t at = l->order[a];

		l->all[a].pose = p->poses[l->idx[at]];
		l->all[a].distance = sqrt(l->d2[at]);
		l->all[a].score = -1.0;
		l->all[a].index = l->idx[at];
	}
	return (int)a;
}

int lm_pca_locate(lm_pca_locator *l, lm_pca_candidate *out, size_t k,
		  const float *ranges)
{
	int n;

	if (!l || !out || !ranges || k < 1)
		return lm_error_set(LM_EINVAL, "locate: no locator, output or ranges, or k = 0");
	if (l->o.method == LM_PCA_PLAIN && k > l->cap) {
		/* The plain method may return more than the candidates. */
		lm_pca_candidate *more = realloc(l->all, k * sizeof(*more));

		if (!more)
			return lm_error_set(LM_ENOMEM, "out of memory");
		l->all = more;
		l->cap = k;
	}
	if ((n = locate(l, ranges)) < 0)
		return n;
	if ((size_t)n > k)
		n = (int)k;
	memcpy(out, l->all, (size_t)n * sizeof(*out));
	return n;
}

int lm_pca_locate_places(lm_pca_locator *l, lm_pca_locate_result *out,
			 const float *ranges)
{
	lm_pca_locate_result r;
	size_t c, b;
	int n;

	if (!l || !out || !ranges)
		return lm_error_set(LM_EINVAL, "locate: no locator, output or ranges");
	if ((n = locate(l, ranges)) < 0)
		return n;
	memset(&r, 0, sizeof(r));
	for (c = 0; c < (size_t)n && r.count < LM_PCA_PLACES_MAX; c++) {
		for (b = 0; b < r.count; b++)
			if (!distinct(&l->all[c].pose, &r.places[b].pose, l->o.distinct_m,
				      l->o.distinct_deg))
				break;
		if (b == r.count)
			r.places[r.count++] = l->all[c];
	}
	if (r.count > 1 && l->o.method != LM_PCA_PLAIN) {
		r.margin = r.places[0].score - r.places[1].score;
		r.ambiguous = r.margin <= l->o.ambiguity_margin;
	} else {
		r.margin = 1.0;
	}
	*out = r;
	return 0;
}
