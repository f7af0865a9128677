/* Incremental mapper: loop closing as the scans come. Each scan placed
 * becomes a node of a pose graph kept for the whole run, tied to the
 * previous one by its step; its loop candidates come from a grid hash
 * over the poses, within a radius that grows with the chain's drift since
 * the map last held it; the alignments against them run in the worker
 * (mapper-worker.c) and their answers become robust edges LOOP_LAG scans
 * later; the graph is solved, from where it is, when new edges came and
 * enough scans passed: the whole graph when it grew by a quarter since
 * it last was, else only the scans since the last solve, against the
 * map as solved (a building's loops make the whole graph's factor fill
 * in faster than the scans grow). */
#include "config.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "align-private.h"
#include "mapper-private.h"
#include "parallel.h"
#include "sym3.h"

void lm__loop_align_options(lm_align_options *out, const lm_align_options *chain)
{
	*out = *chain;
	out->window_m = LM__LOOP_WINDOW_M;
	out->window_deg = LM__LOOP_WINDOW_DEG;
	out->threads = 1; /* the worker is a core of its own */
	if (out->rotation_hypotheses > LM__LOOP_ROTATIONS)
		out->rotation_hypotheses = LM__LOOP_ROTATIONS;
	if (out->shift_hypotheses > LM__LOOP_SHIFTS)
		out->shift_hypotheses = LM__LOOP_SHIFTS;
}

int lm__loops_init(lm_mapper *m)
{
	lm_align_options loop;
	int threaded = m->o.loop_thread < 0 ? lm__online_cpus() > 1 : m->o.loop_thread;
	int rc;

	lm__loop_align_options(&loop, &m->o.align);
	lm__pindex_init(&m->index, m->o.loop_radius_m);
	if ((rc = lm__loop_queue_init(&m->queue, &loop, threaded)) < 0)
		return rc;
	m->queue_up = 1;
	return 0;
}

static void drop_pending(lm_mapper *m);
static void solver_stop(lm_mapper *m);

void lm__loops_free(lm_mapper *m)
{
	drop_pending(m);
	solver_stop(m);
	if (m->queue_up)
		lm__loop_queue_free(&m->queue);
	m->queue_up = 0;
	lm__pindex_free(&m->index);
	lm_graph_free(m->graph);
	m->graph = NULL;
	lm_graph_free(m->spare);
	m->spare = NULL;
	lm__graph_plan_free(m->plan);
	m->plan = NULL;
}

/* ------------------------------------------------------------ drift */

/* Inverse of a symmetric 3×3 matrix; a singular one is inverted on its
 * diagonal (a direction with no information at all gets a huge
 * variance, not a crash). */
static void invert3(double out[9], const double a[9])
{
	int k;

	if (lm__sym3_inverse(out, a) != 0.0)
		return;
	memset(out, 0, 9 * sizeof(*out));
	for (k = 0; k < 3; k++)
		out[4 * k] = a[4 * k] > 0.0 ? 1.0 / a[4 * k] : 1e6;
}

/* F P Fᵀ: a drift P carried through a composition whose Jacobian over
 * the pose is F. */
static void carried(double out[9], const double F[9], const double P[9])
{
	double t[9];
	int r, k, l;

	for (r = 0; r < 3; r++)
		for (k = 0; k < 3; k++) {
			double v = 0.0;

			for (l = 0; l < 3; l++)
				v += F[3 * r + l] * P[3 * l + k];
			t[3 * r + k] = v;
		}
	for (r = 0; r < 3; r++)
		for (k = 0; k < 3; k++) {
			double v = 0.0;

			for (l = 0; l < 3; l++)
				v += t[3 * r + l] * F[3 * k + l];
			out[3 * r + k] = v;
		}
}

/* cov[i] from cov[i-1] and step i: Σ = F Σ Fᵀ + G Q Gᵀ in the world
 * frame, F the composition's Jacobian over the previous pose, G its
 * Jacobian over the step, Q the step's covariance. */
