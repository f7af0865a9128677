/* lasmap-map's read-ahead queue (src/read-ahead.c): the scans of a log
 * read on a thread come out as a reader on the caller's thread gives
 * them, and so do its failures, with their line. */
#include "config.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "../src/read-ahead.h"
#include "test-util.h"

static int want_lasers(lm_carmen_kind kind, void *payload)
{
	int *calls = payload;

	(*calls)++;
	return kind == LM_CARMEN_FLASER;
}

/* A log of n FLASER lines of 5 rays, each after an ODOM line, in a
 * fresh copy of tu_tmp(name); `tail` after the last. */
static char *write_log(const char *name, int n, const char *tail)
{
	size_t cap = (size_t)n * 160 + strlen(tail) + 1, len = 0;
	char *text = malloc(cap), *path = strdup(tu_tmp(name));
	int i;

	ck_assert_ptr_nonnull(text);
	text[0] = '\0';
	for (i = 0; i < n; i++)
		len += (size_t)snprintf(text + len, cap - len,
					"ODOM %d 0 0 0 0 0 %d.5 h %d.5\n"
					"FLASER 5 1.%03d 2.5 %d.25 6 0.5 %d 1 0 %d 1 0.%d %d h %d\n",
					i, i, i, i, i % 9, i, i, i % 10, i, i);
	snprintf(text + len, cap - len, "%s", tail);
	tu_write(path, text);
	free(text);
	return path;
}

static int same_scan(const lm_scan *a, const lm_scan *b)
{
	size_t j;

	if (lm_scan_size(a) != lm_scan_size(b) ||
	    lm_scan_timestamp(a) != lm_scan_timestamp(b) ||
	    lm_scan_pose(a).x != lm_scan_pose(b).x)
		return 0;
	for (j = 0; j < lm_scan_size(a); j++)
		if (lm_scan_status(a, j) != lm_scan_status(b, j) ||
		    lm_scan_range(a, j) != lm_scan_range(b, j))
			return 0;
	return 1;
}

/* Read path ahead (limit, ceiling) against a reader on this thread, to
 * the end; returns the status read_ahead_next() ended with. */
static int against_direct(const char *path, double ceil_m, size_t limit, int views,
			  size_t *count)
{
	lm_carmen_reader *r, *direct;
	lm_carmen_record rec;
	read_ahead *ra;
	lm_scan *s;
	lm_pose odom;
	lm_mapper_view *view;
	int calls = 0, rc, drc;

	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	ck_assert_int_eq(lm_carmen_open(&direct, path, NULL), 0);
	ck_assert_int_eq(read_ahead_start(&ra, r, want_lasers, &calls, ceil_m, limit, views, NULL), 0);
	*count = 0;
	while ((rc = read_ahead_next(ra, &s, &odom, &view)) > 0) {
		lm_scan *want = NULL;

		ck_assert(views ? view != NULL : view == NULL);
		lm_mapper_view_free(view);
		while ((drc = lm_carmen_next(direct, &rec)) > 0 && rec.kind != LM_CARMEN_FLASER)
			;
		ck_assert_int_eq(drc, 1);
		ck_assert_int_eq(lm_scan_copy(&want, rec.scan), 0);
		if (ceil_m > 0.0)
			cut_at_ceiling(want, ceil_m);
		ck_assert_msg(same_scan(s, want), "scan %zu differs", *count);
		ck_assert_double_eq(odom.x, rec.odom.x);
		ck_assert_double_eq(odom.y, rec.odom.y);
		lm_scan_free(want);
		lm_scan_free(s);
		(*count)++;
	}
	if (rc < 0) {
		/* The direct reader fails on the same line, the same way. */
		char detail[512];

		snprintf(detail, sizeof(detail), "%s", lm_error_detail());
		while ((drc = lm_carmen_next(direct, &rec)) > 0 && rec.kind != LM_CARMEN_FLASER)
			;
		ck_assert_int_eq(drc, rc);
		ck_assert_str_eq(detail, lm_error_detail());
	} else if (*count < limit) {
		while ((drc = lm_carmen_next(direct, &rec)) > 0 && rec.kind != LM_CARMEN_FLASER)
			;
		ck_assert_int_eq(drc, 0);
	}
	read_ahead_free(ra);
	lm_carmen_close(direct);
	ck_assert_int_gt(calls, 0);
	return rc;
}

