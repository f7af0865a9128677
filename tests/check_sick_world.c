/* The emulator fed by the world's ray caster and by a scan set replay,
 * read by the driver over a real pty: the scans are exactly what the ray
 * caster (or the recording) gives, quantised as the scanner does. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "sick-tu.h"
#include "test-util.h"

static double cast(void *payload, double x, double y, double a, double maxr)
{
	return lm_raycast(payload, x, y, a, maxr);
}

static lm_raycaster *office(lm_world **w)
{
	char path[4096];
	lm_raycaster *rc = NULL;

	snprintf(path, sizeof(path), "%s/data/office.yaml", TOP_SRCDIR);
	ck_assert_msg(lm_world_load(w, path, NULL) == 0, "%s", lm_error_detail());
	ck_assert_int_eq(lm_raycaster_new(&rc, *w, NULL), 0);
	return rc;
}

/* A pose in free space, seen walls all round. */
static lm_pose free_pose(const lm_world *w, const lm_raycaster *rc)
{
	lm_bbox b = lm_world_bbox(w);

	for (;;) {
		lm_pose p = { tu_uniform(b.xmin, b.xmax), tu_uniform(b.ymin, b.ymax),
			      tu_uniform(-M_PI, M_PI) };
		int k, hits = 0;

		if (!(lm_world_clearance(w, p.x, p.y, 1.0) > 0.4))
			continue;
		for (k = 0; k < 8; k++)
			hits += isfinite(lm_raycast(rc, p.x, p.y, k * M_PI / 4, 8.0));
		if (hits >= 6)
			return p;
	}
}

static lm_sick_emu *start(lm_sick_emu_source_fn src, void *payload, const lm_pose *pose)
{
	lm_sick_emu_options o = LM_SICK_EMU_OPTIONS_INIT;
	static int serial;
	char name[64];
	lm_sick_emu *e = NULL;

	snprintf(name, sizeof(name), "world%d", serial++);
	o.link_path = tu_tmp(name);
	o.source = src;
	o.source_payload = payload;
	o.pose = *pose;
	ck_assert_msg(lm_sick_emu_start(&e, &o) == 0, "%s", lm_error_detail());
	return e;
}

/* 361 and 181 beams, mm and cm, from several poses set while it runs. */
START_TEST(test_raycast_world)
{
	int res = _i % 2 ? 100 : 50;
	lm_sick_units u = _i < 2 ? LM_SICK_UNITS_MM_8M : LM_SICK_UNITS_CM_80M;
	lm_sick_options o = stu_options(500000, 180, res, u);
	lm_world *w = NULL;
	lm_raycaster *rc = office(&w);
	lm_pose pose;
	lm_sick_emu *e;
	lm_sick *s = NULL;
	int k, checked = 0;

	tu_seed(1000 + (unsigned long long)_i);
	pose = free_pose(w, rc);
	e = start(lm_sick_emu_raycast_source, rc, &pose);
	s = stu_open(e, &o);
	for (k = 0; k < 3; k++) {
		lm_scan *scan = NULL;
		int tries;

		/* The scans in flight still show the previous pose. */
		for (tries = 0; tries < 4; tries++) {
			ck_assert_int_eq(lm_sick_read_scan(&scan, s, 2000), 0);
			lm_scan_free(scan);
		}
		ck_assert_int_eq(lm_sick_read_scan(&scan, s, 2000), 0);
		ck_assert_uint_eq(lm_scan_size(scan), res == 50 ? 361 : 181);
		ck_assert_uint_gt(lm_scan_valid_count(scan), lm_scan_size(scan) / 2);
		stu_assert_scan(scan, &pose, &lm_sick_info_get(s)->format, cast, rc);
		checked++;
		lm_scan_free(scan);
		pose = free_pose(w, rc);
		lm_sick_emu_set_pose(e, &pose);
	}
	ck_assert_int_eq(checked, 3);
	lm_sick_close(s);
	lm_sick_emu_free(e);
	lm_raycaster_free(rc);
	lm_world_free(w);
}
END_TEST

/* A recorded set of 361-ray scans, replayed in order and round again;
 * a 181-beam host gets every second ray. */
START_TEST(test_replay)
{
	enum { NSCANS = 5 };
	lm_scanset_info info = { 361, 0, -M_PI / 2, M_PI / 360, 8.0 };
	static float ranges[NSCANS][361];
	const char *path = tu_tmp(_i ? "replay.txt" : "replay.bin");
	lm_sick_options o = stu_options(500000, 180, _i ? 100 : 50, LM_SICK_UNITS_MM_8M);
	lm_pose pose = { 0, 0, 0 };
	lm_scanset_writer *wr;
	lm_sick_emu_replay *rp;
	lm_sick_emu *e;
	lm_sick *s = NULL;
	int k, first = -1;
	size_t i;

	tu_seed(55);
	ck_assert_int_eq(lm_scanset_writer_open(&wr, path, &info,
						_i ? LM_SCANSET_TEXT : LM_SCANSET_BINARY), 0);
	for (k = 0; k < NSCANS; k++) {
		lm_pose p = { k, 0, 0 };

		for (i = 0; i < 361; i++)
			ranges[k][i] = i % 37 == 5 ? INFINITY : (float)tu_uniform(0.2, 7.9);
		ck_assert_int_eq(lm_scanset_writer_add(wr, &p, ranges[k]), 0);
	}
	ck_assert_int_eq(lm_scanset_writer_close(wr), 0);
	ck_assert_int_eq(lm_sick_emu_replay_open(&rp, path), 0);
	e = start(lm_sick_emu_replay_source, rp, &pose);
	s = stu_open(e, &o);
	for (k = 0; k < 2 * NSCANS; k++) {
		const lm_sick_format *f = &lm_sick_info_get(s)->format;
		size_t step = f->res_cdeg == 50 ? 1 : 2;
		lm_scan *scan = NULL;
		int which = -1, j;

		ck_assert_int_eq(lm_sick_read_scan(&scan, s, 2000), 0);
		/* Which recorded scan is it? Then the next one must follow. */
		for (j = 0; j < NSCANS && which < 0; j++) {
			lm_ray_status st;

			if (lm_scan_range(scan, 0) == stu_quantize(ranges[j][0], f, &st))
				which = j;
		}
		ck_assert_int_ge(which, 0);
		if (first < 0)
			first = which;
		ck_assert_int_eq(which, (first + k) % NSCANS);
		for (i = 0; i < lm_scan_size(scan); i++) {
			lm_ray_status st;
			double r = stu_quantize(ranges[which][i * step], f, &st);

			ck_assert_int_eq(lm_scan_status(scan, i), st);
			ck_assert(lm_scan_range(scan, i) == r);
		}
		lm_scan_free(scan);
	}
	ck_assert_uint_ge(lm_sick_emu_replay_served(rp), 2 * NSCANS);
	lm_sick_close(s);
	lm_sick_emu_free(e);
	lm_sick_emu_replay_free(rp);
	ck_assert_int_eq(lm_sick_emu_replay_open(&rp, "/nonexistent/set"), LM_EIO);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick_world");
	TCase *tc = tcase_create("world");

	tcase_set_timeout(tc, 60);
	tcase_add_loop_test(tc, test_raycast_world, 0, 4);
	tcase_add_loop_test(tc, test_replay, 0, 2);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