static void propagate(lm_mapper *m, size_t i)
{
	const lm_pose *a = &m->traj[i - 1].pose, *b = &m->traj[i].pose;
	double c = cos(a->theta), s = sin(a->theta);
	double F[9] = { 1, 0, -(b->y - a->y), 0, 1, b->x - a->x, 0, 0, 1 };
	double G[9] = { c, -s, 0, s, c, 0, 0, 0, 1 };
	double Q[9], v[9], out[9];
	int r, k, l;

	invert3(Q, m->step_info[i]);
	carried(v, F, m->cov[i - 1]);
	for (r = 0; r < 3; r++)
		for (k = 0; k < 3; k++) {
			double w = 0.0;

			for (l = 0; l < 3; l++) {
				int p;

				for (p = 0; p < 3; p++)
					w += G[3 * r + l] * Q[3 * l + p] * G[3 * k + p];
			}
			out[3 * r + k] = v[3 * r + k] + w;
		}
	memcpy(m->cov[i], out, sizeof(out));
}

/* How far from scan i's pose to look: the loop radius and the drift's
 * largest standard deviation in position, LOOP_SIGMAS of it. */
static double search_radius(const lm_mapper *m, size_t i)
{
	const double *P = m->cov[i];
	double h = 0.5 * (P[0] - P[4]);
	double lmax = 0.5 * (P[0] + P[4]) + sqrt(h * h + P[1] * P[1]);
	double r = m->o.loop_radius_m + LM__LOOP_SIGMAS * sqrt(fmax(lmax, 0.0));

	return fmin(r, LM__LOOP_RADIUS_GROWTH * m->o.loop_radius_m);
}

/* The score a loop match needs: LOOP_SCORE, or less where even the
 * consecutive scans agree less. */
static double least_score(const lm_mapper *m)
{
	double least = LM__LOOP_SCORE;

	if (m->st.aligned)
		least = fmin(least, LM__LOOP_SCORE_REL * m->step_scores / (double)m->st.aligned);
	return least;
}

/* The largest standard deviation in position of a drift P. */
static double sigma_xy(const double P[9])
{
	double h = 0.5 * (P[0] - P[4]);
	double lmax = 0.5 * (P[0] + P[4]) + sqrt(h * h + P[1] * P[1]);

	return sqrt(fmax(lmax, 0.0));
}

/* Whether scan i's drift since the anchor is too large for least squares
 * from its predicted pose to reach a loop's true pose: its standard
 * deviation beyond LOOP_SEED_M or LOOP_SEED_DEG. */
static int drift_large(const lm_mapper *m, size_t i)
{
	const double *P = m->cov[i];

	return sigma_xy(P) > LM__LOOP_SEED_M ||
	       sqrt(fmax(P[8], 0.0)) > LM_DEG2RAD(LM__LOOP_SEED_DEG);
}

/* The drift between scan j and scan i along the chain, where both come
 * from one propagation (j at or after cov_from): cov[i] less cov[j]
 * carried to i, F cov[j] Fᵀ, F the composition's Jacobian over j's pose
 * (the steps' F multiply to this one). 0 when it cannot be told. */
int lm__loop_drift_between(double out[9], const lm_mapper *m, size_t j, size_t i)
{
	const lm_pose *a = &m->traj[j].pose, *b = &m->traj[i].pose;
	const double F[9] = { 1, 0, -(b->y - a->y), 0, 1, b->x - a->x, 0, 0, 1 };
	double v[9];
	int k;

	if (j < m->cov_from || j > i)
		return 0;
	carried(v, F, m->cov[j]);
	for (k = 0; k < 9; k++)
		out[k] = m->cov[i][k] - v[k];
	return 1;
}

/* Whether a whole search of scan j's place from scan i cannot decide:
 * the drift between them (since the anchor, when j is in the solved
 * map) beyond the largest search radius. */
static int search_hopeless(const lm_mapper *m, size_t i, size_t j)
{
	double R[9];
	const double *P = m->cov[i];

	if (j > m->anchor && lm__loop_drift_between(R, m, j, i))
		P = R;
	return sigma_xy(P) > LM__LOOP_RADIUS_GROWTH * m->o.loop_radius_m;
}

