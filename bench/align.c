/* bench/align: alignments per second of the histogram method and of the
 * refined method on 361-ray scans of synthetic indoor scenes, single
 * threaded, measured side by side on the same pairs. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

#include <lasmap.h>

#include "scene.h"
#include "test-util.h"
#include "bench-clock.h"

#define PAIRS 60

/* Run every pair `reps` times with one method; returns pairs per second
 * of processor time, and of wall time in *wall. */
static double rate(lm_align_method method, lm_scan **a, lm_scan **b, int reps,
		   double *wall)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al;
	lm_align_result r;
	double t0, w0, el;
	int i, k;

	o.method = method;
	if (lm_aligner_new(&al, &o) < 0)
		abort();
	w0 = bench_wall_s();
	t0 = bench_cpu_s();
	for (k = 0; k < reps; k++)
		for (i = 0; i < PAIRS; i++)
			lm_aligner_run(al, &r, a[i], b[i], NULL);
	el = bench_cpu_s() - t0;
	*wall = (double)(reps * PAIRS) / (bench_wall_s() - w0);
	lm_aligner_free(al);
	return (double)(reps * PAIRS) / el;
}

int main(void)
{
	lm_scan *a[PAIRS], *b[PAIRS];
	tu_scene sc[3];
	double h, rf, hw, rw;
	int i;

	tu_scene_room(&sc[0]);
	tu_scene_corridor(&sc[1]);
	tu_scene_clutter(&sc[2], 42);
	tu_seed(77);
	for (i = 0; i < PAIRS; i++) {
		const tu_scene *s = &sc[i % 3];
		lm_pose p, m, q;

		do {
			p = tu_scene_random_pose(s, 0.4);
			m.x = tu_uniform(-0.5, 0.5);
			m.y = tu_uniform(-0.5, 0.5);
			m.theta = LM_DEG2RAD(tu_uniform(-40, 40));
			q = lm_pose_compose(&p, &m);
		} while (!tu_scene_is_free(s, q.x, q.y, 0.4));
		a[i] = tu_scene_scan(s, &p, 361, 180, 8.191, 0.01);
		b[i] = tu_scene_scan(s, &q, 361, 180, 8.191, 0.01);
	}
	rate(LM_ALIGN_HISTOGRAM, a, b, 2, &hw); /* warm up */
	h = rate(LM_ALIGN_HISTOGRAM, a, b, 50, &hw);
	rf = rate(LM_ALIGN_REFINED, a, b, 3, &rw);
	printf("bench/align: 361-ray pairs, one thread, %d pairs (per processor second;\n"
	       "             per wall second in brackets, which counts the machine's load)\n",
	       PAIRS);
	printf("  histogram method: %8.0f pairs/s (%.1f us/pair)  [%.0f pairs/s]\n", h,
	       1e6 / h, hw);
	printf("  refined method:   %8.0f pairs/s (%.2f ms/pair)  [%.0f pairs/s]\n", rf,
	       1e3 / rf, rw);
	printf("  refined / histogram time ratio: %.1f\n", h / rf);
	for (i = 0; i < PAIRS; i++) {
		lm_scan_free(a[i]);
		lm_scan_free(b[i]);
	}
	return 0;
}
