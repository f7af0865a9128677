/* Linear and circular histograms, and the angle histogram of a scan. */
#include "config.h"

#include <math.h>

#include <lasmap.h>

#include "test-util.h"

START_TEST(test_linear)
{
	lm_hist *h = NULL;

	ck_assert_int_eq(lm_hist_new(&h, 4, 0.0, 2.0), 0);
	ck_assert_double_eq(lm_hist_width(h), 0.5);
	ck_assert_int_eq(lm_hist_accumulate(h, 0.0, 1), 0);
	ck_assert_int_eq(lm_hist_accumulate(h, 0.49, 1), 0);
	ck_assert_int_eq(lm_hist_accumulate(h, 1.2, 3), 0);
	ck_assert_int_eq(lm_hist_accumulate(h, 2.0, 1), LM_ERANGE); /* [min, max) */
	ck_assert_int_eq(lm_hist_accumulate(h, -0.01, 1), LM_ERANGE);
	ck_assert_int_eq(lm_hist_accumulate(h, NAN, 1), LM_ERANGE);
	ck_assert_double_eq(lm_hist_get(h, 0), 2.0);
	ck_assert_double_eq(lm_hist_get(h, 2), 3.0);
	ck_assert_uint_eq(lm_hist_max_bin(h), 2);
	ck_assert_double_eq(lm_hist_sum(h), 5.0);
	ck_assert_double_eq(lm_hist_bin_center(h, 0), 0.25);
	/* mean of centres 0.25 (x2) and 1.25 (x3) */
	ck_assert_double_eq_tol(lm_hist_mean(h), (0.5 + 3.75) / 5.0, 1e-12);
	lm_hist_reset(h);
	ck_assert_double_eq(lm_hist_sum(h), 0.0);
	ck_assert(isnan(lm_hist_mean(h)));
	lm_hist_free(h);
}
END_TEST

START_TEST(test_circular_centred_bins)
{
	lm_hist *h = NULL;

	/* Figure 6.4: [-2, 2) with bins centred on -2, -1, 0, 1; the bar of
	 * -2 is also the bar of +2. */
	ck_assert_int_eq(lm_hist_new_circular(&h, 4, -2.0, 2.0), 0);
	ck_assert_double_eq(lm_hist_bin_center(h, 0), -2.0);
	ck_assert_double_eq(lm_hist_bin_center(h, 2), 0.0);
	lm_hist_accumulate(h, -2.0, 1);
	lm_hist_accumulate(h, 2.0, 1);   /* wraps onto -2 */
	lm_hist_accumulate(h, 1.6, 1);   /* nearer +2 = -2 than 1 */
	lm_hist_accumulate(h, -0.4, 1);  /* centred bin of 0 */
	lm_hist_accumulate(h, 0.49, 1);
	lm_hist_accumulate(h, 0.51, 1);  /* bin of 1 */
	lm_hist_accumulate(h, 6.0, 1);   /* 6 = -2 + 2 periods */
	ck_assert_double_eq(lm_hist_get(h, 0), 4.0);
	ck_assert_double_eq(lm_hist_get(h, 2), 2.0);
	ck_assert_double_eq(lm_hist_get(h, 3), 1.0);
	ck_assert_uint_eq(lm_hist_max_bin(h), 0);
	lm_hist_free(h);
}
END_TEST

START_TEST(test_circular_angles_wrap)
{
	lm_hist *h = NULL;

	ck_assert_int_eq(lm_hist_new_circular(&h, 180, -90.0, 90.0), 0);
	lm_hist_accumulate(h, 90.0, 1);
	lm_hist_accumulate(h, -90.0, 1);
	lm_hist_accumulate(h, 89.6, 1);
	lm_hist_accumulate(h, -89.6, 1);  /* 0.4 from the -90 centre */
	lm_hist_accumulate(h, -89.4, 1);  /* nearer -89 */
	ck_assert_double_eq(lm_hist_get(h, 0), 4.0);  /* -90 == +90 */
	ck_assert_double_eq(lm_hist_get(h, 1), 1.0);
	/* Circular mean of values around the wrap stays at the wrap. */
	lm_hist_reset(h);
	lm_hist_accumulate(h, 88.0, 1);
	lm_hist_accumulate(h, -88.0, 1);
	ck_assert_double_eq_tol(fabs(lm_hist_mean(h)), 90.0, 1e-9);
	lm_hist_reset(h);
	lm_hist_accumulate(h, 10.0, 1);
	lm_hist_accumulate(h, 20.0, 1);
	ck_assert_double_eq_tol(lm_hist_mean(h), 15.0, 1e-9);
	lm_hist_free(h);
}
END_TEST