/* ------------------------------------------------------------ search */

/* A candidate for the search from ti: its view faces the same way,
 * within 120°, and then it goes to the choice. */
typedef struct facing_choice {
	const lm_pose *ti;
	const lm_stamped_pose *traj;
	lm__loop_chooser ch;
} facing_choice;

static int take_facing(void *ctx, size_t j)
{
	facing_choice *f = ctx;
	double turn = f->ti->theta - f->traj[j].pose.theta;

	/* lm_angle_wrap() returns a turn within (-π, π] as it is. */
	if (!(turn > -M_PI && turn <= M_PI))
		turn = lm_angle_wrap(turn);
	if (fabs(turn) > LM_DEG2RAD(120.0))
		return 1;
	return lm__loop_chooser_take(&f->ch, j);
}

/* Up to loop_tries older scans near scan i, each from a different visit
 * of the place (at least LOOP_GAP scans from the others chosen), the
 * oldest visits first and, within a visit, the nearest pose. Tying new
 * scans to the first visits rather than to the latest keeps the graph a
 * map with chains hanging on it: a place driven through a hundred times
 * otherwise ties every visit to the next, and the factorization's fill
 * grows with the square of the scans. The index hands the places' scans
 * oldest first, and the choice is made once the visits it needs have
 * gone by: a place visited a hundred times costs what its first visits
 * do. Returns how many, in chosen[]. */
static int candidates(lm_mapper *m, size_t i, const lm_pose *ti, size_t *chosen,
		      size_t *nchosen)
{
	facing_choice f = { ti, m->traj, { 0 } };
	int rc;

	lm__loop_chooser_start(&f.ch, chosen, m->o.loop_tries, ti, m->traj);
	if ((rc = lm__pindex_oldest(&m->index, ti->x, ti->y, search_radius(m, i),
				    i + 1 - LM__LOOP_GAP, take_facing, &f)) < 0)
		return rc;
	*nchosen = lm__loop_chooser_end(&f.ch);
	return 0;
}

void lm__loop_chooser_start(lm__loop_chooser *c, size_t *chosen, size_t tries,
			    const lm_pose *ti, const lm_stamped_pose *traj)
{
	memset(c, 0, sizeof(*c));
	c->chosen = chosen;
	c->tries = tries;
	c->ti = ti;
	c->traj = traj;
}

/* The visits come one after another in the order of the scans: the
 * oldest candidate at or past from (the last chosen's LOOP_GAP on)
 * opens a visit, the run of scans from it up to LOOP_GAP on, and the
 * first candidate past that closes it with its nearest pose chosen. */
int lm__loop_chooser_take(lm__loop_chooser *c, size_t j)
{
	const lm_pose *tj;
	double d;

	if (c->n == c->tries)
		return 0;
	if (c->open && j - c->first >= LM__LOOP_GAP) {
		c->chosen[c->n++] = c->best;
		c->from = c->best + LM__LOOP_GAP;
		c->open = 0;
		if (c->n == c->tries)
			return 0;
	}
	if (!c->open) {
		if (j < c->from)
			return 1;
		c->open = 1;
		c->first = j;
		c->best = (size_t)-1;
		c->bd = INFINITY;
	}
	tj = &c->traj[j].pose;
	d = hypot(c->ti->x - tj->x, c->ti->y - tj->y);
	/* Ties go to the older scan. */
	if (d < c->bd || (d == c->bd && j < c->best)) {
		c->bd = d;
		c->best = j;
	}
	return 1;
}

size_t lm__loop_chooser_end(lm__loop_chooser *c)
{
	if (c->open && c->n < c->tries)
		c->chosen[c->n++] = c->best;
	c->open = 0;
	return c->n;
}

/* Whether scan i is a keyframe: it moved LOOP_KEY_SHARE of the loop
 * radius or LOOP_KEY_DEG from the last scan searched. The scans between
 * see what those two saw; searching from each of them costs alignments
 * that find the same loops. */
