/* The multi-hypothesis tracker (lasmap/tracker.h, docs/tracker.md). */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/tracker.h"
#include "track-model.h"

/* PCA proposals looked at per query, before places are told apart. */
#define PCA_LOOK 64
/* The PCA's grid poses are a grid step and a degree or two off: the
 * local search starts with steps of this size. */
#define SEED_STEP_M 0.2
#define SEED_STEP_DEG 3.0
#define SEED_SIGMA_M 0.5
#define SEED_SIGMA_DEG 10.0
/* One place, for the state's share: the tolerance a user judges by. */
#define PLACE_M 0.5
#define PLACE_DEG 10.0

typedef struct hyp {
	lm_pose pose;
	double logw;
	double score; /* this scan's mean log-likelihood */
	double fit;
	double gain;  /* this scan's log-weight change */
	size_t age;
} hyp;

struct lm_tracker {
	const lm_pca *pca;
	lm_tracker_options o;
	lm_pca_locator *loc;
	lm__track_model model;
	lm__track_beams beams;
	hyp *h, *next;
	size_t nh;
	lm_pca_candidate *cand;
	float *ranges;
	size_t scans, drops;
	lm_tracker_state state;
};

const char *lm_tracker_state_name(lm_tracker_state s)
{
	switch (s) {
	case LM_TRACKER_LOST: return "lost";
	case LM_TRACKER_AMBIGUOUS: return "ambiguous";
	case LM_TRACKER_LOCALIZED: return "localized";
	}
	return "unknown";
}

static int positive(double v)
{
	return v > 0.0 && isfinite(v);
}

static int check_options(const lm_tracker_options *o)
{
	if (o->version != LM_TRACKER_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "tracker options version %u, expected %u",
				    o->version, LM_TRACKER_OPTIONS_VERSION);
	if (o->hypotheses < 1 || o->hypotheses > 4096 || o->seeds < 1 ||
	    o->seeds > PCA_LOOK || o->keep_seeds > o->seeds || o->seed_every < 1 ||
	    o->proposals < PCA_LOOK || o->proposals > 65536 || o->beams < 1 ||
	    o->drop_scans < 1)
		return lm_error_set(LM_EINVAL,
				    "tracker: hypotheses 1..4096, seeds 1..%d, keep_seeds <= seeds, "
				    "seed_every, beams and drop_scans >= 1, proposals %d..65536",
				    PCA_LOOK, PCA_LOOK);
	if (!positive(o->max_range_m) || !positive(o->sigma_m) || !positive(o->evidence) ||
	    !(o->floor > 0.0 && o->floor <= 1.0) || !(o->through_m >= 0.0) ||
	    !isfinite(o->through_m) ||
	    !(o->through_likelihood > 0.0 && o->through_likelihood <= 1.0))
		return lm_error_set(LM_EINVAL,
				    "tracker: ranges, sigma and evidence must be > 0, the floor and "
				    "the contradicted likelihood in (0, 1], through_m >= 0");
	if (!(o->odom_m > 0.0) || !(o->odom_deg > 0.0) || !(o->odom_trans >= 0.0) ||
	    !(o->odom_rot >= 0.0) || !(o->odom_deg_per_m >= 0.0) || !isfinite(o->odom_m + o->odom_deg +
	    o->odom_trans + o->odom_rot + o->odom_deg_per_m))
		return lm_error_set(LM_EINVAL,
				    "tracker: the odometry noise's fixed parts must be > 0, the others >= 0");
	if (!(o->entry >= 0.0) || !(o->entry_lost >= 0.0) || !positive(o->prune) ||
	    !positive(o->max_drop) ||
	    !isfinite(o->entry + o->entry_lost))
		return lm_error_set(LM_EINVAL, "tracker: entry margins >= 0, prune > 0");
	if (!(o->localized_share > 0.0 && o->localized_share <= 1.0) ||
	    !(o->lost_fit >= 0.0 && o->lost_fit <= 1.0) ||
	    !(o->drop_fit >= 0.0 && o->drop_fit <= 1.0))
		return lm_error_set(LM_EINVAL, "tracker: shares and fits must be in [0, 1]");
	if (!(o->merge_m >= 0.0) || !(o->merge_deg >= 0.0) || !isfinite(o->merge_m + o->merge_deg))
		return lm_error_set(LM_EINVAL, "tracker: merge radii must be >= 0");
	return 0;
}

