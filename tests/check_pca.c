/* PCA localization: the seed's test vector, the variance rule, the file
 * format and its failures, and localization in a small world. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include <lasmap.h>

#include "lazy-blas.h" /* internal: BLAS opened on first use */
#include "lazy-lib.h"
#include "pca-field.h" /* internal: the likelihood field */
#include "pca-grid.h"  /* internal: grid poses scored from a table */
#include "pca-private.h" /* internal: the eigenspace's nearest search */
#include "pca-sim.h"
#include "test-util.h"

/* ------------------------------------------------ the seed's example */

/* Table 3.2 of the seed: ten 2-D points. */
static const float table32[20] = {
	2.5f, 2.4f, 0.5f, 0.7f, 2.2f, 2.9f, 1.9f, 2.2f, 3.1f, 3.0f,
	2.3f, 2.7f, 2.0f, 1.6f, 1.0f, 1.1f, 1.5f, 1.6f, 1.1f, 0.9f
};

/* Table 3.3 (x: table 3.4 as well), in the signs of the seed's own
 * feature vector of step 5. The printed table has five misprints that
 * its own step 6 contradicts (feature vector × table 3.2(b)): the signs
 * of x in rows 1, 3 and 7, y of row 1 printed as -1.7511 for -0.1751,
 * y of row 9 as 0.1776 for 0.0178, y of row 10 as 0.1626 for -0.1627. */
static const double table33_x[10] = {
	-0.8279, 1.7775, -0.9921, -0.2742, -1.6758,
	-0.9129, 0.0991, 1.1445, 0.4380, 1.2238
};
static const double table33_y[10] = {
	-0.1751, 0.1428, 0.3843, 0.1304, -0.2094,
	0.1752, -0.3498, 0.0464, 0.0178, -0.1627
};

static lm_pca *seed_pca(size_t eigens)
{
	static const lm_scanset_info g = { 2, 0, 0.0, 1.0, 10.0 };
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_pca *p = NULL;

	o.eigens = eigens;
	ck_assert_int_eq(lm_pca_build_rows(&p, table32, NULL, 10, &g, &o), 0);
	return p;
}

/* Column c of the final data against a table up to the sign of the
 * eigenvector; the tables keep 4 decimals (truncated). */
static void check_column(const lm_pca *p, size_t c, const double *want)
{
	const float *fd = lm_pca_final_data(p);
	size_t k = lm_pca_eigens(p), j;
	double sign = fd[c] * want[0] < 0.0 ? -1.0 : 1.0;

	for (j = 0; j < 10; j++)
		ck_assert_msg(fabs(sign * fd[j * k + c] - want[j]) < 1.5e-4,
			      "row %zu column %zu: %.5f, table %.4f", j + 1, c,
			      sign * fd[j * k + c], want[j]);
}

START_TEST(test_seed_vector)
{
	lm_pca *p = seed_pca(2), *one = seed_pca(1);
	const float *ev = lm_pca_eigenvalues(p), *fv = lm_pca_feature_vector(p);
	const float *mean = lm_pca_mean(p);
	double cov[4];

	/* Step 2: the means. */
	ck_assert_double_eq_tol(mean[0], 1.81, 1e-6);
	ck_assert_double_eq_tol(mean[1], 1.91, 1e-6);
	/* Step 3: the covariance. */
	ck_assert_int_eq(lm_pca_covariance(cov, p), 0);
	ck_assert_double_eq_tol(cov[0], 0.616555556, 1e-6);
	ck_assert_double_eq_tol(cov[1], 0.615444444, 1e-6);
	ck_assert_double_eq_tol(cov[2], 0.615444444, 1e-6);
	ck_assert_double_eq_tol(cov[3], 0.716555556, 1e-6);
	/* Step 4: eigenvalues (decreasing here) and eigenvectors up to sign. */
	ck_assert_double_eq_tol(ev[0], 1.28402771, 1e-6);
	ck_assert_double_eq_tol(ev[1], 0.0490833989, 1e-6);
	ck_assert_double_eq_tol(fabs(fv[0]), 0.677873399, 1e-6);
	ck_assert_double_eq_tol(fabs(fv[1]), 0.735178656, 1e-6);
	ck_assert_double_eq_tol(fabs(fv[2]), 0.735178656, 1e-6);
	ck_assert_double_eq_tol(fabs(fv[3]), 0.677873399, 1e-6);
	ck_assert(fv[0] * fv[1] > 0.0f && fv[2] * fv[3] < 0.0f);
	/* Step 6: tables 3.3 and 3.4. */
	check_column(p, 0, table33_x);
	check_column(p, 1, table33_y);
	ck_assert_uint_eq(lm_pca_eigens(one), 1);
	check_column(one, 0, table33_x);
	/* 1.284 of 1.333 is 96.3 % of the variance. */
	ck_assert_double_eq_tol(lm_pca_variance_held(one), 1.28402771 / 1.3331111089, 1e-6);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(ev, 2, 0.95), 1);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(ev, 2, 0.99), 2);
	lm_pca_free(p);
	lm_pca_free(one);
}
END_TEST

/* Readings beyond the PCA's maximum range count as that range, like
 * rays without echo; the PCA records the range it used. */
/* A thread count asked for before BLAS is loaded is kept for its load:
 * lasmap-map asks for one and never loads BLAS. */
START_TEST(test_blas_threads_before_load)
{
	const char *f = getenv("CK_FORK");
	lm_pca *p;

	if (f && strcmp(f, "no") == 0)
		return; /* one process for every test: BLAS may be loaded */
	ck_assert(!lm__lazy_present(LM_BLAS_SONAME));
	ck_assert_int_eq(lm_pca_blas_threads(1), 1);
	ck_assert(!lm__lazy_present(LM_BLAS_SONAME));
	p = seed_pca(1);
	ck_assert(lm__lazy_present(LM_BLAS_SONAME));
	ck_assert_ptr_nonnull(lm__blas.sgemm);
	ck_assert_ptr_nonnull(lm__lapacke.ssyevd);
	if (lm__blas.get_num_threads)
		ck_assert_int_eq(lm_pca_blas_threads(0), 1);
	lm_pca_free(p);
}
END_TEST

START_TEST(test_range_cap)
{
	static const lm_scanset_info g = { 3, 0, -1.0, 1.0, 80.0 };
	static const float rows[4 * 3] = {
		1.0f, 50.0f, INFINITY,
		2.0f, 4.0f, 70.0f,
		3.0f, 60.0f, 2.0f,
		4.0f, 8.0f, INFINITY
	};
	lm_pca_options o = LM_PCA_OPTIONS_INIT, bad = LM_PCA_OPTIONS_INIT;
	lm_pca *p = NULL;

	ck_assert_double_eq(o.max_range_m, 12.0);
	o.eigens = 1;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 4, &g, &o), 0);
	ck_assert_double_eq(lm_pca_geometry(p)->max_range, 12.0);
	ck_assert_double_eq_tol(lm_pca_mean(p)[0], 2.5, 1e-6);
	ck_assert_double_eq_tol(lm_pca_mean(p)[1], (12.0 + 4.0 + 12.0 + 8.0) / 4.0, 1e-5);
	ck_assert_double_eq_tol(lm_pca_mean(p)[2], (12.0 + 12.0 + 2.0 + 12.0) / 4.0, 1e-5);
	lm_pca_free(p);
	/* 0: the set's own range; a cap above it changes nothing. */
	o.max_range_m = 0.0;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 4, &g, &o), 0);
	ck_assert_double_eq(lm_pca_geometry(p)->max_range, 80.0);
	ck_assert_double_eq_tol(lm_pca_mean(p)[1], (50.0 + 4.0 + 60.0 + 8.0) / 4.0, 1e-5);
	lm_pca_free(p);
	o.max_range_m = 100.0;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 4, &g, &o), 0);
	ck_assert_double_eq(lm_pca_geometry(p)->max_range, 80.0);
	lm_pca_free(p);
	p = NULL;
	bad.max_range_m = -1.0;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 4, &g, &bad), LM_EINVAL);
	bad.max_range_m = NAN;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 4, &g, &bad), LM_EINVAL);
	ck_assert_ptr_null(p);
}
END_TEST

/* The likelihood field: a wall at x = 2 m (world rotated and shifted,
 * to test the frames), a scan of three rays ending on it from the
 * origin, and the same scan 0.1 m, 0.2 m and 1 m off. */
START_TEST(test_field)
{
	static const lm_scanset_info g = { 4, 0, -0.2, 0.2, 8.0 };
	lm_pose origin = { -1.0, -3.0, 0.0 }, at = { 0.0, 0.0, 0.0 };
	float r[4];
	lm__field f;
	lm_world *w = NULL;
	double s0, s1, s2, s3;
	long iy;
	size_t i;

	ck_assert_int_eq(lm_world_new(&w, 80, 120, 0.05, &origin), 0);
	for (iy = 0; iy < 120; iy++)
		ck_assert_int_eq(lm_world_set_cell(w, 60, iy, LM_CELL_OCCUPIED), 0);
	ck_assert_int_eq(lm__field_build(&f, w), 0);
	/* The wall's cells span x in [2.0, 2.05): aim at x = 2.025. */
	for (i = 0; i < 3; i++)
		r[i] = (float)(2.025 / cos(g.start_angle + (double)i * g.step));
	r[3] = INFINITY; /* no echo: not counted */
	s0 = lm__field_score(&f, &g, r, &at, 0.2);
	ck_assert_double_eq_tol(s0, 1.0, 1e-9);
	at.x = 0.1;
	s1 = lm__field_score(&f, &g, r, &at, 0.2);
	at.x = -0.2;
	s2 = lm__field_score(&f, &g, r, &at, 0.2);
	at.x = 1.0;
	s3 = lm__field_score(&f, &g, r, &at, 0.2);
	ck_assert_double_lt(s1, s0);
	ck_assert_double_lt(s2, s1);
	ck_assert_double_lt(s3, 1e-3);
	/* 0.1 m off, rounded to cells: exp(-d^2 / 0.08) with d 0.1 m. */
	ck_assert_double_eq_tol(s1, exp(-0.01 / 0.08), 0.05);
	/* Off the map, or not a pose at all: nothing lands. */
	at.x = 1e300;
	ck_assert_double_eq(lm__field_score(&f, &g, r, &at, 0.2), 0.0);
	at.x = NAN;
	ck_assert_double_eq(lm__field_score(&f, &g, r, &at, 0.2), 0.0);
	at.x = 1.0;
	for (i = 0; i < 4; i++)
		r[i] = INFINITY;
	ck_assert_double_eq(lm__field_score(&f, &g, r, &at, 0.2), 0.0);
	lm__field_free(&f);
	lm_world_free(w);
}
END_TEST

