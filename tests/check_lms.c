/* The simulated LMS: geometry, range limits, quantisation, noise and its
 * reproducibility. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "test-util.h"

/* A 10 m x 10 m room of 0.05 m cells; its inner walls are 1 m from the
 * map edge, so a scanner at (5, 5) sees every wall at 4 m square on. */
static lm_raycaster *room(unsigned threads)
{
	const lm_pose o = { 0, 0, 0 };
	lm_raycast_options opt = LM_RAYCAST_OPTIONS_INIT;
	lm_raycaster *rc;
	lm_world *w;
	long i;

	ck_assert_int_eq(lm_world_new(&w, 200, 200, 0.05, &o), 0);
	for (i = 0; i < 200; i++) {
		lm_world_set_cell(w, i, 19, LM_CELL_OCCUPIED);  /* y in [0.95, 1) */
		lm_world_set_cell(w, i, 180, LM_CELL_OCCUPIED); /* y in [9, 9.05) */
		lm_world_set_cell(w, 19, i, LM_CELL_OCCUPIED);
		lm_world_set_cell(w, 180, i, LM_CELL_OCCUPIED);
	}
	opt.threads = threads;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, &opt), 0);
	lm_world_free(w);
	return rc;
}

START_TEST(test_geometry)
{
	static const struct { size_t beams; double fov, start, step; } ok[] = {
		{ 181, 180, -90, 1 }, { 361, 180, -90, 0.5 },
		{ 101, 100, -50, 1 }, { 201, 100, -50, 0.5 }, { 401, 100, -50, 0.25 }
	};
	lm_lms_model m = LM_LMS_MODEL_INIT;
	lm_scanset_info g;
	size_t i;

	ck_assert_int_eq(lm_lms_model_geometry(&g, &m), 0);
	ck_assert_uint_eq(g.rays, 361);
	ck_assert_double_eq(g.max_range, 8.191);
	for (i = 0; i < sizeof(ok) / sizeof(ok[0]); i++) {
		m.beams = ok[i].beams;
		m.fov_deg = ok[i].fov;
		ck_assert_int_eq(lm_lms_model_geometry(&g, &m), 0);
		ck_assert_double_eq_tol(LM_RAD2DEG(g.start_angle), ok[i].start, 1e-12);
		ck_assert_double_eq_tol(LM_RAD2DEG(g.step), ok[i].step, 1e-12);
	}
	m.units = LM_LMS_CM;
	ck_assert_int_eq(lm_lms_model_geometry(&g, &m), 0);
	ck_assert_double_eq(g.max_range, 81.91);
	m.max_range_m = 30.0;
	ck_assert_int_eq(lm_lms_model_geometry(&g, &m), 0);
	ck_assert_double_eq(g.max_range, 30.0);
	/* What the real scanner cannot do. */
	m = (lm_lms_model)LM_LMS_MODEL_INIT;
	m.beams = 401;
	ck_assert_int_eq(lm_lms_model_check(&m), LM_EINVAL);
	ck_assert(strstr(lm_error_detail(), "181 or 361") != NULL);
	m.fov_deg = 270;
	ck_assert_int_eq(lm_lms_model_check(&m), LM_EINVAL);
	m = (lm_lms_model)LM_LMS_MODEL_INIT;
	m.max_range_m = 10.0;
	ck_assert_int_eq(lm_lms_model_check(&m), LM_EINVAL);
	ck_assert(strstr(lm_error_detail(), "at most 8.191 m") != NULL);
	m.max_range_m = 0;
	m.noise_m = -0.1;
	ck_assert_int_eq(lm_lms_model_check(&m), LM_EINVAL);
	m.noise_m = 0;
	m.units = 5;
	ck_assert_int_eq(lm_lms_model_check(&m), LM_EINVAL);
}
END_TEST

/* Beam 0 on the right; exact readings in 1 mm or 1 cm units. */
START_TEST(test_exact_readings)
{
	lm_raycaster *rc = room(1);
	lm_lms_model m = LM_LMS_MODEL_INIT;
	const lm_pose p = { 5.0, 5.0, 0.0 }, q = { 5.0, 2.0, M_PI / 2 };
	lm_scan *s;
	double r;
	size_t i;

	m.noise_m = 0;
	m.beams = 181;
	ck_assert_int_eq(lm_lms_simulate_scan(&s, &m, rc, &p, 0), 0);
	ck_assert_uint_eq(lm_scan_size(s), 181);
	/* Walls 4 m to the right (beam 0, y = 1), ahead (beam 90, x = 9)
	 * and to the left (beam 180). */
	ck_assert_double_eq_tol(lm_scan_range(s, 0), 4.0, 1e-6);
	ck_assert_double_eq_tol(lm_scan_range(s, 90), 4.0, 1e-6);
	ck_assert_double_eq_tol(lm_scan_range(s, 180), 4.0, 1e-6);
	ck_assert_double_eq_tol(lm_scan_point(s, 0).y, -4.0, 1e-5);
	ck_assert_double_eq(lm_scan_pose(s).x, 5.0);
	/* 45 degrees to the right: the corner region, 4 sqrt 2 = 5.657 m;
	 * in 1 mm steps. */
	r = lm_scan_range(s, 45);
	ck_assert_double_eq_tol(r, 5.657, 1e-6);
	for (i = 0; i < 181; i++) {
		double mm = lm_scan_range(s, i) * 1000.0;

		ck_assert_double_eq_tol(mm, floor(mm + 0.5), 1e-3);
		ck_assert_int_eq(lm_scan_status(s, i), LM_RAY_VALID);
	}
	lm_scan_free(s);
	/* Facing +y from (5, 2): the far wall at 7 m; the walls on the
	 * sides at 4 m (right, x = 9) and 4 m (left, x = 1). */
	m.units = LM_LMS_CM;
	ck_assert_int_eq(lm_lms_simulate_scan(&s, &m, rc, &q, 0), 0);
	ck_assert_double_eq_tol(lm_scan_range(s, 90), 7.0, 1e-6);
	ck_assert_double_eq_tol(lm_scan_range(s, 0), 4.0, 1e-6);
	for (i = 0; i < 181; i++) {
		double cm = lm_scan_range(s, i) * 100.0;

		ck_assert_double_eq_tol(cm, floor(cm + 0.5), 1e-4);
	}
	lm_scan_free(s);
	lm_raycaster_free(rc);
}
END_TEST