static int moved_on(const lm_mapper *m, size_t i)
{
	const lm_pose *a = &m->traj[m->last_search].pose, *b = &m->traj[i].pose;

	return hypot(b->x - a->x, b->y - a->y) >= LM__LOOP_KEY_SHARE * m->o.loop_radius_m ||
	       fabs(lm_angle_wrap(b->theta - a->theta)) >= LM_DEG2RAD(LM__LOOP_KEY_DEG);
}

/* Where a strong loop edge made from scan i' ≥ i - LOOP_JOINED into the
 * visit of scan j puts scan i now: the edge's scan of that visit, the
 * edge, and the chain from i' to i. 1 when there is one. */
static int joined(const lm_mapper *m, size_t i, size_t j, lm_pose *out)
{
	size_t k, n = m->nrecent < LM__LOOP_RECENT ? m->nrecent : LM__LOOP_RECENT;

	for (k = 1; k <= n; k++) {
		const lm__loop_edge *e = &m->recent[(m->nrecent - k) % LM__LOOP_RECENT];
		lm_pose g, rel;

		if (e->i + LM__LOOP_JOINED < i)
			break; /* newest first: the rest are older still */
		if ((e->j > j ? e->j - j : j - e->j) >= LM__LOOP_GAP)
			continue;
		g = lm_pose_compose(&m->traj[e->j].pose, &e->z);
		rel = lm_pose_between(&m->traj[e->i].pose, &m->traj[i].pose);
		*out = lm_pose_compose(&g, &rel);
		return 1;
	}
	return 0;
}

/* Scan i's loop search: the views of the places near it, as a job. */
static int submit(lm_mapper *m, size_t i)
{
	size_t chosen[LM__LOOP_MAX_TRIES], nchosen, k;
	lm_pose raw = m->traj[i].pose;
	lm_pose fixed = lm__loop_predicted(m, i);
	lm__loop_job *job;
	int rc;

	if (i < LM__LOOP_GAP)
		return 0;
	if (m->loop_edges && m->newest_loop + LM__LOOP_HELD >= i &&
	    i - m->last_search < LM__LOOP_HELD_STRIDE)
		return 0;
	if (m->last_search && !moved_on(m, i))
		return 0;
	m->last_search = i;
	/* A run long enough to look for loops will solve the graph. */
	if (m->searches++ == 0)
		lm__loop_queue_open_cholmod(&m->queue);
	if ((rc = candidates(m, i, &fixed, chosen, &nchosen)) < 0)
		return rc;
	if (nchosen == 0)
		return 0;
	job = lm__loop_queue_tail(&m->queue);
	if (!job) /* cannot happen: jobs are applied LOOP_LAG scans on */
		return lm_error_set(LM_EINVAL, "the loop queue is full");
	job->i = i;
	job->ti = raw;
	job->solved = m->solves;
	job->least = least_score(m);
	job->info_least = m->infos_late ? INFINITY : job->least;
	job->search = drift_large(m, i);
	m->wide_searches += (size_t)job->search;
	job->scan = lm_map_scan(m->map, i);
	job->key = m->key[i];
	/* The chain's aligner made the scan's view in the step just taken:
	 * shared, the job's runs need not make it again. Without it (no
	 * memory, or a view the aligner cannot share) they make their own. */
	if (!m->no_lend && lm__aligner_share(&job->cur, m->al, job->key) == 0)
		m->lent++;
	for (k = 0; k < nchosen; k++) {
		size_t j = chosen[k], c;
		lm__loop_try *t = &job->t[job->ntries];

		/* The worker builds the view: the poses are copied now. */
		for (c = j >= LM__LOOP_SPAN ? j - LM__LOOP_SPAN : 0;
		     c <= j + LM__LOOP_SPAN && c + LM__LOOP_GAP <= i; c++) {
			t->src[t->nsrc] = lm_map_scan(m->map, c);
			t->src_pose[t->nsrc++] = m->traj[c].pose;
		}
		t->j = j;
		t->tj = m->traj[j].pose;
		/* A scan the last solve placed is in the map's frame; a newer
		 * one is in the chain's, as scan i is without the fix. */
		t->ti = j <= m->anchor ? fixed : raw;
		t->search = job->search;
		if (job->search && (joined(m, i, j, &t->ti) || search_hopeless(m, i, j)))
			t->search = 0;
		job->ntries++;
	}
	lm__loop_queue_push(&m->queue);
	return 0;
}

