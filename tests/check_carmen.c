/* CARMEN log reader: good logs of every kind, and broken ones. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "test-util.h"

static const char *good_log =
	"# a comment\n"
	"PARAM robot_frontlaser_offset 0.0 nohost 0\n"
	"SYNC tag\n"
	"ODOM 1.5 -2 0.25 0.3 0.1 0 12.5 host 12.6\n"
	"FLASER 4 1.0 2.0 81.83 0.5 1 2 0.1 1.1 2.1 0.2 13.0 host 13.1\n"
	"RLASER 3 1 1 1 0 0 3.14 0 0 3.14 14.0\n"
	"TRUEPOS 1 2 3 4 5 6 15 host 15\n"
	"ROBOTLASER1 0 -1.5707963 3.1415926 0.0174533 8.1 0.01 0 3 1 2 3 0 "
	"0.1 0.2 0.3 0.4 0.5 0.6 0.7 0.8 1 2 3 16.0 host 16.1\n"
	"ROBOTLASER1 0 -1 2 1 8 0.01 0 2 4 5 2 9 9 1 2 3 4 5 6 0 0 1 2 17 host 17\n"
	"FLASER 181";

static void compare_survey(const char *path, int mixed);

START_TEST(test_good_log)
{
	const char *path = tu_tmp("good.log");
	lm_carmen_reader *r;
	lm_carmen_record rec;
	char *text = malloc(strlen(good_log) + 2000);
	int i;

	/* A last FLASER of 181 rays, 1° apart (odd count: both ends). */
	strcpy(text, good_log);
	for (i = 0; i < 181; i++)
		strcat(text, " 2");
	strcat(text, " 0 0 0 0 0 0 18.0 host 18.0\n");
	tu_write(path, text);
	free(text);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);

	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_ODOM);
	ck_assert_double_eq(rec.pose.x, 1.5);
	ck_assert_double_eq(rec.odom.theta, 0.25);
	ck_assert_double_eq(rec.tv, 0.3);
	ck_assert_double_eq(rec.timestamp, 12.5);
	ck_assert_double_eq(rec.logger_timestamp, 12.6);
	ck_assert_ptr_null(rec.scan);
	ck_assert_uint_eq(rec.line, 4);

	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_FLASER);
	ck_assert_uint_eq(lm_scan_size(rec.scan), 4);
	/* Even count: 180°/n apart from -90°. */
	ck_assert_double_eq_tol(lm_scan_start_angle(rec.scan), -M_PI / 2, 1e-12);
	ck_assert_double_eq_tol(lm_scan_step(rec.scan), M_PI / 4, 1e-12);
	ck_assert_int_eq(lm_scan_status(rec.scan, 2), LM_RAY_OUT_OF_RANGE); /* 81.83 */
	ck_assert_double_eq(lm_scan_range(rec.scan, 3), 0.5);
	ck_assert_double_eq(rec.pose.x, 1.0);
	ck_assert_double_eq(rec.odom.x, 1.1);
	ck_assert_double_eq(lm_scan_pose(rec.scan).y, 2.0);
	ck_assert_double_eq(lm_scan_timestamp(rec.scan), 13.0);

	/* A short trailer (old logs): the timestamp only. */
	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_RLASER);
	ck_assert_double_eq(rec.timestamp, 14.0);
	ck_assert(isnan(rec.logger_timestamp));
	ck_assert_double_eq_tol(lm_scan_step(rec.scan), M_PI / 2, 1e-12);

	/* TRUEPOS is skipped; ROBOTLASER1 carries its own geometry. */
	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_ROBOTLASER1);
	ck_assert_uint_eq(lm_scan_size(rec.scan), 3);
	ck_assert_double_eq_tol(lm_scan_step(rec.scan), 0.0174533, 1e-12);
	ck_assert_double_eq(lm_scan_max_range(rec.scan), 8.1);
	ck_assert_double_eq(rec.pose.x, 0.1);
	ck_assert_double_eq(rec.odom.x, 0.4);
	ck_assert_double_eq(rec.tv, 0.7);
	ck_assert_double_eq(rec.timestamp, 16.0);

	/* With remissions, and with the turn_axis field left out. */
	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_ROBOTLASER1);
	ck_assert_uint_eq(lm_scan_size(rec.scan), 2);
	ck_assert_double_eq(rec.pose.x, 1.0);
	ck_assert_double_eq(rec.odom.theta, 6.0);
	ck_assert_double_eq(rec.timestamp, 17.0);

	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_uint_eq(lm_scan_size(rec.scan), 181);
	ck_assert_double_eq_tol(lm_scan_step(rec.scan), M_PI / 180, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(rec.scan, 180).y, 2.0, 1e-12);

	ck_assert_int_eq(lm_carmen_next(r, &rec), 0);
	lm_carmen_close(r);
	compare_survey(path, 0);
	compare_survey(path, 1);
}
END_TEST

