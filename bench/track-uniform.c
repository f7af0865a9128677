/* bench/track-uniform: the baseline of `lasmap-pca track`, global
 * localization the way AMCL (ROS nav2_amcl) does it: a particle filter
 * whose particles start uniformly over the free space, moved by AMCL's
 * odometry model ("diff", alphas 0.2), weighted by the SAME scan
 * likelihood as the tracker (track-model.h: the likelihood field with
 * the rays' negative information, the same beams and evidence),
 * resampled after every scan with KLD sampling (AMCL's pf_err 0.01,
 * pf_z 0.99, 0.5 m × 0.5 m × 10 degree bins) between min and max
 * particles. It prints the lines `lasmap-pca track` prints, so that
 * bench/track-score.awk scores both alike: the pose is the weighted mean
 * of the particles near the best one (AMCL's best cluster), localized
 * when that cluster holds 95 % of the weight (the tracker's rule).
 *
 *   bench/track-uniform [--particles N] [--min-particles N] [--seed S]
 *                       [--max-scans K] WORLD LOG */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>
#include <lasmap/tracker.h>

#include "track-model.h"

typedef struct particle {
	lm_pose p;
	double w;
} particle;

static unsigned long long rng_state = 88172645463325252ULL;

static double uniform01(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return (double)((rng_state * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

static double gauss(double sigma)
{
	double u = uniform01(), v = uniform01();

	return sigma * sqrt(-2.0 * log(u > 1e-300 ? u : 1e-300)) * cos(2.0 * M_PI * v);
}

static double now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void die(const char *what)
{
	fprintf(stderr, "track-uniform: %s: %s\n", what, lm_error_detail());
	exit(1);
}

/* AMCL's sample_motion_odometry ("diff" model). */
static lm_pose move(const lm_pose *p, const lm_pose *step)
{
	const double a1 = 0.2, a2 = 0.2, a3 = 0.2, a4 = 0.2;
	double trans = hypot(step->x, step->y);
	double rot1 = trans < 0.01 ? 0.0 : atan2(step->y, step->x);
	double rot2 = lm_angle_wrap(step->theta - rot1);
	double r1 = fmin(fabs(rot1), fabs(lm_angle_wrap(rot1 - M_PI)));
	double r2 = fmin(fabs(rot2), fabs(lm_angle_wrap(rot2 - M_PI)));
	double h1 = rot1 - gauss(sqrt(a1 * r1 * r1 + a2 * trans * trans));
	double ht = trans - gauss(sqrt(a3 * trans * trans + a4 * r1 * r1 + a4 * r2 * r2));
	double h2 = rot2 - gauss(sqrt(a1 * r2 * r2 + a2 * trans * trans));
	lm_pose q;

	q.x = p->x + ht * cos(p->theta + h1);
	q.y = p->y + ht * sin(p->theta + h1);
	q.theta = lm_angle_wrap(p->theta + h1 + h2);
	return q;
}

/* KLD sampling's particle count for k occupied bins. */
static size_t kld_count(size_t k, size_t lo, size_t hi)
{
	const double err = 0.01, z = 2.326; /* pf_err, the 0.99 quantile */
	double a, n;

	if (k <= 1)
		return lo;
	a = 2.0 / (9.0 * (double)(k - 1));
	n = (double)(k - 1) / (2.0 * err) * pow(1.0 - a + sqrt(a) * z, 3.0);
	return n < (double)lo ? lo : n > (double)hi ? hi : (size_t)n;
}

static int cmp_key(const void *a, const void *b)
{
	unsigned long long x = *(const unsigned long long *)a, y = *(const unsigned long long *)b;

	return x < y ? -1 : x > y;
}

static size_t bins(const particle *ps, size_t n, unsigned long long *keys)
{
	size_t i, k = 0;

	for (i = 0; i < n; i++) {
		long bx = (long)floor(ps[i].p.x / 0.5), by = (long)floor(ps[i].p.y / 0.5);
		long bt = (long)floor(LM_RAD2DEG(lm_angle_wrap(ps[i].p.theta)) / 10.0);

		keys[i] = ((unsigned long long)(bx + 100000) << 40) ^
			  ((unsigned long long)(by + 100000) << 16) ^ (unsigned long long)(bt + 100);
	}
	qsort(keys, n, sizeof(*keys), cmp_key);
	for (i = 0; i < n; i++)
		k += i == 0 || keys[i] != keys[i - 1];
	return k;
}

int main(int argc, char **argv)
{
	lm_tracker_options to = LM_TRACKER_OPTIONS_INIT;
	lm__track_params tp;
	lm__track_model m;
	lm__track_beams b;
	lm_world *w = NULL;
	lm_carmen_reader *log = NULL;
	lm_carmen_record rec;
	lm_scanset_info g;
	particle *ps, *next;
	unsigned long long *keys;
	size_t np = 5000, lo = 500, hi = 5000, max_scans = (size_t)-1, scans = 0, nfree = 0;
	size_t i, j, localized = 0, width, height;
	lm_pose last = { 0, 0, 0 };
	double spent = 0.0;
	int a;

	for (a = 1; a + 2 < argc; a += 2) {
		if (!strcmp(argv[a], "--particles"))
			np = hi = strtoul(argv[a + 1], NULL, 10);
		else if (!strcmp(argv[a], "--min-particles"))
			lo = strtoul(argv[a + 1], NULL, 10);
		else if (!strcmp(argv[a], "--seed"))
			rng_state ^= strtoull(argv[a + 1], NULL, 10) * 0x9E3779B97F4A7C15ULL;
		else if (!strcmp(argv[a], "--max-scans"))
			max_scans = strtoul(argv[a + 1], NULL, 10);
		else
			break;
	}
	if (argc - a != 2 || lo < 1 || hi < lo) {
		fprintf(stderr, "usage: track-uniform [--particles N] [--min-particles N] [--seed S] "
				"[--max-scans K] WORLD LOG\n");
		return 2;
	}
	if (lm_world_load(&w, argv[a], NULL) < 0)
		die(argv[a]);
	tp.sigma_m = to.sigma_m;
	tp.floor = to.floor;
	tp.through_m = to.through_m;
	tp.through_likelihood = to.through_likelihood;
	if (lm__track_model_init(&m, w, &tp) < 0)
		die("the likelihood");
	if (lm_carmen_open(&log, argv[a + 1], NULL) < 0)
		die(argv[a + 1]);
	ps = malloc(hi * sizeof(*ps));
	next = malloc(hi * sizeof(*next));
	keys = malloc(hi * sizeof(*keys));
	if (!ps || !next || !keys)
		return 1;
	/* Uniform over the free cells, uniform heading. */
	width = lm_world_width(w);
	height = lm_world_height(w);
	nfree = lm_world_count(w, LM_CELL_FREE);
	if (nfree == 0)
		return 1;
	{
		size_t *cells = malloc(nfree * sizeof(*cells)), c, k = 0;
		double res = lm_world_resolution(w);

		if (!cells)
			return 1;
		for (c = 0; c < width * height; c++)
			if (lm_world_cell(w, (long)(c % width), (long)(c / width)) == LM_CELL_FREE)
				cells[k++] = c;
		for (i = 0; i < np; i++) {
			size_t at = cells[(size_t)(uniform01() * (double)nfree) % nfree];
			lm_point q = lm_world_cell_center(w, (long)(at % width), (long)(at / width));

			ps[i].p.x = q.x + res * (uniform01() - 0.5);
			ps[i].p.y = q.y + res * (uniform01() - 0.5);
			ps[i].p.theta = M_PI * (2.0 * uniform01() - 1.0);
			ps[i].w = 1.0 / (double)np;
		}
		free(cells);
	}
	while (scans < max_scans && lm_carmen_next(log, &rec) > 0) {
		float r[LM_SCAN_MAX_RAYS];
		lm_pose step, best, mean;
		double t0 = now_s(), top = -INFINITY, sum = 0.0, here = 0.0, sx = 0, sy = 0, sc = 0,
		       ss = 0, acc, u;
		size_t n, bi = 0;

		if (!rec.scan)
			continue;
		n = lm_scan_size(rec.scan);
		g.rays = n;
		g.start_angle = lm_scan_start_angle(rec.scan);
		g.step = lm_scan_step(rec.scan);
		g.max_range = lm_scan_max_range(rec.scan);
		for (i = 0; i < n; i++)
			r[i] = lm_scan_status(rec.scan, i) == LM_RAY_VALID ? (float)lm_scan_range(rec.scan, i)
									    : INFINITY;
		lm__track_beams_pick(&b, r, &g, to.beams, to.max_range_m);
		step = lm_pose_between(&last, &rec.odom);
		last = rec.odom;
		for (i = 0; i < np; i++) {
			if (scans)
				ps[i].p = move(&ps[i].p, &step);
			ps[i].w = to.evidence * lm__track_score(&m, &b, &ps[i].p, NULL);
			if (ps[i].w > top) {
				top = ps[i].w;
				bi = i;
			}
		}
		for (i = 0; i < np; i++)
			sum += ps[i].w = exp(ps[i].w - top);
		best = ps[bi].p;
		for (i = 0; i < np; i++) {
			ps[i].w /= sum;
			if (hypot(ps[i].p.x - best.x, ps[i].p.y - best.y) <= 1.0 &&
			    fabs(lm_angle_wrap(ps[i].p.theta - best.theta)) <= LM_DEG2RAD(30.0)) {
				here += ps[i].w;
				sx += ps[i].w * ps[i].p.x;
				sy += ps[i].w * ps[i].p.y;
				sc += ps[i].w * cos(ps[i].p.theta);
				ss += ps[i].w * sin(ps[i].p.theta);
			}
		}
		mean.x = sx / here;
		mean.y = sy / here;
		mean.theta = atan2(ss, sc);
		/* Low-variance resampling into the KLD count. */
		{
			size_t want = kld_count(bins(ps, np, keys), lo, hi);

			u = uniform01() / (double)want;
			acc = ps[0].w;
			for (i = 0, j = 0; i < want; i++) {
				double target = u + (double)i / (double)want;

				while (target > acc && j + 1 < np)
					acc += ps[++j].w;
				next[i] = ps[j];
			}
			memcpy(ps, next, want * sizeof(*ps));
			np = want;
		}
		spent += now_s() - t0;
		localized += here >= to.localized_share;
		printf("%.6f %.4f %.4f %.3f %s %zu\n", isfinite(rec.timestamp) ? rec.timestamp
			       : (double)scans, mean.x, mean.y, LM_RAD2DEG(mean.theta),
		       here >= to.localized_share ? "localized" : "ambiguous", np);
		scans++;
	}
	fprintf(stderr, "track-uniform: %zu scans: localized %.1f %%; %.2f ms per scan\n", scans,
		scans ? 100.0 * (double)localized / (double)scans : 0.0,
		scans ? 1e3 * spent / (double)scans : 0.0);
	free(ps);
	free(next);
	free(keys);
	lm_carmen_close(log);
	lm__track_model_free(&m);
	lm_world_free(w);
	return 0;
}