/* ---------------------------------------------------- the variance rule */

START_TEST(test_variance_rule)
{
	static const float spec[5] = { 5.0f, 3.0f, 1.0f, 0.5f, 0.5f };
	static const float noisy[3] = { 4.0f, 1.0f, -1e-7f };
	static const float zero[2] = { 0.0f, 0.0f };

	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.5), 1);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.51), 2);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.8), 2);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.81), 3);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.95), 4);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.96), 5);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 1.0), 5);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(noisy, 3, 1.0), 2);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(zero, 2, 0.9), 0);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 0.0), 0);
	ck_assert_uint_eq(lm_pca_eigens_for_variance(spec, 5, 1.5), 0);
}
END_TEST

/* Scans with a known spectrum: along four orthonormal directions of
 * R^12 the 16 scans vary by ±sigma in the pattern of a Hadamard matrix's
 * columns, so their sample covariance is exactly diagonal in that basis
 * with eigenvalues sigma² · 16/15. */
START_TEST(test_crafted_spectrum)
{
	static const double sigma[4] = { 3.0, 2.0, 1.0, 0.5 };
	static const lm_scanset_info g = { 12, 0, -1.0, 0.1, 20.0 };
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	double basis[4][12], total = 0.0;
	float rows[16 * 12];
	lm_pca *p = NULL;
	size_t i, j, c;

	/* An orthonormal basis: Gram-Schmidt on random vectors. */
	tu_seed(12);
	for (c = 0; c < 4; c++) {
		double norm = 0.0;

		for (j = 0; j < 12; j++)
			basis[c][j] = tu_uniform(-1.0, 1.0);
		for (i = 0; i < c; i++) {
			double d = 0.0;

			for (j = 0; j < 12; j++)
				d += basis[c][j] * basis[i][j];
			for (j = 0; j < 12; j++)
				basis[c][j] -= d * basis[i][j];
		}
		for (j = 0; j < 12; j++)
			norm += basis[c][j] * basis[c][j];
		for (j = 0; j < 12; j++)
			basis[c][j] /= sqrt(norm);
	}
	for (i = 0; i < 16; i++)
		for (j = 0; j < 12; j++) {
			double v = 10.0;

			for (c = 0; c < 4; c++) {
				/* Sylvester's Hadamard matrix: H[i][w] = (-1)^popcount(i & w),
				 * w = 1, 2, 4, 8 give balanced, orthogonal columns. */
				double h = (i >> c) & 1 ? -1.0 : 1.0;

				v += sigma[c] * h * basis[c][j];
			}
			rows[i * 12 + j] = (float)v;
		}
	for (c = 0; c < 4; c++)
		total += sigma[c] * sigma[c];
	o.variance = 0.9; /* 13 of 14.25 is 91.2 % */
	o.max_range_m = 0.0; /* the rows reach 14 m: no cap */
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 16, &g, &o), 0);
	ck_assert_uint_eq(lm_pca_eigens(p), 2);
	for (c = 0; c < 4; c++)
		ck_assert_double_eq_tol(lm_pca_eigenvalues(p)[c],
					sigma[c] * sigma[c] * 16.0 / 15.0, 2e-4);
	ck_assert_double_eq_tol(lm_pca_variance_held(p), 13.0 / total, 1e-5);
	lm_pca_free(p);
	o.variance = 0.95; /* 14 of 14.25 */
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 16, &g, &o), 0);
	ck_assert_uint_eq(lm_pca_eigens(p), 3);
	lm_pca_free(p);
	o.eigens = 4;
	ck_assert_int_eq(lm_pca_build_rows(&p, rows, NULL, 16, &g, &o), 0);
	ck_assert_uint_eq(lm_pca_eigens(p), 4);
	lm_pca_free(p);
}
END_TEST

/* ------------------------------------------------- a small world */

/* An 8 m × 6 m floor: two rooms joined by a door, a cabinet, a desk,
 * a pillar and a slanted bench, so that no two places look alike. */
#define WORLD_W 160
#define WORLD_H 120
#define GRID_M 0.5
#define HEADING_DEG 5.0

static char world_path[4096], set_path[4096], pca_path[4096];

static void block(unsigned char *img, double x0, double y0, double x1, double y1)
{
	int cx, cy;

	for (cy = 0; cy < WORLD_H; cy++)
		for (cx = 0; cx < WORLD_W; cx++) {
			double x = (cx + 0.5) * 0.05, y = (WORLD_H - cy - 0.5) * 0.05;

			if (x >= x0 && x <= x1 && y >= y0 && y <= y1)
				img[cy * WORLD_W + cx] = 0;
		}
}

static void write_world(const char *path)
{
	static unsigned char img[WORLD_W * WORLD_H];
	FILE *f;
	int cx, cy;

	memset(img, 254, sizeof(img));
	block(img, 0.0, 0.0, 8.0, 0.1);      /* walls */
	block(img, 0.0, 5.9, 8.0, 6.0);
	block(img, 0.0, 0.0, 0.1, 6.0);
	block(img, 7.9, 0.0, 8.0, 6.0);
	block(img, 4.5, 0.0, 4.6, 2.5);      /* the wall between the rooms */
	block(img, 4.5, 3.5, 4.6, 6.0);
	block(img, 1.0, 4.6, 2.6, 5.3);      /* cabinet */
	block(img, 6.0, 1.0, 7.2, 1.6);      /* desk */
	block(img, 2.9, 1.4, 3.3, 1.8);      /* pillar */
	for (cy = 0; cy < WORLD_H; cy++)     /* a slanted bench */
		for (cx = 0; cx < WORLD_W; cx++) {
			double x = (cx + 0.5) * 0.05, y = (WORLD_H - cy - 0.5) * 0.05;

			if (x > 5.5 && x < 7.0 && fabs((y - 4.0) - 0.5 * (x - 5.5)) < 0.08)
				img[cy * WORLD_W + cx] = 0;
		}
	f = fopen(path, "wb");
	ck_assert(f != NULL);
	fprintf(f, "P5\n%d %d\n255\n", WORLD_W, WORLD_H);
	ck_assert_uint_eq(fwrite(img, 1, sizeof(img), f), sizeof(img));
	ck_assert_int_eq(fclose(f), 0);
}

static lm_world *load_world(void)
{
	lm_world *w = NULL;

	ck_assert_int_eq(lm_world_load(&w, world_path, NULL), 0);
	return w;
}

static lm_lms_model model181(double noise)
{
	lm_lms_model m = LM_LMS_MODEL_INIT;

	m.beams = 181;
	m.noise_m = noise;
	return m;
}

/* Built once, before the tests fork: the world, a grid set of it and
 * its PCA with the world recorded. */
static void make_fixture(void)
{
	lm_lms_model m = model181(0.0);
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_scanset_writer *wr = NULL;
	lm_raycaster *rc = NULL;
	lm_scanset_info g;
	lm_world *w;
	lm_pose *poses;
	lm_pca *p = NULL;
	float *r;
	size_t n, i;

	snprintf(world_path, sizeof(world_path), "%s", tu_tmp("floor.pgm"));
	snprintf(set_path, sizeof(set_path), "%s", tu_tmp("floor.lss"));
	snprintf(pca_path, sizeof(pca_path), "%s", tu_tmp("floor.pca"));
	write_world(world_path);
	w = load_world();
	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	n = tu_grid_poses(w, GRID_M, HEADING_DEG, 0.2, &poses);
	ck_assert_uint_gt(n, 5000);
	lm_lms_model_geometry(&g, &m);
	r = malloc(n * g.rays * sizeof(*r));
	ck_assert(r != NULL);
	ck_assert_int_eq(lm_lms_simulate(&m, rc, poses, n, 0, r), 0);
	ck_assert_int_eq(lm_scanset_writer_open(&wr, set_path, &g, LM_SCANSET_BINARY), 0);
	for (i = 0; i < n; i++)
		ck_assert_int_eq(lm_scanset_writer_add(wr, &poses[i], r + i * g.rays), 0);
	ck_assert_int_eq(lm_scanset_writer_close(wr), 0);
	o.world_path = world_path;
	ck_assert_int_eq(lm_pca_build(&p, set_path, &o), 0);
	ck_assert_int_eq(lm_pca_save(p, pca_path), 0);
	lm_pca_free(p);
	free(r);
	free(poses);
	lm_raycaster_free(rc);
	lm_world_free(w);
}