lm_pose lm__loop_predicted(const lm_mapper *m, size_t i)
{
	return m->fixed ? lm_pose_compose(&m->fix, &m->traj[i].pose) : m->traj[i].pose;
}

/* The newest loop edge into the solved map, from scan i at g_i there:
 * later searches predict from it (see lm_mapper's fix). */
void lm__loop_refix(lm_mapper *m, size_t i, const lm_pose *g_i)
{
	lm_pose back = lm_pose_inverse(&m->traj[i].pose);
	size_t k;

	m->fix = lm_pose_compose(g_i, &back);
	m->fixed = 1;
	m->fix_i = i;
	m->fix_j = SIZE_MAX; /* apply() says */
	m->refixes++;
	m->cov_from = i;
	memset(m->cov[i], 0, sizeof(m->cov[i]));
	for (k = i + 1; k < m->n; k++)
		propagate(m, k);
}

/* A computed search: its good matches become robust edges. */
static int apply(lm_mapper *m, const lm__loop_job *job)
{
	double least = least_score(m), best = LM__LOOP_SCORE;
	lm_pose g_best;
	size_t k, j_best = SIZE_MAX;
	int rc, refixed = 0;

	for (k = 0; k < job->ntries; k++) {
		const lm__loop_try *t = &job->t[k];
		lm_pose g_i, z;
		double info[9], dl[9], ti_info[9];
		int l;

		if (t->rc == LM_ENOMEM)
			return t->rc;
		if (t->rc < 0 || t->score < least)
			continue;
		if (!t->info_made) {
			/* The least fell since the job was made: the information
			 * the worker left out, made here from the same view. */
			static const lm_pose here = { 0.0, 0.0, 0.0 };

			if ((rc = lm__aligner_information(ti_info, m->loop, t->view, job->scan,
							  &here, &t->pose)) < 0)
				return rc;
			m->late_infos++;
		} else {
			memcpy(ti_info, t->info, sizeof(ti_info));
		}
		g_i = lm_pose_compose(&t->ti, &t->pose);
		z = lm_pose_between(&t->tj, &g_i);
		/* The information is over i's pose in its own predicted frame;
		 * the edge's parameters are in j's frame. */
		for (l = 0; l < 9; l++)
			dl[l] = ti_info[l] / LM__INFO_DISCOUNT;
		lm__reframe_info(info, dl, -lm_angle_wrap(t->ti.theta - t->tj.theta));
		rc = lm_graph_add_edge(m->graph, t->j, job->i, &z, info, 1);
		if (rc == LM_ENOMEM)
			return rc;
		if (rc < 0)
			continue;
		m->loop_edges++;
		m->new_edges++;
		if (t->score >= LM__LOOP_SCORE) {
			lm__loop_edge *r = &m->recent[m->nrecent++ % LM__LOOP_RECENT];

			r->i = job->i;
			r->j = t->j;
			r->z = z;
		}
		if (job->i > m->newest_loop)
			m->newest_loop = job->i;
		/* Only a strong match into what the last solve placed, made
		 * since that solve, says where the map has the chain. */
		if (t->j <= m->anchor && job->solved == m->solves && t->score >= best) {
			best = t->score;
			g_best = g_i;
			j_best = t->j;
			refixed = 1;
		}
	}
	if (refixed) {
		lm__loop_refix(m, job->i, &g_best);
		m->fix_j = j_best;
	}
	return 0;
}

/* ------------------------------------------------------------ solve */