START_TEST(test_gzip)
{
	const char *path = tu_tmp("z.log");
	char cmd[8192], gz[4200];
	lm_carmen_reader *r;
	lm_carmen_record rec;

	tu_write(path, "ODOM 1 2 3 0 0 0 1 h 1\n");
	snprintf(cmd, sizeof(cmd), "gzip -f '%s'", path);
	ck_assert_int_eq(system(cmd), 0);
	snprintf(gz, sizeof(gz), "%s.gz", path);
	ck_assert_int_eq(lm_carmen_open(&r, gz, NULL), 0);
	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	ck_assert_double_eq(rec.pose.theta, 3.0);
	lm_carmen_close(r);
}
END_TEST

/* The largest reading of a scan's valid rays, -1 for none. */
static double scan_largest(const lm_scan *s)
{
	double mx = -1.0;
	size_t i;

	for (i = 0; s && i < lm_scan_size(s); i++)
		if (lm_scan_status(s, i) == LM_RAY_VALID && lm_scan_range(s, i) > mx)
			mx = lm_scan_range(s, i);
	return mx;
}

/* lm_carmen_survey() against lm_carmen_next() over the log at path:
 * the same records (all but the scan), each laser's largest valid
 * reading, the same end and the same message. mixed: the surveying
 * reader takes every other record with lm_carmen_next() (its scans
 * are then the plain reader's, rays and all). */
static void compare_survey(const char *path, int mixed)
{
	lm_carmen_reader *a, *b;
	lm_carmen_record ra, rb;
	char detail[512];
	int rca, rcb, k = 0;

	ck_assert_int_eq(lm_carmen_open(&a, path, NULL), 0);
	ck_assert_int_eq(lm_carmen_open(&b, path, NULL), 0);
	do {
		double largest = -2.0;
		int plain = mixed && k++ % 2;

		rca = lm_carmen_next(a, &ra);
		snprintf(detail, sizeof(detail), "%s", rca < 0 ? lm_error_detail() : "");
		rcb = plain ? lm_carmen_next(b, &rb) : lm_carmen_survey(b, &rb, &largest);
		ck_assert_int_eq(rca, rcb);
		if (rca < 0)
			ck_assert_str_eq(lm_error_detail(), detail);
		if (rca <= 0)
			break;
		ck_assert_int_eq(ra.kind, rb.kind);
		ck_assert_uint_eq(ra.line, rb.line);
		ck_assert(memcmp(&ra.pose, &rb.pose, sizeof(ra.pose)) == 0);
		ck_assert(memcmp(&ra.odom, &rb.odom, sizeof(ra.odom)) == 0);
		ck_assert(ra.tv == rb.tv && ra.rv == rb.rv);
		ck_assert(memcmp(&ra.timestamp, &rb.timestamp, sizeof(double)) == 0);
		ck_assert(memcmp(&ra.logger_timestamp, &rb.logger_timestamp, sizeof(double)) == 0);
		if (plain) {
			size_t i;

			ck_assert(!ra.scan == !rb.scan);
			for (i = 0; ra.scan && i < lm_scan_size(ra.scan); i++) {
				lm_point pa = lm_scan_point(ra.scan, i), pb = lm_scan_point(rb.scan, i);

				ck_assert_uint_eq(lm_scan_size(ra.scan), lm_scan_size(rb.scan));
				ck_assert(lm_scan_range(ra.scan, i) == lm_scan_range(rb.scan, i));
				ck_assert(memcmp(&pa, &pb, sizeof(pa)) == 0);
			}
		} else {
			ck_assert_ptr_null(rb.scan);
			ck_assert_msg(largest == scan_largest(ra.scan), "line %zu: %g, not %g",
				      ra.line, largest, scan_largest(ra.scan));
		}
	} while (1);
	lm_carmen_close(a);
	lm_carmen_close(b);
}