static lm_pca *load_fixture(void)
{
	lm_pca *p = NULL;

	ck_assert_msg(lm_pca_load(&p, pca_path) == 0, "%s", lm_error_detail());
	return p;
}

/* Every array of two PCAs, byte for byte. */
static void check_same(const lm_pca *a, const lm_pca *b)
{
	size_t n = lm_pca_dim(a), k = lm_pca_eigens(a), m = lm_pca_count(a);
	const lm_scanset_info *ga = lm_pca_geometry(a), *gb = lm_pca_geometry(b);

	ck_assert_uint_eq(lm_pca_dim(b), n);
	ck_assert_uint_eq(lm_pca_eigens(b), k);
	ck_assert_uint_eq(lm_pca_count(b), m);
	ck_assert(ga->start_angle == gb->start_angle && ga->step == gb->step &&
		  ga->max_range == gb->max_range && ga->rays == gb->rays);
	ck_assert_mem_eq(lm_pca_mean(a), lm_pca_mean(b), n * sizeof(float));
	ck_assert_mem_eq(lm_pca_eigenvalues(a), lm_pca_eigenvalues(b), n * sizeof(float));
	ck_assert_mem_eq(lm_pca_feature_vector(a), lm_pca_feature_vector(b),
			 k * n * sizeof(float));
	ck_assert_mem_eq(lm_pca_final_data(a), lm_pca_final_data(b), k * m * sizeof(float));
	ck_assert_mem_eq(lm_pca_poses(a), lm_pca_poses(b), m * sizeof(lm_pose));
}

/* ------------------------------------------------------ the file */

START_TEST(test_round_trip)
{
	char again[4096], es[4096];
	lm_pca *built = NULL, *p = load_fixture(), *q = NULL;
	const char *wp;
	uint32_t crc;
	lm_world *w = load_world();
	char *x, *y;
	size_t lx, ly;

	/* What was built is what is loaded. */
	ck_assert_int_eq(lm_pca_build(&built, set_path, NULL), 0);
	check_same(built, p);
	ck_assert_int_eq(lm_pca_world(built, NULL, NULL), LM_ENOTFOUND);
	ck_assert_int_eq(lm_pca_world(p, &wp, &crc), 0);
	ck_assert_str_eq(wp, world_path);
	ck_assert_uint_eq(crc, lm_pca_world_checksum(w));
	/* Saved again, in C and in a ',' locale: the same bytes. */
	snprintf(again, sizeof(again), "%s", tu_tmp("again.pca"));
	snprintf(es, sizeof(es), "%s", tu_tmp("es.pca"));
	ck_assert_int_eq(lm_pca_save(p, again), 0);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	ck_assert_int_eq(lm_pca_save(p, es), 0);
	setlocale(LC_ALL, "C");
	x = tu_read(pca_path, &lx);
	y = tu_read(again, &ly);
	ck_assert_uint_eq(lx, ly);
	ck_assert_mem_eq(x, y, lx);
	free(y);
	y = tu_read(es, &ly);
	ck_assert_uint_eq(lx, ly);
	ck_assert_mem_eq(x, y, lx);
	ck_assert_int_eq(lm_pca_load(&q, again), 0);
	check_same(p, q);
	/* A loaded PCA has no covariance. */
	{
		double *cov = malloc(lm_pca_dim(p) * lm_pca_dim(p) * sizeof(*cov));

		ck_assert_int_eq(lm_pca_covariance(cov, q), LM_ENOTFOUND);
		ck_assert_int_eq(lm_pca_covariance(cov, built), 0);
		ck_assert_double_gt(cov[0], 0.0);
		free(cov);
	}
	free(x);
	free(y);
	lm_pca_free(built);
	lm_pca_free(p);
	lm_pca_free(q);
	lm_world_free(w);
}
END_TEST

/* Header fields of the file (docs/formats.md). */
static uint32_t rd32(const unsigned char *b)
{
	return (uint32_t)b[0] | (uint32_t)b[1] << 8 | (uint32_t)b[2] << 16 |
	       (uint32_t)b[3] << 24;
}

static void wr32(unsigned char *b, uint32_t v)
{
	b[0] = (unsigned char)v;
	b[1] = (unsigned char)(v >> 8);
	b[2] = (unsigned char)(v >> 16);
	b[3] = (unsigned char)(v >> 24);
}

static void write_bytes(const char *path, const void *b, size_t n)
{
	FILE *f = fopen(path, "wb");

	ck_assert(f != NULL);
	ck_assert_uint_eq(fwrite(b, 1, n, f), n);
	ck_assert_int_eq(fclose(f), 0);
}

/* The load fails with `code` and a detail holding the path and `text`. */
static void load_fails(const char *path, int code, const char *text)
{
	lm_pca *p = NULL;
	int rc = lm_pca_load(&p, path);

	ck_assert_msg(rc == code, "%s: got %d (%s), expected %d", text, rc,
		      lm_error_detail(), code);
	ck_assert(p == NULL);
	ck_assert_msg(strstr(lm_error_detail(), path) != NULL, "no path in '%s'",
		      lm_error_detail());
	ck_assert_msg(strstr(lm_error_detail(), text) != NULL, "'%s' lacks '%s'",
		      lm_error_detail(), text);
}

/* Where each section starts: 64-byte header, then name (16), length
 * (8), payload, CRC (4) in the order of the file. */
typedef struct layout {
	size_t mean, feature, final_data, eigenvalues, poses, world, end;
} layout;

static layout file_layout(const lm_pca *p, size_t path_len)
{
	size_t n = lm_pca_dim(p), k = lm_pca_eigens(p), m = lm_pca_count(p);
	layout l;

	l.mean = 64;
	l.feature = l.mean + 28 + 4 * n;
	l.final_data = l.feature + 28 + 4 * k * n;
	l.eigenvalues = l.final_data + 28 + 4 * k * m;
	l.poses = l.eigenvalues + 28 + 4 * n;
	l.world = l.poses + 28 + 24 * m;
	l.end = l.world + 28 + 8 + path_len;
	return l;
}

START_TEST(test_corrupt)
{
	lm_pca *p = load_fixture();
	layout l = file_layout(p, strlen(world_path));
	char bad[4096], text[128];
	unsigned char *b, *c;
	size_t len, i;
	const struct {
		size_t at;
		const char *section;
	} payload[] = {
		{ l.mean + 24 + 7, "mean" },
		{ l.feature + 24 + 100, "feature_vector" },
		{ l.final_data + 24 + 4 * 1000 + 2, "final_data" },
		{ l.eigenvalues + 24 + 3, "eigenvalues" },
		{ l.poses + 24 + 50, "poses" },
		{ l.world + 24 + 9, "world" },
	};

	snprintf(bad, sizeof(bad), "%s", tu_tmp("bad.pca"));
	b = (unsigned char *)tu_read(pca_path, &len);
	ck_assert_uint_eq(len, l.end);
	c = malloc(len);
	/* A flipped bit in any payload: that section's checksum, named
	 * with the offset of the section. */
	for (i = 0; i < sizeof(payload) / sizeof(payload[0]); i++) {
		size_t start = payload[i].at < l.feature ? l.mean
			       : payload[i].at < l.final_data ? l.feature
			       : payload[i].at < l.eigenvalues ? l.final_data
			       : payload[i].at < l.poses ? l.eigenvalues
			       : payload[i].at < l.world ? l.poses : l.world;

		memcpy(c, b, len);
		c[payload[i].at] ^= 0x10;
		write_bytes(bad, c, len);
		snprintf(text, sizeof(text), "offset %zu: %s: checksum mismatch", start,
			 payload[i].section);
		load_fails(bad, LM_ECORRUPT, text);
	}
	/* In the header: its own checksum. */
	memcpy(c, b, len);
	c[17] ^= 1;
	write_bytes(bad, c, len);
	load_fails(bad, LM_ECORRUPT, "offset 60: header checksum mismatch");
	/* A wrong section name, a wrong length. */
	memcpy(c, b, len);
	c[l.feature + 2] = 'X';
	write_bytes(bad, c, len);
	snprintf(text, sizeof(text), "offset %zu: expected section 'feature_vector', found 'feXture_vector'",
		 l.feature);
	load_fails(bad, LM_EFORMAT, text);
	memcpy(c, b, len);
	c[l.poses + 16] ^= 8;
	write_bytes(bad, c, len);
	snprintf(text, sizeof(text), "offset %zu: section poses holds", l.poses + 16);
	load_fails(bad, LM_EFORMAT, text);
	/* The checksum itself damaged. */
	memcpy(c, b, len);
	c[l.eigenvalues - 1] ^= 0x80;
	write_bytes(bad, c, len);
	snprintf(text, sizeof(text), "offset %zu: final_data: checksum mismatch", l.final_data);
	load_fails(bad, LM_ECORRUPT, text);
	free(b);
	free(c);
	lm_pca_free(p);
}
END_TEST

START_TEST(test_truncated)
{
	lm_pca *p = load_fixture();
	layout l = file_layout(p, strlen(world_path));
	size_t cuts[] = { 0, 5, 8, 40, 63, 64, 70, l.feature + 10, l.final_data + 5000,
			  l.poses + 30, l.world + 20, l.end - 4, l.end - 1 };
	char bad[4096];
	unsigned char *b, *c;
	size_t len, i;

	snprintf(bad, sizeof(bad), "%s", tu_tmp("short.pca"));
	b = (unsigned char *)tu_read(pca_path, &len);
	for (i = 0; i < sizeof(cuts) / sizeof(cuts[0]); i++) {
		write_bytes(bad, b, cuts[i]);
		load_fails(bad, LM_EFORMAT, cuts[i] < 8 ? "not a LasMap PCA file"
					    : cuts[i] < 64 ? "truncated header" : "truncated");
	}
	/* Bytes after the last section. */
	c = malloc(len + 3);
	memcpy(c, b, len);
	memset(c + len, 0, 3);
	write_bytes(bad, c, len + 3);
	load_fails(bad, LM_EFORMAT, "bytes left");
	load_fails(tu_tmp("nonexistent.pca"), LM_EIO, "nonexistent.pca");
	/* Not a PCA file at all. */
	load_fails(set_path, LM_EFORMAT, "offset 0: not a LasMap PCA file");
	free(b);
	free(c);
	lm_pca_free(p);
}
END_TEST