/* The graph's solve, as every solve is made: from where it is. A
 * millimetre (and 0.06°): the solve is warm-started and redone as loops
 * come; the kits' and the office run's errors are the same as with
 * 0.01 mm, and Intel's solves cost 13 % less. */
static int optimize(lm_graph *g, lm_graph_report *rep, size_t fixed, lm__graph_plan *plan)
{
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;

	go.tolerance = LM__LOOP_SOLVE_TOLERANCE;
	go.cost_tolerance = LM__LOOP_SOLVE_COST_TOLERANCE;
	go.fixed_nodes = fixed;
	/* The mapper reads the outliers only: no χ² report. */
	return lm__graph_optimize_planned(g, rep, &go, plan, 0);
}

static void *solver_main(void *arg)
{
	lm_mapper *m = arg;

	pthread_mutex_lock(&m->solver.mu);
	for (;;) {
		while (!m->solver.busy && !m->solver.quit)
			pthread_cond_wait(&m->solver.cv, &m->solver.mu);
		if (!m->solver.busy)
			break;
		pthread_mutex_unlock(&m->solver.mu);
		m->pending_rc = optimize(m->pending, &m->pending_rep, m->pending_fixed,
					 m->solver.plan);
		pthread_mutex_lock(&m->solver.mu);
		m->solver.plan = NULL; /* taken */
		m->solver.busy = 0;
		pthread_cond_broadcast(&m->solver.cv);
	}
	pthread_mutex_unlock(&m->solver.mu);
	return NULL;
}

/* The pending solve to the solver thread (started now if it is not),
 * with plan: 0, or -1 when no thread could be started (the plan not
 * taken: the caller solves). */
static int solver_give(lm_mapper *m, lm__graph_plan *plan)
{
	if (!m->solver.started) {
		if (pthread_mutex_init(&m->solver.mu, NULL) != 0)
			return -1;
		if (pthread_cond_init(&m->solver.cv, NULL) != 0) {
			pthread_mutex_destroy(&m->solver.mu);
			return -1;
		}
		m->solver.quit = m->solver.busy = 0;
		if (pthread_create(&m->solver.tid, NULL, solver_main, m) != 0) {
			pthread_cond_destroy(&m->solver.cv);
			pthread_mutex_destroy(&m->solver.mu);
			return -1;
		}
		m->solver.started = 1;
	}
	pthread_mutex_lock(&m->solver.mu);
	m->solver.plan = plan;
	m->solver.busy = 1;
	pthread_cond_broadcast(&m->solver.cv);
	pthread_mutex_unlock(&m->solver.mu);
	return 0;
}

/* Until the solver thread's solve is done. */
static void solver_wait(lm_mapper *m)
{
	pthread_mutex_lock(&m->solver.mu);
	while (m->solver.busy)
		pthread_cond_wait(&m->solver.cv, &m->solver.mu);
	pthread_mutex_unlock(&m->solver.mu);
}

/* The solver thread ended, if it was started. */
static void solver_stop(lm_mapper *m)
{
	if (!m->solver.started)
		return;
	pthread_mutex_lock(&m->solver.mu);
	m->solver.quit = 1;
	pthread_cond_broadcast(&m->solver.cv);
	pthread_mutex_unlock(&m->solver.mu);
	pthread_join(m->solver.tid, NULL);
	pthread_cond_destroy(&m->solver.cv);
	pthread_mutex_destroy(&m->solver.mu);
	m->solver.started = 0;
}

/* The nodes a solve at scan i holds: none but node 0 when the graph grew
 * by FULL_SOLVE_GROWTH since the last full solve (and in the last one),
 * else those the last solve placed: the loops found since move what came
 * since, against the map as solved. */
static size_t solve_fixed(const lm_mapper *m, size_t i, int last)
{
	if (last || m->full_n == 0 || (double)(i + 1) >= LM__FULL_SOLVE_GROWTH * (double)m->full_n)
		return 1;
	return m->last_at + 1;
}

