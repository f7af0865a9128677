/* Loop closing beside the chain: a queue of loop searches in order of
 * scan, worked through by a thread of their own. Every job holds all it
 * needs (the views, the poses at the time), so its answer is the same
 * whichever thread computes it and whenever: the caller's thread takes
 * the oldest job itself when it needs the answer and nobody has started
 * it, and while the worker computes that one, it computes later ones
 * nobody has started instead of waiting. */
#include "config.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "align-private.h"
#include "lazy-cholmod.h"
#include "mapper-private.h"

int lm__loop_search_after(int rc, const lm_align_result *local, double least)
{
	if (rc < 0)
		return 1;
	if (local->score >= least)
		return 0;
	/* A local-only run's iterations are 0 only when the first found
	 * fewer than three pairs on all points (see LOOP_ROTATIONS). */
	return local->iterations > 0 || local->matched > 0;
}

static void run_job(lm__loop_job *job, lm_aligner *al)
{
	static const lm_pose here = { 0.0, 0.0, 0.0 };
	size_t k;

	/* Only an answer scoring the job's least can become an edge (or
	 * one scoring a little less, should the least fall by the time it is
	 * applied: then apply() makes its information). */
	lm__aligner_info_least(al, job->info_least);
	lm__aligner_lend(al, job->cur);
	for (k = 0; k < job->ntries; k++) {
		lm__loop_try *t = &job->t[k];
		lm_align_result r;

		t->score = -1.0;
		t->info_made = 0;
		t->rc = lm__view_of(&t->view, t->src, t->src_pose, t->nsrc, &t->ti,
				    lm_scan_max_range(job->scan));
		if (t->rc < 0) /* nothing to see there, or no memory */
			continue;
		/* The view is in the scan's predicted frame: least squares from
		 * there, which is all a loop needs while the drift is small;
		 * where it is large, the whole hypothesis search around the
		 * prediction when least squares do not make a loop edge but found
		 * something to pair. */
		lm__aligner_local_only(al, 1);
		lm__aligner_fit_floor(al, LM__LOOP_FIT_AT, t->search ? 0.0 : LM__LOOP_FIT_SHARE);
		t->rc = lm__aligner_run_keyed(al, &r, t->view, NULL, job->scan, &job->key, &here);
		lm__aligner_fit_floor(al, 0, 0.0);
		lm__aligner_local_only(al, 0);
		if (t->search && lm__loop_search_after(t->rc, &r, job->least))
			t->rc = lm__aligner_run_keyed(al, &r, t->view, NULL, job->scan, &job->key,
						      NULL);
		if (t->rc < 0)
			continue;
		t->score = r.score;
		t->pose = r.pose;
		t->info_made = r.score >= job->info_least;
		memcpy(t->info, r.information, sizeof(t->info));
	}
	lm__aligner_lend(al, NULL);
	lm__aligner_info_least(al, -INFINITY);
	/* Let go now, not when the job is applied LOOP_LAG scans on: the
	 * views of a ring of jobs would be kept meanwhile. */
	lm__made_view_release(job->cur);
	job->cur = NULL;
}

static lm__loop_job *at(lm__loop_queue *q, size_t k)
{
	return &q->ring[(q->head + k) % (LM__LOOP_LAG + 1)];
}

/* The first job from the k-th on that nobody has started, or NULL.
 * Under the lock. */
static lm__loop_job *first_queued(lm__loop_queue *q, size_t k)
{
	for (; k < q->count; k++)
		if (at(q, k)->state == LM__JOB_QUEUED)
			return at(q, k);
	return NULL;
}

/* Compute a queued job with al, the lock let go meanwhile; the waiters
 * are told. Under the lock. */
static void compute(lm__loop_queue *q, lm__loop_job *job, lm_aligner *al)
{
	job->state = LM__JOB_RUNNING;
	pthread_mutex_unlock(&q->mu);
	run_job(job, al);
	pthread_mutex_lock(&q->mu);
	job->state = LM__JOB_DONE;
	pthread_cond_broadcast(&q->cv);
}

static void *worker(void *arg)
{
	lm__loop_queue *q = arg;
	int opened = 0;

	pthread_mutex_lock(&q->mu);
	for (;;) {
		lm__loop_job *job = first_queued(q, 0);

		if (!job) {
			if (q->stop)
				break;
			if (q->open_cholmod && !opened) {
				/* Some 5 ms, done before the first solve waits
				 * for it; the caller takes any job that comes
				 * meanwhile. A failure is the solve's to report. */
				opened = 1;
				pthread_mutex_unlock(&q->mu);
				(void)lm__cholmod_load();
				pthread_mutex_lock(&q->mu);
				continue;
			}
			pthread_cond_wait(&q->cv, &q->mu);
			continue;
		}
		compute(q, job, q->al);
	}
	pthread_mutex_unlock(&q->mu);
	return NULL;
}

