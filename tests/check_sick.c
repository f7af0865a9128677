/* The LMS driver against the emulator over real pseudo-terminals:
 * initialisation from every starting rate, restoring on close, and the
 * errors a user can act on (busy, no reply, NAK, unplugged). */
#include "config.h"

#include <fcntl.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "sick-tu.h"
#include "test-util.h"

static const long rates[4] = { 9600, 19200, 38400, 500000 };

/* Every starting rate, idle or left streaming by another program; the
 * driver finds it, switches, sets variant and units, and streams the
 * room exactly; closing puts the scanner back as it was found. */
START_TEST(test_init_from_each_rate)
{
	lm_pose pose = { 0.5 - 0.25 * _i, -0.7 + 0.3 * _i, LM_DEG2RAD(20.0 * _i - 30.0) };
	long start = rates[_i], want = _i % 2 ? 38400 : 500000;
	int res = _i % 2 ? 100 : 50;
	lm_sick_units u = _i < 2 ? LM_SICK_UNITS_MM_8M : LM_SICK_UNITS_CM_80M;
	lm_sick_emu *e = stu_emu(start, _i % 2, &pose);
	lm_sick_options o = stu_options(want, 180, res, u);
	const lm_sick_info *info;
	lm_sick_emu_stats st;
	lm_sick *s = NULL;
	int k;

	s = stu_open(e, &o);
	info = lm_sick_info_get(s);
	ck_assert_int_eq(info->found_baud, start);
	ck_assert_int_eq(info->baud, want);
	ck_assert_int_eq(info->status_baud, want);
	ck_assert_int_eq(info->status_unit, u == LM_SICK_UNITS_MM_8M);
	ck_assert_int_eq(info->format.res_cdeg, res);
	ck_assert_int_eq(strncmp(info->type, "LMS200;30106", 12), 0);
	for (k = 0; k < 2; k++) {
		lm_scan *scan = NULL;

		ck_assert_msg(lm_sick_read_scan(&scan, s, 2000) == 0, "%s", lm_error_detail());
		ck_assert_uint_eq(lm_scan_size(scan), res == 50 ? 361 : 181);
		stu_assert_room_scan(scan, &pose, &info->format);
		lm_scan_free(scan);
	}
	st = lm_sick_emu_stats_get(e);
	ck_assert_int_eq(st.baud, want);
	ck_assert_int_eq(st.host_baud, want);
	ck_assert_int_eq(st.mode, 0x24);
	lm_sick_close(s);
	/* Stopped and back at the rate it was found at. */
	usleep(100000);
	st = lm_sick_emu_stats_get(e);
	ck_assert_int_eq(st.mode, 0x25);
	ck_assert_int_eq(st.baud, start);
	lm_sick_emu_free(e);
}
END_TEST

START_TEST(test_port_busy)
{
	lm_sick_emu *e = stu_emu(9600, 0, NULL);
	lm_sick_options o = stu_options(500000, 180, 100, LM_SICK_UNITS_MM_8M);
	lm_sick *s = NULL, *s2 = (lm_sick *)0x1;

	ck_assert_int_eq(lm_sick_open(&s, lm_sick_emu_path(e), &o), 0);
	ck_assert_int_eq(lm_sick_open(&s2, lm_sick_emu_path(e), &o), LM_EBUSY);
	ck_assert_ptr_eq(s2, (lm_sick *)0x1);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "port busy"));
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

/* A pty nobody answers on: every rate is tried, then a clear error. */
START_TEST(test_no_reply)
{
	lm_sick_options o = stu_options(38400, 180, 50, LM_SICK_UNITS_CM_80M);
	lm_sick *s = NULL;
	int m = posix_openpt(O_RDWR | O_NOCTTY);
	double t0 = stu_now();

	ck_assert_int_ge(m, 0);
	ck_assert_int_eq(grantpt(m), 0);
	ck_assert_int_eq(unlockpt(m), 0);
	ck_assert_int_eq(lm_sick_open(&s, ptsname(m), &o), LM_ETIMEOUT);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "no reply at any baud rate"));
	/* Four probes of 250 ms and two telegrams' time each: 4.3 s. */
	ck_assert_double_lt(stu_now() - t0, 8.0);
	close(m);
	ck_assert_int_eq(lm_sick_open(&s, "/nonexistent/ttyS9", &o), LM_ENODEV);
}
END_TEST

