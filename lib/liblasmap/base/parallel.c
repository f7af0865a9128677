/* A parallel loop over an index range with pthreads. */
#include "config.h"

#include <pthread.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <unistd.h>

#include "parallel.h"

typedef struct job {
	atomic_size_t next;
	size_t n, chunk;
	lm__range_fn fn;
	void *ctx;
} job;

unsigned lm__online_cpus(void)
{
	long n = sysconf(_SC_NPROCESSORS_ONLN);

	return n >= 1 ? (unsigned)n : 1u;
}

static void *worker(void *arg)
{
	job *j = arg;

	for (;;) {
		size_t b = atomic_fetch_add(&j->next, j->chunk);

		if (b >= j->n)
			break;
		j->fn(j->ctx, b, b + j->chunk < j->n ? b + j->chunk : j->n);
	}
	return NULL;
}

void lm__parallel_for(size_t n, size_t chunk, unsigned threads,
		      lm__range_fn fn, void *ctx)
{
	pthread_t *tid = NULL;
	unsigned started = 0, i;
	job j;

	if (n == 0)
		return;
	if (chunk == 0)
		chunk = 1;
	if ((size_t)threads > (n + chunk - 1) / chunk)
		threads = (unsigned)((n + chunk - 1) / chunk);
	atomic_init(&j.next, 0);
	j.n = n;
	j.chunk = chunk;
	j.fn = fn;
	j.ctx = ctx;
	if (threads > 1 && (tid = malloc((threads - 1) * sizeof(*tid))))
		for (i = 0; i + 1 < threads; i++)
			if (pthread_create(&tid[started], NULL, worker, &j) == 0)
				started++;
	worker(&j);
	for (i = 0; i < started; i++)
		pthread_join(tid[i], NULL);
	free(tid);
}
