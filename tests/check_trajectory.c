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

static Suite *trajectory_suite(void)
{
	Suite *s = suite_create("trajectory");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_roundtrip_and_locale);
	tcase_add_test(tc, test_malformed);
	tcase_add_test(tc, test_relations_metric);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(trajectory_suite());
}