/* Header fields that disagree with the sections, with a valid header
 * checksum: refused, not misread. */
START_TEST(test_mismatched)
{
	lm_pca *p = load_fixture();
	layout l = file_layout(p, strlen(world_path));
	char bad[4096], text[128];
	unsigned char *b;
	size_t len;

	snprintf(bad, sizeof(bad), "%s", tu_tmp("mismatch.pca"));
	b = (unsigned char *)tu_read(pca_path, &len);
	/* One eigenvector fewer than stored: the sections are longer. */
	wr32(b + 20, rd32(b + 20) - 1);
	wr32(b + 60, (uint32_t)crc32(0L, b, 60));
	write_bytes(bad, b, len);
	snprintf(text, sizeof(text), "offset %zu: section feature_vector holds", l.feature + 16);
	load_fails(bad, LM_EFORMAT, text);
	/* One more: the file is too short for what the header says. */
	wr32(b + 20, rd32(b + 20) + 2);
	wr32(b + 60, (uint32_t)crc32(0L, b, 60));
	write_bytes(bad, b, len);
	load_fails(bad, LM_EFORMAT, "the header announces at least");
	wr32(b + 20, rd32(b + 20) - 1);
	/* More eigenvectors than dimensions. */
	wr32(b + 20, (uint32_t)lm_pca_dim(p) + 1);
	wr32(b + 60, (uint32_t)crc32(0L, b, 60));
	write_bytes(bad, b, len);
	load_fails(bad, LM_EFORMAT, "offset 20: num_eigens");
	wr32(b + 20, (uint32_t)lm_pca_eigens(p));
	/* A later version. */
	wr32(b + 8, 2);
	wr32(b + 60, (uint32_t)crc32(0L, b, 60));
	write_bytes(bad, b, len);
	load_fails(bad, LM_EUNSUPPORTED, "offset 8: PCA format version 2 is not supported");
	free(b);
	lm_pca_free(p);
}
END_TEST

/* ------------------------------------------------ localization */

static float *read_set(size_t *count, lm_pose **poses)
{
	lm_scanset_reader *r = NULL;
	const lm_scanset_info *in;
	float *x;
	size_t got;

	ck_assert_int_eq(lm_scanset_reader_open(&r, set_path), 0);
	in = lm_scanset_reader_info(r);
	x = malloc(in->count * in->rays * sizeof(*x));
	*poses = malloc(in->count * sizeof(**poses));
	ck_assert(x && *poses);
	ck_assert_int_eq(lm_scanset_reader_read_block(r, *poses, x, in->count, &got), 0);
	ck_assert_uint_eq(got, in->count);
	*count = got;
	lm_scanset_reader_close(r);
	return x;
}

START_TEST(test_own_pose)
{
	lm_pca *p = load_fixture();
	lm_pca_candidate c[5], batch[40 * 5];
	size_t m, n = lm_pca_dim(p), i, j;
	lm_pose *poses;
	float *x = read_set(&m, &poses), *queries = malloc(40 * n * sizeof(*queries));

	tu_seed(5);
	for (i = 0; i < 40; i++) {
		size_t s = (size_t)tu_uniform(0.0, (double)m);

		memcpy(queries + i * n, x + s * n, n * sizeof(*x));
		ck_assert_int_eq(lm_pca_localize(c, 5, p, x + s * n), 5);
		/* Its own pose, or one whose scan is the same (a corner seen
		 * from the opposite corner of the floor). */
		for (j = 0; j < 5 && c[j].index != s; j++)
			ck_assert_double_lt(c[j].distance, 1e-3);
		ck_assert_uint_lt(j, 5);
		ck_assert(c[j].pose.x == poses[s].x && c[j].pose.y == poses[s].y &&
			  c[j].pose.theta == poses[s].theta);
		ck_assert_double_lt(c[j].distance, 1e-3);
		ck_assert_double_eq(c[0].score, -1.0);
		for (j = 1; j < 5; j++)
			ck_assert_double_ge(c[j].distance, c[j - 1].distance);
	}
	/* The batch gives the same candidates. */
	ck_assert_int_eq(lm_pca_localize_batch(batch, 5, p, queries, 40), 5);
	tu_seed(5);
	for (i = 0; i < 40; i++) {
		size_t s = (size_t)tu_uniform(0.0, (double)m);

		ck_assert_int_eq(lm_pca_localize(c, 5, p, x + s * n), 5);
		/* sgemm and sgemv round differently: the same candidates, in
		 * the same order unless two are equally near. */
		for (j = 0; j < 5; j++) {
			int tie = (j > 0 && c[j].distance - c[j - 1].distance < 1e-4) ||
				  (j < 4 && c[j + 1].distance - c[j].distance < 1e-4);

			ck_assert(tie || batch[i * 5 + j].index == c[j].index);
			ck_assert_double_eq_tol(batch[i * 5 + j].distance, c[j].distance, 1e-4);
		}
	}
	/* More candidates than scans: as many as there are. */
	ck_assert_int_eq(lm_pca_localize(c, 1, p, x), 1);
	free(x);
	free(poses);
	free(queries);
	lm_pca_free(p);
}
END_TEST

/* Rays without echo count as the maximum range when building and when
 * localizing. */
START_TEST(test_no_echo)
{
	static const lm_scanset_info g = { 4, 0, 0.0, 0.5, 8.0 };
	const float with_inf[12] = { 1.0f, INFINITY, 3.0f, 2.0f, 8.5f, 1.5f,
				     2.5f, 3.5f, INFINITY, 0.0f, 1.0f, 7.0f };
	const float with_max[12] = { 1.0f, 8.0f, 3.0f, 2.0f, 8.0f, 1.5f,
				     2.5f, 3.5f, 8.0f, 8.0f, 1.0f, 7.0f };
	lm_pca *a = NULL, *b = NULL;
	lm_pca_candidate ca, cb;
	float pa[4], pb[4];

	ck_assert_int_eq(lm_pca_build_rows(&a, with_inf, NULL, 3, &g, NULL), 0);
	ck_assert_int_eq(lm_pca_build_rows(&b, with_max, NULL, 3, &g, NULL), 0);
	ck_assert_uint_eq(lm_pca_eigens(a), lm_pca_eigens(b));
	ck_assert_mem_eq(lm_pca_final_data(a), lm_pca_final_data(b),
			 3 * lm_pca_eigens(a) * sizeof(float));
	lm_pca_project(a, pa, with_inf + 8);
	lm_pca_project(a, pb, with_max + 8);
	ck_assert_mem_eq(pa, pb, lm_pca_eigens(a) * sizeof(float));
	ck_assert_int_eq(lm_pca_localize(&ca, 1, a, with_inf + 4), 1);
	ck_assert_int_eq(lm_pca_localize(&cb, 1, a, with_max + 4), 1);
	ck_assert_uint_eq(ca.index, 1);
	ck_assert_uint_eq(cb.index, 1);
	lm_pca_free(a);
	lm_pca_free(b);
}
END_TEST

/* Small blocks, the file read twice or kept in memory, rows in memory:
 * the same PCA; and centring keeps float sums accurate for scans that
 * sit far from zero. */
