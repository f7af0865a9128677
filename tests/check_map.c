/* The map object: scans with global poses, points, bounds, map files. */
#include "config.h"

#include <dirent.h>
#include <errno.h>
#include <locale.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <zlib.h>

#include <lasmap.h>

#include "test-util.h"

/* A 181-ray SICK-like scan with random readings in [lo, hi) m. */
static lm_scan *random_scan(double lo, double hi)
{
	lm_scan *s = NULL;
	size_t i;

	ck_assert_int_eq(lm_scan_new(&s, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1),
				     8.0), 0);
	for (i = 0; i < 181; i++)
		ck_assert_int_eq(lm_scan_set_range(s, i, tu_uniform(lo, hi)), 0);
	return s;
}

static lm_pose random_pose(void)
{
	lm_pose p;

	p.x = tu_uniform(-20, 20);
	p.y = tu_uniform(-20, 20);
	p.theta = tu_uniform(-M_PI, M_PI);
	return p;
}

static int same_double(double a, double b)
{
	return (isnan(a) && isnan(b)) || memcmp(&a, &b, sizeof(a)) == 0;
}

START_TEST(test_add_remove_clear)
{
	lm_map *m = NULL;
	lm_scan *s;
	lm_pose p = { 1, 2, 0.5 }, bad = { NAN, 0, 0 };
	size_t i;

	tu_seed(1);
	s = random_scan(1, 5);
	ck_assert_int_eq(lm_map_new(&m), 0);
	ck_assert_uint_eq(lm_map_count(m), 0);
	ck_assert_int_eq(lm_map_remove_last(m), LM_EEMPTY);
	for (i = 0; i < 100; i++) {
		p.x = (double)i;
		ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	}
	ck_assert_uint_eq(lm_map_count(m), 100);
	ck_assert_uint_eq(lm_map_point_count(m), 100 * 181);
	ck_assert_int_eq(lm_map_add(m, s, &bad), LM_EINVAL);
	ck_assert_uint_eq(lm_map_count(m), 100);
	ck_assert_int_eq(lm_map_remove_last(m), 0);
	ck_assert_uint_eq(lm_map_count(m), 99);
	ck_assert_double_eq(lm_map_pose(m, 98).x, 98.0);
	ck_assert(isnan(lm_map_pose(m, 99).x));
	ck_assert_ptr_null(lm_map_scan(m, 99));
	ck_assert_ptr_nonnull(lm_map_scan(m, 98));
	lm_map_clear(m);
	ck_assert_uint_eq(lm_map_count(m), 0);
	ck_assert_uint_eq(lm_map_point_count(m), 0);
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	ck_assert_uint_eq(lm_map_count(m), 1);
	lm_map_free(m);
	lm_scan_free(s);
}
END_TEST

/* Thousands of scans (more than one block of the map's memory, some on
 * huge pages), some removed and others added in their place, then all
 * cleared and added again: each copy holds what it was given. */
START_TEST(test_many_scans_kept)
{
	enum { N = 3000, BACK = 700 };
	lm_map *m = NULL;
	lm_scan *s[4];
	lm_pose p = { 0, 0, 0 };
	size_t i, k, j;
	int round;

	tu_seed(2);
	for (k = 0; k < 4; k++)
		s[k] = random_scan(0.5, 7.5);
	ck_assert_int_eq(lm_map_new(&m), 0);
	for (round = 0; round < 2; round++) {
		for (i = 0; i < N; i++)
			ck_assert_int_eq(lm_map_add(m, s[i % 4], &p), 0);
		for (i = 0; i < BACK; i++)
			ck_assert_int_eq(lm_map_remove_last(m), 0);
		for (i = N - BACK; i < N; i++)
			ck_assert_int_eq(lm_map_add(m, s[(i + 1) % 4], &p), 0);
		ck_assert_uint_eq(lm_map_count(m), N);
		for (i = 0; i < N; i++) {
			const lm_scan *c = lm_map_scan(m, i);
			const lm_scan *o = s[i < N - BACK ? i % 4 : (i + 1) % 4];

			ck_assert_uint_eq(lm_scan_size(c), 181);
			for (j = 0; j < 181; j += 15) {
				ck_assert(same_double(lm_scan_range(c, j), lm_scan_range(o, j)));
				ck_assert(same_double(lm_scan_point(c, j).x, lm_scan_point(o, j).x));
			}
			ck_assert_int_eq(lm_scan_status(c, 180), lm_scan_status(o, 180));
		}
		lm_map_clear(m);
		ck_assert_uint_eq(lm_map_count(m), 0);
	}
	lm_map_free(m);
	for (k = 0; k < 4; k++)
		lm_scan_free(s[k]);
}
END_TEST

