/* Clocks of the benchmarks (s). On a shared machine the processor time
 * of this process measures it alone; the wall clock counts the others. */
#ifndef LM_BENCH_CLOCK_H
#define LM_BENCH_CLOCK_H

#include <time.h>

static inline double bench_clock_s(clockid_t id)
{
	struct timespec ts;

	clock_gettime(id, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static inline double bench_wall_s(void)
{
	return bench_clock_s(CLOCK_MONOTONIC);
}

static inline double bench_cpu_s(void)
{
	return bench_clock_s(CLOCK_PROCESS_CPUTIME_ID);
}

#endif
