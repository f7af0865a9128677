/* bench/pca: the PCA localization on the office demo world's default
 * grid (0.5 m, 1 degree: 272,160 scans of 361 beams): reading the set
 * beside building its PCA, the covariance's GFLOP/s beside a plain sgemm
 * of the same shape on the same blocks, plain localizations per second
 * and the time of a verified localization, all measured in one run
 * (docs/BENCHMARKS.md). The set lives under $TMPDIR and is removed.
 *
 *   bench/pca [STEP_M [HEADING_DEG [QUERIES]]]   (0.5, 1, 1000) */
#include "config.h"

#include <cblas.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include <lasmap.h>

#include "pca-sim.h"
#include "test-util.h"
#include "bench-clock.h"

#define REPEATS 3
#define BLOCK 4096
#define COV_BLOCKS 16
#define VERIFIED_QUERIES 100

/* The set is removed whatever happens. */
static char tmp_dir[4096], tmp_set[4200];

static void cleanup(void)
{
	if (tmp_set[0])
		unlink(tmp_set);
	if (tmp_dir[0])
		rmdir(tmp_dir);
}

static void need(int rc, const char *what)
{
	if (rc < 0) {
		fprintf(stderr, "bench/pca: %s: %s\n", what, lm_error_detail());
		exit(1);
	}
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double median(double *v, size_t n)
{
	qsort(v, n, sizeof(*v), cmp_double);
	return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

/* The grid set of the world, written in blocks. */
static size_t write_grid(const char *path, const lm_world *w, double step,
			 double heading)
{
	lm_lms_model m = LM_LMS_MODEL_INIT;
	lm_scanset_writer *wr = NULL;
	lm_raycaster *rc = NULL;
	lm_scanset_info g;
	lm_pose *poses;
	size_t n, i, done;
	float *r;

	m.noise_m = 0.0;
	lm_lms_model_geometry(&g, &m);
	n = tu_grid_poses(w, step, heading, 0.2, &poses);
	r = malloc(BLOCK * g.rays * sizeof(*r));
	if (!r)
		abort();
	need(lm_raycaster_new(&rc, w, NULL), "ray caster");
	need(lm_scanset_writer_open(&wr, path, &g, LM_SCANSET_BINARY), path);
	for (done = 0; done < n; done += BLOCK) {
		size_t take = n - done < BLOCK ? n - done : BLOCK;

		need(lm_lms_simulate(&m, rc, poses + done, take, done, r), "simulation");
		for (i = 0; i < take; i++)
			need(lm_scanset_writer_add(wr, &poses[done + i], r + i * g.rays), path);
	}
	need(lm_scanset_writer_close(wr), path);
	free(r);
	free(poses);
	lm_raycaster_free(rc);
	return n;
}

/* Scans between the grid points: 1 cm noise, 10 % of the beams occluded. */
static float *make_queries(const lm_world *w, double step, size_t q, lm_pose *truth)
{
	lm_lms_model m = LM_LMS_MODEL_INIT;
	lm_raycaster *rc = NULL;
	float *r = malloc(q * m.beams * sizeof(*r));
	size_t i;

	if (!r)
		abort();
	need(lm_raycaster_new(&rc, w, NULL), "ray caster");
	tu_seed(2024);
	m.seed = 2024;
	for (i = 0; i < q; i++)
		truth[i] = tu_between_pose(w, step, 0.2);
	need(lm_lms_simulate(&m, rc, truth, q, 0, r), "simulation");
	for (i = 0; i < q; i++)
		tu_occlude(r + i * m.beams, m.beams, 0.1, 0.5, 2.0);
	lm_raycaster_free(rc);
	return r;
}

/* Stream the whole set through the reader: the baseline. */
static double time_read(const char *path)
{
	static float buf[BLOCK * LM_SCAN_MAX_RAYS];
	static lm_pose poses[BLOCK];
	lm_scanset_reader *r = NULL;
	double t0 = bench_wall_s();
	size_t got;

	need(lm_scanset_reader_open(&r, path), path);
	do
		need(lm_scanset_reader_read_block(r, poses, buf, BLOCK, &got), path);
	while (got > 0);
	lm_scanset_reader_close(r);
	return bench_wall_s() - t0;
}

static double minimum(const double *v, size_t n)
{
	double m = v[0];
	size_t i;

	for (i = 1; i < n; i++)
		if (v[i] < m)
			m = v[i];
	return m;
}

/* The covariance of COV_BLOCKS blocks in memory (its phase of a build),
 * and sgemm and ssyrk of the same shape on the same blocks, interleaved,
 * with `threads` BLAS threads. */
#define COV_REPEATS 5

static void covariance_vs_sgemm(const float *x, const lm_scanset_info *in, int threads)
{
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	double tc[COV_REPEATS], tg[COV_REPEATS], ts[COV_REPEATS], n, rows, fc, fg, fs;
	float *c;
	size_t b, k, rays = in->rays;
	lm_pca *p;

	n = (double)rays;
	rows = (double)COV_BLOCKS * BLOCK;
	c = malloc(rays * rays * sizeof(*c));
	if (!c)
		abort();
	o.eigens = 1;
	lm_pca_blas_threads(threads);
	for (k = 0; k < COV_REPEATS; k++) {
		double t0 = bench_wall_s();

		for (b = 0; b < COV_BLOCKS; b++)
			cblas_sgemm(CblasRowMajor, CblasTrans, CblasNoTrans, (int)rays, (int)rays,
				    BLOCK, 1.0f, x + b * BLOCK * rays, (int)rays,
				    x + b * BLOCK * rays, (int)rays, 0.0f, c, (int)rays);
		tg[k] = bench_wall_s() - t0;
		need(lm_pca_build_rows(&p, x, NULL, (size_t)rows, in, &o), "covariance");
		tc[k] = lm_pca_build_timing(p).covariance_s;
		lm_pca_free(p);
		t0 = bench_wall_s();
		for (b = 0; b < COV_BLOCKS; b++)
			cblas_ssyrk(CblasRowMajor, CblasUpper, CblasTrans, (int)rays, BLOCK, 1.0f,
				    x + b * BLOCK * rays, (int)rays, 0.0f, c, (int)rays);
		ts[k] = bench_wall_s() - t0;
	}
	/* Useful work: ssyrk's upper triangle and diagonal, n(n+1)/2 dot
	 * products of `rows` multiply-adds; sgemm's n² of them. */
	fc = rows * n * (n + 1.0) / minimum(tc, COV_REPEATS) / 1e9;
	fg = rows * 2.0 * n * n / minimum(tg, COV_REPEATS) / 1e9;
	fs = rows * n * (n + 1.0) / minimum(ts, COV_REPEATS) / 1e9;
	printf(" %d BLAS thread%s, best (median) of %d, interleaved:\n", threads,
	       threads > 1 ? "s" : "", COV_REPEATS);
	printf("  covariance pass (clamp, centre, ssyrk, sums):   %6.1f GFLOP/s (%.3f s, median %.3f s)\n",
	       fc, minimum(tc, COV_REPEATS), median(tc, COV_REPEATS));
	printf("  plain sgemm A^T A on the same blocks:           %6.1f GFLOP/s (%.3f s, median %.3f s)\n",
	       fg, minimum(tg, COV_REPEATS), median(tg, COV_REPEATS));
	printf("  bare ssyrk on the same blocks:                  %6.1f GFLOP/s (%.3f s)\n", fs,
	       minimum(ts, COV_REPEATS));
	printf("  covariance / sgemm: %.0f %% of the GFLOP/s; the covariance takes %.0f %% of sgemm's time\n",
	       100.0 * fc / fg, 100.0 * minimum(tc, COV_REPEATS) / minimum(tg, COV_REPEATS));
	free(c);
}

static void covariance_rounds(const char *path, int blas_default)
{
	lm_scanset_reader *r = NULL;
	const lm_scanset_info *in;
	size_t got, i, rows = (size_t)COV_BLOCKS * BLOCK;
	float *x;

	need(lm_scanset_reader_open(&r, path), path);
	in = lm_scanset_reader_info(r);
	x = malloc(rows * in->rays * sizeof(*x));
	if (!x)
		abort();
	need(lm_scanset_reader_read_block(r, NULL, x, rows, &got), path);
	for (i = 0; i < got * in->rays; i++)
		if (!(x[i] < (float)in->max_range))
			x[i] = (float)in->max_range;
	printf("covariance of %zu scans of %zu rays in memory (%d blocks of %d):\n", got,
	       in->rays, COV_BLOCKS, BLOCK);
	covariance_vs_sgemm(x, in, 1);
	if (blas_default > 1)
		covariance_vs_sgemm(x, in, blas_default);
	lm_pca_blas_threads(blas_default);
	free(x);
	lm_scanset_reader_close(r);
}

/* Read the whole set into one array, as the original did: the baseline
 * that includes filling fresh memory. */
static double time_read_all(const char *path, size_t m, size_t n)
{
	lm_scanset_reader *r = NULL;
	double t0 = bench_wall_s();
	float *x = malloc(m * n * sizeof(*x));
	lm_pose *p = malloc(m * sizeof(*p));
	size_t got;

	if (!x || !p)
		abort();
	need(lm_scanset_reader_open(&r, path), path);
	need(lm_scanset_reader_read_block(r, p, x, m, &got), path);
	lm_scanset_reader_close(r);
	t0 = bench_wall_s() - t0;
	free(x);
	free(p);
	return t0;
}

/* Fill fresh memory of the build's result size: on some virtual machines
 * the first touch of a page costs far more than the arithmetic. */
static double time_fresh(size_t bytes)
{
	double t0 = bench_wall_s();
	volatile unsigned char *b = malloc(bytes);
	size_t i;

	if (!b)
		abort();
	for (i = 0; i < bytes; i += 4096)
		b[i] = 1;
	t0 = bench_wall_s() - t0;
	free((void *)b);
	return t0;
}

static lm_pca *build_vs_read(const char *path, size_t m, int blas_default)
{
	int threads[2] = { 0, blas_default }, nt = blas_default > 1 ? 2 : 1, i;
	long cpus = sysconf(_SC_NPROCESSORS_ONLN);
	double tr[REPEATS], ta[REPEATS], tb[2][REPEATS], cb[2][REPEATS], cr[REPEATS];
	double tf[REPEATS];
	double mr, ma;
	lm_pca_timing t[2];
	lm_pca *p = NULL;
	size_t k, n = 361;

	threads[0] = cpus > 2 ? (int)cpus - 1 : 1;
	if (threads[1] == threads[0])
		nt = 1;
	for (k = 0; k < REPEATS; k++) {
		double c0 = bench_cpu_s();

		tr[k] = time_read(path);
		cr[k] = bench_cpu_s() - c0;
		ta[k] = time_read_all(path, m, n);
		for (i = 0; i < nt; i++) {
			double t0;

			lm_pca_blas_threads(threads[i]);
			lm_pca_free(p);
			c0 = bench_cpu_s();
			t0 = bench_wall_s();
			need(lm_pca_build(&p, path, NULL), "build");
			tb[i][k] = bench_wall_s() - t0;
			cb[i][k] = bench_cpu_s() - c0;
			t[i] = lm_pca_build_timing(p);
		}
		tf[k] = time_fresh(m * (lm_pca_eigens(p) * sizeof(float) + sizeof(lm_pose)));
	}
	lm_pca_blas_threads(blas_default);
	mr = median(tr, REPEATS);
	ma = median(ta, REPEATS);
	printf("set of %zu scans of %zu rays (%.0f MB); median (best) of %d, alternating:\n", m,
	       lm_pca_dim(p), (double)m * (24.0 + 4.0 * (double)lm_pca_dim(p)) / 1e6, REPEATS);
	printf("  read the set, streamed in blocks:  %6.3f s (%.3f), CPU %.3f s\n", mr,
	       minimum(tr, REPEATS), median(cr, REPEATS));
	printf("  read the set into one array:       %6.3f s (%.3f)\n", ma, minimum(ta, REPEATS));
	for (i = 0; i < nt; i++) {
		double mb = median(tb[i], REPEATS), best = minimum(tb[i], REPEATS);

		printf("  build, %d BLAS thread%s%s: %6.3f s (%.3f) = %.2f x streamed (best %.2f), %.2f x into memory; CPU %.3f s\n",
		       threads[i], threads[i] > 1 ? "s" : "", i == 0 ? " (lasmap-pca)" : "",
		       mb, best, mb / mr, best / minimum(tr, REPEATS), mb / ma,
		       median(cb[i], REPEATS));
		printf("      last build: covariance pass %.3f s, eigenvectors %.3f s, projection pass %.3f s; reading beside them %.3f s\n",
		       t[i].covariance_s, t[i].eigen_s, t[i].projection_s, t[i].read_s);
	}
	printf("  first touch of fresh memory the size of the result (%.0f MB): %.3f s;\n"
	       "      the build without it: %.2f x streamed\n",
	       (double)m * (double)(lm_pca_eigens(p) * sizeof(float) + sizeof(lm_pose)) / 1e6,
	       median(tf, REPEATS), (median(tb[0], REPEATS) - median(tf, REPEATS)) / mr);
	printf("  kept %zu eigenvectors, %.2f %% of the variance\n", lm_pca_eigens(p),
	       100.0 * lm_pca_variance_held(p));
	return p;
}

static void plain_rate(const lm_pca *p, const float *qr, size_t nq)
{
	size_t single = nq < 200 ? nq : 200, i, k;
	lm_pca_candidate *c = malloc(nq * sizeof(*c));
	double tb[REPEATS], t0, ts, c0 = bench_cpu_s(), cpu;

	if (!c)
		abort();
	for (k = 0; k < REPEATS; k++) {
		t0 = bench_wall_s();
		need(lm_pca_localize_batch(c, 1, p, qr, nq), "batch");
		tb[k] = bench_wall_s() - t0;
	}
	cpu = (bench_cpu_s() - c0) / (double)(REPEATS * nq);
	t0 = bench_wall_s();
	for (i = 0; i < single; i++)
		need(lm_pca_localize(c, 1, p, qr + i * lm_pca_dim(p)), "localize");
	ts = bench_wall_s() - t0;
	printf("  batch (sgemm, %zu queries, best (median) of %d): %7.0f (%.0f) queries/s, %.2f ms CPU per query\n",
	       nq, REPEATS, (double)nq / minimum(tb, REPEATS), (double)nq / median(tb, REPEATS),
	       1e3 * cpu);
	printf("  one at a time (sgemv, %zu queries):             %7.0f queries/s\n", single,
	       (double)single / ts);
	free(c);
}

static void verified_time(const lm_pca *p, const lm_world *w, const float *qr,
			  const lm_pose *truth, size_t nq)
{
	lm_pca_locator *loc = NULL;
	lm_pca_candidate c;
	double *t = malloc(nq * sizeof(*t)), sum = 0.0, c0;
	size_t i, good = 0;

	need(lm_pca_locator_new(&loc, p, w, NULL), "locator");
	c0 = bench_cpu_s();
	for (i = 0; i < nq; i++) {
		double t0 = bench_wall_s();

		need(lm_pca_locate(loc, &c, 1, qr + i * lm_pca_dim(p)), "locate");
		t[i] = bench_wall_s() - t0;
		sum += t[i];
		good += hypot(c.pose.x - truth[i].x, c.pose.y - truth[i].y) <= 0.5 &&
			fabs(lm_angle_wrap(c.pose.theta - truth[i].theta)) <= LM_DEG2RAD(10);
	}
	printf("  %5.1f ms mean, %5.1f ms median, %5.1f ms CPU per query; %zu of %zu within 0.5 m and 10 deg\n",
	       1e3 * sum / (double)nq, 1e3 * median(t, nq),
	       1e3 * (bench_cpu_s() - c0) / (double)nq, good, nq);
	lm_pca_locator_free(loc);
	free(t);
}

int main(int argc, char **argv)
{
	double step = argc > 1 ? atof(argv[1]) : 0.5, heading = argc > 2 ? atof(argv[2]) : 1.0;
	size_t nq = argc > 3 ? (size_t)atol(argv[3]) : 1000, m, vq;
	const char *base = getenv("TMPDIR");
	char *dir = tmp_dir, *set = tmp_set, world[4200];
	int blas_default = lm_pca_blas_threads(0);
	lm_pose *truth;
	lm_world *w = NULL;
	lm_pca *p;
	float *qr;
	double t0;

	if (!(step > 0.0) || !(heading > 0.0) || nq < 1) {
		fprintf(stderr, "usage: bench/pca [STEP_M [HEADING_DEG [QUERIES]]]\n");
		return 2;
	}
	snprintf(dir, sizeof(tmp_dir), "%s/lasmap-bench-pca-XXXXXX", base && *base ? base : "/tmp");
	if (!mkdtemp(dir)) {
		perror(dir);
		return 1;
	}
	atexit(cleanup);
	snprintf(set, sizeof(tmp_set), "%s/grid.lss", dir);
	snprintf(world, sizeof(world), "%s/data/office.yaml", TOP_SRCDIR);
	need(lm_world_load(&w, world, NULL), world);
	printf("bench/pca: office world, grid %g m x %g deg, BLAS threads %d\n", step, heading,
	       blas_default);
	t0 = bench_wall_s();
	m = write_grid(set, w, step, heading);
	printf("  simulated and wrote the set in %.1f s\n", bench_wall_s() - t0);
	truth = malloc(nq * sizeof(*truth));
	if (!truth)
		abort();
	qr = make_queries(w, step, nq, truth);

	p = build_vs_read(set, m, blas_default);
	covariance_rounds(set, blas_default);
	need(lm_pca_set_world(p, world), world);

	printf("plain localization of scans between the grid points (1 cm noise, 10 %% occluded):\n");
	plain_rate(p, qr, nq);
	if (blas_default > 1) {
		lm_pca_blas_threads(1);
		printf(" with 1 BLAS thread:\n");
		plain_rate(p, qr, nq);
		lm_pca_blas_threads(blas_default);
	}
	vq = nq < VERIFIED_QUERIES ? nq : VERIFIED_QUERIES;
	printf("verified localization (default options, %zu queries):\n", vq);
	if (blas_default > 0) {
		lm_pca_blas_threads(1);
		printf(" 1 BLAS thread (as lasmap-pca):\n");
		verified_time(p, w, qr, truth, vq);
		lm_pca_blas_threads(blas_default);
		printf(" %d BLAS threads:\n", blas_default);
	}
	verified_time(p, w, qr, truth, vq);

	lm_pca_free(p);
	lm_world_free(w);
	free(qr);
	free(truth);
	return 0;
}