START_TEST(test_copies_in_sensor_frame)
{
	lm_map *m = NULL;
	lm_scan *s;
	lm_pose p = { 0, 0, 0 }, moved = { 3, -1, 1.2 };
	lm_point a, b;
	double r40;

	tu_seed(2);
	s = random_scan(1, 5);
	a = lm_scan_point(s, 40);
	r40 = lm_scan_range(s, 40);
	/* The caller had moved its points (e.g. drawn them aligned): the map
	 * still holds sensor-frame points. */
	lm_scan_transform(s, &moved);
	ck_assert_int_eq(lm_map_new(&m), 0);
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	/* A copy: changing the caller's scan leaves the map alone. */
	lm_scan_set_range(s, 40, 7.5);
	b = lm_scan_point(lm_map_scan(m, 0), 40);
	ck_assert_double_eq_tol(a.x, b.x, 1e-12);
	ck_assert_double_eq_tol(a.y, b.y, 1e-12);
	ck_assert_double_eq(lm_scan_range(lm_map_scan(m, 0), 40), r40);
	lm_map_free(m);
	lm_scan_free(s);
}
END_TEST

/* Whatever made the points, the map holds each where its ray and range
 * put it: a scan as read (nothing to do), a translated copy of one, and a
 * view, whose points keep their own bearings within their rays. */
START_TEST(test_points_where_rays_put_them)
{
	const lm_point pts[3] = { { 2.0, 0.03 }, { 1.0, 1.04 }, { -0.02, 3.0 } };
	lm_pose here = { 0, 0, 0 };
	lm_scan *made[3], *placed;
	lm_map *m = NULL;
	size_t k, i;

	tu_seed(3);
	made[0] = random_scan(1, 5);
	ck_assert_int_eq(lm_scan_copy(&made[1], made[0]), 0);
	lm_scan_translate(made[1], 0.5, -0.25);
	ck_assert_int_eq(lm_scan_new_view(&made[2], pts, 3, &here, 5, 0.0, M_PI / 4.0, 8.0),
			 0);
	ck_assert_int_eq(lm_map_new(&m), 0);
	for (k = 0; k < 3; k++) {
		ck_assert_int_eq(lm_map_add(m, made[k], &here), 0);
		ck_assert_int_eq(lm_scan_copy(&placed, made[k]), 0);
		lm_scan_reset_points(placed);
		for (i = 0; i < lm_scan_size(placed); i++) {
			lm_point a = lm_scan_point(placed, i), b = lm_scan_point(lm_map_scan(m, k), i);

			if (isnan(a.x)) {
				ck_assert(isnan(b.x));
				continue;
			}
			ck_assert_msg(a.x == b.x && a.y == b.y, "scan %zu, ray %zu: (%g, %g) not (%g, %g)",
				      k, i, b.x, b.y, a.x, a.y);
		}
		lm_scan_free(placed);
		lm_scan_free(made[k]);
	}
	lm_map_free(m);
}
END_TEST

