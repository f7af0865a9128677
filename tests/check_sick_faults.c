/* Faults on the line, from the emulator over a real pty: 1 % of the
 * bytes corrupted, lost bytes, a stall. */
#include "config.h"

#include <stdlib.h>
#include <unistd.h>

#include "sick-tu.h"
#include "test-util.h"

/* 1 % of the bytes corrupted, independently: at 181 values 2.4 % of the
 * telegrams arrive intact. Every scan delivered is exact, the stream
 * goes on, and the telegram indices account for every lost telegram. */
START_TEST(test_corrupt_one_percent)
{
	lm_pose pose = { 0.3, 0.2, 0.1 };
	lm_sick_emu *e = stu_emu(9600, 0, &pose);
	lm_sick_emu_faults f = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_options o = stu_options(500000, 180, 100, LM_SICK_UNITS_MM_8M);
	lm_sick *s = stu_open(e, &o);
	const lm_sick_format *fmt = &lm_sick_info_get(s)->format;
	lm_sick_emu_stats e0, e1;
	lm_sick_stats d0, d1;
	lm_scan *scan;
	int delivered = 0, k;

	scan = stu_read(s);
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
		scan = stu_read(s);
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
	lm_sick *s = stu_open(e, &o);
	const lm_sick_format *fmt = &lm_sick_info_get(s)->format;
	lm_scan *scan = NULL;
	uint64_t sent0;
	int k;

	f.drop = 0.0005;
	f.seed = 77;
	lm_sick_emu_set_faults(e, &f);
	sent0 = lm_sick_emu_stats_get(e).scans;
	for (k = 0; k < 10; k++) {
		scan = stu_read(s);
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
	scan = stu_read(s);
	stu_assert_room_scan(scan, &pose, fmt);
	lm_scan_free(scan);
	lm_sick_close(s);
	lm_sick_emu_free(e);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick_faults");
	TCase *tc = tcase_create("faults");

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