START_TEST(test_streaming)
{
	lm_pca_options small = LM_PCA_OPTIONS_INIT, twice = LM_PCA_OPTIONS_INIT;
	static const lm_scanset_info g = { 8, 0, 0.0, 0.1, 20.0 };
	lm_pca *a = NULL, *b = NULL, *c = NULL, *d = NULL;
	size_t m, n, i, j, q, big = 60000;
	lm_pose *poses;
	float *x = read_set(&m, &poses), *far = malloc(big * 8 * sizeof(*far));
	double ref[8][8], mean[8] = { 0 }, cov[64];
	char text[4096];

	snprintf(text, sizeof(text), "%s", tu_tmp("floor.txt"));
	small.max_range_m = 0.0; /* rows far off, up to 20 m: no cap */

	/* A text set kept in memory between the passes, read twice, and the
	 * binary set: the very same numbers. */
	twice.cache_bytes = 0;
	ck_assert_int_eq(lm_scanset_convert(set_path, text, LM_SCANSET_TEXT), 0);
	ck_assert_int_eq(lm_pca_build(&d, set_path, NULL), 0);
	ck_assert_int_eq(lm_pca_build(&b, text, &twice), 0);
	check_same(d, b);
	lm_pca_free(b);
	ck_assert_int_eq(lm_pca_build(&b, text, NULL), 0);
	check_same(d, b);
	/* Other blocks, or rows in memory: the same to float rounding. */
	small.block_scans = 333;
	ck_assert_int_eq(lm_pca_build(&a, set_path, &small), 0);
	n = lm_pca_dim(a);
	ck_assert_int_eq(lm_pca_build_rows(&c, x, poses, m, lm_pca_geometry(a), NULL), 0);
	ck_assert_uint_eq(lm_pca_eigens(c), lm_pca_eigens(d));
	ck_assert_uint_eq(lm_pca_eigens(a), lm_pca_eigens(d));
	for (i = 0; i < n; i++) {
		ck_assert_double_eq_tol(lm_pca_eigenvalues(a)[i], lm_pca_eigenvalues(d)[i],
					1e-4 * lm_pca_eigenvalues(d)[0]);
		ck_assert_double_eq_tol(lm_pca_eigenvalues(c)[i], lm_pca_eigenvalues(d)[i],
					1e-4 * lm_pca_eigenvalues(d)[0]);
	}
	lm_pca_free(a);
	lm_pca_free(b);
	lm_pca_free(c);
	lm_pca_free(d);
	/* 60000 scans near 15 m varying by millimetres: a float sum of
	 * squares would lose everything. */
	tu_seed(9);
	for (i = 0; i < big; i++)
		for (j = 0; j < 8; j++)
			far[i * 8 + j] = (float)(15.0 + 0.002 * (double)j +
						 tu_gauss(0.003 * (double)(j + 1)));
	for (i = 0; i < big; i++)
		for (j = 0; j < 8; j++)
			mean[j] += far[i * 8 + j] / (double)big;
	memset(ref, 0, sizeof(ref));
	for (i = 0; i < big; i++)
		for (j = 0; j < 8; j++)
			for (q = 0; q < 8; q++)
				ref[j][q] += (far[i * 8 + j] - mean[j]) *
					     (far[i * 8 + q] - mean[q]) / (double)(big - 1);
	small.block_scans = 4096;
	ck_assert_int_eq(lm_pca_build_rows(&a, far, NULL, big, &g, &small), 0);
	ck_assert_int_eq(lm_pca_covariance(cov, a), 0);
	for (j = 0; j < 8; j++) {
		ck_assert_double_eq_tol(lm_pca_mean(a)[j], mean[j], 1e-5);
		for (q = 0; q < 8; q++)
			ck_assert_msg(fabs(cov[j * 8 + q] - ref[j][q]) < 1e-3 * ref[0][0],
				      "cov[%zu][%zu] %g, reference %g", j, q, cov[j * 8 + q],
				      ref[j][q]);
	}
	lm_pca_free(a);
	free(far);
	free(x);
	free(poses);
}
END_TEST

START_TEST(test_build_errors)
{
	static const lm_scanset_info g = { 3, 0, 0.0, 0.5, 8.0 };
	const float same[6] = { 1.0f, 2.0f, 3.0f, 1.0f, 2.0f, 3.0f };
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_pca *p = NULL;

	ck_assert_int_eq(lm_pca_build_rows(&p, same, NULL, 1, &g, NULL), LM_EEMPTY);
	ck_assert_int_eq(lm_pca_build_rows(&p, same, NULL, 2, &g, NULL), LM_EEMPTY);
	ck_assert(strstr(lm_error_detail(), "do not vary") != NULL);
	o.eigens = 4;
	ck_assert_int_eq(lm_pca_build_rows(&p, same, NULL, 2, &g, &o), LM_EINVAL);
	o.eigens = 0;
	o.variance = 0.0;
	ck_assert_int_eq(lm_pca_build_rows(&p, same, NULL, 2, &g, &o), LM_EINVAL);
	ck_assert_int_eq(lm_pca_build(&p, tu_tmp("missing.lss"), NULL), LM_EIO);
	ck_assert(strstr(lm_error_detail(), "missing.lss") != NULL);
	ck_assert(p == NULL);
}
END_TEST

START_TEST(test_geometry)
{
	lm_pca *p = load_fixture();
	lm_scan *s = NULL;
	float r[LM_SCAN_MAX_RAYS];
	size_t i;

	ck_assert_int_eq(lm_scan_new(&s, 361, -M_PI / 2, M_PI / 360, 8.191), 0);
	ck_assert_int_eq(lm_pca_scan_ranges(r, p, s), LM_EMISMATCH);
	ck_assert(strstr(lm_error_detail(), "361 rays") != NULL);
	lm_scan_free(s);
	ck_assert_int_eq(lm_scan_new(&s, 181, -M_PI / 2 + 0.01, M_PI / 180, 8.191), 0);
	ck_assert_int_eq(lm_pca_scan_ranges(r, p, s), LM_EMISMATCH);
	lm_scan_free(s);
	/* A matching scan: valid rays their reading, the others the PCA's
	 * maximum range (here below the scan's own). */
	ck_assert_int_eq(lm_scan_new(&s, 181, -M_PI / 2, M_PI / 180, 30.0), 0);
	for (i = 0; i < 181; i++)
		lm_scan_set_range(s, i, i == 7 ? 0.0 : i == 9 ? 20.0 : 1.0 + 0.01 * (double)i);
	ck_assert_int_eq(lm_pca_scan_ranges(r, p, s), 0);
	ck_assert_float_eq(r[0], 1.0f);
	ck_assert_float_eq(r[7], (float)8.191);
	ck_assert_float_eq(r[9], (float)8.191);
	lm_scan_free(s);
	/* CARMEN's 180 readings of a 181-ray fan: the last ray no echo;
	 * two rays fewer is a mismatch. */
	ck_assert_int_eq(lm_scan_new(&s, 180, -M_PI / 2, M_PI / 180, 8.191), 0);
	for (i = 0; i < 180; i++)
		lm_scan_set_range(s, i, 2.0);
	ck_assert_int_eq(lm_pca_scan_ranges(r, p, s), 0);
	ck_assert_float_eq(r[179], 2.0f);
	ck_assert_float_eq(r[180], (float)8.191);
	lm_scan_free(s);
	ck_assert_int_eq(lm_scan_new(&s, 179, -M_PI / 2, M_PI / 180, 8.191), 0);
	ck_assert_int_eq(lm_pca_scan_ranges(r, p, s), LM_EMISMATCH);
	lm_scan_free(s);
	lm_pca_free(p);
}
END_TEST

START_TEST(test_world_check)
{
	lm_pca *p = load_fixture();
	lm_pca_locate_options o = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_pca_locator *loc = NULL;
	lm_world *w = load_world();
	uint32_t before = lm_pca_world_checksum(w);

	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, NULL), 0);
	lm_pca_locator_free(loc);
	ck_assert_int_eq(lm_world_set_cell(w, 3, 3, LM_CELL_OCCUPIED), 0);
	ck_assert_uint_ne(lm_pca_world_checksum(w), before);
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, NULL), LM_EMISMATCH);
	ck_assert(strstr(lm_error_detail(), world_path) != NULL);
	o.check_world = 0;
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, &o), 0);
	lm_pca_locator_free(loc);
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, NULL, NULL), LM_EINVAL);
	o.method = LM_PCA_PLAIN;
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, NULL, &o), 0);
	lm_pca_locator_free(loc);
	o.method = LM_PCA_VERIFIED;
	o.candidates = 0;
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, &o), LM_EINVAL);
	lm_pca_free(p);
	lm_world_free(w);
}
END_TEST

/* The eigenspace's nearest scans, searched in shares on threads and
 * through the leading coordinates first (a lower bound), are exactly
 * those of a brute-force search by the exact distance, in its order. */
START_TEST(test_nearest_lead)
{
	enum { QUERIES = 6 };
	static const size_t ks[] = { 1, 37, 600 };
	static const size_t leads[] = { 0, 1, 3, 12 };
	static const unsigned threads[] = { 1, 2, 3 };
	lm_pca *p = load_fixture();
	size_t m = lm_pca_count(p), k = lm_pca_eigens(p);
	size_t *idx = malloc(600 * sizeof(*idx)), qi, a, b, c, i;
	double *d2 = malloc(600 * sizeof(*d2));
	lm__pca_hit *all = malloc(m * sizeof(*all));
	float q[LM_SCAN_MAX_RAYS];

	ck_assert(idx && d2 && all);
	ck_assert_uint_gt(m, 4096); /* more than one share of the search */
	ck_assert_uint_gt(k, 12);
	tu_seed(33);
	for (qi = 0; qi < QUERIES; qi++) {
		/* A scan of the set, disturbed: near many, equal to none. */
		size_t j0 = (size_t)(tu_uniform(0.0, 1.0) * (double)(m - 1));

		for (i = 0; i < k; i++)
			q[i] = lm_pca_final_data(p)[j0 * k + i] + (float)tu_gauss(0.3);
		for (i = 0; i < m; i++) {
			all[i].key = lm__pca_distance2(p, q, i);
			all[i].pos = i;
		}
		qsort(all, m, sizeof(*all), lm__pca_hit_up);
		for (a = 0; a < sizeof(ks) / sizeof(ks[0]); a++)
			for (b = 0; b < sizeof(leads) / sizeof(leads[0]); b++)
				for (c = 0; c < sizeof(threads) / sizeof(threads[0]); c++) {
					lm__pca_lead lead;
					int got;

					memset(&lead, 0, sizeof(lead));
					if (leads[b])
						ck_assert_int_eq(lm__pca_lead_build(&lead, p, leads[b]), 0);
					got = lm__pca_nearest(p, leads[b] ? &lead : NULL, q, ks[a], idx,
							      d2, NULL, threads[c]);
					ck_assert_int_eq(got, (int)ks[a]);
					for (i = 0; i < ks[a]; i++) {
						ck_assert_msg(idx[i] == all[i].pos,
							      "k %zu lead %zu threads %u: %zu-th %zu, not %zu",
							      ks[a], leads[b], threads[c], i, idx[i],
							      all[i].pos);
						ck_assert_double_eq_tol(d2[i], all[i].key, 1e-9);
					}
					lm__pca_lead_free(&lead);
				}
	}
	free(idx);
	free(d2);
	free(all);
	lm_pca_free(p);
}
END_TEST

