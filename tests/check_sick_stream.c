/* Streaming from the emulator over a real pty: the scan rate each line
 * rate allows, every variant (interlaced too), a poll() loop with the
 * pose moving, and 1 % of the bytes corrupted. */
#include "config.h"

#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sick-tu.h"
#include "test-util.h"

static lm_sick *open_driver(lm_sick_emu *e, const lm_sick_options *o)
{
	lm_sick *s = NULL;

	ck_assert_msg(lm_sick_open(&s, lm_sick_emu_path(e), o) == 0, "%s", lm_error_detail());
	return s;
}

static lm_scan *read_scan(lm_sick *s)
{
	lm_scan *scan = NULL;

	ck_assert_msg(lm_sick_read_scan(&scan, s, 2000) == 0, "%s", lm_error_detail());
	return scan;
}

/* The line limits the rate: a telegram of 10-bit bytes must end before
 * the next one starts, and the next is the scan of the first mirror
 * revolution (75 Hz) after that. */
static double expected_rate(long baud, size_t values, int parts)
{
	double line = (double)(2 * values + 10) * 10.0 / (double)baud;
	double period = parts / 75.0;

	return 1.0 / (ceil(line / period - 1e-9) * period);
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
	lm_sick *s = open_driver(e, &o);
	size_t n = lm_sick_variant_values(180, res);
	double want = expected_rate(baud, n, res == 50 ? 2 : 1), t0 = 0.0, t1 = 0.0;
	int k, count = (int)ceil(want) + 1;

	for (k = 0; k < count; k++) {
		lm_scan *scan = read_scan(s);

		if (k == 0)
			t0 = lm_scan_timestamp(scan);
		t1 = lm_scan_timestamp(scan);
		lm_scan_free(scan);
	}
	ck_assert_double_eq_tol((count - 1) / (t1 - t0), want, want * 0.08);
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
	s = open_driver(e, &o);
	ck_assert_int_eq(lm_sick_emu_stats_get(e).mode, o.interlaced ? 0x2A : 0x24);
	for (k = 0; k < 3; k++) {
		lm_scan *scan = read_scan(s);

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
	lm_sick *s = open_driver(e, &o);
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
	ck_assert_int_eq(at_p1, 5);
	ck_assert_int_eq(lm_sick_pop_scan(&(lm_scan *){ NULL }, s), LM_EEMPTY);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

/* 1 % of the bytes corrupted, independently: at 181 values 2.4 % of the
 * telegrams arrive intact. Every scan delivered is exact, the stream
 * goes on, and the telegram indices account for every lost telegram. */
START_TEST(test_corrupt_one_percent)
{
	lm_pose pose = { 0.3, 0.2, 0.1 };
	lm_sick_emu *e = stu_emu(9600, 0, &pose);
	lm_sick_emu_faults f = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_options o = stu_options(500000, 180, 100, LM_SICK_UNITS_MM_8M);
	lm_sick *s = open_driver(e, &o);
	const lm_sick_format *fmt = &lm_sick_info_get(s)->format;
	lm_sick_emu_stats e0, e1;
	lm_sick_stats d0, d1;
	lm_scan *scan;
	int delivered = 0, k;

	scan = read_scan(s);
	lm_scan_free(scan);
	f.corrupt = 0.01;
	f.seed = 20240611;
	lm_sick_emu_set_faults(e, &f);
	e0 = lm_sick_emu_stats_get(e);
	d0 = lm_sick_stats_get(s);
	/* 300 telegrams at 75 Hz. */
	while (lm_sick_emu_stats_get(e).scans < e0.scans + 300) {
		int rc = lm_sick_read_scan(&scan, s, 200);

		if (rc == LM_ETIMEOUT)
			continue;
		ck_assert_int_eq(rc, 0);
		stu_assert_room_scan(scan, &pose, fmt);
		lm_scan_free(scan);
		delivered++;
	}
	f.corrupt = 0.0;
	lm_sick_emu_set_faults(e, &f);
	/* Clean again: the stream flows at once, without re-initialising. */
	for (k = 0; k < 5; k++) {
		scan = read_scan(s);
		stu_assert_room_scan(scan, &pose, fmt);
		lm_scan_free(scan);
	}
	e1 = lm_sick_emu_stats_get(e);
	d1 = lm_sick_stats_get(s);
	ck_assert_msg(delivered >= 3, "%d scans of 300 delivered, %d intact", delivered,
		      (int)((e1.scans - e0.scans) - (e1.damaged_scans - e0.damaged_scans)));
	ck_assert_uint_ge(e1.damaged_scans - e0.damaged_scans, 250);
	ck_assert_uint_eq(d1.rejected, 0);
	ck_assert_uint_ge(d1.bad_frames - d0.bad_frames, 200);
	/* Sent = delivered + reported lost, give or take the telegrams still
	 * on the line at either end. */
	ck_assert_int_le(llabs((long long)(e1.scans - e0.scans) -
			       (long long)((d1.scans - d0.scans) +
					   (d1.dropped_telegrams - d0.dropped_telegrams))), 3);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

/* Lost bytes and a stall: the parser resynchronises on the next good
 * telegram; nothing corrupt comes out. */
START_TEST(test_drop_and_stall)
{
	lm_pose pose = { -0.3, 0.8, 2.0 };
	lm_sick_emu *e = stu_emu(9600, 0, &pose);
	lm_sick_emu_faults f = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_options o = stu_options(500000, 180, 50, LM_SICK_UNITS_CM_80M);
	lm_sick *s = open_driver(e, &o);
	const lm_sick_format *fmt = &lm_sick_info_get(s)->format;
	lm_scan *scan = NULL;
	uint64_t sent0;
	int k;

	f.drop = 0.0005;
	f.seed = 77;
	lm_sick_emu_set_faults(e, &f);
	sent0 = lm_sick_emu_stats_get(e).scans;
	for (k = 0; k < 10; k++) {
		scan = read_scan(s);
		stu_assert_room_scan(scan, &pose, fmt);
		lm_scan_free(scan);
	}
	ck_assert_uint_gt(lm_sick_emu_stats_get(e).damaged_scans, 0);
	ck_assert_uint_gt(lm_sick_emu_stats_get(e).scans - sent0, 10);
	lm_sick_emu_stall(e, 0.5);
	usleep(100000);
	ck_assert_int_ge(lm_sick_pump(s), 0);
	while (lm_sick_pop_scan(&scan, s) == 0)
		lm_scan_free(scan);
	ck_assert_int_eq(lm_sick_read_scan(&scan, s, 200), LM_ETIMEOUT);
	scan = read_scan(s);
	stu_assert_room_scan(scan, &pose, fmt);
	lm_scan_free(scan);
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
	tc = tcase_create("faults");
	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_corrupt_one_percent);
	tcase_add_test(tc, test_drop_and_stall);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
