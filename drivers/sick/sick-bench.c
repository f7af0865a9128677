/*
 * sick-bench: scans per second and delivery latency of the LMS driver
 * reading the emulator over a real pty, at each line rate and variant.
 *
 *   sick-bench [SECONDS]     (default 5 per configuration)
 *
 * Latency is the time from the emulator's write() of a scan telegram's
 * last byte (paced at the line rate) to lm_sick_read_scan() returning the
 * decoded scan, both on CLOCK_REALTIME. Each scan carries its number in
 * beam 0 (in mm), so the two ends are matched exactly.
 */
#include "config.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>

#include "lm-sick-emu.h"
#include "lm-sick.h"

#define MAX_SCANS 8000

typedef struct bench {
	pthread_mutex_t mu;
	uint64_t calls;
	double sent[MAX_SCANS + 1];
} bench;

static int numbered_source(void *payload, const lm_pose *pose, lm_scan *scan)
{
	bench *b = payload;
	uint64_t k;

	pthread_mutex_lock(&b->mu);
	k = ++b->calls;
	pthread_mutex_unlock(&b->mu);
	lm_sick_emu_room_source(NULL, pose, scan);
	/* Scan number k is the emulator's k-th scan telegram. */
	return lm_scan_set_range(scan, 0, (double)(k % MAX_SCANS) / 1000.0);
}

static void on_sent(void *payload, uint64_t k, double t)
{
	bench *b = payload;

	pthread_mutex_lock(&b->mu);
	b->sent[k % MAX_SCANS] = t;
	pthread_mutex_unlock(&b->mu);
}

static double wall(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_REALTIME, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static int run(long baud, int res, double seconds)
{
	static bench b;
	static double lat[MAX_SCANS], stamp[MAX_SCANS];
	lm_sick_emu_options eo = LM_SICK_EMU_OPTIONS_INIT;
	lm_sick_options o = LM_SICK_OPTIONS_INIT;
	double t_first = 0.0, t_last = 0.0, t_end;
	lm_sick_emu *e;
	lm_sick *s;
	size_t n = 0;
	int rc;

	memset(&b, 0, sizeof(b));
	pthread_mutex_init(&b.mu, NULL);
	eo.source = numbered_source;
	eo.source_payload = &b;
	eo.sent = on_sent;
	eo.sent_payload = &b;
	if ((rc = lm_sick_emu_start(&e, &eo)) < 0) {
		fprintf(stderr, "sick-bench: %s\n", lm_error_detail());
		return rc;
	}
	o.baud = baud;
	o.res_cdeg = res;
	o.units = LM_SICK_UNITS_MM_8M;
	if ((rc = lm_sick_open(&s, lm_sick_emu_path(e), &o)) < 0) {
		fprintf(stderr, "sick-bench: %s\n", lm_error_detail());
		lm_sick_emu_free(e);
		return rc;
	}
	t_end = wall() + seconds;
	while (wall() < t_end && n < MAX_SCANS) {
		lm_scan *scan = NULL;
		double t_api, t_sent;
		long k;

		if ((rc = lm_sick_read_scan(&scan, s, 2000)) < 0) {
			fprintf(stderr, "sick-bench: %s\n", lm_error_detail());
			break;
		}
		t_api = wall();
		k = lround(lm_scan_range(scan, 0) * 1000.0);
		/* The emulator notes the time just after its write(); the scan
		 * may be decoded here before that note is taken. */
		do {
			pthread_mutex_lock(&b.mu);
			t_sent = b.sent[k];
			b.sent[k] = 0.0;
			pthread_mutex_unlock(&b.mu);
		} while (t_sent == 0.0 && wall() < t_api + 0.1);
		if (n == 0)
			t_first = lm_scan_timestamp(scan);
		t_last = lm_scan_timestamp(scan);
		lat[n] = (t_api - t_sent) * 1000.0;
		stamp[n] = (lm_scan_timestamp(scan) - t_sent) * 1000.0;
		n++;
		lm_scan_free(scan);
	}
	lm_sick_close(s);
	lm_sick_emu_free(e);
	pthread_mutex_destroy(&b.mu);
	if (n < 3)
		return -1;
	qsort(lat, n, sizeof(*lat), cmp_double);
	qsort(stamp, n, sizeof(*stamp), cmp_double);
	printf("%7ld  %4zu  %8.2f  %6zu  %8.3f  %8.3f  %8.3f  %8.3f\n", baud,
	       lm_sick_variant_values(180, res), (double)(n - 1) / (t_last - t_first), n,
	       lat[n / 2], lat[(size_t)(0.99 * (double)(n - 1))], lat[n - 1], stamp[n / 2]);
	fflush(stdout);
	return 0;
}

int main(int argc, char **argv)
{
	static const struct { long baud; int res; } cases[] = {
		{ 9600, 50 }, { 38400, 50 }, { 38400, 100 }, { 500000, 50 }, { 500000, 100 },
	};
	double seconds = argc > 1 ? atof(argv[1]) : 5.0;
	size_t i;
	int bad = 0;

	if (!(seconds > 0.0)) {
		fprintf(stderr, "usage: sick-bench [SECONDS]\n");
		return 2;
	}
	printf("   baud  rays  scans/s  scans  lat_p50  lat_p99  lat_max  stamp_p50   (ms)\n");
	for (i = 0; i < sizeof(cases) / sizeof(cases[0]); i++)
		bad |= run(cases[i].baud, cases[i].res, seconds) < 0;
	return bad;
}