static void expect_error(const char *text, const char *detail)
{
	const char *path = tu_tmp("bad.log");
	lm_carmen_reader *r;
	lm_carmen_record rec;
	int rc;

	tu_write(path, text);
	compare_survey(path, 0);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	while ((rc = lm_carmen_next(r, &rec)) > 0)
		;
	ck_assert_msg(rc == LM_EFORMAT, "\"%s\": got %d", text, rc);
	ck_assert_msg(strstr(lm_error_detail(), detail) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), detail);
	lm_carmen_close(r);
}

/* Consecutive scans of one geometry share the reader's bearings; a scan
 * of another geometry (more rays, another start or range) takes new ones:
 * every scan read is, bit for bit, the one lm_scan_set_range() builds. */
START_TEST(test_geometry_changes)
{
	static const struct {
		const char *line;
		size_t n;
		double start, step, maxr;
	} recs[] = {
		{ "FLASER 3 1.5 0 90 0 0 0 0 0 0 1", 3, -M_PI / 2, M_PI / 2, 80 },
		{ "FLASER 3 2.25 7.75 0 0 0 0 0 0 0 2", 3, -M_PI / 2, M_PI / 2, 80 },
		{ "FLASER 4 1 2 3 4 0 0 0 0 0 0 3", 4, -M_PI / 2, M_PI / 4, 80 },
		{ "ROBOTLASER1 0 -1 2 0.5 8 0.01 0 4 1 7.5 8 0.25 0 0 0 0 0 0 0 0 0 0 0 4 h 4",
		  4, -1, 0.5, 8 },
		{ "ROBOTLASER1 0 -1 2 0.5 9 0.01 0 4 1 7.5 8 0.25 0 0 0 0 0 0 0 0 0 0 0 5 h 5",
		  4, -1, 0.5, 9 },
		{ "FLASER 3 3.5 0.001 79.999 0 0 0 0 0 0 6", 3, -M_PI / 2, M_PI / 2, 80 },
	};
	const char *path = tu_tmp("geometry.log");
	char text[2048] = "";
	lm_carmen_reader *r;
	lm_carmen_record rec;
	size_t k, i;

	for (k = 0; k < sizeof(recs) / sizeof(recs[0]); k++) {
		strcat(text, recs[k].line);
		strcat(text, "\n");
	}
	tu_write(path, text);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	for (k = 0; k < sizeof(recs) / sizeof(recs[0]); k++) {
		lm_scan *want;
		double v[4];
		const char *p;
		int skip = recs[k].line[0] == 'F' ? 2 : 9; /* words before the readings */

		ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
		ck_assert_uint_eq(lm_scan_size(rec.scan), recs[k].n);
		ck_assert_int_eq(lm_scan_new(&want, recs[k].n, recs[k].start, recs[k].step,
					     recs[k].maxr), 0);
		for (p = recs[k].line; skip > 0; p++)
			if (*p == ' ')
				skip--;
		for (i = 0; i < recs[k].n; i++) {
			v[i] = strtod(p, (char **)&p);
			ck_assert_int_eq(lm_scan_set_range(want, i, v[i]), 0);
		}
		ck_assert(lm_scan_start_angle(rec.scan) == lm_scan_start_angle(want));
		ck_assert(lm_scan_step(rec.scan) == lm_scan_step(want));
		ck_assert(lm_scan_max_range(rec.scan) == lm_scan_max_range(want));
		for (i = 0; i < recs[k].n; i++) {
			lm_point a = lm_scan_point(rec.scan, i), b = lm_scan_point(want, i);

			ck_assert_int_eq(lm_scan_status(rec.scan, i), lm_scan_status(want, i));
			ck_assert(lm_scan_range(rec.scan, i) == v[i]);
			if (lm_scan_status(want, i) == LM_RAY_VALID) {
				ck_assert(memcmp(&a, &b, sizeof(a)) == 0);
			} else {
				ck_assert(isnan(a.x) && isnan(a.y));
			}
		}
		lm_scan_free(want);
	}
	ck_assert_int_eq(lm_carmen_next(r, &rec), 0);
	lm_carmen_close(r);
	compare_survey(path, 0);
	compare_survey(path, 1);
}
END_TEST

