/* Pose composition, inversion and angle wrapping. */
#include "config.h"

#include <math.h>

#include <lasmap.h>

#include "test-util.h"

START_TEST(test_wrap)
{
	ck_assert_double_eq_tol(lm_angle_wrap(3 * M_PI), M_PI, 1e-12);
	ck_assert_double_eq_tol(lm_angle_wrap(-M_PI), M_PI, 1e-12);
	ck_assert_double_eq_tol(lm_angle_wrap(-3 * M_PI / 2), M_PI / 2, 1e-12);
	ck_assert_double_eq(lm_angle_wrap(0.25), 0.25);
	ck_assert_double_eq_tol(lm_angle_wrap(100.0), 100.0 - 32 * M_PI, 1e-9);
}
END_TEST

START_TEST(test_compose_inverse)
{
	lm_pose a = { 1.0, 2.0, M_PI / 2 }, b = { 1.0, 0.0, 0.5 }, c, i, id;
	int k;

	c = lm_pose_compose(&a, &b);         /* one metre forward of a = +y */
	ck_assert_double_eq_tol(c.x, 1.0, 1e-12);
	ck_assert_double_eq_tol(c.y, 3.0, 1e-12);
	ck_assert_double_eq_tol(c.theta, M_PI / 2 + 0.5, 1e-12);
	i = lm_pose_inverse(&a);
	id = lm_pose_compose(&a, &i);
	ck_assert_double_eq_tol(id.x, 0.0, 1e-12);
	ck_assert_double_eq_tol(id.y, 0.0, 1e-12);
	ck_assert_double_eq_tol(id.theta, 0.0, 1e-12);
	/* between(a, a ⊕ b) == b, for random poses */
	tu_seed(3);
	for (k = 0; k < 100; k++) {
		lm_pose p = { tu_uniform(-5, 5), tu_uniform(-5, 5), tu_uniform(-4, 4) };
		lm_pose q = { tu_uniform(-5, 5), tu_uniform(-5, 5), tu_uniform(-3, 3) };
		lm_pose pq = lm_pose_compose(&p, &q), r = lm_pose_between(&p, &pq);

		ck_assert_double_eq_tol(r.x, q.x, 1e-9);
		ck_assert_double_eq_tol(r.y, q.y, 1e-9);
		ck_assert_double_eq_tol(lm_angle_wrap(r.theta - q.theta), 0.0, 1e-9);
	}
}
END_TEST

START_TEST(test_apply)
{
	lm_pose p = { 1.0, 0.0, M_PI / 2 };
	lm_point q = { 2.0, 0.0 }, r;

	r = lm_pose_apply(&p, q);
	ck_assert_double_eq_tol(r.x, 1.0, 1e-12);
	ck_assert_double_eq_tol(r.y, 2.0, 1e-12);
}
END_TEST

START_TEST(test_errors)
{
	int c;

	for (c = 0; c >= -16; c--)
		ck_assert_str_ne(lm_strerror(c), "unknown error");
	ck_assert_str_eq(lm_strerror(-999), "unknown error");
	ck_assert_int_eq(lm_error_set(LM_EFORMAT, "f:%d: bad", 3), LM_EFORMAT);
	ck_assert_str_eq(lm_error_detail(), "f:3: bad");
	lm_error_clear();
	ck_assert_str_eq(lm_error_detail(), "");
}
END_TEST

START_TEST(test_fuse)
{
	lm_pose a = { 1.0, 0.0, 0.1 }, b = { 2.0, 1.0, 0.3 }, f;
	double strong_x[9] = { 1e6, 0, 0, 0, 1, 0, 0, 0, 1 };
	double strong_y[9] = { 1, 0, 0, 0, 1e6, 0, 0, 0, 1e6 };
	double equal[9] = { 4, 0, 0, 0, 4, 0, 0, 0, 4 }, zero[9] = { 0 };

	/* Each estimate decides where it is the surer. */
	ck_assert_int_eq(lm_pose_fuse(&f, &a, strong_x, &b, strong_y), 0);
	ck_assert_double_eq_tol(f.x, 1.0, 1e-5);
	ck_assert_double_eq_tol(f.y, 1.0, 1e-5);
	ck_assert_double_eq_tol(f.theta, 0.3, 1e-5);
	ck_assert_int_eq(lm_pose_fuse(&f, &a, equal, &b, equal), 0);
	ck_assert_double_eq_tol(f.x, 1.5, 1e-12);
	ck_assert_double_eq_tol(f.theta, 0.2, 1e-12);
	/* Angles are averaged across the ±π wrap, not through zero. */
	a.theta = M_PI - 0.1;
	b.theta = -M_PI + 0.1;
	ck_assert_int_eq(lm_pose_fuse(&f, &a, equal, &b, equal), 0);
	ck_assert_double_eq_tol(fabs(f.theta), M_PI, 1e-12);
	ck_assert_int_eq(lm_pose_fuse(&f, &a, zero, &b, zero), LM_EINVAL);
}
END_TEST

static Suite *pose_suite(void)
{
	Suite *s = suite_create("pose");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_wrap);
	tcase_add_test(tc, test_compose_inverse);
	tcase_add_test(tc, test_apply);
	tcase_add_test(tc, test_errors);
	tcase_add_test(tc, test_fuse);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(pose_suite());
}