START_TEST(test_points_and_bbox)
{
	enum { NSCANS = 7 };
	lm_map *m = NULL;
	lm_point *pts, *ref;
	lm_bbox b;
	lm_pose poses[NSCANS];
	size_t i, j, n = 0, k = 0, got = 12345;
	double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;

	tu_seed(3);
	ck_assert_int_eq(lm_map_new(&m), 0);
	ref = malloc(NSCANS * 181 * sizeof(*ref));
	for (i = 0; i < NSCANS; i++) {
		lm_scan *s = random_scan(0.5, 7.5);

		/* Some rays carry no point; they must not appear. */
		lm_scan_set_range(s, i, 0.0);
		lm_scan_set_range(s, 100 + i, 9.0);
		lm_scan_invalidate(s, 150, LM_RAY_FILTERED);
		poses[i] = random_pose();
		ck_assert_int_eq(lm_map_add(m, s, &poses[i]), 0);
		for (j = 0; j < 181; j++) {
			double r = lm_scan_range(s, j), a;

			if (lm_scan_status(s, j) != LM_RAY_VALID)
				continue;
			/* Polar to global, written out independently of
			 * lm_pose_apply. */
			a = poses[i].theta + LM_DEG2RAD(-90.0 + (double)j);
			ref[n].x = poses[i].x + r * cos(a);
			ref[n].y = poses[i].y + r * sin(a);
			xmin = fmin(xmin, ref[n].x);
			xmax = fmax(xmax, ref[n].x);
			ymin = fmin(ymin, ref[n].y);
			ymax = fmax(ymax, ref[n].y);
			n++;
		}
		lm_scan_free(s);
	}
	ck_assert_uint_eq(n, NSCANS * 178);
	ck_assert_uint_eq(lm_map_point_count(m), n);
	pts = malloc(n * sizeof(*pts));
	ck_assert_int_eq(lm_map_points(pts, n - 1, &got, m), LM_ERANGE);
	ck_assert_uint_eq(got, 12345);
	ck_assert_int_eq(lm_map_points(pts, n, &got, m), 0);
	ck_assert_uint_eq(got, n);
	for (k = 0; k < n; k++) {
		ck_assert_double_eq_tol(pts[k].x, ref[k].x, 1e-9);
		ck_assert_double_eq_tol(pts[k].y, ref[k].y, 1e-9);
	}
	ck_assert_int_eq(lm_map_bbox(&b, m), 0);
	ck_assert_double_eq_tol(b.xmin, xmin, 1e-9);
	ck_assert_double_eq_tol(b.xmax, xmax, 1e-9);
	ck_assert_double_eq_tol(b.ymin, ymin, 1e-9);
	ck_assert_double_eq_tol(b.ymax, ymax, 1e-9);
	free(pts);
	free(ref);
	lm_map_free(m);
}
END_TEST

START_TEST(test_set_pose_moves_points)
{
	lm_map *m = NULL;
	lm_scan *s;
	lm_pose p = { 0, 0, 0 }, q = { 10, -4, M_PI / 2 }, bad = { 0, INFINITY, 0 };
	lm_point pt;
	size_t n;

	tu_seed(4);
	s = random_scan(2, 3);
	ck_assert_int_eq(lm_map_new(&m), 0);
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	ck_assert_int_eq(lm_map_set_pose(m, 0, &q), 0);
	ck_assert_int_eq(lm_map_set_pose(m, 1, &q), LM_EINVAL);
	ck_assert_int_eq(lm_map_set_pose(m, 0, &bad), LM_EINVAL);
	ck_assert_double_eq(lm_map_pose(m, 0).x, 10.0);
	/* Ray 90 points straight ahead: with theta = 90° it points along +y. */
	{
		lm_point *all = malloc(181 * sizeof(*all));

		ck_assert_int_eq(lm_map_points(all, 181, &n, m), 0);
		pt = all[90];
		free(all);
	}
	ck_assert_double_eq_tol(pt.x, 10.0, 1e-9);
	ck_assert_double_eq_tol(pt.y, -4.0 + lm_scan_range(s, 90), 1e-9);
	lm_map_free(m);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_empty_bbox)
{
	lm_map *m = NULL;
	lm_scan *s = NULL;
	lm_pose p = { 0, 0, 0 };
	lm_bbox b = { 1, 2, 3, 4 };
	size_t i;

	ck_assert_int_eq(lm_map_new(&m), 0);
	ck_assert_int_eq(lm_map_bbox(&b, m), LM_EEMPTY);
	ck_assert_int_eq(lm_scan_new(&s, 10, 0, 0.1, 8), 0);
	for (i = 0; i < 10; i++)
		lm_scan_set_range(s, i, 8.5); /* all out of range */
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	ck_assert_int_eq(lm_map_bbox(&b, m), LM_EEMPTY);
	ck_assert_double_eq(b.xmin, 1.0); /* untouched */
	lm_map_free(m);
	lm_scan_free(s);
}
END_TEST

