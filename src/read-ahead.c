/* The read-ahead queue of lasmap-map: one reader thread, one consumer. */
#include "config.h"

#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "read-ahead.h"

/* Scans parsed ahead: enough to ride over the stretches where the
 * mapper's thread is slow (the loop jobs it computes at the queue's
 * head, a solve's end), which the reader would otherwise wait out and
 * then be behind when the mapper is fast again; few enough to stay small
 * (a 361-ray scan and its view are some 10 KiB: Intel's peak memory
 * grows by 0.6 MiB, the sim's by 1 MiB against 32). */
#define QUEUE 128

/* A slot's step from the scan before: none to align (or aligned), noted
 * and nobody's yet, being aligned. */
enum { STEP_NONE, STEP_NOTED, STEP_TAKEN };

typedef struct slot {
	lm_scan *scan;
	lm_pose odom;
	lm_mapper_view *view;
	int step;
} slot;

struct read_ahead {
	lm_carmen_reader *r;
	read_ahead_want want;
	void *payload;
	double ceil_m;
	size_t limit;
	int views;
	lm_mapper_ahead *ahead; /* the reader thread's */
	int (*idle)(void *);    /* the caller's, while it waits */
	void *idle_arg;

	pthread_t thread;
	pthread_mutex_t lock;
	pthread_cond_t filled, emptied;
	slot q[QUEUE];
	size_t head, count; /* q[head] is the oldest */
	int done, stop, rc; /* rc: the reader's status once done */
	char detail[512];   /* its lm_error_detail(), which is per thread */
};

int start_quiet_thread(pthread_t *thread, void *(*fn)(void *), void *arg)
{
	sigset_t all, old;
	int err;

	/* Signals stay the main thread's, whose handlers clean up. */
	sigfillset(&all);
	pthread_sigmask(SIG_SETMASK, &all, &old);
	err = pthread_create(thread, NULL, fn, arg);
	pthread_sigmask(SIG_SETMASK, &old, NULL);
	return err;
}

void cut_at_ceiling(lm_scan *s, double ceil_m)
{
	size_t j;

	for (j = 0; j < lm_scan_size(s); j++)
		if (lm_scan_status(s, j) == LM_RAY_VALID && lm_scan_range(s, j) >= ceil_m)
			lm_scan_invalidate(s, j, LM_RAY_OUT_OF_RANGE);
}

/* Wait for room; returns 0 when told to stop instead. */
static int wait_room(read_ahead *ra)
{
	while (ra->count == QUEUE && !ra->stop)
		pthread_cond_wait(&ra->emptied, &ra->lock);
	return !ra->stop;
}

static void finish(read_ahead *ra, int rc)
{
	pthread_mutex_lock(&ra->lock);
	ra->rc = rc < 0 ? rc : 0;
	if (rc < 0) {
		const char *d = lm_error_detail();

		snprintf(ra->detail, sizeof(ra->detail), "%s", d ? d : "");
	}
	ra->done = 1;
	pthread_cond_signal(&ra->filled);
	pthread_mutex_unlock(&ra->lock);
}

/* The steps noted in the queue, aligned on the reader's thread, but the
 * oldest's: the caller, who takes that scan next, aligns it itself
 * (read_ahead_next()) while the reader goes on. When the reader is
 * behind, the two share the steps; when it is ahead, the caller finds
 * them aligned. Under the lock, let go while aligning. */
static void align_steps(read_ahead *ra)
{
	for (;;) {
		slot *s = NULL;
		size_t i;

		for (i = 1; i < ra->count && !s; i++)
			if (ra->q[(ra->head + i) % QUEUE].step == STEP_NOTED)
				s = &ra->q[(ra->head + i) % QUEUE];
		if (!s || ra->stop)
			return;
		s->step = STEP_TAKEN;
		pthread_mutex_unlock(&ra->lock);
		(void)lm_mapper_ahead_step(ra->ahead, s->view, 0);
		pthread_mutex_lock(&ra->lock);
		s->step = STEP_NONE;
		pthread_cond_signal(&ra->filled);
	}
}

static void *reader_main(void *arg)
{
	read_ahead *ra = arg;
	lm_carmen_record rec;
	size_t got = 0;
	int rc = 0;

	while (got < ra->limit && (rc = lm_carmen_next(ra->r, &rec)) > 0) {
		lm_scan *copy = NULL;
		lm_mapper_view *view = NULL;
		int go;

		if (!ra->want(rec.kind, ra->payload))
			continue;
		if ((rc = lm_scan_copy(&copy, rec.scan)) < 0)
			break;
		if (ra->ceil_m > 0.0)
			cut_at_ceiling(copy, ra->ceil_m);
		/* Only a matter of time: without it the mapper makes its own. */
		if (ra->views && (ra->ahead ? lm_mapper_ahead_read(&view, ra->ahead, copy, &rec.odom)
					    : lm_mapper_view_new(&view, copy)) < 0)
			view = NULL;
		pthread_mutex_lock(&ra->lock);
		if ((go = wait_room(ra))) {
			slot *s = &ra->q[(ra->head + ra->count) % QUEUE];

			s->scan = copy;
			s->odom = rec.odom;
			s->view = view;
			s->step = lm_mapper_view_pending(view) ? STEP_NOTED : STEP_NONE;
			ra->count++;
			pthread_cond_signal(&ra->filled);
			align_steps(ra);
		}
		pthread_mutex_unlock(&ra->lock);
		if (!go) {
			lm_scan_free(copy);
			lm_mapper_view_free(view);
			return NULL;
		}
		got++;
	}
	if (got == ra->limit)
		rc = 0;
	finish(ra, rc);
	return NULL;
}