/* Scans between the grid points, 1 cm noise, 10 % of the beams occluded
 * by people: the verified method finds nearly all of them, to within
 * centimetres, and does better than the original. */
START_TEST(test_verified)
{
	enum { QUERIES = 40 };
	lm_pca *p = load_fixture();
	lm_pca_locate_options plain = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_lms_model m = model181(0.01);
	lm_pca_locate_options eigen = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_pca_locator *loc = NULL, *orig = NULL, *eig = NULL;
	lm_raycaster *rc = NULL;
	lm_world *w = load_world();
	lm_pca_candidate c[3];
	double err[QUERIES];
	size_t i, good = 0, good_plain = 0, good_eigen = 0, j;
	float r[181];

	eigen.sweep = 0;
	ck_assert_int_eq(lm_pca_locator_new(&eig, p, w, &eigen), 0);
	eigen.sweep = 65537;
	ck_assert_int_eq(lm_pca_locator_new(&orig, p, w, &eigen), LM_EINVAL);
	plain.method = LM_PCA_PLAIN;
	plain.occlusion_m = 0.0;
	plain.trim = 1.0;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, NULL), 0);
	ck_assert_int_eq(lm_pca_locator_new(&orig, p, NULL, &plain), 0);
	tu_seed(21);
	for (i = 0; i < QUERIES; i++) {
		lm_pose truth = tu_between_pose(w, GRID_M, 0.2);
		int n;

		ck_assert_int_eq(lm_lms_simulate(&m, rc, &truth, 1, 1000 + i, r), 0);
		tu_occlude(r, 181, 0.1, 0.5, 2.0);
		n = lm_pca_locate(loc, c, 3, r);
		ck_assert_int_ge(n, 1);
		for (j = 1; j < (size_t)n; j++)
			ck_assert_double_le(c[j].score, c[0].score);
		err[i] = hypot(c[0].pose.x - truth.x, c[0].pose.y - truth.y);
		good += err[i] <= 0.5 &&
			fabs(lm_angle_wrap(c[0].pose.theta - truth.theta)) <= LM_DEG2RAD(10);
		ck_assert_int_eq(lm_pca_locate(eig, c, 1, r), 1);
		good_eigen += hypot(c[0].pose.x - truth.x, c[0].pose.y - truth.y) <= 0.5 &&
			      fabs(lm_angle_wrap(c[0].pose.theta - truth.theta)) <= LM_DEG2RAD(10);
		ck_assert_int_eq(lm_pca_locate(orig, c, 1, r), 1);
		good_plain += hypot(c[0].pose.x - truth.x, c[0].pose.y - truth.y) <= 0.5 &&
			      fabs(lm_angle_wrap(c[0].pose.theta - truth.theta)) <= LM_DEG2RAD(10);
	}
	for (i = 1; i < QUERIES; i++) /* insertion sort for the median */
		for (j = i; j > 0 && err[j] < err[j - 1]; j--) {
			double t = err[j];

			err[j] = err[j - 1];
			err[j - 1] = t;
		}
	/* 37 of 40 before issue 14, 33 since (34 with the field's sweep,
	 * 33 without it): on this small floor of thin
	 * walls the likelihood field's share forgives wrong places that the
	 * alignment alone punished; on the office world the same default
	 * finds 96 % (94 % before), on the real Intel run 70 % of every
	 * fifth scan (63 % before): docs/BENCHMARKS.md. */
	ck_assert_msg(good >= QUERIES * 8 / 10, "verified: %zu of %d", good, QUERIES);
	ck_assert_msg(good > good_plain, "verified %zu, plain %zu", good, good_plain);
	/* The field's sweep only adds candidates to the eigenspace's. */
	ck_assert_msg(good >= good_eigen, "verified %zu, without the sweep %zu", good,
		      good_eigen);
	/* About 1 mm before issue 14, a few centimetres since: the field's
	 * climb after the alignment moves exact simulated poses along walls
	 * (and takes the real Intel run's median from 17 to under 5 cm):
	 * docs/BENCHMARKS.md. */
	ck_assert_msg(err[QUERIES / 2] < 0.06, "median error %.3f m", err[QUERIES / 2]);
	lm_pca_locator_free(loc);
	lm_pca_locator_free(orig);
	lm_pca_locator_free(eig);
	lm_raycaster_free(rc);
	lm_world_free(w);
	lm_pca_free(p);
}
END_TEST

/* --------------------------------- negative information, ambiguity */

/* A world of w × h cells of 5 cm, all free, with walls along its edges
 * and the given blocks (x0, y0, x1, y1 in metres) occupied. */
static lm_world *boxed_world(size_t w, size_t h, const double (*blocks)[4], size_t nb)
{
	lm_world *world = NULL;
	lm_pose origin = { 0.0, 0.0, 0.0 };
	size_t ix, iy, b;

	ck_assert_int_eq(lm_world_new(&world, w, h, 0.05, &origin), 0);
	for (iy = 0; iy < h; iy++)
		for (ix = 0; ix < w; ix++) {
			double x = (ix + 0.5) * 0.05, y = (iy + 0.5) * 0.05;
			int occ = ix < 2 || iy < 2 || ix >= w - 2 || iy >= h - 2;

			for (b = 0; b < nb; b++)
				occ |= x >= blocks[b][0] && x <= blocks[b][2] &&
				       y >= blocks[b][1] && y <= blocks[b][3];
			lm_world_set_cell(world, (long)ix, (long)iy,
					  occ ? LM_CELL_OCCUPIED : LM_CELL_FREE);
		}
	return world;
}

/* A grid set simulated in `w` and its PCA, in memory. */
static lm_pca *world_pca(const lm_world *w)
{
	lm_lms_model m = model181(0.0);
	lm_raycaster *rc = NULL;
	lm_scanset_info g;
	lm_pose *poses;
	lm_pca *p = NULL;
	float *r;
	size_t n;

	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	n = tu_grid_poses(w, GRID_M, HEADING_DEG, 0.2, &poses);
	ck_assert_uint_gt(n, 100);
	lm_lms_model_geometry(&g, &m);
	r = malloc(n * g.rays * sizeof(*r));
	ck_assert(r != NULL);
	ck_assert_int_eq(lm_lms_simulate(&m, rc, poses, n, 0, r), 0);
	ck_assert_int_eq(lm_pca_build_rows(&p, r, poses, n, &g, NULL), 0);
	free(r);
	free(poses);
	lm_raycaster_free(rc);
	return p;
}

/* The ray term: a wall at x = 3 m, a short one at x = 2 m in front of
 * the pose behind it (y = 1.5 m). A scan taken at y = 4.5 m, where
 * nothing stands between the robot and the far wall, lands many of its
 * points on the far wall seen from y = 1.5 m too, but its rays pass
 * through the short wall there: with the ray term that pose loses. */
START_TEST(test_ray_term)
{
	static const double blocks[][4] = { { 3.0, 0.0, 3.1, 6.0 }, { 2.0, 0.5, 2.1, 2.5 } };
	lm_world *w = boxed_world(80, 120, blocks, 2);
	lm_lms_model m = model181(0.0);
	lm_raycaster *rc = NULL;
	lm_scanset_info g;
	lm__field f;
	lm_pose seen = { 1.0, 4.5, 0.0 }, behind = { 1.0, 1.5, 0.0 };
	float r[181], e_seen[181], e_behind[181];
	double fit_seen, fit_behind, like_seen, like_behind;

	lm_lms_model_geometry(&g, &m);
	g.max_range = 12.0;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	ck_assert_int_eq(lm_lms_simulate(&m, rc, &seen, 1, 0, r), 0);
	ck_assert_int_eq(lm_raycast_fans(rc, &seen, 1, 181, g.start_angle, g.step, 12.0, e_seen), 0);
	ck_assert_int_eq(lm_raycast_fans(rc, &behind, 1, 181, g.start_angle, g.step, 12.0, e_behind), 0);
	ck_assert_int_eq(lm__field_build(&f, w), 0);
	ck_assert_int_eq(lm__field_set_sigma(&f, 0.2), 0);
	like_seen = lm__field_like(&f, &g, r, &seen, 0.2);
	like_behind = lm__field_like(&f, &g, r, &behind, 0.2);
	fit_seen = lm__field_fit(&f, &g, r, e_seen, &seen, 0.1, 1.0);
	fit_behind = lm__field_fit(&f, &g, r, e_behind, &behind, 0.1, 1.0);
	/* The rays through the short wall cost the pose behind it; where
	 * no ray crossed a wall nothing changes, and no penalty is the
	 * field alone. */
	ck_assert_msg(fit_behind < like_behind - 0.2, "fit behind %.3f, field %.3f",
		      fit_behind, like_behind);
	ck_assert_msg(fit_seen > fit_behind + 0.3, "fit: %.3f seen, %.3f behind", fit_seen,
		      fit_behind);
	ck_assert_double_eq_tol(lm__field_fit(&f, &g, r, e_behind, &behind, 0.1, 0.0),
				like_behind, 0.02);
	ck_assert_double_eq_tol(fit_seen, like_seen, 0.02); /* like: bilinear */
	lm__field_free(&f);
	lm_raycaster_free(rc);
	lm_world_free(w);
}
END_TEST

/* The rays' term from the grid's table of open distances is the one
 * the march gives: for rays all round the grid's positions of the
 * world of test_ray_term, "open space before t" by table and by march
 * agree for every t, and a scan's fit at a grid pose from the table is
 * its fit from rays cast at that pose (the table's field in 255ths:
 * within 1/255); the pose behind the short wall loses by the table too. */
