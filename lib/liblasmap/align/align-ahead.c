/* The next scan's view made ahead, on a thread of its own, while the
 * aligner's caller works on the current one: in a chain each scan's view
 * is built once, as the current scan, and only from the scan, so it can
 * be built before its run. The run takes it when its content hashes the
 * same; the view is the one the run would build (the same code on the
 * same copy), and its normals are kept aside so that the run sees them
 * only where it would have made them itself. */
#include "config.h"

#include <pthread.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "align-private.h"

enum { AHEAD_IDLE, AHEAD_POSTED, AHEAD_DONE };

/* A view made ahead, with what it was made of. */
typedef struct made {
	lm_scan *scan;          /* the copy the view is made of, or NULL */
	unsigned long long key; /* lm__scan_key() of it */
	lm__view view;          /* when rc == 0 */
	lm__pool pool;
	int rc;
} made;

struct lm__ahead {
	pthread_t thread;
	pthread_mutex_t mu;
	pthread_cond_t posted, done;
	int state, quit;
	/* The job (the scan posted last), and the one before it, done and
	 * not yet taken: the caller posts scan i+1 before its run of scan i,
	 * whose view was posted the time before. */
	made job, ready;
};

static void build(made *j)
{
	j->key = lm__scan_key(j->scan);
	j->rc = lm__view_build(&j->view, j->scan, &j->pool);
	if (j->rc < 0)
		return;
	/* Made now, shown when the run asks (lm__surface_normals()). */
	if (lm__surface_normals(&j->view.surf) == 0) {
		j->view.surf.normal_ahead = j->view.surf.normal;
		j->view.surf.normal = NULL;
	}
}

static void *ahead_main(void *arg)
{
	lm__ahead *h = arg;

	pthread_mutex_lock(&h->mu);
	for (;;) {
		while (h->state != AHEAD_POSTED && !h->quit)
			pthread_cond_wait(&h->posted, &h->mu);
		if (h->quit)
			break;
		pthread_mutex_unlock(&h->mu);
		build(&h->job);
		pthread_mutex_lock(&h->mu);
		h->state = AHEAD_DONE;
		pthread_cond_signal(&h->done);
	}
	pthread_mutex_unlock(&h->mu);
	return NULL;
}

/* A made view and its copy dropped (its pool kept). */
static void drop(made *j)
{
	if (j->scan && j->rc == 0)
		lm__view_free(&j->view);
	memset(&j->view, 0, sizeof(j->view));
	lm_scan_free(j->scan);
	j->scan = NULL;
}

/* Swap two made views, their surfaces kept on their own pools. */
static void swap(made *a, made *b)
{
	made t = *a;

	*a = *b;
	*b = t;
	if (a->view.surf.pool)
		a->view.surf.pool = &a->pool;
	if (b->view.surf.pool)
		b->view.surf.pool = &b->pool;
}

static void wait_job(lm__ahead *h)
{
	while (h->state == AHEAD_POSTED)
		pthread_cond_wait(&h->done, &h->mu);
}

static int start(lm__ahead **out)
{
	lm__ahead *h = calloc(1, sizeof(*h));
	sigset_t all, old;
	int err;

	if (!h)
		return lm_error_set(LM_ENOMEM, "out of memory");
	pthread_mutex_init(&h->mu, NULL);
	pthread_cond_init(&h->posted, NULL);
	pthread_cond_init(&h->done, NULL);
	/* Signals are the caller's threads' business. */
	sigfillset(&all);
	pthread_sigmask(SIG_SETMASK, &all, &old);
	err = pthread_create(&h->thread, NULL, ahead_main, h);
	pthread_sigmask(SIG_SETMASK, &old, NULL);
	if (err) {
		pthread_cond_destroy(&h->done);
		pthread_cond_destroy(&h->posted);
		pthread_mutex_destroy(&h->mu);
		free(h);
		return lm_error_set(LM_ENOMEM, "cannot start a thread");
	}
	*out = h;
	return 0;
}

int lm__ahead_post(lm__ahead **slot, const lm_scan *scan)
{
	lm_scan *copy = NULL;
	lm__ahead *h;
	int rc;

	if (!*slot && (rc = start(slot)) < 0)
		return rc;
	h = *slot;
	if ((rc = lm_scan_copy(&copy, scan)) < 0)
		return rc;
	pthread_mutex_lock(&h->mu);
	wait_job(h);
	/* The last job waits for its run; the one before had its chance. */
	drop(&h->ready);
	if (h->state == AHEAD_DONE)
		swap(&h->ready, &h->job);
	drop(&h->job);
	h->job.scan = copy;
	h->state = AHEAD_POSTED;
	pthread_cond_signal(&h->posted);
	pthread_mutex_unlock(&h->mu);
	return 0;
}

/* Whether j may be scan's: the test is only quicker than the key's, and
 * a scan it passes over is built as it would have been. */
static int may_be(const made *j, const lm_scan *scan)
{
	return j->scan && lm_scan_size(j->scan) == lm_scan_size(scan) &&
	       lm_scan_timestamp(j->scan) == lm_scan_timestamp(scan);
}

/* Move j's view into *v and its pool's buffers into *pool. */
static void give(made *j, const lm_scan *scan, lm__view *v, lm__pool *pool)
{
	lm__pool mine = *pool;

	*v = j->view;
	v->scan = scan; /* the same content; the copy goes */
	*pool = j->pool;
	j->pool = mine;
	if (v->surf.pool)
		v->surf.pool = pool;
	memset(&j->view, 0, sizeof(j->view));
	j->rc = -1; /* nothing left to free but the copy */
	drop(j);
}

int lm__ahead_take(lm__ahead *h, unsigned long long key, const lm_scan *scan, lm__view *v,
		   lm__pool *pool)
{
	int took = 0;

	if (!h)
		return 0;
	pthread_mutex_lock(&h->mu);
	if (may_be(&h->ready, scan) && h->ready.rc == 0 && h->ready.key == key) {
		give(&h->ready, scan, v, pool);
		took = 1;
	} else if (h->state != AHEAD_IDLE && may_be(&h->job, scan)) {
		wait_job(h);
		if (h->job.rc == 0 && h->job.key == key) {
			give(&h->job, scan, v, pool);
			h->state = AHEAD_IDLE;
			took = 1;
		}
	}
	pthread_mutex_unlock(&h->mu);
	return took;
}

void lm__ahead_free(lm__ahead *h)
{
	if (!h)
		return;
	pthread_mutex_lock(&h->mu);
	wait_job(h);
	drop(&h->job);
	drop(&h->ready);
	h->quit = 1;
	pthread_cond_signal(&h->posted);
	pthread_mutex_unlock(&h->mu);
	pthread_join(h->thread, NULL);
	lm__pool_free(&h->job.pool);
	lm__pool_free(&h->ready.pool);
	pthread_cond_destroy(&h->done);
	pthread_cond_destroy(&h->posted);
	pthread_mutex_destroy(&h->mu);
	free(h);
}