/* Readings in every form strtod takes are read as strtod reads them,
 * the short decimals by the fast path, the rest by the general one. */
START_TEST(test_reading_forms)
{
	static const char *forms[] = { "0.5", "+2.5", "1e1", "0x1p1", "007", ".5", "3.",
				       "12345678901234567890.5", "0.1e-2", "4.25E+1", "-0" };
	const char *path = tu_tmp("forms.log");
	char text[1024];
	lm_carmen_reader *r;
	lm_carmen_record rec;
	size_t n = sizeof(forms) / sizeof(forms[0]), i;

	snprintf(text, sizeof(text), "FLASER %zu", n);
	for (i = 0; i < n; i++) {
		strcat(text, i % 2 ? "\t" : "  ");
		strcat(text, forms[i]);
	}
	strcat(text, " 0 0 0 0 0 0 1 h 1\n");
	tu_write(path, text);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
	for (i = 0; i < n; i++)
		ck_assert_msg(lm_scan_range(rec.scan, i) == strtod(forms[i], NULL), "%s: %a", forms[i],
			      lm_scan_range(rec.scan, i));
	ck_assert_double_eq(rec.timestamp, 1.0);
	lm_carmen_close(r);
}
END_TEST

/* A random reading or pose word: mostly the small decimals' shapes and
 * the ones just beyond them (more digits, no fraction digit, a sign),
 * sometimes another form strtod takes. */
static void random_word(char *w, int sign)
{
	static const char *const others[] = { ".5", "1e1", "0x1p1", "+2", "00012.50000",
					      "4.25E+1", "7.", "1234567.125", "0.000001" };
	int n = 0;

	if (tu_uniform(0, 1) < 0.05) {
		strcpy(w, others[(int)tu_uniform(0, 9)]);
		return;
	}
	if (sign && tu_uniform(0, 1) < 0.5)
		w[n++] = '-';
	n = tu_random_decimal(w, n);
	w[n] = '\0';
}

/* Random records read as strtod reads each word, ranges and poses, the
 * blanks between them of every kind; the survey agrees with the scans. */
START_TEST(test_reading_words)
{
	static const char *const blanks[] = { " ", " ", " ", "  ", "\t", " \t" };
	enum { LINES = 300, RAYS = 40 };
	const char *path = tu_tmp("words.log");
	char (*words)[RAYS + 6][24] = malloc(LINES * sizeof(*words));
	char *text = malloc((size_t)LINES * (RAYS + 6) * 30 + 64);
	lm_carmen_reader *r;
	lm_carmen_record rec;
	size_t at = 0;
	int l, i;

	ck_assert_ptr_nonnull(words);
	ck_assert_ptr_nonnull(text);
	tu_seed(21);
	for (l = 0; l < LINES; l++) {
		at += (size_t)sprintf(text + at, "FLASER %d", RAYS);
		for (i = 0; i < RAYS + 6; i++) {
			random_word(words[l][i], i >= RAYS); /* the poses may be negative */
			at += (size_t)sprintf(text + at, "%s%s", blanks[(int)tu_uniform(0, 6)],
					      words[l][i]);
		}
		at += (size_t)sprintf(text + at, " %d.5 h %d\n", l, l);
	}
	tu_write(path, text);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	for (l = 0; l < LINES; l++) {
		const double *pose;

		ck_assert_int_eq(lm_carmen_next(r, &rec), 1);
		for (i = 0; i < RAYS; i++) {
			double want = strtod(words[l][i], NULL), got = lm_scan_range(rec.scan, i);

			ck_assert_msg(memcmp(&want, &got, sizeof(got)) == 0, "line %d: \"%s\": %a",
				      l + 1, words[l][i], got);
		}
		pose = &rec.pose.x;
		for (i = 0; i < 6; i++) {
			double want = strtod(words[l][RAYS + i], NULL);
			double got = i < 3 ? pose[i] : (&rec.odom.x)[i - 3];

			ck_assert_msg(memcmp(&want, &got, sizeof(got)) == 0, "line %d: \"%s\": %a",
				      l + 1, words[l][RAYS + i], got);
		}
		ck_assert_double_eq(rec.timestamp, l + 0.5);
	}
	ck_assert_int_eq(lm_carmen_next(r, &rec), 0);
	lm_carmen_close(r);
	compare_survey(path, 0);
	compare_survey(path, 1);
	free(words);
	free(text);
}
END_TEST