static void drop_pending(lm_mapper *m)
{
	if (m->pending_threaded)
		solver_wait(m);
	m->pending_threaded = 0;
	lm_graph_free(m->pending);
	m->pending = NULL;
}

/* Solve a copy of the graph as it is at scan i, by a thread of its own
 * when threaded (and one can be started), else when the answer is
 * wanted. 0 or LM_ENOMEM. */
static int start_solve(lm_mapper *m, size_t i, int threaded, int last)
{
	int rc;

	/* The last solve's copy is the graph's but for what came since. */
	if (m->spare) {
		if ((rc = lm__graph_refresh(m->spare, m->graph)) < 0)
			return rc;
		m->pending = m->spare;
		m->spare = NULL;
	} else if ((rc = lm__graph_copy(&m->pending, m->graph)) < 0) {
		return rc;
	}
	m->pending_at = i;
	m->pending_fixed = solve_fixed(m, i, last);
	m->pending_anchor = m->newest_loop;
	m->pending_edges = m->loop_edges;
	m->pending_rc = 0;
	m->new_edges = 0;
	m->since_loops = 0;
	m->pending_threaded = threaded && solver_give(m, NULL) == 0;
	return 0;
}

/* The solve in flight, at scan i (pending_at or later): the solved poses
 * up to pending_at, the scans since moved with the newest of them; the
 * trajectory, the map, the index and the graph follow, and the drift
 * starts again from the newest loop then. Returns 1 when the poses moved,
 * 0 when the graph could not be solved (they stay), LM_ENOMEM. */
static int finish_solve(lm_mapper *m, size_t i)
{
	size_t k, at = m->pending_at, from;
	lm_pose old_at = m->traj[at].pose, new_at, g_fix;
	int rc;
	/* A fix made meanwhile into nodes the solve held (a partial solve
	 * does not move them), of a scan the solve moves rigidly, still
	 * says where the map has the chain: kept, the drift counting from
	 * it rather than from the solve's anchor. */
	int carry = m->fixed && m->pending_fixed > 1 && m->fix_j < m->pending_fixed &&
		    m->fix_i > at && m->fix_i <= i;

	if (carry)
		g_fix = lm_pose_compose(&m->fix, &m->traj[m->fix_i].pose);
	if (m->pending_threaded) {
		solver_wait(m);
	} else if (m->solver.started && solver_give(m, m->plan) == 0) {
		/* Waited for here, but solved where the memory of the solves
		 * before is (the last solve, the largest). */
		m->plan = NULL; /* taken */
		solver_wait(m);
	} else {
		m->pending_rc = optimize(m->pending, &m->pending_rep, m->pending_fixed, m->plan);
		m->plan = NULL; /* taken */
	}
	m->pending_threaded = 0;
	m->solves++;
	m->fixed = 0;
	rc = m->pending_rc;
	if (rc < 0) {
		drop_pending(m);
		return rc == LM_ENOMEM ? lm_error_set(rc, "out of memory") : 0;
	}
	new_at = lm_graph_pose(m->pending, at);
	lm__graph_take_weights(m->graph, m->pending);
	/* The nodes the solve held are where the last solve put them, in
	 * the trajectory, the map, the index and the graph alike. */
	for (k = m->pending_fixed; k <= i; k++) {
		lm_pose p;

		if (k <= at) {
			p = lm_graph_pose(m->pending, k);
		} else {
			lm_pose rel = lm_pose_between(&old_at, &m->traj[k].pose);

			p = lm_pose_compose(&new_at, &rel);
		}
		m->traj[k].pose = p;
		lm_map_set_pose(m->map, k, &p);
		if ((rc = lm_graph_set_pose(m->graph, k, &p)) < 0 ||
		    (rc = lm__pindex_move(&m->index, k, p.x, p.y)) < 0) {
			drop_pending(m);
			return rc;
		}
	}
	m->last_at = at;
	if (m->pending_fixed <= 1)
		m->full_n = at + 1;
	m->st.loops = m->pending_edges - m->pending_rep.outliers;
	m->st.loop_outliers = m->pending_rep.outliers;
	m->anchor = m->pending_anchor;
	from = m->anchor;
	if (carry) {
		lm_pose back = lm_pose_inverse(&m->traj[m->fix_i].pose);

		m->fix = lm_pose_compose(&g_fix, &back);
		m->fixed = 1;
		m->carried++;
		if (m->fix_i > from)
			from = m->fix_i;
	}
	m->cov_from = from;
	memset(m->cov[from], 0, sizeof(m->cov[from]));
	for (k = from + 1; k <= i; k++)
		propagate(m, k);
	/* Its weights are the graph's now: kept for the next solve. */
	lm_graph_free(m->spare);
	m->spare = m->pending;
	m->pending = NULL;
	return 1;
}

