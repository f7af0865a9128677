/* A parallel loop over an index range with pthreads. Not installed. */
#ifndef LM_PARALLEL_H
#define LM_PARALLEL_H

#include <stddef.h>

/* Work on indices [begin, end). */
typedef void (*lm__range_fn)(void *ctx, size_t begin, size_t end);

/* Number of online CPUs (>= 1). */
unsigned lm__online_cpus(void);

/* Call fn over [0, n) in chunks of `chunk` indices handed out to up to
 * `threads` threads (the caller's included) as each finishes its last one.
 * Falls back to fewer threads if some cannot be started; the work is done
 * either way. */
void lm__parallel_for(size_t n, size_t chunk, unsigned threads,
		      lm__range_fn fn, void *ctx);

#endif