START_TEST(test_ray_table)
{
	static const double blocks[][4] = { { 3.0, 0.0, 3.1, 6.0 }, { 2.0, 0.5, 2.1, 2.5 } };
	static const double px[] = { 1.0, 1.0, 0.5, 2.5 }, py[] = { 4.5, 1.5, 3.0, 1.0 };
	lm_world *w = boxed_world(80, 120, blocks, 2);
	lm_lms_model m = model181(0.0);
	lm_raycaster *rc = NULL;
	lm_scanset_info g;
	lm__field f;
	lm__grid gr;
	lm__grid_query q;
	lm_pose seen = { 1.0, 4.5, 0.0 };
	float r[181], e[181];
	size_t p, j, h, opened = 0;
	double fit[4];

	lm_lms_model_geometry(&g, &m);
	g.max_range = 12.0;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	ck_assert_int_eq(lm__field_build(&f, w), 0);
	ck_assert_int_eq(lm__field_set_sigma(&f, 0.2), 0);
	ck_assert_int_eq(lm__grid_build(&gr, rc, &f, &g, px, py, 4, 2, 1), 0);
	ck_assert_uint_eq(gr.dirs, 360);
	for (p = 0; p < gr.npos; p++)
		for (j = 0; j < gr.dirs; j++) {
			float ex = gr.table[p * gr.dirs + j], o = gr.open[p * gr.dirs + j];
			double t;

			if (!isfinite(ex)) {
				ck_assert(!isfinite(o));
				continue;
			}
			opened += isfinite(o);
			for (t = 0.0; t < 12.0; t += 0.37)
				ck_assert_int_eq(lm__field_crossed(&f, gr.gx[p], gr.gy[p], gr.cosd[j],
								   gr.sind[j], ex, t),
						 o < t);
		}
	ck_assert_uint_gt(opened, 10); /* the rays past the short wall */
	ck_assert_int_eq(lm_lms_simulate(&m, rc, &seen, 1, 0, r), 0);
	lm__grid_query_init(&q, &g, r, 0.1, 1.0);
	for (p = 0; p < gr.npos; p++) {
		for (h = 0; h < gr.dirs; h += 45) {
			lm_pose at = lm__grid_pose(&gr, p, h);
			double cast;

			ck_assert_int_eq(lm_raycast_fans(rc, &at, 1, 181, g.start_angle, g.step,
							 12.0, e),
					 0);
			cast = lm__field_fit(&f, &g, r, e, &at, 0.1, 1.0);
			ck_assert_msg(fabs(lm__grid_fit(&gr, &f, &q, p, h) - cast) < 1.0 / 255.0 + 1e-6,
				      "position %zu heading %zu: table %.4f, cast %.4f", p, h,
				      lm__grid_fit(&gr, &f, &q, p, h), cast);
		}
		fit[p] = lm__grid_fit(&gr, &f, &q, p, 0);
	}
	ck_assert_msg(fit[0] > fit[1] + 0.3, "table: %.3f seen, %.3f behind", fit[0], fit[1]);
	/* The sweep, which cuts off poses that cannot reach its best, keeps
	 * the best of every pose scored in full, in their order. */
	{
		enum { POSES = 4 * 360, KEEP = 12 };
		static const size_t strides[] = { 1, 3 };
		static const unsigned threads[] = { 1, 2 };
		static const size_t rays[] = { 0, 24 };
		uint32_t pos[POSES];
		uint16_t dir[POSES];
		lm__pca_hit all[POSES];
		size_t got[KEEP], a, b, c, i, n;
		lm__grid_query thin;

		for (i = 0; i < POSES; i++) {
			pos[i] = (uint32_t)(i / 360);
			dir[i] = (uint16_t)(i % 360);
		}
		for (c = 0; c < 2; c++) {
			lm__grid_query_thin(&thin, &q, rays[c], 12.0);
			for (a = 0; a < 2; a++) {
				for (i = n = 0; i < POSES; i += strides[a], n++) {
					all[n].key = -(double)(float)lm__grid_fit(&gr, &f, &thin, pos[i],
										dir[i]);
					all[n].pos = i;
				}
				qsort(all, n, sizeof(*all), lm__pca_hit_up);
				for (b = 0; b < 2; b++) {
					ck_assert_int_eq(lm__grid_sweep(got, KEEP, &gr, &f, &thin, pos, dir,
									POSES, strides[a], threads[b]),
							 KEEP);
					for (i = 0; i < KEEP; i++)
						ck_assert_msg(got[i] == all[i].pos,
							      "rays %zu stride %zu threads %u: %zu-th %zu, not %zu",
							      rays[c], strides[a], threads[b], i, got[i],
							      all[i].pos);
				}
			}
		}
	}
	lm__grid_free(&gr);
	/* Without the rays' term there is no table to march, and a query's
	 * penalty has nothing to count: the likelihood field alone. */
	ck_assert_int_eq(lm__grid_build(&gr, rc, &f, &g, px, py, 4, 2, 0), 0);
	ck_assert_ptr_null(gr.open);
	{
		lm__grid_query q0;

		lm__grid_query_init(&q0, &g, r, 0.1, 0.0);
		ck_assert_double_eq(lm__grid_fit(&gr, &f, &q, 1, 0), lm__grid_fit(&gr, &f, &q0, 1, 0));
	}
	lm__grid_free(&gr);
	lm__field_free(&f);
	lm_raycaster_free(rc);
	lm_world_free(w);
}
END_TEST

/* Localize noise-free scans at `count` random poses; returns how many
 * were flagged ambiguous, and checks the places are distinct and
 * ordered. */
static size_t flagged(const lm_world *w, const lm_pca *p, lm_pca_method method,
		      size_t count, size_t *found, size_t *wrong_unflagged)
{
	lm_pca_locate_options o = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_lms_model m = model181(0.0);
	lm_pca_locator *loc = NULL;
	lm_raycaster *rc = NULL;
	lm_pca_locate_result res;
	size_t i, j, n = 0;
	float r[181];
	int right;

	o.method = method;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, NULL), 0);
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, &o), 0);
	*found = 0;
	*wrong_unflagged = 0;
	for (i = 0; i < count; i++) {
		lm_pose truth = tu_between_pose(w, GRID_M, 0.3);
		const lm_pca_candidate *c = res.places;

		ck_assert_int_eq(lm_lms_simulate(&m, rc, &truth, 1, i, r), 0);
		ck_assert_int_eq(lm_pca_locate_places(loc, &res, r), 0);
		ck_assert_uint_ge(res.count, 1);
		for (j = 1; j < res.count; j++) {
			ck_assert_double_le(c[j].score, c[0].score);
			ck_assert(hypot(c[j].pose.x - c[0].pose.x, c[j].pose.y - c[0].pose.y) > 0.5 ||
				  fabs(lm_angle_wrap(c[j].pose.theta - c[0].pose.theta)) >
					  LM_DEG2RAD(10));
		}
		ck_assert_double_eq_tol(res.margin, res.count > 1 ? c[0].score - c[1].score : 1.0,
					1e-12);
		ck_assert_int_eq(res.ambiguous, res.count > 1 && res.margin <= o.ambiguity_margin);
		n += (size_t)res.ambiguous;
		right = hypot(c[0].pose.x - truth.x, c[0].pose.y - truth.y) <= 0.1 &&
			fabs(lm_angle_wrap(c[0].pose.theta - truth.theta)) <= LM_DEG2RAD(2);
		*found += (size_t)right;
		*wrong_unflagged += (size_t)(!right && !res.ambiguous);
	}
	lm_pca_locator_free(loc);
	lm_raycaster_free(rc);
	return n;
}

/* A bare rectangular room looks the same turned half round about its
 * centre: every answer is ambiguous. The floor of the fixture, built so
 * that no two places look alike, gives hardly any (the field forgives
 * much: one of six here), and no answer left unflagged is wrong. */
START_TEST(test_ambiguity)
{
	lm_world *sym = boxed_world(120, 70, NULL, 0), *w = load_world();
	lm_pca *ps = world_pca(sym), *p = load_fixture();
	size_t found, wrong;

	tu_seed(5);
	ck_assert_uint_eq(flagged(sym, ps, LM_PCA_VERIFIED, 6, &found, &wrong), 6);
	ck_assert_uint_le(flagged(w, p, LM_PCA_VERIFIED, 6, &found, &wrong), 1);
	ck_assert_uint_ge(found, 5);
	ck_assert_uint_eq(wrong, 0);
	lm_pca_free(ps);
	lm_pca_free(p);
	lm_world_free(sym);
	lm_world_free(w);
}
END_TEST

/* The reference search finds the pose without the PCA's proposals. */
START_TEST(test_exhaustive)
{
	lm_pca_locate_options o = LM_PCA_LOCATE_OPTIONS_INIT;
	lm_pca_locator *loc = NULL;
	lm_world *w = load_world();
	lm_pca *p = load_fixture();
	size_t found, wrong;

	tu_seed(8);
	flagged(w, p, LM_PCA_EXHAUSTIVE, 4, &found, &wrong);
	ck_assert_uint_eq(found, 4);
	/* A heading step that is not a whole number of the scans' steps. */
	o.method = LM_PCA_EXHAUSTIVE;
	o.exhaustive_step_deg = 2.5;
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, &o), LM_EINVAL);
	o.exhaustive_step_deg = 2.0;
	o.exhaustive_keep = 2; /* fewer than the 4 refined */
	ck_assert_int_eq(lm_pca_locator_new(&loc, p, w, &o), LM_EINVAL);
	ck_assert(loc == NULL);
	lm_pca_free(p);
	lm_world_free(w);
}
END_TEST