int read_ahead_start(read_ahead **out, lm_carmen_reader *r, read_ahead_want want,
		     void *payload, double ceil_m, size_t limit, int views,
		     lm_mapper_ahead *ahead)
{
	read_ahead *ra = calloc(1, sizeof(*ra));
	int err;

	if (!ra) {
		lm_mapper_ahead_free(ahead);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	ra->ahead = ahead;
	ra->r = r;
	ra->want = want;
	ra->payload = payload;
	ra->ceil_m = ceil_m;
	ra->limit = limit;
	ra->views = views;
	pthread_mutex_init(&ra->lock, NULL);
	pthread_cond_init(&ra->filled, NULL);
	pthread_cond_init(&ra->emptied, NULL);
	if ((err = start_quiet_thread(&ra->thread, reader_main, ra)) != 0) {
		pthread_cond_destroy(&ra->emptied);
		pthread_cond_destroy(&ra->filled);
		pthread_mutex_destroy(&ra->lock);
		lm_mapper_ahead_free(ahead);
		free(ra);
		return lm_error_set(LM_ENOMEM, "cannot start the reader thread: %s",
				    strerror(err));
	}
	*out = ra;
	return 0;
}

void read_ahead_idle(read_ahead *ra, int (*idle)(void *), void *arg)
{
	ra->idle = idle;
	ra->idle_arg = arg;
}

int read_ahead_next(read_ahead *ra, lm_scan **scan, lm_pose *odom, lm_mapper_view **view)
{
	int rc = 1;

	pthread_mutex_lock(&ra->lock);
	for (;;) {
		slot *h = ra->count > 0 ? &ra->q[ra->head] : NULL;
		int helped;

		if (h && h->step == STEP_NOTED) {
			/* The reader is on to other scans: the step this
			 * thread needs next is aligned here, now. */
			h->step = STEP_TAKEN;
			pthread_mutex_unlock(&ra->lock);
			(void)lm_mapper_ahead_step(ra->ahead, h->view, 1);
			pthread_mutex_lock(&ra->lock);
			h->step = STEP_NONE;
		}
		if (h ? h->step == STEP_NONE : ra->done)
			break;
		if (!ra->idle) {
			pthread_cond_wait(&ra->filled, &ra->lock);
			continue;
		}
		/* Other work while the reader is behind, the lock let go. */
		pthread_mutex_unlock(&ra->lock);
		helped = ra->idle(ra->idle_arg);
		pthread_mutex_lock(&ra->lock);
		h = ra->count > 0 ? &ra->q[ra->head] : NULL;
		if (!helped && (h ? h->step == STEP_TAKEN : !ra->done))
			pthread_cond_wait(&ra->filled, &ra->lock);
	}
	if (ra->count > 0) {
		slot *s = &ra->q[ra->head];

		*scan = s->scan;
		*odom = s->odom;
		*view = s->view;
		s->scan = NULL;
		s->view = NULL;
		ra->head = (ra->head + 1) % QUEUE;
		/* The reader, stopped by a full queue, is woken once half is
		 * free: a wake-up per scan costs more than the scan. */
		if (ra->count-- == QUEUE / 2 + 1)
			pthread_cond_signal(&ra->emptied);
	} else {
		rc = ra->rc;
	}
	pthread_mutex_unlock(&ra->lock);
	if (rc < 0)
		lm_error_set(rc, "%s", ra->detail);
	return rc;
}

void read_ahead_free(read_ahead *ra)
{
	size_t i;

	if (!ra)
		return;
	pthread_mutex_lock(&ra->lock);
	ra->stop = 1;
	pthread_cond_signal(&ra->emptied);
	pthread_mutex_unlock(&ra->lock);
	pthread_join(ra->thread, NULL);
	for (i = 0; i < ra->count; i++) {
		lm_scan_free(ra->q[(ra->head + i) % QUEUE].scan);
		lm_mapper_view_free(ra->q[(ra->head + i) % QUEUE].view);
	}
	lm_carmen_close(ra->r);
	lm_mapper_ahead_free(ra->ahead);
	pthread_cond_destroy(&ra->emptied);
	pthread_cond_destroy(&ra->filled);
	pthread_mutex_destroy(&ra->lock);
	free(ra);
}