int lm__loop_queue_init(lm__loop_queue *q, const lm_align_options *loop, int threaded)
{
	int rc;

	memset(q, 0, sizeof(*q));
	if (!threaded)
		return 0;
	if ((rc = lm_aligner_new(&q->al, loop)) < 0)
		return rc;
	lm__aligner_lean(q->al, 1);
	if (pthread_mutex_init(&q->mu, NULL) != 0) {
		lm_aligner_free(q->al);
		q->al = NULL;
		return 0; /* no thread: the caller's does the work */
	}
	if (pthread_cond_init(&q->cv, NULL) != 0) {
		pthread_mutex_destroy(&q->mu);
		lm_aligner_free(q->al);
		q->al = NULL;
		return 0;
	}
	if (pthread_create(&q->tid, NULL, worker, q) != 0) {
		pthread_cond_destroy(&q->cv);
		pthread_mutex_destroy(&q->mu);
		lm_aligner_free(q->al);
		q->al = NULL;
		return 0;
	}
	q->threaded = 1;
	return 0;
}

static void clear_job(lm__loop_job *job)
{
	size_t k;

	for (k = 0; k < job->ntries; k++)
		lm_scan_free(job->t[k].view);
	lm__made_view_release(job->cur);
	memset(job, 0, sizeof(*job));
}

void lm__loop_queue_open_cholmod(lm__loop_queue *q)
{
	if (!q->threaded)
		return;
	pthread_mutex_lock(&q->mu);
	q->open_cholmod = 1;
	pthread_cond_broadcast(&q->cv);
	pthread_mutex_unlock(&q->mu);
}

void lm__loop_queue_free(lm__loop_queue *q)
{
	size_t k;

	if (q->threaded) {
		pthread_mutex_lock(&q->mu);
		q->stop = 1;
		/* Nothing still queued needs computing. */
		for (k = 0; k < q->count; k++)
			if (at(q, k)->state == LM__JOB_QUEUED)
				at(q, k)->state = LM__JOB_DONE;
		pthread_cond_broadcast(&q->cv);
		pthread_mutex_unlock(&q->mu);
		pthread_join(q->tid, NULL);
		pthread_cond_destroy(&q->cv);
		pthread_mutex_destroy(&q->mu);
	}
	for (k = 0; k < q->count; k++)
		clear_job(at(q, k));
	lm_aligner_free(q->al);
	memset(q, 0, sizeof(*q));
}

lm__loop_job *lm__loop_queue_tail(lm__loop_queue *q)
{
	lm__loop_job *job;

	if (q->count == LM__LOOP_LAG + 1)
		return NULL;
	job = at(q, q->count);
	memset(job, 0, sizeof(*job));
	return job;
}

void lm__loop_queue_push(lm__loop_queue *q)
{
	lm__loop_job *job = at(q, q->count);

	if (!q->threaded) {
		job->state = LM__JOB_QUEUED;
		q->count++;
		return;
	}
	pthread_mutex_lock(&q->mu);
	job->state = job->ntries ? LM__JOB_QUEUED : LM__JOB_DONE;
	q->count++;
	pthread_cond_broadcast(&q->cv);
	pthread_mutex_unlock(&q->mu);
}

size_t lm__loop_queue_next(const lm__loop_queue *q)
{
	/* The main thread alone writes a job's scan, before pushing it. */
	return q->count ? q->ring[q->head].i : SIZE_MAX - LM__LOOP_LAG;
}

int lm__loop_queue_help(lm__loop_queue *q, lm_aligner *al)
{
	lm__loop_job *job;

	if (!q->threaded)
		return 0; /* the caller's thread does them all anyway, in turn */
	pthread_mutex_lock(&q->mu);
	job = first_queued(q, 0);
	if (job)
		compute(q, job, al);
	pthread_mutex_unlock(&q->mu);
	return job != NULL;
}

lm__loop_job *lm__loop_queue_head(lm__loop_queue *q, lm_aligner *al)
{
	lm__loop_job *job;

	if (q->count == 0)
		return NULL;
	job = at(q, 0);
	if (!q->threaded) {
		if (job->state == LM__JOB_QUEUED)
			run_job(job, al);
		job->state = LM__JOB_DONE;
		return job;
	}
	pthread_mutex_lock(&q->mu);
	if (job->state == LM__JOB_QUEUED)
		compute(q, job, al);
	while (job->state != LM__JOB_DONE) {
		/* While the worker computes the head, a later job the worker
		 * has not started is computed here rather than waited beside:
		 * the caller's core would otherwise idle (on Intel the loop
		 * work is longer than the chain's). */
		lm__loop_job *later = first_queued(q, 1);

		if (later)
			compute(q, later, al);
		else
			pthread_cond_wait(&q->cv, &q->mu);
	}
	pthread_mutex_unlock(&q->mu);
	return job;
}

void lm__loop_queue_pop(lm__loop_queue *q)
{
	if (q->threaded)
		pthread_mutex_lock(&q->mu);
	clear_job(at(q, 0));
	q->head = (q->head + 1) % (LM__LOOP_LAG + 1);
	q->count--;
	if (q->threaded)
		pthread_mutex_unlock(&q->mu);
}