START_TEST(test_broken_logs)
{
	/* Truncated lines. */
	expect_error("ODOM 1 2 3 0 0 0 1 h 1\nFLASER 3 1 2\n", "bad.log:2: FLASER line ends before a range reading");
	expect_error("FLASER 2 1 2 0 0 0 0 0\n", ":1: FLASER line ends before the odometry pose");
	expect_error("ODOM 1 2\n", ":1: ODOM line ends before the pose");
	/* Counts that are not counts. */
	expect_error("FLASER -3 1 2 3\n", "must be a count");
	expect_error("FLASER 2.5 1 2 3\n", "must be a count");
	expect_error("FLASER 5000 1 2 3\n", "must be a count");
	expect_error("FLASER 1 2 0 0 0 0 0 0 1\n", "too few");
	expect_error("ROBOTLASER1 0 -1 2 1 8 0.01 0 2 1 2 -1 0\n", "remissions");
	/* Non-numbers. */
	expect_error("FLASER 2 1 x 0 0 0 0 0 0 1 h 1\n", ":1: FLASER: a range reading is not a number: \"x\"");
	expect_error("FLASER 2 1 1,5 0 0 0 0 0 0 1 h 1\n", "not a number");
	expect_error("ODOM 1 2 nan 0 0 0 1 h 1\n", "not finite");
	expect_error("FLASER 2 1 -1 0 0 0 0 0 0 1 h 1\n", "reading 2 is negative");
	/* A reading the fast path reads only in part is the whole word's. */
	expect_error("FLASER 2 1 1.5x 0 0 0 0 0 0 1 h 1\n", "a range reading is not a number: \"1.5x\"");
	expect_error("FLASER 2 1 1.5-3 0 0 0 0 0 0 1 h 1\n", "a range reading is not a number: \"1.5-3\"");
	expect_error("FLASER 2 1 2.5\r 0 0 0 0 0 0 1 h 1\n", "a range reading is not a number");
	expect_error("FLASER 2 1 1e999 0 0 0 0 0 0 1 h 1\n", "a range reading is not a number");
	expect_error("FLASER 2 1 -0.25 0 0 0 0 0 0 1 h 1\n", "reading 2 is negative");
	expect_error("ODOM 1 2 3 0 0 0 1 h 1 extra\n", "unexpected field");
	/* The other fields' short decimals too. */
	expect_error("FLASER 2 1 2 0.5x 0 0 0 0 0 1 h 1\n",
		     ":1: FLASER: the laser pose is not a number: \"0.5x\"");
	expect_error("FLASER 2 1 2 0 0 0 0 0 0 1.5.2 h 1\n",
		     ":1: FLASER: the timestamp is not a number: \"1.5.2\"");
	expect_error("ODOM 1 2 3 0 0 0 1 h 1e\n", ":1: ODOM: the logger timestamp is not a number");
	expect_error("FLASER 2.0001 1 2 3\n", "must be a count");
	/* Too many readings for the announced count end up where the pose
	 * should be: caught when the trailer does not fit. */
	expect_error("FLASER 2 1 1 1 0 0 0 0 0 0 1 h 1\n", "the logger timestamp is not a number");
}
END_TEST

/* The survey's largest reading: valid readings only (above 0, below the
 * maximum range, the laser's own for ROBOTLASER1), whatever their form;
 * -1 without one. */