/* ------------------------------------------------------------ files */

/* A map exercising every field: statuses, odd readings, a point scan. */
static lm_map *varied_map(void)
{
	lm_map *m = NULL;
	lm_point pts[5] = { { 1, 0.5 }, { 2, -0.25 }, { 0.1, 3 }, { -1, 1 }, { 1e-7, 4 } };
	lm_scan *s;
	lm_pose sp = { 0.25, -3, 0.1 };
	size_t i;

	ck_assert_int_eq(lm_map_new(&m), 0);
	for (i = 0; i < 4; i++) {
		lm_pose p = random_pose();

		s = random_scan(0.02, 7.99);
		lm_scan_set_range(s, 3, INFINITY);
		lm_scan_set_range(s, 4, NAN);
		lm_scan_set_range(s, 5, 0.0);
		lm_scan_set_range(s, 6, 8.191);
		lm_scan_invalidate(s, 7, LM_RAY_DAZZLE);
		lm_scan_invalidate(s, 8, LM_RAY_FILTERED);
		lm_scan_set_range(s, 9, 1.0 / 3.0);
		lm_scan_set_timestamp(s, 1234567890.123456 + (double)i);
		lm_scan_set_pose(s, &sp);
		ck_assert_int_eq(lm_map_add(m, s, &p), 0);
		lm_scan_free(s);
	}
	ck_assert_int_eq(lm_scan_new_points(&s, pts, 5), 0);
	lm_scan_invalidate(s, 2, LM_RAY_FILTERED);
	ck_assert_int_eq(lm_map_add(m, s, &sp), 0);
	lm_scan_free(s);
	return m;
}

static void assert_same_map(const lm_map *a, const lm_map *b)
{
	size_t i, j;

	ck_assert_uint_eq(lm_map_count(a), lm_map_count(b));
	for (i = 0; i < lm_map_count(a); i++) {
		const lm_scan *s = lm_map_scan(a, i), *t = lm_map_scan(b, i);
		lm_pose pa = lm_map_pose(a, i), pb = lm_map_pose(b, i);
		lm_pose qa = lm_scan_pose(s), qb = lm_scan_pose(t);

		ck_assert(same_double(pa.x, pb.x) && same_double(pa.y, pb.y) &&
			  same_double(pa.theta, pb.theta));
		ck_assert(same_double(qa.x, qb.x) && same_double(qa.y, qb.y) &&
			  same_double(qa.theta, qb.theta));
		ck_assert(same_double(lm_scan_timestamp(s), lm_scan_timestamp(t)));
		ck_assert_uint_eq(lm_scan_size(s), lm_scan_size(t));
		ck_assert_int_eq(lm_scan_is_polar(s), lm_scan_is_polar(t));
		ck_assert(same_double(lm_scan_start_angle(s), lm_scan_start_angle(t)));
		ck_assert(same_double(lm_scan_step(s), lm_scan_step(t)));
		ck_assert(same_double(lm_scan_max_range(s), lm_scan_max_range(t)));
		for (j = 0; j < lm_scan_size(s); j++) {
			lm_point u = lm_scan_point(s, j), v = lm_scan_point(t, j);

			ck_assert_int_eq(lm_scan_status(s, j), lm_scan_status(t, j));
			if (lm_scan_is_polar(s) || lm_scan_status(s, j) == LM_RAY_VALID)
				ck_assert_msg(same_double(lm_scan_range(s, j),
							  lm_scan_range(t, j)),
					      "scan %zu ray %zu: %.17g != %.17g", i, j,
					      lm_scan_range(s, j), lm_scan_range(t, j));
			ck_assert(same_double(u.x, v.x) && same_double(u.y, v.y));
		}
	}
}