static size_t solve_every(const lm_mapper *m)
{
	size_t every = m->n / LM__LOOP_SOLVES;

	if (m->o.loop_every)
		return m->o.loop_every;
	return every > LM__LOOP_MIN_EVERY ? every : LM__LOOP_MIN_EVERY;
}

/* How many scans after its start a solve's answer is applied: SOLVE_LAG,
 * or half the scans between solves, as a solve's time grows with the
 * scans. */
static size_t solve_lag(const lm_mapper *m)
{
	size_t half = solve_every(m) / 2;

	return half > LM__SOLVE_LAG ? half : LM__SOLVE_LAG;
}

int lm__loops_added(lm_mapper *m, size_t i)
{
	const lm_pose *p = &m->traj[i].pose;
	lm__loop_job *job;
	int rc, solved = 0;

	if (i == 0) {
		if ((rc = lm_graph_new(&m->graph, 1)) < 0)
			return rc;
		memset(m->cov[0], 0, sizeof(m->cov[0]));
		m->cov_from = 0;
		return lm__pindex_add(&m->index, p->x, p->y);
	}
	if ((rc = lm_graph_add_node(m->graph, p)) < 0 ||
	    (rc = lm_graph_add_edge(m->graph, i - 1, i, &m->step[i], m->step_info[i], 0)) < 0 ||
	    (rc = lm__pindex_add(&m->index, p->x, p->y)) < 0)
		return rc;
	propagate(m, i);
	m->since_loops++;
	while (lm__loop_queue_next(&m->queue) + LM__LOOP_LAG <= i) {
		job = lm__loop_queue_head(&m->queue, m->loop);
		rc = apply(m, job);
		lm__loop_queue_pop(&m->queue);
		if (rc < 0)
			return rc;
	}
	if (m->pending && i >= m->pending_at + solve_lag(m) && (rc = finish_solve(m, i)) != 0) {
		if (rc < 0)
			return rc;
		solved = 1;
	}
	if (!m->pending && m->new_edges && m->since_loops >= solve_every(m) &&
	    (rc = start_solve(m, i, m->queue.threaded, 0)) < 0)
		return rc;
	if ((rc = submit(m, i)) < 0)
		return rc;
	return solved;
}

int lm__loops_finish(lm_mapper *m)
{
	lm__loop_job *job;
	int rc, solved = 0;

	while ((job = lm__loop_queue_head(&m->queue, m->loop))) {
		rc = apply(m, job);
		lm__loop_queue_pop(&m->queue);
		if (rc < 0)
			return rc;
	}
	/* Loop edges came since the solve in flight: the last solve follows
	 * it, of the graph whose shape is final now. Its plan is made while
	 * that solve's thread ends (the answer the same: it depends on the
	 * shape alone); a plan that cannot be made is the solve's to make. */
	if (m->pending && m->pending_threaded && m->new_edges &&
	    lm__graph_plan_new(&m->plan, m->graph, 1) < 0)
		m->plan = NULL;
	if (m->pending && (solved = finish_solve(m, m->n - 1)) < 0)
		return solved;
	if (m->new_edges) {
		if ((rc = start_solve(m, m->n - 1, 0, 1)) < 0)
			return rc;
		if ((rc = finish_solve(m, m->n - 1)) != 0)
			return rc;
	}
	return solved;
}
