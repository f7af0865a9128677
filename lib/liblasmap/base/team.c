/* A team of persistent threads for short parallel loops. */
#include "config.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "team.h"

/* The loop's items are claimed from one word: the loop's generation in
 * the high half, the next item in the low half. A helper that wakes
 * late, after its loop ended and the next began, cannot claim an item of
 * the new loop with the old loop's function: its claim names the old
 * generation and fails. */
#define GEN_SHIFT 32
#define ITEM_MASK ((UINT64_C(1) << GEN_SHIFT) - 1)

/* How long a thread that waits (a helper for the next loop, the caller
 * for the helpers' last items) polls before it sleeps: some
 * microseconds, the gap between the loops of one alignment, far less
 * than one item (100–300 µs). Longer polls cost the core's time when
 * other processes want it (measured: +0.3 s of user time on Freiburg at
 * 2,000 polls, about 50 µs). */
#define SPIN 300

static inline void relax(void)
{
#if defined(__x86_64__) || defined(__i386__)
	__builtin_ia32_pause();
#endif
}

struct lm__team {
	pthread_mutex_t mu;
	pthread_cond_t go;       /* a loop was posted, or quit */
	pthread_cond_t done;     /* the loop's last item finished */
	uint64_t gen;            /* the posted loop, < 2^32 (under mu) */
	_Atomic uint64_t posted; /* gen, to poll without the lock */
	int quit;
	lm__team_fn fn;          /* the posted loop (under mu) */
	void *ctx;
	size_t n;
	_Atomic uint64_t claim;  /* generation << 32 | next item */
	atomic_size_t finished;  /* items of the loop done */
	unsigned helpers;        /* started */
	pthread_t *tid;
};

/* Claim and run items of loop `gen` until none is left. */
static void run(lm__team *t, uint64_t gen, lm__team_fn fn, void *ctx, size_t n,
		unsigned slot)
{
	for (;;) {
		uint64_t c = atomic_load(&t->claim);
		size_t i;

		do {
			if (c >> GEN_SHIFT != gen || (c & ITEM_MASK) >= n)
				return;
		} while (!atomic_compare_exchange_weak(&t->claim, &c, c + 1));
		i = (size_t)(c & ITEM_MASK);
		fn(ctx, i, slot);
		if (atomic_fetch_add(&t->finished, 1) + 1 == n) {
			pthread_mutex_lock(&t->mu);
			pthread_cond_signal(&t->done);
			pthread_mutex_unlock(&t->mu);
		}
	}
}

typedef struct helper_arg {
	lm__team *t;
	unsigned slot;
} helper_arg;

static void *helper(void *arg)
{
	lm__team *t = ((helper_arg *)arg)->t;
	unsigned slot = ((helper_arg *)arg)->slot;
	uint64_t seen;
	int k;

	free(arg);
	pthread_mutex_lock(&t->mu);
	seen = t->gen;
	for (;;) {
		lm__team_fn fn;
		void *ctx;
		size_t n;

		while (t->gen == seen && !t->quit)
			pthread_cond_wait(&t->go, &t->mu);
		if (t->quit)
			break;
		seen = t->gen;
		fn = t->fn;
		ctx = t->ctx;
		n = t->n;
		pthread_mutex_unlock(&t->mu);
		run(t, seen, fn, ctx, n, slot);
		for (k = 0; k < SPIN && atomic_load(&t->posted) == seen; k++)
			relax();
		pthread_mutex_lock(&t->mu);
	}
	pthread_mutex_unlock(&t->mu);
	return NULL;
}

int lm__team_new(lm__team **out, unsigned helpers)
{
	lm__team *t = calloc(1, sizeof(*t));
	unsigned i;

	if (!t || (helpers && !(t->tid = calloc(helpers, sizeof(*t->tid))))) {
		free(t);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	if (pthread_mutex_init(&t->mu, NULL) != 0) {
		free(t->tid);
		free(t);
		return lm_error_set(LM_ENOMEM, "cannot make a mutex");
	}
	if (pthread_cond_init(&t->go, NULL) != 0 || pthread_cond_init(&t->done, NULL) != 0) {
		/* go is destroyed only when it was made: a second init failing
		 * is as good as out of memory, and rare enough to leak one. */
		pthread_mutex_destroy(&t->mu);
		free(t->tid);
		free(t);
		return lm_error_set(LM_ENOMEM, "cannot make a condition variable");
	}
	atomic_init(&t->claim, 0);
	atomic_init(&t->posted, 0);
	atomic_init(&t->finished, 0);
	for (i = 0; i < helpers; i++) {
		helper_arg *h = malloc(sizeof(*h));

		if (!h)
			break;
		h->t = t;
		h->slot = i + 1;
		if (pthread_create(&t->tid[i], NULL, helper, h) != 0) {
			free(h);
			break;
		}
		t->helpers++;
	}
	*out = t;
	return 0;
}

void lm__team_free(lm__team *t)
{
	unsigned i;

	if (!t)
		return;
	pthread_mutex_lock(&t->mu);
	t->quit = 1;
	pthread_cond_broadcast(&t->go);
	pthread_mutex_unlock(&t->mu);
	for (i = 0; i < t->helpers; i++)
		pthread_join(t->tid[i], NULL);
	pthread_cond_destroy(&t->go);
	pthread_cond_destroy(&t->done);
	pthread_mutex_destroy(&t->mu);
	free(t->tid);
	free(t);
}

unsigned lm__team_threads(const lm__team *t)
{
	return t ? t->helpers + 1 : 1;
}

void lm__team_for(lm__team *t, size_t n, lm__team_fn fn, void *ctx)
{
	uint64_t gen;
	size_t i;
	int k;

	if (!t || t->helpers == 0 || n < 2 || n > ITEM_MASK) {
		for (i = 0; i < n; i++)
			fn(ctx, i, 0);
		return;
	}
	pthread_mutex_lock(&t->mu);
	gen = t->gen = (t->gen + 1) & ITEM_MASK;
	t->fn = fn;
	t->ctx = ctx;
	t->n = n;
	atomic_store(&t->finished, 0);
	atomic_store(&t->claim, gen << GEN_SHIFT);
	atomic_store(&t->posted, gen);
	pthread_cond_broadcast(&t->go);
	pthread_mutex_unlock(&t->mu);
	run(t, gen, fn, ctx, n, 0);
	/* The helpers' items: each done before the loop returns, as the
	 * caller's data they read may change right after. */
	for (k = 0; k < SPIN && atomic_load(&t->finished) < n; k++)
		relax();
	if (atomic_load(&t->finished) < n) {
		pthread_mutex_lock(&t->mu);
		while (atomic_load(&t->finished) < n)
			pthread_cond_wait(&t->done, &t->mu);
		pthread_mutex_unlock(&t->mu);
	}
}