START_TEST(test_save_load_roundtrip)
{
	const char *p1 = strdup(tu_tmp("map1.lmap")), *p2 = strdup(tu_tmp("map2.lmap"));
	lm_map *m, *back = NULL, *empty = NULL, *e2 = NULL;
	char *t1, *t2;

	tu_seed(5);
	m = varied_map();
	ck_assert_int_eq(lm_map_save(m, p1), 0);
	ck_assert_msg(lm_map_load(&back, p1) == 0, "%s", lm_error_detail());
	assert_same_map(m, back);
	/* Saving what was loaded gives the same bytes. */
	ck_assert_int_eq(lm_map_save(back, p2), 0);
	t1 = tu_read(p1, NULL);
	t2 = tu_read(p2, NULL);
	ck_assert_str_eq(t1, t2);
	ck_assert_ptr_nonnull(strstr(t1, "LASMAP-MAP 1\n"));
	free(t1);
	free(t2);
	/* An empty map is a valid map too. */
	ck_assert_int_eq(lm_map_new(&empty), 0);
	ck_assert_int_eq(lm_map_save(empty, p2), 0);
	ck_assert_int_eq(lm_map_load(&e2, p2), 0);
	ck_assert_uint_eq(lm_map_count(e2), 0);
	lm_map_free(empty);
	lm_map_free(e2);
	lm_map_free(m);
	lm_map_free(back);
	free((char *)p1);
	free((char *)p2);
}
END_TEST

START_TEST(test_load_gzip)
{
	char plain[4096], gz[4096];
	lm_map *m, *back = NULL;
	gzFile g;
	char *text;
	size_t len;

	snprintf(plain, sizeof(plain), "%s", tu_tmp("plain.lmap"));
	snprintf(gz, sizeof(gz), "%s", tu_tmp("zipped.lmap.gz"));
	tu_seed(6);
	m = varied_map();
	ck_assert_int_eq(lm_map_save(m, plain), 0);
	text = tu_read(plain, &len);
	g = gzopen(gz, "wb");
	ck_assert_ptr_nonnull(g);
	ck_assert_int_eq(gzwrite(g, text, (unsigned)len), (int)len);
	ck_assert_int_eq(gzclose(g), Z_OK);
	ck_assert_int_eq(lm_map_load(&back, gz), 0);
	assert_same_map(m, back);
	free(text);
	lm_map_free(m);
	lm_map_free(back);
}
END_TEST

static int decimal_comma(const char *t)
{
	const char *p;

	for (p = t; (p = strchr(p, ',')) != NULL; p++)
		if (p > t && p[-1] >= '0' && p[-1] <= '9' && p[1] >= '0' && p[1] <= '9')
			return 1;
	return 0;
}

