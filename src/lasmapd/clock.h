/* Clocks of lasmapd: monotonic for timeouts, real time for timestamps
 * (the LMS driver stamps scans with CLOCK_REALTIME). */
#ifndef LMD_CLOCK_H
#define LMD_CLOCK_H

#include <time.h>

static inline double lmd_mono(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static inline double lmd_realtime(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

#endif