START_TEST(test_in_order)
{
	char *path = write_log("ahead.log", 300, "");
	size_t n;

	/* Ten times the queue: the reader waits for room, often. */
	ck_assert_int_eq(against_direct(path, 0.0, 1000, 0, &n), 0);
	ck_assert_uint_eq(n, 300);
	/* The ceiling's cut is made on the reader thread. */
	ck_assert_int_eq(against_direct(path, 2.5, 1000, 1, &n), 0);
	ck_assert_uint_eq(n, 300);
	/* A limit stops the reader there. */
	ck_assert_int_eq(against_direct(path, 0.0, 41, 1, &n), 0);
	ck_assert_uint_eq(n, 41);
	free(path);
}
END_TEST

START_TEST(test_gzip)
{
	char *path = write_log("ahead-z.log", 100, ""), cmd[8192], gz[4200];
	size_t n;

	snprintf(cmd, sizeof(cmd), "gzip -f '%s'", path);
	ck_assert_int_eq(system(cmd), 0);
	snprintf(gz, sizeof(gz), "%s.gz", path);
	ck_assert_int_eq(against_direct(gz, 0.0, 1000, 0, &n), 0);
	ck_assert_uint_eq(n, 100);
	free(path);
}
END_TEST

/* A bad line, and a log cut in the middle of one: every scan before,
 * then the failure with its file:line, on the caller's thread. */
START_TEST(test_failures)
{
	char *bad = write_log("ahead-bad.log", 70, "FLASER 5 1 2 x 4 5 0 0 0 0 0 0 1 h 1\n");
	char *cut = write_log("ahead-cut.log", 50, "ODOM 1 2 3 0 0 0 1 h 1\nFLASER 5 1 2 3");
	size_t n;

	ck_assert_int_eq(against_direct(bad, 0.0, 1000, 1, &n), LM_EFORMAT);
	ck_assert_uint_eq(n, 70);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "ahead-bad.log:141: FLASER: a range "
					 "reading is not a number: \"x\""));
	ck_assert_int_eq(against_direct(cut, 0.0, 1000, 0, &n), LM_EFORMAT);
	ck_assert_uint_eq(n, 50);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "ahead-cut.log:102: FLASER line ends"));
	free(bad);
	free(cut);
}
END_TEST

/* Freed mid-log, the reader waiting for room or not: it stops. */
START_TEST(test_free_early)
{
	char *path = write_log("ahead-early.log", 200, "");
	int k;

	for (k = 0; k < 20; k++) {
		lm_carmen_reader *r;
		read_ahead *ra;
		lm_scan *s;
		lm_pose odom;
		lm_mapper_view *view;
		int calls = 0, i;

		ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
		ck_assert_int_eq(read_ahead_start(&ra, r, want_lasers, &calls, 0.0, 1000, k % 2, NULL), 0);
		for (i = 0; i < k; i++) {
			ck_assert_int_eq(read_ahead_next(ra, &s, &odom, &view), 1);
			lm_scan_free(s);
			lm_mapper_view_free(view);
		}
		read_ahead_free(ra);
	}
	read_ahead_free(NULL);
	free(path);
}
END_TEST

static Suite *read_ahead_suite(void)
{
	Suite *s = suite_create("read_ahead");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_in_order);
	tcase_add_test(tc, test_gzip);
	tcase_add_test(tc, test_failures);
	tcase_add_test(tc, test_free_early);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(read_ahead_suite());
}