START_TEST(test_save_locale_independent)
{
	char a[4096], b[4096];
	lm_map *m, *back = NULL;
	char *ta, *tb;

	snprintf(a, sizeof(a), "%s", tu_tmp("c.lmap"));
	snprintf(b, sizeof(b), "%s", tu_tmp("es.lmap"));
	tu_seed(7);
	m = varied_map();
	ck_assert_int_eq(lm_map_save(m, a), 0);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	ck_assert_int_eq(lm_map_save(m, b), 0);
	ck_assert_int_eq(lm_map_load(&back, a), 0);
	setlocale(LC_ALL, "C");
	assert_same_map(m, back);
	ta = tu_read(a, NULL);
	tb = tu_read(b, NULL);
	ck_assert_str_eq(ta, tb);
	ck_assert_msg(!decimal_comma(ta), "a number with a decimal comma");
	free(ta);
	free(tb);
	lm_map_free(m);
	lm_map_free(back);
}
END_TEST

/* Load @text; expect @code and a detail naming "file:line". */
static void expect_broken(const char *text, int code, int line,
			  const char *words)
{
	const char *path = tu_tmp("broken.lmap");
	char where[4200];
	lm_map *m = (lm_map *)0x1;
	int rc;

	tu_write(path, text);
	rc = lm_map_load(&m, path);
	ck_assert_msg(rc == code, "expected %d, got %d (%s) for:\n%s", code, rc,
		      lm_error_detail(), text);
	ck_assert_ptr_eq(m, (lm_map *)0x1);
	snprintf(where, sizeof(where), "%s:%d: ", path, line);
	ck_assert_msg(strstr(lm_error_detail(), where) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), where);
	ck_assert_msg(strstr(lm_error_detail(), words) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), words);
}

#define HEAD "LASMAP-MAP 1\nSCANS 1\n"
#define SCAN3 "SCAN 0 POLAR 3 -0.5 0.5 8\n"
#define META "POSE 1 2 0.5\nSCAN_POSE 0 0 0\nTIME 3.5\n"

