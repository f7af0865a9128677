/* Streaming from the emulator over a real pty: the scan rate each line
 * rate allows, every variant (interlaced too), and a poll() loop with the
 * pose moving. */
#include "config.h"

#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sick-tu.h"
#include "test-util.h"

/* The line limits the rate: a telegram of 10-bit bytes must end before
 * the next one starts, and the next is the scan of the first mirror
 * revolution (75 Hz) after that. */
static double expected_rate(long baud, size_t values, int parts)
{
	double line = (double)(2 * values + 10) * 10.0 / (double)baud;
	double period = parts / 75.0;

	return 1.0 / (ceil(line / period - 1e-9) * period);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

static const struct { long baud; int res; } rate_cases[] = {
	{ 38400, 50 }, { 500000, 50 }, { 500000, 100 },
};

START_TEST(test_scan_rate)
{
	long baud = rate_cases[_i].baud;
	int res = rate_cases[_i].res;
	lm_sick_emu *e = stu_emu(9600, 0, NULL);
	lm_sick_options o = stu_options(baud, 180, res, LM_SICK_UNITS_MM_8M);
	lm_sick *s = stu_open(e, &o);
	size_t n = lm_sick_variant_values(180, res);
	double want = expected_rate(baud, n, res == 50 ? 2 : 1), t_prev = 0.0;
	int k, count = 2 * (int)ceil(want) + 1;
	double *gap = calloc((size_t)count, sizeof(*gap));

	ck_assert_ptr_nonnull(gap);
	for (k = 0; k < count; k++) {
		lm_scan *scan = stu_read(s);
		double t = lm_scan_timestamp(scan);

		if (k > 0)
			gap[k - 1] = t - t_prev;
		t_prev = t;
		lm_scan_free(scan);
	}
	/* The median gap, not the mean: on a loaded machine a scan the host
	 * read late (or lost to a full pty) stretches one gap, and that is
	 * the host's doing, not the line's. */
	qsort(gap, (size_t)(count - 1), sizeof(*gap), cmp_double);
	ck_assert_double_eq_tol(1.0 / gap[(count - 1) / 2], want, want * 0.08);
	free(gap);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

static const struct { int fov, res, interlaced; } variants[] = {
	{ 180, 100, 0 }, { 100, 50, 0 }, { 100, 25, 1 }, { 180, 50, 1 }, { 100, 100, 0 },
};

START_TEST(test_variants)
{
	lm_pose pose = { 1.2, -0.4, LM_DEG2RAD(-75.0) };
	lm_sick_emu *e = stu_emu(9600, 0, &pose);
	lm_sick_options o = stu_options(500000, variants[_i].fov, variants[_i].res,
					LM_SICK_UNITS_MM_8M);
	lm_sick *s;
	int k;

	o.interlaced = variants[_i].interlaced;
	s = stu_open(e, &o);
	ck_assert_int_eq(lm_sick_emu_stats_get(e).mode, o.interlaced ? 0x2A : 0x24);
	for (k = 0; k < 3; k++) {
		lm_scan *scan = stu_read(s);

		stu_assert_room_scan(scan, &pose, &lm_sick_info_get(s)->format);
		lm_scan_free(scan);
	}
	ck_assert_uint_eq(lm_sick_stats_get(s).rejected, 0);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

/* The descriptor API in a poll() loop, while the scanner moves. */
START_TEST(test_poll_loop_moving)
{
	lm_pose p0 = { 0.0, 0.0, 0.0 }, p1 = { -2.5, 1.0, LM_DEG2RAD(135.0) };
	lm_sick_emu *e = stu_emu(9600, 0, &p0);
	lm_sick_options o = stu_options(500000, 180, 100, LM_SICK_UNITS_CM_80M);
	lm_sick *s = stu_open(e, &o);
	int got = 0, moved = 0, at_p1 = 0;
	double t_prev = 0.0, deadline = stu_now() + 3.0;

	while (at_p1 < 5 && stu_now() < deadline) {
		struct pollfd pf = { lm_sick_fd(s), POLLIN, 0 };
		lm_scan *scan;

		ck_assert_int_ge(poll(&pf, 1, 500), 1);
		ck_assert_int_ge(lm_sick_pump(s), 0);
		while (lm_sick_pop_scan(&scan, s) == 0) {
			double t = lm_scan_timestamp(scan);
			lm_ray_status st;

			/* Receive timestamps: increasing, and now-ish. */
			ck_assert_double_gt(t, t_prev);
			t_prev = t;
			/* Beam 90 looks ahead: which pose did this scan see? */
			if (lm_scan_range(scan, 90) ==
			    stu_room_reading(&p1, 0.0, &lm_sick_info_get(s)->format, &st)) {
				stu_assert_room_scan(scan, &p1, &lm_sick_info_get(s)->format);
				at_p1++;
			} else {
				ck_assert_int_eq(at_p1, 0);
				stu_assert_room_scan(scan, &p0, &lm_sick_info_get(s)->format);
			}
			lm_scan_free(scan);
			if (++got == 5 && !moved) {
				lm_sick_emu_set_pose(e, &p1);
				moved = 1;
			}
		}
	}
	ck_assert_int_ge(at_p1, 5); /* a late host pops several at once */
	ck_assert_int_eq(lm_sick_pop_scan(&(lm_scan *){ NULL }, s), LM_EEMPTY);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick_stream");
	TCase *tc = tcase_create("rate");

	tcase_set_timeout(tc, 60);
	tcase_add_loop_test(tc, test_scan_rate, 0, (int)(sizeof(rate_cases) / sizeof(rate_cases[0])));
	suite_add_tcase(s, tc);
	tc = tcase_create("scans");
	tcase_set_timeout(tc, 60);
	tcase_add_loop_test(tc, test_variants, 0, (int)(sizeof(variants) / sizeof(variants[0])));
	tcase_add_test(tc, test_poll_loop_moving);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