void lm_tracker_free(lm_tracker *t)
{
	if (!t)
		return;
	lm_pca_locator_free(t->loc);
	lm__track_model_free(&t->model);
	free(t->h);
	free(t->next);
	free(t->cand);
	free(t->ranges);
	free(t);
}

int lm_tracker_new(lm_tracker **out, const lm_pca *pca, const lm_world *world,
		   const lm_tracker_options *options)
{
	lm_tracker_options d = LM_TRACKER_OPTIONS_INIT;
	lm_pca_locate_options lo = LM_PCA_LOCATE_OPTIONS_INIT;
	lm__track_params mp;
	lm_tracker *t;
	size_t cap;
	int rc;

	if (!out || !pca || !world)
		return lm_error_set(LM_EINVAL, "tracker: no output, PCA or world");
	if (!options)
		options = &d;
	if ((rc = check_options(options)) < 0)
		return rc;
	if (options->check_world) {
		uint32_t want, have = lm_pca_world_checksum(world);

		if (lm_pca_world(pca, NULL, &want) == 0 && want != have)
			return lm_error_set(LM_EMISMATCH,
					    "the world's grid checksum %08x is not the %08x the PCA records",
					    (unsigned)have, (unsigned)want);
	}
	t = calloc(1, sizeof(*t));
	if (!t)
		return lm_error_set(LM_ENOMEM, "out of memory");
	t->pca = pca;
	t->o = *options;
	cap = t->o.hypotheses + t->o.seeds;
	t->h = malloc(cap * sizeof(*t->h));
	t->next = malloc(cap * sizeof(*t->next));
	t->cand = malloc(PCA_LOOK * sizeof(*t->cand));
	t->ranges = malloc(lm_pca_dim(pca) * sizeof(*t->ranges));
	if (!t->h || !t->next || !t->cand || !t->ranges) {
		lm_tracker_free(t);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	/* The plain method's proposals: the tracker verifies them itself,
	 * with the odometry's help, at a fraction of the cost. */
	lo.method = LM_PCA_PLAIN;
	lo.proposals = t->o.proposals;
	lo.threads = 1;
	if ((rc = lm_pca_locator_new(&t->loc, pca, NULL, &lo)) < 0) {
		lm_tracker_free(t);
		return rc;
	}
	mp.sigma_m = t->o.sigma_m;
	mp.floor = t->o.floor;
	mp.through_m = t->o.through_m;
	mp.through_likelihood = t->o.through_likelihood;
	if ((rc = lm__track_model_init(&t->model, world, &mp)) < 0) {
		lm_tracker_free(t);
		return rc;
	}
	t->state = LM_TRACKER_LOST;
	*out = t;
	return 0;
}

void lm_tracker_reset(lm_tracker *t)
{
	if (!t)
		return;
	t->nh = 0;
	t->scans = 0;
	t->drops = 0;
	t->state = LM_TRACKER_LOST;
}

static int same_place(const lm_pose *a, const lm_pose *b, double m, double deg)
{
	return hypot(a->x - b->x, a->y - b->y) <= m &&
	       fabs(lm_angle_wrap(a->theta - b->theta)) <= LM_DEG2RAD(deg);
}

/* Move a hypothesis by the odometry step, align it and score it. */
static void advance(lm_tracker *t, hyp *h, const lm_pose *step)
{
	const lm_tracker_options *o = &t->o;
	double dist = hypot(step->x, step->y), rot = fabs(lm_angle_wrap(step->theta));
	lm__track_prior pr;

	pr.at = lm_pose_compose(&h->pose, step);
	pr.sigma_m = o->odom_m + o->odom_trans * dist;
	pr.sigma_rad = LM_DEG2RAD(o->odom_deg + o->odom_deg_per_m * dist) + o->odom_rot * rot;
	h->pose = lm__track_align(&t->model, &t->beams, &pr, o->evidence);
	h->score = lm__track_score(&t->model, &t->beams, &h->pose, &h->fit);
	h->gain = o->evidence * h->score - lm__track_prior_cost(&pr, &h->pose);
	h->age++;
}

/* A hypothesis from a PCA candidate, aligned from the grid pose. */
static hyp seed(lm_tracker *t, const lm_pose *at)
{
	lm__track_prior pr = { *at, SEED_SIGMA_M, LM_DEG2RAD(SEED_SIGMA_DEG) };
	hyp h;

	h.pose = lm__track_refine(&t->model, &t->beams, at, &pr, t->o.evidence, SEED_STEP_M,
				  LM_DEG2RAD(SEED_STEP_DEG));
	h.score = lm__track_score(&t->model, &t->beams, &h.pose, &h.fit);
	h.logw = 0.0;
	h.age = 0;
	return h;
}

static int by_weight(const void *a, const void *b)
{
	double x = ((const hyp *)a)->logw, y = ((const hyp *)b)->logw;

	return x > y ? -1 : x < y;
}

static double log_add(double a, double b)
{
	return a > b ? a + log1p(exp(b - a)) : b + log1p(exp(a - b));
}

/* Add up to n PCA seeds, `entry` below the leader (adjusted by how much
 * better they explain this scan than the leader). */
static int add_seeds(lm_tracker *t, size_t n, double entry)
{
	double lead_w = -INFINITY, lead_s = 0.0;
	size_t i, j, added = 0;
	int got;

	for (i = 0; i < t->nh; i++)
		if (t->h[i].logw > lead_w) {
			lead_w = t->h[i].logw;
			lead_s = t->h[i].score;
		}
	got = lm_pca_locate(t->loc, t->cand, PCA_LOOK, t->ranges);
	if (got < 0)
		return got;
	for (i = 0; i < (size_t)got && added < n; i++) {
		const lm_pose *p = &t->cand[i].pose;
		int taken = 0;
		hyp h;

		/* One seed per place, none where a hypothesis already is. */
		for (j = 0; j < t->nh && !taken; j++)
			taken = same_place(p, &t->h[j].pose, PLACE_M, PLACE_DEG);
		for (j = 0; j < i && !taken; j++)
			taken = same_place(p, &t->cand[j].pose, PLACE_M, PLACE_DEG);
		if (taken)
			continue;
		h = seed(t, p);
		if (isfinite(lead_w)) {
			/* No more than max_drop over the leader from one
			 * scan, as between the others. */
			double gain = t->o.evidence * (h.score - lead_s);

			h.logw = lead_w - entry + (gain < t->o.max_drop ? gain : t->o.max_drop);
		} else
			h.logw = t->o.evidence * h.score;
		t->next[added++] = h;
	}
	memcpy(t->h + t->nh, t->next, added * sizeof(*t->h));
	t->nh += added;
	return 0;
}

/* Merge hypotheses at the same place, keep the best, normalise. */
static void prune(lm_tracker *t)
{
	size_t i, j, kept = 0;
	double top;

	qsort(t->h, t->nh, sizeof(*t->h), by_weight);
	for (i = 0; i < t->nh; i++) {
		hyp *h = &t->h[i];
		int merged = 0;

		if (!isfinite(h->logw))
			continue;
		for (j = 0; j < kept && !merged; j++)
			if (same_place(&h->pose, &t->next[j].pose, t->o.merge_m, t->o.merge_deg)) {
				t->next[j].logw = log_add(t->next[j].logw, h->logw);
				if (h->age > t->next[j].age)
					t->next[j].age = h->age;
				merged = 1;
			}
		if (merged)
			continue;
		if (kept == t->o.hypotheses ||
		    (kept && h->logw < t->next[0].logw - t->o.prune))
			break;
		t->next[kept++] = *h;
	}
	top = kept ? t->next[0].logw : 0.0;
	for (i = 0; i < kept; i++)
		t->next[i].logw -= top;
	memcpy(t->h, t->next, kept * sizeof(*t->h));
	t->nh = kept;
}

static void judge(lm_tracker *t, lm_tracker_estimate *out)
{
	double all = 0.0, here = 0.0;
	const hyp *lead = &t->h[0];
	size_t i;

	memset(out, 0, sizeof(*out));
	out->hypotheses = t->nh;
	if (t->nh == 0) {
		t->state = LM_TRACKER_LOST;
		out->state = t->state;
		return;
	}
	for (i = 0; i < t->nh; i++) {
		double w = exp(t->h[i].logw);

		all += w;
		if (same_place(&t->h[i].pose, &lead->pose, PLACE_M, PLACE_DEG))
			here += w;
	}
	out->pose = lead->pose;
	out->share = here / all;
	out->fit = lead->fit;
	out->age = lead->age;
	if (lead->fit < t->o.lost_fit)
		t->state = LM_TRACKER_LOST;
	else if (out->share >= t->o.localized_share && lead->age >= t->o.min_age)
		t->state = LM_TRACKER_LOCALIZED;
	else
		t->state = LM_TRACKER_AMBIGUOUS;
	t->drops = lead->fit < t->o.drop_fit ? t->drops + 1 : 0;
	out->state = t->state;
}

int lm_tracker_add_ranges(lm_tracker *t, lm_tracker_estimate *out,
			  const float *ranges, const lm_pose *step)
{
	const lm_scanset_info *g;
	double best_gain;
	size_t i, n;
	int rc, searching;

	if (!t || !out || !ranges)
		return lm_error_set(LM_EINVAL, "tracker: no tracker, output or ranges");
	if (step && !isfinite(step->x + step->y + step->theta))
		return lm_error_set(LM_EINVAL, "tracker: the odometry step is not finite");
	g = lm_pca_geometry(t->pca);
	n = lm_pca_dim(t->pca);
	for (i = 0; i < n; i++)
		t->ranges[i] = ranges[i] > 0.0f && isfinite(ranges[i]) ? ranges[i] : INFINITY;
	lm__track_beams_pick(&t->beams, t->ranges, g, t->o.beams, t->o.max_range_m);
	if (!step)
		t->nh = 0;
	best_gain = -INFINITY;
	for (i = 0; i < t->nh; i++) {
		advance(t, &t->h[i], step);
		if (t->h[i].gain > best_gain)
			best_gain = t->h[i].gain;
	}
	/* One scan (people around the robot, a glass door) can be worse
	 * for the right place than for a wrong one: it costs at most
	 * max_drop, so that a place followed for long survives it. */
	for (i = 0; i < t->nh; i++)
		t->h[i].logw += t->h[i].gain > best_gain - t->o.max_drop
				? t->h[i].gain : best_gain - t->o.max_drop;
	searching = t->nh == 0 || t->state != LM_TRACKER_LOCALIZED ||
		    t->drops >= t->o.drop_scans;
	if (searching)
		rc = add_seeds(t, t->o.seeds, t->o.entry_lost);
	else if (t->o.keep_seeds && t->scans % t->o.seed_every == 0)
		rc = add_seeds(t, t->o.keep_seeds, t->o.entry);
	else
		rc = 0;
	if (rc < 0)
		return rc;
	prune(t);
	judge(t, out);
	t->scans++;
	return 0;
}

int lm_tracker_add(lm_tracker *t, lm_tracker_estimate *out, const lm_scan *scan,
		   const lm_pose *step)
{
	float r[LM_SCAN_MAX_RAYS];
	size_t i, n;
	int rc;

	if (!t || !out || !scan)
		return lm_error_set(LM_EINVAL, "tracker: no tracker, output or scan");
	/* The PCA's checks of the geometry; the readings themselves are
	 * kept whole (the PCA's view caps them). */
	if ((rc = lm_pca_scan_ranges(r, t->pca, scan)) < 0)
		return rc;
	n = lm_pca_dim(t->pca);
	for (i = 0; i < n; i++)
		r[i] = i < lm_scan_size(scan) && lm_scan_status(scan, i) == LM_RAY_VALID
		       ? (float)lm_scan_range(scan, i)
		       : INFINITY;
	return lm_tracker_add_ranges(t, out, r, step);
}