START_TEST(test_bad_args)
{
	lm_hist *h = (lm_hist *)0x1;

	ck_assert_int_eq(lm_hist_new(&h, 0, 0, 1), LM_EINVAL);
	ck_assert_int_eq(lm_hist_new(&h, 3, 1, 1), LM_EINVAL);
	ck_assert_int_eq(lm_hist_new_circular(&h, 3, 0, INFINITY), LM_EINVAL);
	ck_assert_ptr_eq(h, (lm_hist *)0x1);
}
END_TEST

/* A scan of an L-shaped corner: a wall along x = 2 (vertical) and one
 * along y = 1.5, seen from the origin. */
static lm_scan *corner_scan(double rot)
{
	lm_scan *s;
	size_t i;

	lm_scan_new(&s, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1), 8.191);
	for (i = 0; i < 181; i++) {
		double a = LM_DEG2RAD(-90.0 + (double)i) + rot;
		double r = INFINITY;

		if (cos(a) > 1e-9)
			r = fmin(r, 2.0 / cos(a));
		if (sin(a) > 1e-9)
			r = fmin(r, 1.5 / sin(a));
		lm_scan_set_range(s, i, r > 8.0 ? 0.0 : r);
	}
	return s;
}

START_TEST(test_angle_histogram)
{
	lm_hist *h;
	lm_scan *s = corner_scan(0.0);
	int n;

	lm_hist_new_circular(&h, 180, -90, 90);
	n = lm_hist_angles(h, s, 10, 0.0);
	ck_assert_int_gt(n, 100);
	/* Peaks at the two wall directions: 90° (= -90°) and 0°. */
	ck_assert(lm_hist_get(h, 0) > 0.3 * n);
	ck_assert(lm_hist_get(h, 90) > 0.2 * n);
	ck_assert_int_eq(lm_hist_angles(h, s, 0, 0.0), LM_EINVAL);
	lm_scan_free(s);

	/* Rotating the scanner by +20° turns the walls by -20° in its frame. */
	s = corner_scan(LM_DEG2RAD(20));
	lm_hist_angles(h, s, 10, 0.0);
	ck_assert(lm_hist_get(h, 160) > 0.3 * n); /* 90 - 20 = 70° */
	ck_assert(lm_hist_get(h, 70) > 0.2 * n);  /* 0 - 20 = -20° */
	lm_scan_free(s);
	lm_hist_free(h);
}
END_TEST

START_TEST(test_angle_histogram_skips_invalid_and_gaps)
{
	lm_hist *h;
	lm_point pts[4] = { { 1, 0 }, { 1, 1 }, { 5, 1 }, { 5, 2 } };
	lm_scan *s;

	lm_hist_new_circular(&h, 180, -90, 90);
	lm_scan_new_points(&s, pts, 4);
	ck_assert_int_eq(lm_hist_angles(h, s, 1, 0.0), 3);
	ck_assert_int_eq(lm_hist_angles(h, s, 1, 2.0), 2); /* 4 m jump skipped */
	lm_scan_invalidate(s, 1, LM_RAY_DAZZLE);
	/* k counts valid points: 0 -> 2 and 2 -> 3 */
	ck_assert_int_eq(lm_hist_angles(h, s, 1, 0.0), 2);
	lm_scan_free(s);
	lm_hist_free(h);
}
END_TEST

static Suite *hist_suite(void)
{
	Suite *s = suite_create("histogram");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_linear);
	tcase_add_test(tc, test_circular_centred_bins);
	tcase_add_test(tc, test_circular_angles_wrap);
	tcase_add_test(tc, test_bad_args);
	tcase_add_test(tc, test_angle_histogram);
	tcase_add_test(tc, test_angle_histogram_skips_invalid_and_gaps);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(hist_suite());
}