START_TEST(test_survey)
{
	static const char *logs[] = {
		"FLASER 4 0 80 81.91 79.999 0 0 0 0 0 0 1 h 1\n",
		"FLASER 3 0 80 1e9 0 0 0 0 0 0 1\n"
		"ODOM 1 2 3 0 0 0 1 h 1\n"
		"RLASER 3 0x1p2 4.5e0 +3 0 0 0 0 0 0 2\n"
		"ROBOTLASER1 0 -1 2 0.5 8 0.01 0 4 1 7.5 8 0.25 0 0 0 0 0 0 0 0 0 0 0 4 h 4\n",
	};
	static const double want[][3] = { { 79.999, -2 }, { -1, -1, 4.5 } };
	const char *path = tu_tmp("survey.log");
	lm_carmen_reader *r;
	lm_carmen_record rec;
	double largest;
	size_t k, i;

	for (k = 0; k < sizeof(logs) / sizeof(logs[0]); k++) {
		tu_write(path, logs[k]);
		compare_survey(path, 0);
		compare_survey(path, 1);
		ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
		for (i = 0; lm_carmen_survey(r, &rec, &largest) > 0 && i < 3; i++)
			if (want[k][i] != -2)
				ck_assert_msg(largest == want[k][i], "log %zu record %zu: %g", k, i,
					      largest);
		ck_assert_int_eq(lm_carmen_survey(r, NULL, &largest), LM_EINVAL);
		ck_assert_int_eq(lm_carmen_survey(r, &rec, NULL), LM_EINVAL);
		lm_carmen_close(r);
	}
	/* ROBOTLASER1's own range: 7.5 of 8 (8 is beyond). */
	tu_write(path, logs[1]);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	for (i = 0; i < 4; i++)
		ck_assert_int_eq(lm_carmen_survey(r, &rec, &largest), 1);
	ck_assert_int_eq(rec.kind, LM_CARMEN_ROBOTLASER1);
	ck_assert_double_eq(largest, 7.5);
	ck_assert_int_eq(lm_carmen_survey(r, &rec, &largest), 0);
	lm_carmen_close(r);
	ck_assert_int_eq(lm_carmen_survey(NULL, &rec, &largest), LM_EINVAL);
	compare_survey(tu_data("carmen/intel-head.log"), 0);
	compare_survey(tu_data("carmen/intel-head.log"), 1);
}
END_TEST

START_TEST(test_empty_and_missing)
{
	const char *path = tu_tmp("empty.log");
	lm_carmen_reader *r = (lm_carmen_reader *)0x1;
	lm_carmen_record rec;
	lm_carmen_options o = LM_CARMEN_OPTIONS_INIT;

	tu_write(path, "");
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	ck_assert_int_eq(lm_carmen_next(r, &rec), 0);
	lm_carmen_close(r);
	r = (lm_carmen_reader *)0x1;
	ck_assert_int_eq(lm_carmen_open(&r, tu_tmp("nope.log"), NULL), LM_EIO);
	ck_assert_ptr_eq(r, (lm_carmen_reader *)0x1);
	o.max_range_m = -1;
	ck_assert_int_eq(lm_carmen_open(&r, path, &o), LM_EINVAL);
}
END_TEST

START_TEST(test_intel_sample)
{
	/* The first lines of the Intel log in tests/data, if read whole. */
	lm_carmen_reader *r;
	lm_carmen_record rec;
	int lasers = 0, odoms = 0, rc;

	ck_assert_int_eq(lm_carmen_open(&r, tu_data("carmen/intel-head.log"), NULL), 0);
	while ((rc = lm_carmen_next(r, &rec)) > 0) {
		if (rec.kind == LM_CARMEN_FLASER) {
			lasers++;
			ck_assert_uint_eq(lm_scan_size(rec.scan), 180);
		} else {
			odoms++;
		}
	}
	ck_assert_int_eq(rc, 0);
	ck_assert_int_eq(lasers, 5);
	ck_assert_int_eq(odoms, 5);
	lm_carmen_close(r);
}
END_TEST

/* What a reader gives, record by record: kind, line and timestamp. */
typedef struct seen {
	int kind;
	size_t line;
	double t;
} seen;

static size_t read_all(lm_carmen_reader *r, seen *out, size_t at, size_t max)
{
	lm_carmen_record rec;
	int rc;

	while ((rc = lm_carmen_next(r, &rec)) > 0) {
		ck_assert_uint_lt(at, max);
		out[at].kind = (int)rec.kind;
		out[at].line = rec.line;
		out[at].t = rec.timestamp;
		at++;
	}
	ck_assert_int_eq(rc, 0);
	return at;
}

/* The parts of a log, read one after the other, are the log read whole:
 * every record once, in order, with the whole file's line numbers,
 * whatever the cuts (in a line, at its start, more parts than lines). */