START_TEST(test_nak)
{
	lm_sick_emu *e = stu_emu(9600, 0, NULL);
	lm_sick_emu_faults f = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_options o = stu_options(9600, 180, 50, LM_SICK_UNITS_CM_80M);
	lm_sick *s = NULL;

	f.nak_cmd = 0x3B;
	lm_sick_emu_set_faults(e, &f);
	ck_assert_int_eq(lm_sick_open(&s, lm_sick_emu_path(e), &o), LM_EPROTO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "NAK for command 0x3B"));
	ck_assert_uint_ge(lm_sick_emu_stats_get(e).naks, 3);
	lm_sick_emu_free(e);
}
END_TEST

START_TEST(test_bad_options)
{
	lm_sick_options o = stu_options(38400, 180, 25, LM_SICK_UNITS_CM_80M);
	lm_sick *s = NULL;

	ck_assert_int_eq(lm_sick_open(&s, "/dev/null", &o), LM_EINVAL);
	o.res_cdeg = 50;
	o.baud = 115200;
	ck_assert_int_eq(lm_sick_open(&s, "/dev/null", &o), LM_EINVAL);
	/* Not a serial port at all. */
	o.baud = 38400;
	ck_assert_int_eq(lm_sick_open(&s, "/dev/null", &o), LM_EIO);
}
END_TEST

/* The emulator goes away (the pty closes) and comes back on a new pty
 * behind the same link: the driver reports it and re-initialises. */
START_TEST(test_unplug_and_back)
{
	lm_pose pose = { -1.0, 0.5, 0.3 };
	lm_sick_emu *e = stu_emu(9600, 0, &pose);
	lm_sick_options o = stu_options(500000, 180, 100, LM_SICK_UNITS_MM_8M);
	lm_scan *scan = NULL;
	lm_sick *s = NULL;
	double t0;

	ck_assert_int_eq(lm_sick_open(&s, lm_sick_emu_path(e), &o), 0);
	ck_assert_int_eq(lm_sick_read_scan(&scan, s, 1000), 0);
	lm_scan_free(scan);
	lm_sick_emu_disappear(e);
	ck_assert(!lm_sick_emu_stats_get(e).present);
	t0 = stu_now();
	ck_assert_int_eq(lm_sick_read_scan(&scan, s, 2000), LM_ENODEV);
	ck_assert_double_lt(stu_now() - t0, 1.0);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "device unplugged"));
	ck_assert_int_eq(lm_sick_fd(s), -1);
	ck_assert_int_eq(lm_sick_reconnect(s, 300), LM_ENODEV);
	ck_assert_int_eq(lm_sick_emu_reappear(e), 0);
	ck_assert_msg(lm_sick_reconnect(s, 5000) == 0, "%s", lm_error_detail());
	ck_assert_int_ge(lm_sick_fd(s), 0);
	/* Powered on afresh at 9600, so it was found there again. */
	ck_assert_int_eq(lm_sick_info_get(s)->found_baud, 9600);
	ck_assert_int_eq(lm_sick_read_scan(&scan, s, 1000), 0);
	stu_assert_room_scan(scan, &pose, &lm_sick_info_get(s)->format);
	lm_scan_free(scan);
	ck_assert_uint_eq(lm_sick_stats_get(s).reconnects, 1);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick");
	TCase *tc = tcase_create("init");

	tcase_set_timeout(tc, 60);
	tcase_add_loop_test(tc, test_init_from_each_rate, 0, 4);
	suite_add_tcase(s, tc);
	tc = tcase_create("errors");
	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_port_busy);
	tcase_add_test(tc, test_no_reply);
	tcase_add_test(tc, test_nak);
	tcase_add_test(tc, test_bad_options);
	tcase_add_test(tc, test_unplug_and_back);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