START_TEST(test_broken_files)
{
	/* The good one first, so the cases below fail for their own reason. */
	{
		const char *path = tu_tmp("good.lmap");
		lm_map *m = NULL;

		tu_write(path, "# comment\n" HEAD SCAN3 META
			 "RANGES 1 inf 2.5\nSTATUS 010\n\nEND\n");
		ck_assert_msg(lm_map_load(&m, path) == 0, "%s", lm_error_detail());
		ck_assert_uint_eq(lm_map_point_count(m), 2);
		lm_map_free(m);
	}
	expect_broken("", LM_EFORMAT, 1, "truncated");
	expect_broken("P5 3 3 255\n", LM_EFORMAT, 1, "not a LasMap map");
	expect_broken("LASMAP-MAP 2\nSCANS 0\nEND\n", LM_EUNSUPPORTED, 1, "version 2");
	expect_broken("LASMAP-MAP one\n", LM_EFORMAT, 1, "version");
	expect_broken("LASMAP-MAP 1\nSCANS -1\nEND\n", LM_EFORMAT, 2, "whole number");
	expect_broken(HEAD, LM_EFORMAT, 3, "truncated: expected SCAN");
	expect_broken(HEAD "SCAN 1 POLAR 3 -0.5 0.5 8\n", LM_EFORMAT, 3, "expected SCAN 0");
	expect_broken(HEAD "SCAN 0 RING 3 -0.5 0.5 8\n", LM_EFORMAT, 3, "POLAR or POINTS");
	expect_broken(HEAD "SCAN 0 POLAR 0 -0.5 0.5 8\n", LM_EFORMAT, 3, "at least one ray");
	expect_broken(HEAD "SCAN 0 POLAR 1082 -0.5 0.5 8\n", LM_EFORMAT, 3, "up to 1081");
	expect_broken(HEAD "SCAN 0 POLAR 3 -0.5 -0.5 8\n", LM_EFORMAT, 3, "step");
	expect_broken(HEAD "SCAN 0 POLAR 3 -0.5 0.5 nan\n", LM_EFORMAT, 3, "not finite");
	expect_broken(HEAD "SCAN 0 POLAR 3 -0.5 0.5\n", LM_EFORMAT, 3, "expected 3 numbers");
	expect_broken(HEAD SCAN3 "POSE 1 2\n", LM_EFORMAT, 4, "expected 3 numbers");
	expect_broken(HEAD SCAN3 "POSE 1 2 x\n", LM_EFORMAT, 4, "not a number: \"x\"");
	expect_broken(HEAD SCAN3 "POSE 1,5 2 3\n", LM_EFORMAT, 4, "not a number: \"1,5\"");
	expect_broken(HEAD SCAN3 "POSE 1 2 inf\n", LM_EFORMAT, 4, "not finite");
	expect_broken(HEAD SCAN3 "POSE 1 2 3 4\n", LM_EFORMAT, 4, "unexpected \"4\"");
	expect_broken(HEAD SCAN3 "POSE 1 2 1e999\n", LM_EFORMAT, 4, "out of range");
	expect_broken(HEAD SCAN3 "TIME 1\n", LM_EFORMAT, 4, "expected POSE");
	expect_broken(HEAD SCAN3 META "RANGES 1 2\n", LM_EFORMAT, 7, "expected 3 numbers, found 2");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3 4\n", LM_EFORMAT, 7, "unexpected");
	expect_broken(HEAD SCAN3 META "RANGES 1 two 3\n", LM_EFORMAT, 7, "not a number");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\n", LM_EFORMAT, 8, "truncated: expected STATUS");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 00\n", LM_EFORMAT, 8, "ray 3");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 0000\n", LM_EFORMAT, 8, "unexpected");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 050\n", LM_EFORMAT, 8, "ray 2");
	expect_broken(HEAD SCAN3 META "RANGES 1 nan 3\nSTATUS 000\n", LM_EFORMAT, 7,
		      "ray 2 is valid");
	expect_broken(HEAD SCAN3 META "RANGES 1 9 3\nSTATUS 000\n", LM_EFORMAT, 7,
		      "ray 2 is valid");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 000\n", LM_EFORMAT, 9,
		      "truncated: expected END");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 000\nSCAN 1\n", LM_EFORMAT, 9,
		      "expected END after 1 scans");
	expect_broken(HEAD SCAN3 META "RANGES 1 2 3\nSTATUS 000\nEND\nmore\n", LM_EFORMAT,
		      10, "data after END");
	expect_broken(HEAD "SCAN 0 POINTS 2 5\n" META "XY 1 1 2\n", LM_EFORMAT, 7,
		      "expected 4 numbers");
	expect_broken(HEAD "SCAN 0 POINTS 2 5\n" META "XY 1 1 2 nan\nSTATUS 00\n",
		      LM_EFORMAT, 7, "point 2 is valid");
	expect_broken(HEAD "SCAN 0 POINTS 2 5\n" META "XY 1 1 6 0\nSTATUS 00\n",
		      LM_EFORMAT, 7, "point 2 is valid");
}
END_TEST

/* Every cut of a good file short of its end is refused. */
START_TEST(test_truncated_anywhere)
{
	char full[4096], cut[4096];
	lm_map *m;
	char *text;
	size_t len, at, refused = 0;
	lm_scan *s;
	lm_pose p = { 1, 1, 1 };

	snprintf(full, sizeof(full), "%s", tu_tmp("full.lmap"));
	snprintf(cut, sizeof(cut), "%s", tu_tmp("cut.lmap"));
	tu_seed(8);
	ck_assert_int_eq(lm_map_new(&m), 0);
	ck_assert_int_eq(lm_scan_new(&s, 20, -1, 0.1, 8), 0);
	for (at = 0; at < 20; at++)
		lm_scan_set_range(s, at, tu_uniform(1, 9));
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	ck_assert_int_eq(lm_map_add(m, s, &p), 0);
	ck_assert_int_eq(lm_map_save(m, full), 0);
	lm_map_free(m);
	lm_scan_free(s);
	text = tu_read(full, &len);
	for (at = 0; at + 1 < len; at++) {
		char save = text[at];
		int rc;

		/* A cut inside a number can leave a number: the counts and
		 * the closing END line catch what the numbers cannot. */
		text[at] = '\0';
		tu_write(cut, text);
		text[at] = save;
		m = NULL;
		rc = lm_map_load(&m, cut);
		ck_assert_msg(rc == LM_EFORMAT, "a file cut at byte %zu of %zu loaded (%d)",
			      at, len, rc);
		ck_assert_ptr_null(m);
		refused++;
	}
	ck_assert_uint_eq(refused, len - 1);
	free(text);
}
END_TEST