START_TEST(test_parts)
{
	const char *path = tu_tmp("parts.log");
	seen whole[64], parted[64];
	lm_carmen_reader *r;
	size_t n, got, k;
	unsigned part, parts, try;
	char text[4096];

	/* Lines of many lengths, a blank, a CRLF and no final newline. */
	snprintf(text, sizeof(text),
		 "# head\nODOM 1 2 3 0 0 0 1 h 1\n\nFLASER 2 1 2 0 0 0 0 0 0 2 h 2\r\n"
		 "PARAM x y\nODOM 1 2 3 0 0 0 3 h 3\nFLASER 3 1 2 3 0 0 0 0 0 0 4 h 4\n"
		 "ODOM 1 2 3 0 0 0 5 h 5\nSYNC\nODOM 1 2 3 0 0 0 6 h 6\n"
		 "FLASER 2 5 5 0 0 0 0 0 0 7 h 7");
	tu_write(path, text);
	ck_assert_int_eq(lm_carmen_open(&r, path, NULL), 0);
	n = read_all(r, whole, 0, 64);
	lm_carmen_close(r);
	ck_assert_uint_eq(n, 7);
	/* Cuts in every line with up to 44 parts; then a part a byte, and
	 * more parts than bytes (most of them empty). */
	for (try = 1; try <= 48; try++) {
		unsigned len = (unsigned)strlen(text);

		parts = try <= 44 ? try : try == 45 ? len - 1 : try == 46 ? len
			: try == 47 ? len + 1 : 2 * len;
		got = 0;
		for (part = 0; part < parts; part++) {
			ck_assert_int_eq(lm_carmen_open_part(&r, path, NULL, part, parts), 0);
			got = read_all(r, parted, got, 64);
			lm_carmen_close(r);
		}
		ck_assert_msg(got == n, "%u parts: %zu records, not %zu", parts, got, n);
		for (k = 0; k < n; k++) {
			ck_assert_int_eq(parted[k].kind, whole[k].kind);
			ck_assert_uint_eq(parted[k].line, whole[k].line);
			ck_assert_double_eq(parted[k].t, whole[k].t);
		}
	}
}
END_TEST

/* A part's failure names the whole file's line; a gzip log, and a part
 * that does not exist, are refused. */
START_TEST(test_part_errors)
{
	char path[4096], cmd[8192], gz[4200];
	lm_carmen_reader *r = (lm_carmen_reader *)0x1;
	lm_carmen_record rec;
	int rc;

	snprintf(path, sizeof(path), "%s", tu_tmp("part-bad.log")); /* tu_tmp()'s is reused */
	tu_write(path, "ODOM 1 2 3 0 0 0 1 h 1\nODOM 1 2 3 0 0 0 1 h 1\n"
		       "ODOM 1 2 3 0 0 0 1 h 1\nFLASER 3 1 2\n");
	ck_assert_int_eq(lm_carmen_open_part(&r, path, NULL, 1, 2), 0);
	while ((rc = lm_carmen_next(r, &rec)) > 0)
		;
	ck_assert_int_eq(rc, LM_EFORMAT);
	ck_assert_msg(strstr(lm_error_detail(), "part-bad.log:4: FLASER") != NULL, "%s",
		      lm_error_detail());
	lm_carmen_close(r);
	r = (lm_carmen_reader *)0x1;
	ck_assert_int_eq(lm_carmen_open_part(&r, path, NULL, 2, 2), LM_EINVAL);
	ck_assert_int_eq(lm_carmen_open_part(&r, path, NULL, 0, 0), LM_EINVAL);
	ck_assert_int_eq(lm_carmen_open_part(&r, tu_tmp("nope.log"), NULL, 0, 2), LM_EIO);
	snprintf(cmd, sizeof(cmd), "gzip -kf '%s'", path);
	ck_assert_int_eq(system(cmd), 0);
	snprintf(gz, sizeof(gz), "%s.gz", path);
	ck_assert_int_eq(lm_carmen_open_part(&r, gz, NULL, 0, 2), LM_EUNSUPPORTED);
	ck_assert_ptr_eq(r, (lm_carmen_reader *)0x1);
}
END_TEST

static Suite *carmen_suite(void)
{
	Suite *s = suite_create("carmen");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_good_log);
	tcase_add_test(tc, test_gzip);
	tcase_add_test(tc, test_geometry_changes);
	tcase_add_test(tc, test_reading_forms);
	tcase_add_test(tc, test_reading_words);
	tcase_add_test(tc, test_broken_logs);
	tcase_add_test(tc, test_survey);
	tcase_add_test(tc, test_empty_and_missing);
	tcase_add_test(tc, test_intel_sample);
	tcase_add_test(tc, test_parts);
	tcase_add_test(tc, test_part_errors);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(carmen_suite());
}