/* Past the maximum range there is no echo; a shorter maximum clips. */
START_TEST(test_max_range)
{
	lm_raycaster *rc = room(1);
	lm_lms_model m = LM_LMS_MODEL_INIT;
	/* Looking at the far corner, 7.8 sqrt 2 = 11.03 m away; beam 0
	 * sees the wall y = 1 at 0.2 sqrt 2 = 0.283 m. */
	const lm_pose p = { 1.2, 1.2, M_PI / 4 };
	float r[361];

	m.noise_m = 0;
	ck_assert_int_eq(lm_lms_simulate(&m, rc, &p, 1, 0, r), 0);
	ck_assert(isinf(r[180]));
	ck_assert_float_eq_tol(r[0], 0.283f, 1e-6f);
	m.units = LM_LMS_CM;
	ck_assert_int_eq(lm_lms_simulate(&m, rc, &p, 1, 0, r), 0);
	ck_assert_float_eq_tol(r[180], 11.03f, 1e-5f);
	ck_assert_float_eq_tol(r[0], 0.28f, 1e-6f);
	m.max_range_m = 3.0;
	ck_assert_int_eq(lm_lms_simulate(&m, rc, &p, 1, 0, r), 0);
	ck_assert(isinf(r[180]));
	ck_assert_float_eq_tol(r[0], 0.28f, 1e-6f);
	lm_raycaster_free(rc);
}
END_TEST

/* Gaussian noise of the given sigma, from reproducible streams that do
 * not depend on threads or batch boundaries. */
START_TEST(test_noise)
{
	enum { N = 400 };
	lm_raycaster *rc1 = room(1), *rc3 = room(3);
	lm_lms_model m = LM_LMS_MODEL_INIT;
	lm_pose poses[N];
	float *a = malloc(sizeof(float) * N * 361), *b = malloc(sizeof(float) * N * 361);
	float one[361];
	double sum = 0, sum2 = 0;
	int k;

	for (k = 0; k < N; k++) {
		poses[k].x = 5.0;
		poses[k].y = 5.0;
		poses[k].theta = 0.0;
	}
	ck_assert_int_eq(lm_lms_simulate(&m, rc1, poses, N, 1000, a), 0);
	ck_assert_int_eq(lm_lms_simulate(&m, rc3, poses, N, 1000, b), 0);
	ck_assert_mem_eq(a, b, sizeof(float) * N * 361);
	/* Pose 17 simulated on its own with its index gives its row. */
	ck_assert_int_eq(lm_lms_simulate(&m, rc1, &poses[17], 1, 1017, one), 0);
	ck_assert_mem_eq(one, a + 17 * 361, sizeof(one));
	/* The straight-ahead beam: 4 m, sigma 1 cm (plus the 1 mm steps). */
	for (k = 0; k < N; k++) {
		double e = a[k * 361 + 180] - 4.0;

		sum += e;
		sum2 += e * e;
	}
	ck_assert_double_eq_tol(sum / N, 0.0, 0.002);
	ck_assert_double_eq_tol(sqrt(sum2 / N - (sum / N) * (sum / N)), 0.01, 0.0015);
	/* Scans differ from each other, and with the seed. */
	ck_assert(memcmp(a, a + 361, sizeof(one)) != 0);
	m.seed = 2;
	ck_assert_int_eq(lm_lms_simulate(&m, rc1, poses, 1, 1000, one), 0);
	ck_assert(memcmp(one, a, sizeof(one)) != 0);
	free(a);
	free(b);
	lm_raycaster_free(rc1);
	lm_raycaster_free(rc3);
}
END_TEST

static Suite *lms_suite(void)
{
	Suite *s = suite_create("lms-model");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_geometry);
	tcase_add_test(tc, test_exact_readings);
	tcase_add_test(tc, test_max_range);
	tcase_add_test(tc, test_noise);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(lms_suite());
}