/* A binary set's records are checked as the reader checks them, in
 * whatever block they fall, with the reader's own words: a NaN, a
 * negative range, one beyond the set's maximum, a pose not finite;
 * no echo (+inf) is a reading. */
START_TEST(test_build_checks_records)
{
	static const lm_scanset_info g = { 4, 0, 0.0, 0.5, 8.0 };
	const float nan_v = NAN, inf_v = INFINITY, neg = -1.0f, far_v = 99.0f;
	const double nan_d = NAN, inf_d = INFINITY;
	const struct {
		size_t scan, at; /* the record, the byte in it */
		const void *value;
		size_t size;
	} damage[] = {
		{ 7, 24 + 4 * 2, &nan_v, 4 },
		{ 10, 24, &neg, 4 },
		{ 19, 24 + 4 * 3, &far_v, 4 },
		{ 4, 0, &nan_d, 8 },
		{ 0, 16, &inf_d, 8 },
		{ 12, 24 + 4, &inf_v, 4 },
	};
	const size_t rec = 24 + 4 * 4, count = 20;
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_scanset_writer *wr = NULL;
	char good[4096], bad[4096];
	unsigned char *b, *c;
	size_t len, i, k;

	snprintf(good, sizeof(good), "%s", tu_tmp("records.lss"));
	snprintf(bad, sizeof(bad), "%s", tu_tmp("records-bad.lss"));
	ck_assert_int_eq(lm_scanset_writer_open(&wr, good, &g, LM_SCANSET_BINARY), 0);
	for (i = 0; i < count; i++) {
		lm_pose pose = { 0.1 * (double)i, 0.0, 0.0 };
		float r[4] = { 1.0f + 0.1f * (float)i, 2.0f - 0.05f * (float)(i % 3),
			       3.0f + 0.2f * (float)(i % 5), 0.5f + 0.01f * (float)(i * i) };

		ck_assert_int_eq(lm_scanset_writer_add(wr, &pose, r), 0);
	}
	ck_assert_int_eq(lm_scanset_writer_close(wr), 0);
	b = (unsigned char *)tu_read(good, &len);
	ck_assert_uint_eq(len, 64 + count * rec);
	c = malloc(len);
	o.block_scans = 3;
	for (k = 0; k < sizeof(damage) / sizeof(damage[0]); k++) {
		lm_scanset_reader *r = NULL;
		lm_pose pose;
		float ranges[4];
		char said[1024];
		lm_pca *p = NULL;
		int want = 1, rc;

		memcpy(c, b, len);
		memcpy(c + 64 + damage[k].scan * rec + damage[k].at, damage[k].value,
		       damage[k].size);
		write_bytes(bad, c, len);
		/* What the reader says of it, scan by scan. */
		ck_assert_int_eq(lm_scanset_reader_open(&r, bad), 0);
		while ((rc = lm_scanset_reader_next(r, &pose, ranges)) > 0)
			;
		snprintf(said, sizeof(said), "%s", rc < 0 ? lm_error_detail() : "");
		lm_scanset_reader_close(r);
		/* Blocks of 3: seven, shared between one to three threads. */
		o.threads = 1 + (unsigned)(k % 3);
		rc = lm_pca_build(&p, bad, &o);
		if (damage[k].value == &inf_v) {
			/* No echo: the set is good, and so is its PCA. */
			want = 0;
			ck_assert_int_eq(rc, 0);
			ck_assert_uint_eq(lm_pca_count(p), count);
			ck_assert_double_eq(lm_pca_poses(p)[damage[k].scan].x,
					   0.1 * (double)damage[k].scan);
			lm_pca_free(p);
		}
		if (want) {
			ck_assert_msg(rc == LM_ECORRUPT, "damage %zu: %d", k, rc);
			ck_assert(p == NULL);
			ck_assert_msg(strstr(said, "scan ") != NULL, "damage %zu: %s", k, said);
			ck_assert_msg(strstr(lm_error_detail(), said) != NULL,
				      "damage %zu: the build says '%s', the reader '%s'", k,
				      lm_error_detail(), said);
		}
	}
	free(b);
	free(c);
}
END_TEST

/* A binary set's lanes (lm_pca_options.threads) split the work, not the
 * answer: the same PCA from one thread or several; with two damaged
 * records in blocks of different threads, the earlier is the one said. */
START_TEST(test_build_threads_agree)
{
	static const lm_scanset_info g = { 6, 0, 0.0, 0.5, 8.0 };
	const size_t count = 47, rec = 24 + 4 * 6;
	const unsigned threads[] = { 2, 3, 5, 64 };
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_scanset_writer *wr = NULL;
	lm_pca *one = NULL;
	char path[4096], bad[4096];
	unsigned char *b;
	size_t i, j, t, len;

	snprintf(path, sizeof(path), "%s", tu_tmp("lanes.lss"));
	snprintf(bad, sizeof(bad), "%s", tu_tmp("lanes-bad.lss"));
	ck_assert_int_eq(lm_scanset_writer_open(&wr, path, &g, LM_SCANSET_BINARY), 0);
	for (i = 0; i < count; i++) {
		lm_pose pose = { 0.1 * (double)i, -0.2 * (double)(i % 7), 0.01 * (double)i };
		float r[6];

		for (j = 0; j < 6; j++)
			r[j] = 0.5f + (float)((i * 7 + j * 13) % 17) * 0.4f;
		if (i % 9 == 0)
			r[2] = INFINITY; /* no echo instead */
		ck_assert_int_eq(lm_scanset_writer_add(wr, &pose, r), 0);
	}
	ck_assert_int_eq(lm_scanset_writer_close(wr), 0);
	o.block_scans = 4; /* 12 blocks */
	o.eigens = 4;
	o.threads = 1;
	ck_assert_int_eq(lm_pca_build(&one, path, &o), 0);
	for (t = 0; t < sizeof(threads) / sizeof(threads[0]); t++) {
		lm_pca *p = NULL;
		const float *a, *c;

		o.threads = threads[t];
		ck_assert_int_eq(lm_pca_build(&p, path, &o), 0);
		ck_assert_uint_eq(lm_pca_count(p), count);
		for (i = 0; i < count; i++)
			ck_assert_double_eq(lm_pca_poses(p)[i].y, lm_pca_poses(one)[i].y);
		a = lm_pca_eigenvalues(one);
		c = lm_pca_eigenvalues(p);
		for (j = 0; j < 6; j++)
			ck_assert_float_eq_tol(c[j], a[j], 1e-5f * (fabsf(a[0]) + 1.0f));
		a = lm_pca_final_data(one);
		c = lm_pca_final_data(p);
		for (i = 0; i < count * 4; i++)
			ck_assert_float_eq_tol(c[i], a[i], 1e-3f);
		lm_pca_free(p);
	}
	lm_pca_free(one);
	/* Two bad records: scan 30 (block 7) and scan 9 (block 2), which
	 * different threads read; the report names scan 10 (1-based). */
	b = (unsigned char *)tu_read(path, &len);
	{
		const float neg = -2.0f;

		memcpy(b + 64 + 30 * rec + 24, &neg, 4);
		memcpy(b + 64 + 9 * rec + 24 + 4, &neg, 4);
	}
	write_bytes(bad, b, len);
	free(b);
	for (t = 0; t < sizeof(threads) / sizeof(threads[0]); t++) {
		lm_pca *p = NULL;

		o.threads = threads[t];
		ck_assert_int_eq(lm_pca_build(&p, bad, &o), LM_ECORRUPT);
		ck_assert(p == NULL);
		ck_assert_msg(strstr(lm_error_detail(), "scan 10") != NULL, "%u threads: %s",
			      threads[t], lm_error_detail());
	}
	o.threads = LM_PCA_MAX_THREADS + 1;
	ck_assert_int_eq(lm_pca_build(&one, path, &o), LM_EINVAL);
}
END_TEST

static Suite *pca_suite(void)
{
	Suite *s = suite_create("pca");
	TCase *core = tcase_create("core"), *file = tcase_create("file");

	tcase_add_test(core, test_seed_vector);
	tcase_add_test(core, test_blas_threads_before_load);
	tcase_add_test(core, test_variance_rule);
	tcase_add_test(core, test_crafted_spectrum);
	tcase_add_test(core, test_no_echo);
	tcase_add_test(core, test_range_cap);
	tcase_add_test(core, test_field);
	tcase_add_test(core, test_ray_term);
	tcase_add_test(core, test_ray_table);
	tcase_add_test(core, test_build_errors);
	tcase_add_test(core, test_build_checks_records);
	tcase_add_test(core, test_build_threads_agree);
	suite_add_tcase(s, core);
	tcase_add_unchecked_fixture(file, make_fixture, NULL);
	tcase_add_test(file, test_round_trip);
	tcase_add_test(file, test_corrupt);
	tcase_add_test(file, test_truncated);
	tcase_add_test(file, test_mismatched);
	tcase_add_test(file, test_own_pose);
	tcase_add_test(file, test_streaming);
	tcase_add_test(file, test_geometry);
	tcase_add_test(file, test_world_check);
	tcase_add_test(file, test_nearest_lead);
	tcase_add_test(file, test_verified);
	tcase_add_test(file, test_ambiguity);
	tcase_add_test(file, test_exhaustive);
	suite_add_tcase(s, file);
	return s;
}

int main(void)
{
	return tu_run(pca_suite());
}