/* No "NAME.tmp-XXXXXX" left beside the files of this test. */
static void assert_no_temporaries(void)
{
	char dir[4096];
	DIR *d;
	struct dirent *e;

	snprintf(dir, sizeof(dir), "%s", tu_tmp(""));
	d = opendir(dir);
	ck_assert_ptr_nonnull(d);
	while ((e = readdir(d)) != NULL)
		ck_assert_msg(strstr(e->d_name, ".tmp-") == NULL,
			      "temporary file left: %s", e->d_name);
	closedir(d);
}

START_TEST(test_failed_save_keeps_old_file)
{
	char path[4096], dir[4096];
	struct rlimit old_limit, small;
	lm_map *m;
	char *old;

	tu_seed(9);
	m = varied_map();
	snprintf(path, sizeof(path), "%s", tu_tmp("keep.lmap"));
	tu_write(path, "old contents\n");
	/* The disk fills up half-way through the file (a file size limit
	 * makes write() fail with EFBIG). */
	signal(SIGXFSZ, SIG_IGN);
	ck_assert_int_eq(getrlimit(RLIMIT_FSIZE, &old_limit), 0);
	small = old_limit;
	small.rlim_cur = 2000;
	ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &small), 0);
	ck_assert_int_eq(lm_map_save(m, path), LM_EIO);
	ck_assert_int_eq(setrlimit(RLIMIT_FSIZE, &old_limit), 0);
	old = tu_read(path, NULL);
	ck_assert_str_eq(old, "old contents\n");
	free(old);
	/* A directory cannot be replaced by a file: the rename fails. */
	snprintf(dir, sizeof(dir), "%s", tu_tmp("a-directory.lmap"));
	ck_assert_int_eq(mkdir(dir, 0755), 0);
	ck_assert_int_eq(lm_map_save(m, dir), LM_EIO);
	ck_assert_int_eq(lm_map_save(m, "/nonexistent-dir/x.lmap"), LM_EIO);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "/nonexistent-dir/x.lmap"));
	assert_no_temporaries();
	lm_map_free(m);
}
END_TEST

static Suite *map_suite(void)
{
	Suite *s = suite_create("map");
	TCase *core = tcase_create("core"), *io = tcase_create("io");

	tcase_add_test(core, test_add_remove_clear);
	tcase_add_test(core, test_many_scans_kept);
	tcase_add_test(core, test_copies_in_sensor_frame);
	tcase_add_test(core, test_points_where_rays_put_them);
	tcase_add_test(core, test_points_and_bbox);
	tcase_add_test(core, test_set_pose_moves_points);
	tcase_add_test(core, test_empty_bbox);
	suite_add_tcase(s, core);
	tcase_add_test(io, test_save_load_roundtrip);
	tcase_add_test(io, test_load_gzip);
	tcase_add_test(io, test_save_locale_independent);
	tcase_add_test(io, test_broken_files);
	tcase_add_test(io, test_truncated_anywhere);
	tcase_add_test(io, test_failed_save_keeps_old_file);
	suite_add_tcase(s, io);
	return s;
}

int main(void)
{
	return tu_run(map_suite());
}
