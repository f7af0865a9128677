/* Trajectory and relation files, and the relation metric. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "test-util.h"

START_TEST(test_roundtrip_and_locale)
{
	lm_stamped_pose p[3] = { { 0.0, { 0, 0, 0 } }, { 0.2, { 1.25, -0.5, 0.125 } },
				 { 0.4, { 2.5, -1.0, -3.0 } } }, *q;
	char a[4096], b[4096], *ta, *tb;
	size_t n;

	snprintf(a, sizeof(a), "%s", tu_tmp("traj-c.txt"));
	snprintf(b, sizeof(b), "%s", tu_tmp("traj-es.txt"));
	ck_assert_int_eq(lm_trajectory_save(p, 3, a), 0);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	ck_assert_int_eq(lm_trajectory_save(p, 3, b), 0);
	ck_assert_int_eq(lm_trajectory_load(&q, &n, b), 0);
	setlocale(LC_ALL, "C");
	ta = tu_read(a, NULL);
	tb = tu_read(b, NULL);
	ck_assert_str_eq(ta, tb);
	ck_assert_str_eq(ta, "0.000000 0.000000 0.000000 0.000000\n"
			     "0.200000 1.250000 -0.500000 0.125000\n"
			     "0.400000 2.500000 -1.000000 -3.000000\n");
	ck_assert_uint_eq(n, 3);
	ck_assert_double_eq(q[2].pose.theta, -3.0);
	free(q);
	free(ta);
	free(tb);
}
END_TEST

static void expect_error(int relations, const char *text, const char *detail)
{
	const char *path = tu_tmp("bad.txt");
	void *out = (void *)0x1;
	size_t n;
	int rc;

	tu_write(path, text);
	rc = relations ? lm_relations_load((lm_relation **)&out, &n, path)
		       : lm_trajectory_load((lm_stamped_pose **)&out, &n, path);
	ck_assert_int_eq(rc, LM_EFORMAT);
	ck_assert_ptr_eq(out, (void *)0x1);
	ck_assert_msg(strstr(lm_error_detail(), detail) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), detail);
}

START_TEST(test_malformed)
{
	expect_error(0, "0 1 2 3\n0.2 1 2\n", "bad.txt:2: expected 4 numbers");
	expect_error(0, "0 1 2 3 4\n", ":1: expected 4 numbers");
	expect_error(0, "# c\n\n0 1 x 3\n", ":3: not a number");
	expect_error(0, "0 1 inf 3\n", ":1: numbers must be finite");
	expect_error(1, "0 0.2 1 2 0 0 0\n", ":1: expected 8 numbers");
	expect_error(1, "0 0.2 1 2 0 0 0 y\n", ":1: not a number");
}
END_TEST

START_TEST(test_relations_metric)
{
	/* Truth: a straight line 1 m per step. The estimate gets step 2 wrong
	 * by 0.1 m sideways and 1°. */
	lm_stamped_pose est[4] = { { 0, { 0, 0, 0 } }, { 1, { 1, 0, 0 } },
				   { 2, { 2, 0.1, LM_DEG2RAD(1) } }, { 3, { 0, 0, 0 } } };
	lm_relation rel[4] = { { 0, 1, { 1, 0, 0 } }, { 1, 2, { 1, 0, 0 } },
			       { 2, 3, { 1, 0, 0 } }, { 0, 9, { 9, 0, 0 } } };
	lm_relation_stats s = { 0 };
	const char *path = tu_tmp("rel.txt");
	lm_pose one = { 1, 0, 0 };
	lm_relation *r;
	size_t n;

	est[3].pose = lm_pose_compose(&est[2].pose, &one); /* step 3 right again */
	ck_assert_int_eq(lm_relations_evaluate(&s, est, 4, rel, 4, 0.001), 0);
	ck_assert_uint_eq(s.total, 4);
	ck_assert_uint_eq(s.matched, 3); /* t = 9 has no pose */
	ck_assert_double_eq_tol(s.trans_max, 0.1, 1e-9);
	ck_assert_double_eq_tol(s.trans_mean, 0.1 / 3, 1e-9);
	ck_assert_double_eq_tol(s.rot_mean, LM_DEG2RAD(1) / 3, 1e-12);
	ck_assert_double_eq_tol(s.rot_max, LM_DEG2RAD(1), 1e-12);
	ck_assert_double_eq_tol(s.trans_std, sqrt(0.01 / 3 - (0.1 / 3) * (0.1 / 3)), 1e-9);
	/* Timestamps match within the tolerance only. */
	est[1].t = 1.002;
	ck_assert_int_eq(lm_relations_evaluate(&s, est, 4, rel, 4, 0.001), 0);
	ck_assert_uint_eq(s.matched, 1);
	ck_assert_int_eq(lm_relations_evaluate(&s, est, 4, rel + 3, 1, 0.001), LM_EEMPTY);
	/* The file form. */
	tu_write(path, "0.000000 0.200000 0.100571 -0.035326 0 0 0 -0.584138\n");
	ck_assert_int_eq(lm_relations_load(&r, &n, path), 0);
	ck_assert_uint_eq(n, 1);
	ck_assert_double_eq(r[0].delta.theta, -0.584138);
	ck_assert_double_eq(r[0].t2, 0.2);
	free(r);
}
END_TEST

START_TEST(test_check)
{
	lm_stamped_pose p[3] = { { 0.0, { 0, 0, 0 } }, { 0.2, { 1, 0, 0 } }, { 0.4, { 2, 0, 0 } } };

	ck_assert_int_eq(lm_trajectory_check(p, 3), 0);
	ck_assert_int_eq(lm_trajectory_check(p, 0), LM_EEMPTY);
	ck_assert_int_eq(lm_trajectory_check(NULL, 2), LM_EINVAL);
	p[2].t = 0.2;
	ck_assert_int_eq(lm_trajectory_check(p, 3), LM_EFORMAT);
	ck_assert_msg(strstr(lm_error_detail(), "pose 3: time 0.200000 is not after") != NULL,
		      "detail: %s", lm_error_detail());
	p[2].t = 0.1;
	ck_assert_int_eq(lm_trajectory_check(p, 3), LM_EFORMAT);
	p[2].t = 0.4;
	p[1].pose.y = NAN;
	ck_assert_int_eq(lm_trajectory_check(p, 3), LM_EFORMAT);
	ck_assert_msg(strstr(lm_error_detail(), "pose 2: not finite") != NULL,
		      "detail: %s", lm_error_detail());
}
END_TEST

START_TEST(test_pose_at)
{
	/* A gap of 0.4 s between 0.2 and 0.6, one of 1 s after; the heading
	 * crosses ±180° between 0.2 and 0.6. */
	lm_stamped_pose p[4] = { { 0.0, { 0, 0, 0 } }, { 0.2, { 1, 0, LM_DEG2RAD(170) } },
				 { 0.6, { 3, 2, LM_DEG2RAD(-170) } }, { 1.6, { 4, 2, 0 } } };
	lm_trajectory_at_options o = LM_TRAJECTORY_AT_OPTIONS_INIT;
	lm_trajectory_at_kind kind = LM_TRAJECTORY_AT_INTERPOLATED;
	lm_pose q = { 7, 7, 7 };

	/* Exact, and within match_s on either side: the nearest pose. */
	ck_assert_int_eq(lm_trajectory_pose_at(&q, &kind, p, 4, 0.2, NULL), 0);
	ck_assert_int_eq(kind, LM_TRAJECTORY_AT_MATCHED);
	ck_assert_double_eq(q.x, 1.0);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, &kind, p, 4, 0.5995, NULL), 0);
	ck_assert_int_eq(kind, LM_TRAJECTORY_AT_MATCHED);
	ck_assert_double_eq(q.x, 3.0);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 1.6009, NULL), 0);
	ck_assert_double_eq(q.x, 4.0);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, -0.0005, NULL), 0);
	ck_assert_double_eq(q.x, 0.0);
	/* Interpolated, the heading by the shorter turn through 180°. */
	ck_assert_int_eq(lm_trajectory_pose_at(&q, &kind, p, 4, 0.3, NULL), 0);
	ck_assert_int_eq(kind, LM_TRAJECTORY_AT_INTERPOLATED);
	ck_assert_double_eq_tol(q.x, 1.5, 1e-12);
	ck_assert_double_eq_tol(q.y, 0.5, 1e-12);
	ck_assert_double_eq_tol(fabs(q.theta), LM_DEG2RAD(175), 1e-12);
	ck_assert(q.theta > 0);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 0.5, NULL), 0);
	ck_assert_double_eq_tol(q.theta, LM_DEG2RAD(-175), 1e-12);
	/* Wider gaps and outside the trajectory: not found, out untouched. */
	q.x = 7;
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 1.0, NULL), LM_ENOTFOUND);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, -0.01, NULL), LM_ENOTFOUND);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 1.61, NULL), LM_ENOTFOUND);
	ck_assert_double_eq(q.x, 7.0);
	o.max_gap_s = 1.0;
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 1.1, &o), 0);
	ck_assert_double_eq_tol(q.x, 3.5, 1e-12);
	o.max_gap_s = 0.0;
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 0.1, &o), LM_ENOTFOUND);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 0.2, &o), 0);
	/* One pose; none; bad arguments. */
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p + 3, 1, 1.6, NULL), 0);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p + 3, 1, 1.7, NULL), LM_ENOTFOUND);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 0, 0.0, NULL), LM_ENOTFOUND);
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, NAN, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_trajectory_pose_at(NULL, NULL, p, 4, 0.0, NULL), LM_EINVAL);
	o.max_gap_s = -1.0;
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 0.0, &o), LM_EINVAL);
	o.max_gap_s = 0.5;
	o.version = 99;
	ck_assert_int_eq(lm_trajectory_pose_at(&q, NULL, p, 4, 0.0, &o), LM_EINVAL);
}
END_TEST

static Suite *trajectory_suite(void)
{
	Suite *s = suite_create("trajectory");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_roundtrip_and_locale);
	tcase_add_test(tc, test_malformed);
	tcase_add_test(tc, test_relations_metric);
	tcase_add_test(tc, test_check);
	tcase_add_test(tc, test_pose_at);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(trajectory_suite());
}
