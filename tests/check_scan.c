/* Scan storage, geometry, filters and files. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "test-util.h"
#include "scan-private.h"

static lm_scan *make_scan(size_t n, double start_deg, double step_deg,
			  double maxr, double r)
{
	lm_scan *s = NULL;
	size_t i;

	ck_assert_int_eq(lm_scan_new(&s, n, LM_DEG2RAD(start_deg),
				     LM_DEG2RAD(step_deg), maxr), 0);
	for (i = 0; i < n; i++)
		ck_assert_int_eq(lm_scan_set_range(s, i, r), 0);
	return s;
}

START_TEST(test_polar_to_cartesian)
{
	lm_scan *s = make_scan(181, -90, 1, 8.191, 2.0);
	lm_point p;

	p = lm_scan_point(s, 0);            /* beam 0 on the right */
	ck_assert_double_eq_tol(p.x, 0.0, 1e-12);
	ck_assert_double_eq_tol(p.y, -2.0, 1e-12);
	p = lm_scan_point(s, 90);           /* straight ahead */
	ck_assert_double_eq_tol(p.x, 2.0, 1e-12);
	ck_assert_double_eq_tol(p.y, 0.0, 1e-12);
	p = lm_scan_point(s, 180);          /* left */
	ck_assert_double_eq_tol(p.y, 2.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_angle(s, 45), LM_DEG2RAD(-45), 1e-12);
	ck_assert_uint_eq(lm_scan_valid_count(s), 181);
	lm_scan_free(s);
}
END_TEST

/* The views' inline rounding is lround(), ties, their neighbours and
 * the value just above -0.5 (where u + 1 rounds to 0.5) included. */
START_TEST(test_round_away_is_lround)
{
	double u[] = { 0.0, -0.0, 0.5, -0.5, 1.5, -1.5, 2.5, -2.5, 719.5, -719.5,
		       -(0.5 - 0x1p-54), 0.5 - 0x1p-54, 1e14 + 0.5, -1e14 - 0.5 };
	size_t i, k;

	for (i = 0; i < sizeof(u) / sizeof(u[0]); i++) {
		double v[3] = { nextafter(u[i], -INFINITY), u[i], nextafter(u[i], INFINITY) };

		for (k = 0; k < 3; k++)
			ck_assert_msg(lm__round_away(v[k]) == lround(v[k]), "%a: %ld, not %ld",
				      v[k], lm__round_away(v[k]), lround(v[k]));
	}
	srand(7);
	for (i = 0; i < 200000; i++) {
		double x = ((double)rand() / RAND_MAX - 0.5) * 2000.0;

		ck_assert(lm__round_away(x) == lround(x));
		x = (double)(rand() % 2001 - 1000) + 0.5;
		ck_assert(lm__round_away(x) == lround(x));
	}
}
END_TEST

START_TEST(test_ray_status)
{
	lm_scan *s = make_scan(361, -90, 0.5, 8.0, 1.0);

	lm_scan_set_range(s, 1, 8.0);
	lm_scan_set_range(s, 2, 0.0);
	lm_scan_set_range(s, 3, NAN);
	lm_scan_set_range(s, 4, INFINITY);
	ck_assert_int_eq(lm_scan_invalidate(s, 5, LM_RAY_DAZZLE), 0);
	ck_assert_int_eq(lm_scan_status(s, 0), LM_RAY_VALID);
	ck_assert_int_eq(lm_scan_status(s, 1), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(s, 2), LM_RAY_NO_ECHO);
	ck_assert_int_eq(lm_scan_status(s, 3), LM_RAY_NO_ECHO);
	ck_assert_int_eq(lm_scan_status(s, 4), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(s, 5), LM_RAY_DAZZLE);
	/* Invalid rays are flagged and have no point, never a zero one. */
	ck_assert(isnan(lm_scan_point(s, 2).x));
	ck_assert(isnan(lm_scan_point(s, 5).y));
	ck_assert_uint_eq(lm_scan_valid_count(s), 356);
	ck_assert_int_eq(lm_scan_invalidate(s, 6, LM_RAY_VALID), LM_EINVAL);
	ck_assert_int_eq(lm_scan_set_range(s, 361, 1.0), LM_EINVAL);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_bad_geometry)
{
	lm_scan *s = (lm_scan *)0x1;

	ck_assert_int_eq(lm_scan_new(&s, 0, 0, 0.1, 8), LM_EINVAL);
	ck_assert_int_eq(lm_scan_new(&s, LM_SCAN_MAX_RAYS + 1, 0, 0.1, 8), LM_EINVAL);
	ck_assert_int_eq(lm_scan_new(&s, 10, 0, 0.0, 8), LM_EINVAL);
	ck_assert_int_eq(lm_scan_new(&s, 10, 0, 0.1, -1), LM_EINVAL);
	ck_assert_int_eq(lm_scan_new(&s, 10, NAN, 0.1, 8), LM_EINVAL);
	/* The output is written only on success. */
	ck_assert_ptr_eq(s, (lm_scan *)0x1);
	ck_assert_str_ne(lm_error_detail(), "");
}
END_TEST

START_TEST(test_transforms)
{
	lm_point pts[2] = { { 1.0, 0.0 }, { 0.0, 2.0 } };
	lm_scan *s;
	lm_pose p = { 1.0, -1.0, M_PI / 2 };
	lm_bbox b;

	ck_assert_int_eq(lm_scan_new_points(&s, pts, 2), 0);
	ck_assert(!lm_scan_is_polar(s));
	lm_scan_rotate(s, M_PI / 2);
	ck_assert_double_eq_tol(lm_scan_point(s, 0).x, 0.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(s, 0).y, 1.0, 1e-12);
	lm_scan_translate(s, 0.5, 0.25);
	ck_assert_double_eq_tol(lm_scan_point(s, 1).x, -1.5, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(s, 1).y, 0.25, 1e-12);
	lm_scan_free(s);

	ck_assert_int_eq(lm_scan_new_points(&s, pts, 2), 0);
	lm_scan_transform(s, &p);
	ck_assert_double_eq_tol(lm_scan_point(s, 0).x, 1.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(s, 0).y, 0.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(s, 1).x, -1.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(s, 1).y, -1.0, 1e-12);
	ck_assert_int_eq(lm_scan_bbox(&b, s), 0);
	ck_assert_double_eq_tol(b.xmin, -1.0, 1e-12);
	ck_assert_double_eq_tol(b.xmax, 1.0, 1e-12);
	ck_assert_double_eq_tol(b.ymin, -1.0, 1e-12);
	ck_assert_double_eq_tol(b.ymax, 0.0, 1e-12);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_reset_and_copy)
{
	lm_scan *s = make_scan(181, -90, 1, 8.191, 3.0), *c;
	lm_pose pose = { 1, 2, 0.5 };

	lm_scan_set_pose(s, &pose);
	lm_scan_set_timestamp(s, 12.5);
	lm_scan_rotate(s, 1.0);
	ck_assert_int_eq(lm_scan_copy(&c, s), 0);
	lm_scan_reset_points(s);
	ck_assert_double_eq_tol(lm_scan_point(s, 90).x, 3.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(c, 90).x, 3.0 * cos(1.0), 1e-12);
	ck_assert_double_eq(lm_scan_pose(c).y, 2.0);
	ck_assert_double_eq(lm_scan_timestamp(c), 12.5);
	lm_scan_free(s);
	lm_scan_free(c);
}
END_TEST

START_TEST(test_empty_bbox)
{
	lm_scan *s = make_scan(10, -90, 1, 8.0, 0.0);
	lm_bbox b = { 7, 7, 7, 7 };

	ck_assert_int_eq(lm_scan_bbox(&b, s), LM_EEMPTY);
	ck_assert_double_eq(b.xmin, 7);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_trim)
{
	/* s1 looks forward: its end points are at (0,-1) and (0,1). Points of
	 * s2 behind that line (x < 0) cannot have been seen. */
	lm_point a[3] = { { 0.0, -1.0 }, { 2.0, 0.0 }, { 0.0, 1.0 } };
	lm_point b[4] = { { 1.0, 0.0 }, { -1.0, 0.0 }, { 0.5, 3.0 }, { -0.1, -5.0 } };
	lm_scan *s1, *s2;

	ck_assert_int_eq(lm_scan_new_points(&s1, a, 3), 0);
	ck_assert_int_eq(lm_scan_new_points(&s2, b, 4), 0);
	ck_assert_int_eq(lm_scan_trim(s2, s1), 2);
	ck_assert_int_eq(lm_scan_status(s2, 0), LM_RAY_VALID);
	ck_assert_int_eq(lm_scan_status(s2, 1), LM_RAY_FILTERED);
	ck_assert_int_eq(lm_scan_status(s2, 2), LM_RAY_VALID);
	ck_assert_int_eq(lm_scan_status(s2, 3), LM_RAY_FILTERED);
	lm_scan_free(s1);
	lm_scan_free(s2);
}
END_TEST

START_TEST(test_projection_filter)
{
	/* ref sees a wall 2 m ahead across its whole view; cur stands 1 m
	 * ahead of ref turned round (facing ref): cur's view of the space
	 * behind ref's wall... is nothing, so take cur facing forward 1 m
	 * ahead, seeing a wall 4 m ahead of it (3 m past ref's wall). */
	lm_scan *ref = make_scan(181, -90, 1, 8.191, 2.0);
	lm_scan *cur = make_scan(181, -90, 1, 8.191, 4.0);
	lm_pose est = { 1.0, 0.0, 0.0 };
	int n;

	n = lm_scan_projection_filter(ref, cur, &est, 0.3);
	ck_assert_int_gt(n, 0);
	/* cur's straight-ahead point is 5 m from ref, behind ref's 2 m wall. */
	ck_assert_int_eq(lm_scan_status(cur, 90), LM_RAY_FILTERED);
	/* ref's rays to its right (beam 0) hit (0,-2), behind cur's sensor. */
	ck_assert_int_eq(lm_scan_status(ref, 0), LM_RAY_FILTERED);
	/* ref's straight-ahead point (2,0) is 1 m ahead of cur and cur's
	 * reading there is 4 m: visible. */
	ck_assert_int_eq(lm_scan_status(ref, 90), LM_RAY_VALID);
	lm_scan_free(ref);
	lm_scan_free(cur);
}
END_TEST

START_TEST(test_view)
{
	/* A wall at x = 2 seen from (0, 0) and from (1, 0) facing back. */
	lm_point pts[41];
	lm_pose here = { 0, 0, 0 }, back = { 1.0, 0.0, M_PI };
	lm_scan *v;
	size_t i;

	for (i = 0; i < 41; i++) {
		pts[i].x = 2.0;
		pts[i].y = -1.0 + 0.05 * (double)i;
	}
	ck_assert_int_eq(lm_scan_new_view(&v, pts, 41, &here, 181, LM_DEG2RAD(-90),
					  LM_DEG2RAD(1), 8.0), 0);
	ck_assert(lm_scan_is_polar(v));
	ck_assert_int_eq(lm_scan_status(v, 90), LM_RAY_VALID); /* straight ahead */
	ck_assert_double_eq_tol(lm_scan_range(v, 90), 2.0, 1e-12);
	ck_assert_double_eq_tol(lm_scan_point(v, 90).x, 2.0, 1e-12);
	ck_assert_int_eq(lm_scan_status(v, 0), LM_RAY_NO_ECHO); /* nothing on the right */
	/* Each ray keeps a real point: its bearing is within half a step. */
	for (i = 0; i < 181; i++)
		if (lm_scan_status(v, i) == LM_RAY_VALID) {
			lm_point p = lm_scan_point(v, i);

			ck_assert_double_le(fabs(atan2(p.y, p.x) - lm_scan_angle(v, i)),
					    LM_DEG2RAD(0.5) + 1e-12);
			ck_assert_double_eq_tol(p.x, 2.0, 1e-12);
		}
	lm_scan_free(v);
	/* Facing away from the wall over 180°: nothing; over 360°: behind. */
	ck_assert_int_eq(lm_scan_new_view(&v, pts, 41, &back, 181, LM_DEG2RAD(-90),
					  LM_DEG2RAD(1), 8.0), 0);
	ck_assert_uint_eq(lm_scan_valid_count(v), 0);
	lm_scan_free(v);
	ck_assert_int_eq(lm_scan_new_view(&v, pts, 41, &back, 360, -M_PI,
					  LM_DEG2RAD(1), 8.0), 0);
	ck_assert_int_eq(lm_scan_status(v, 0), LM_RAY_VALID); /* at -180° */
	ck_assert_double_eq_tol(lm_scan_range(v, 0), 1.0, 1e-12);
	lm_scan_free(v);
	/* The nearest point wins a ray. */
	pts[0].x = 1.0;
	pts[0].y = 0.0;
	ck_assert_int_eq(lm_scan_new_view(&v, pts, 41, &here, 181, LM_DEG2RAD(-90),
					  LM_DEG2RAD(1), 8.0), 0);
	ck_assert_double_eq_tol(lm_scan_range(v, 90), 1.0, 1e-12);
	lm_scan_free(v);
}
END_TEST

/* The ray libm's atan2 puts a view's point on (lm_scan_new_view()'s
 * definition), or -1. */
static long libm_ray(lm_point p, size_t rays, double start, double step)
{
	double u = (atan2(p.y, p.x) - start) / step, span = step * (double)rays;
	long k;

	if (span >= 2.0 * M_PI - 1e-9) {
		u = fmod(u, 2.0 * M_PI / step);
		if (u < -0.5)
			u += 2.0 * M_PI / step;
	}
	k = lround(u);
	if (k == (long)rays && span >= 2.0 * M_PI - 1e-9)
		k = 0;
	return k < 0 || k >= (long)rays ? -1 : k;
}

START_TEST(test_view_rays_as_libm)
{
	/* Bearings halfway between two rays, and a hair (well within the
	 * fast atan2's error) either side, and where a full turn wraps: each
	 * point lands on the ray libm's atan2 gives, for a full turn and for
	 * a half one. */
	static const struct { size_t rays; double start, step; } g[] = {
		{ 720, -M_PI, M_PI / 360.0 }, { 181, -M_PI / 2.0, M_PI / 180.0 },
	};
	static const double off[] = { 0.0, 1e-12, -1e-12, 1e-7, -1e-7, 1.5e-6, -1.5e-6, 0.3 };
	lm_pose here = { 0.5, -0.25, 0.3 };
	size_t t, k, o, i, bad = 0, tried = 0;

	for (t = 0; t < 2; t++)
		for (k = 0; k <= g[t].rays; k++)
			for (o = 0; o < sizeof(off) / sizeof(off[0]); o++)
				for (i = 0; i < 2; i++) {
					/* half a ray past ray k, or on ray k itself */
					double a = g[t].start + ((double)k + (i ? 0.5 : 0.0)) * g[t].step + off[o];
					double r = 1.0 + 0.37 * (double)(k % 7);
					lm_point q = { r * cos(a), r * sin(a) }, p;
					lm_scan *v;
					long want, got = -1;
					size_t j;

					/* The point in the map frame, so the view's own
					 * transform brings it back to q (to rounding). */
					p = lm_pose_apply(&here, q);
					ck_assert_int_eq(lm_scan_new_view(&v, &p, 1, &here, g[t].rays,
									  g[t].start, g[t].step, 8.0), 0);
					for (j = 0; j < g[t].rays; j++)
						if (lm_scan_status(v, j) == LM_RAY_VALID)
							got = (long)j;
					want = got >= 0 ? libm_ray(lm_scan_point(v, (size_t)got), g[t].rays,
								   g[t].start, g[t].step) : -2;
					if (got >= 0 && got != want)
						bad++;
					tried += got >= 0;
					lm_scan_free(v);
				}
	ck_assert_uint_gt(tried, 7000);
	ck_assert_uint_eq(bad, 0);
}
END_TEST

/* Thousands of points (several of the view's blocks, a ragged last one,
 * points at the viewpoint and beyond the range): each ray holds the
 * nearest point libm's atan2 puts on it, the first of equals, with the
 * very doubles of the point placed one at a time (the view's loop is
 * vectorized: no lane may round otherwise). */
START_TEST(test_view_many_points)
{
	enum { N = 2000, RAYS = 720 };
	lm_pose at = { 1.25, -0.5, 2.0 }, inv = lm_pose_inverse(&at);
	double c = cos(inv.theta), sn = sin(inv.theta), want_r[RAYS];
	lm_point *pts = malloc(N * sizeof(*pts)), want_p[RAYS];
	size_t i, k, valid = 0;
	lm_scan *v;

	ck_assert_ptr_nonnull(pts);
	srand(7);
	for (i = 0; i < N; i++) {
		pts[i].x = at.x + 20.0 * (rand() / (double)RAND_MAX - 0.5);
		pts[i].y = at.y + 20.0 * (rand() / (double)RAND_MAX - 0.5);
	}
	pts[3].x = at.x;
	pts[3].y = at.y;
	pts[1999] = pts[1998]; /* the first of equals stays */
	for (k = 0; k < RAYS; k++)
		want_r[k] = INFINITY;
	for (i = 0; i < N; i++) {
		double x = inv.x + c * pts[i].x - sn * pts[i].y;
		double y = inv.y + sn * pts[i].x + c * pts[i].y;
		double r = sqrt(x * x + y * y);
		lm_point q = { x, y };
		long ray;

		if (!(r > 1e-3 && r < 8.0))
			continue;
		ray = libm_ray(q, RAYS, -M_PI, M_PI / 360.0);
		if (ray >= 0 && r < want_r[ray]) {
			want_r[ray] = r;
			want_p[ray] = q;
		}
	}
	ck_assert_int_eq(lm_scan_new_view(&v, pts, N, &at, RAYS, -M_PI, M_PI / 360.0, 8.0), 0);
	for (k = 0; k < RAYS; k++) {
		if (want_r[k] == INFINITY) {
			ck_assert_int_ne(lm_scan_status(v, k), LM_RAY_VALID);
			continue;
		}
		valid++;
		ck_assert_int_eq(lm_scan_status(v, k), LM_RAY_VALID);
		ck_assert(lm_scan_range(v, k) == want_r[k]);
		ck_assert(lm_scan_point(v, k).x == want_p[k].x);
		ck_assert(lm_scan_point(v, k).y == want_p[k].y);
	}
	ck_assert_uint_gt(valid, 400);
	lm_scan_free(v);
	free(pts);
}
END_TEST

/* ------------------------------------------------------------ files */

START_TEST(test_points_roundtrip)
{
	lm_scan *s = make_scan(181, -90, 1, 8.191, 2.5), *r;
	const char *path = tu_tmp("points.txt");
	size_t i;

	lm_scan_set_range(s, 7, 0.0); /* invalid rays are not written */
	ck_assert_int_eq(lm_scan_save_points(s, path), 0);
	ck_assert_int_eq(lm_scan_load(&r, path, LM_SCAN_FORMAT_AUTO), 0);
	ck_assert_uint_eq(lm_scan_size(r), 180);
	for (i = 0; i < 180; i++) {
		size_t j = i < 7 ? i : i + 1;

		ck_assert_double_eq_tol(lm_scan_point(r, i).x, lm_scan_point(s, j).x, 1e-6);
		ck_assert_double_eq_tol(lm_scan_point(r, i).y, lm_scan_point(s, j).y, 1e-6);
	}
	lm_scan_free(s);
	lm_scan_free(r);
}
END_TEST

START_TEST(test_append)
{
	lm_point a[2] = { { 1, 2 }, { 3, 4 } };
	lm_scan *s, *r;
	const char *p = tu_tmp("append.txt");
	char path[4096];

	snprintf(path, sizeof(path), "%s", p);
	remove(path);
	ck_assert_int_eq(lm_scan_new_points(&s, a, 2), 0);
	ck_assert_int_eq(lm_scan_append_points(s, path), 0);
	ck_assert_int_eq(lm_scan_append_points(s, path), 0);
	ck_assert_int_eq(lm_scan_load(&r, path, LM_SCAN_FORMAT_POINTS), 0);
	ck_assert_uint_eq(lm_scan_size(r), 4);
	ck_assert_double_eq_tol(lm_scan_point(r, 3).y, 4.0, 1e-9);
	lm_scan_free(r);
	/* Appending to a file without a final newline keeps lines apart. */
	tu_write(path, "5 6");
	ck_assert_int_eq(lm_scan_append_points(s, path), 0);
	ck_assert_int_eq(lm_scan_load(&r, path, LM_SCAN_FORMAT_POINTS), 0);
	ck_assert_uint_eq(lm_scan_size(r), 3);
	lm_scan_free(r);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_polar_roundtrip)
{
	lm_scan *s = make_scan(361, -90, 0.5, 8.191, 1.234), *r;
	const char *path = tu_tmp("polar.txt");
	size_t i;

	lm_scan_set_range(s, 0, 9.0);
	lm_scan_set_range(s, 1, 0.0);
	lm_scan_invalidate(s, 2, LM_RAY_DAZZLE);
	lm_scan_invalidate(s, 3, LM_RAY_FILTERED);
	ck_assert_int_eq(lm_scan_save_polar(s, path), 0);
	ck_assert_int_eq(lm_scan_load(&r, path, LM_SCAN_FORMAT_AUTO), 0);
	ck_assert(lm_scan_is_polar(r));
	ck_assert_uint_eq(lm_scan_size(r), 361);
	ck_assert_double_eq_tol(lm_scan_start_angle(r), LM_DEG2RAD(-90), 1e-12);
	ck_assert_double_eq_tol(lm_scan_step(r), LM_DEG2RAD(0.5), 1e-12);
	ck_assert_double_eq_tol(lm_scan_max_range(r), 8.191, 1e-12);
	for (i = 0; i < 361; i++) {
		ck_assert_int_eq(lm_scan_status(r, i), lm_scan_status(s, i));
		if (lm_scan_status(s, i) == LM_RAY_VALID)
			ck_assert_double_eq_tol(lm_scan_range(r, i), 1.234, 1e-9);
	}
	lm_scan_free(s);
	lm_scan_free(r);
}
END_TEST

static void expect_load_error(const char *text, int code, const char *detail)
{
	const char *path = tu_tmp("bad.txt");
	lm_scan *s = NULL;
	int rc;

	tu_write(path, text);
	rc = lm_scan_load(&s, path, LM_SCAN_FORMAT_AUTO);
	ck_assert_msg(rc == code, "\"%s\": expected %d, got %d (%s)", text, code,
		      rc, lm_error_detail());
	ck_assert_ptr_null(s);
	ck_assert_msg(strstr(lm_error_detail(), detail) != NULL,
		      "detail \"%s\" lacks \"%s\"", lm_error_detail(), detail);
}

START_TEST(test_malformed)
{
	expect_load_error("", LM_EFORMAT, "empty file");
	expect_load_error("# only a comment\n\n", LM_EFORMAT, "empty file");
	expect_load_error("1 2\n3 4\n5\n", LM_EFORMAT, "bad.txt:3: expected two numbers");
	expect_load_error("1 2\n3 4 5\n", LM_EFORMAT, ":2: expected two numbers");
	expect_load_error("1 2\nx 4\n", LM_EFORMAT, ":2: not a number");
	expect_load_error("1 2\n1,5 4\n", LM_EFORMAT, ":2: not a number");
	expect_load_error("1 2\nnan 4\n", LM_EFORMAT, ":2: coordinates must be finite");
	expect_load_error("POLAR 3 -90 1\n1 2 3\n", LM_EFORMAT, ":1: expected \"POLAR");
	expect_load_error("POLAR 3.5 -90 1 8\n1 2 3\n", LM_EFORMAT, "whole number");
	expect_load_error("POLAR 2000 -90 1 8\n1 2 3\n", LM_EFORMAT, "whole number");
	expect_load_error("POLAR 3 -90 0 8\n1 2 3\n", LM_EFORMAT, "positive");
	expect_load_error("POLAR 3 -90 1 8\n1 2\n", LM_EFORMAT, ":2: expected 3 readings, found 2");
	expect_load_error("POLAR 3 -90 1 8\n1 2 3 4\n", LM_EFORMAT, ":2: more than the 3");
	expect_load_error("POLAR 3 -90 1 8\n1 abc 3\n", LM_EFORMAT, ":2: reading 2 is not a number");
	expect_load_error("POLAR 3 -90 1 8\n1 -2 3\n", LM_EFORMAT, ":2: reading 2 is negative");
	expect_load_error("POLAR 3 -90 1 8\n1 2 3\n1 2 3\n", LM_EFORMAT, ":3: the readings must be on one line");
	expect_load_error("POLAR 3 -90 1 8\n", LM_EFORMAT, "no readings");
}
END_TEST

START_TEST(test_too_many_points)
{
	const char *path = tu_tmp("many.txt");
	FILE *f = fopen(path, "w");
	lm_scan *s = NULL;
	int i;

	for (i = 0; i < LM_SCAN_MAX_RAYS + 1; i++)
		fprintf(f, "%d.5 1\n", i / 2);
	fclose(f);
	ck_assert_int_eq(lm_scan_load(&s, path, LM_SCAN_FORMAT_AUTO), LM_EFORMAT);
	ck_assert(strstr(lm_error_detail(), ":1082: more than 1081 points") != NULL);
}
END_TEST

/* Issue 15: a reading of 1e20 under a maximum of 1e308 became a point
 * 1e20 m away, which the aligner turned into histogram indices. Scans
 * hold nothing beyond LM_SCAN_RANGE_LIMIT_M. */
START_TEST(test_range_limit)
{
	lm_point far[2] = { { 1.0, 0.0 }, { 1e20, 1e20 } };
	lm_scan *s = NULL;

	ck_assert_int_eq(lm_scan_new(&s, 3, -1.0, 1.0, 1e308), 0);
	ck_assert(lm_scan_max_range(s) == LM_SCAN_RANGE_LIMIT_M);
	lm_scan_set_range(s, 0, 1e20);
	lm_scan_set_range(s, 1, 999.0);
	lm_scan_set_range(s, 2, 1000.0);
	ck_assert_int_eq(lm_scan_status(s, 0), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(s, 1), LM_RAY_VALID);
	ck_assert_int_eq(lm_scan_status(s, 2), LM_RAY_OUT_OF_RANGE);
	lm_scan_free(s);
	s = NULL;
	ck_assert_int_eq(lm_scan_new_points(&s, far, 2), LM_EINVAL);
	ck_assert_ptr_null(s);
	far[1].x = 700.0;
	far[1].y = -700.0;
	ck_assert_int_eq(lm_scan_new_points(&s, far, 2), 0);
	lm_scan_free(s);
	expect_load_error("1 2\n1e20 1e20\n", LM_EFORMAT,
			  ":2: the point lies beyond the 1000 m a scan can hold");
	expect_load_error("0 1001\n", LM_EFORMAT, ":1: the point lies beyond");
	s = NULL;
	{
		const char *path = tu_tmp("far.polar");

		tu_write(path, "POLAR 3 -90 90 1e308\n1e20 5 1e9\n");
		ck_assert_int_eq(lm_scan_load(&s, path, LM_SCAN_FORMAT_AUTO), 0);
	}
	ck_assert_int_eq(lm_scan_valid_count(s), 1);
	ck_assert_int_eq(lm_scan_status(s, 0), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(s, 2), LM_RAY_OUT_OF_RANGE);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_missing_file)
{
	lm_scan *s = NULL;

	ck_assert_int_eq(lm_scan_load(&s, tu_tmp("does-not-exist"), 0), LM_EIO);
	ck_assert(strstr(lm_error_detail(), "does-not-exist") != NULL);
}
END_TEST

START_TEST(test_nul_byte)
{
	const char *path = tu_tmp("nul.txt");
	FILE *f = fopen(path, "wb");
	lm_scan *s = NULL;

	fwrite("1 2\n3\0 4\n", 1, 10, f);
	fclose(f);
	ck_assert_int_eq(lm_scan_load(&s, path, 0), LM_EFORMAT);
	ck_assert(strstr(lm_error_detail(), ":2: NUL byte") != NULL);
}
END_TEST

START_TEST(test_format_mismatch)
{
	const char *path = tu_tmp("fmt.txt");
	lm_scan *s = NULL;

	tu_write(path, "POLAR 2 -90 1 8\n1 2\n");
	ck_assert_int_eq(lm_scan_load(&s, path, LM_SCAN_FORMAT_POINTS), LM_EFORMAT);
	tu_write(path, "1 2\n");
	ck_assert_int_eq(lm_scan_load(&s, path, LM_SCAN_FORMAT_POLAR), LM_EFORMAT);
}
END_TEST

START_TEST(test_gzip_and_crlf)
{
	const char *path = tu_tmp("crlf.txt");
	char cmd[8192];
	lm_scan *s = NULL;

	tu_write(path, "# comment\r\n1.5 2\r\n3 4.25\r\n");
	snprintf(cmd, sizeof(cmd), "gzip -f '%s'", path);
	ck_assert_int_eq(system(cmd), 0);
	snprintf(cmd, sizeof(cmd), "%s.gz", path);
	ck_assert_int_eq(lm_scan_load(&s, cmd, 0), 0);
	ck_assert_uint_eq(lm_scan_size(s), 2);
	ck_assert_double_eq_tol(lm_scan_point(s, 1).y, 4.25, 1e-12);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_locale_independent)
{
	lm_scan *s = make_scan(5, -90, 45, 8.0, 1.5), *r;
	char a[4096], b[4096];
	char *ta, *tb;

	snprintf(a, sizeof(a), "%s", tu_tmp("c-locale.txt"));
	snprintf(b, sizeof(b), "%s", tu_tmp("es-locale.txt"));
	ck_assert_int_eq(lm_scan_save_polar(s, a), 0);
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	ck_assert_int_eq(lm_scan_save_polar(s, b), 0);
	ck_assert_int_eq(lm_scan_load(&r, b, 0), 0);
	ck_assert_double_eq_tol(lm_scan_range(r, 2), 1.5, 1e-12);
	setlocale(LC_ALL, "C");
	ta = tu_read(a, NULL);
	tb = tu_read(b, NULL);
	ck_assert_str_eq(ta, tb);
	ck_assert(strchr(ta, ',') == NULL);
	free(ta);
	free(tb);
	lm_scan_free(s);
	lm_scan_free(r);
}
END_TEST

START_TEST(test_failed_write_keeps_old_file)
{
	lm_scan *s = make_scan(5, -90, 45, 8.0, 1.5);
	lm_point pts[1] = { { 1, 1 } };
	lm_scan *pt;
	char *t;

	/* A directory that cannot be written to: the old file must stay. */
	ck_assert_int_eq(lm_scan_save_polar(s, "/proc/lasmap-test/x.txt"), LM_EIO);
	/* A non-polar scan cannot be saved as polar, and nothing is created. */
	ck_assert_int_eq(lm_scan_new_points(&pt, pts, 1), 0);
	tu_write(tu_tmp("keep.txt"), "old contents\n");
	ck_assert_int_eq(lm_scan_save_polar(pt, tu_tmp("keep.txt")), LM_EINVAL);
	t = tu_read(tu_tmp("keep.txt"), NULL);
	ck_assert_str_eq(t, "old contents\n");
	free(t);
	lm_scan_free(pt);
	lm_scan_free(s);
}
END_TEST

/* The view of several scans at their poses, made a block of rays at a
 * time, against the view of their valid points gathered and placed one
 * at a time (lm__view_of() of old): every ray the same doubles, for a
 * full turn of rays and for a half one. */
START_TEST(test_view_of_scans_as_gathered)
{
	enum { MAXN = 6 * LM_SCAN_MAX_RAYS };
	static const struct { size_t rays; double start, step; } g[] = {
		{ 720, -M_PI, M_PI / 360.0 }, { 181, -M_PI / 2.0, M_PI / 180.0 },
	};
	lm_point *pts = malloc(MAXN * sizeof(*pts));
	size_t t, i, j, k, taken = 0;

	ck_assert_ptr_nonnull(pts);
	tu_seed(37);
	for (t = 0; t < 40; t++) {
		lm_scan *sc[6], *want, *got;
		lm_pose pose[6], at = { tu_uniform(-3, 3), tu_uniform(-3, 3), tu_uniform(-4, 4) };
		size_t ns = 1 + t % 6, n = 0, beams = t % 5 == 0 ? LM_SCAN_MAX_RAYS : 361;
		size_t gi = t % 4 == 3;

		for (i = 0; i < ns; i++) {
			ck_assert_int_eq(lm_scan_new(&sc[i], beams, -M_PI / 2, M_PI / (double)(beams - 1),
						     30.0), 0);
			for (j = 0; j < beams; j++) {
				double u = tu_uniform(0, 1);

				lm_scan_set_range(sc[i], j, u < 0.1 ? 0.0 : u < 0.15 ? 40.0
							   : tu_uniform(0.0005, 29.0));
				if (u > 0.97)
					lm_scan_invalidate(sc[i], j, LM_RAY_FILTERED);
			}
			pose[i].x = at.x + tu_uniform(-1, 1);
			pose[i].y = at.y + tu_uniform(-1, 1);
			pose[i].theta = tu_uniform(-4, 4);
			/* The points gathered as lm__view_of() did. */
			{
				double c = cos(pose[i].theta), sn = sin(pose[i].theta);

				for (j = 0; j < beams; j++)
					if (lm_scan_status(sc[i], j) == LM_RAY_VALID) {
						lm_point q = lm_scan_point(sc[i], j);

						pts[n].x = pose[i].x + c * q.x - sn * q.y;
						pts[n++].y = pose[i].y + sn * q.x + c * q.y;
					}
			}
		}
		ck_assert_int_eq(lm_scan_new_view(&want, pts, n, &at, g[gi].rays,
						  g[gi].start, g[gi].step, 25.0), 0);
		ck_assert_int_eq(lm__scan_new_view_of(&got, (const lm_scan *const *)sc, pose, ns, &at,
						      g[gi].rays, g[gi].start, g[gi].step, 25.0), 0);
		ck_assert_uint_eq(lm_scan_size(got), g[gi].rays);
		for (k = 0; k < g[gi].rays; k++) {
			lm_point a = lm_scan_point(want, k), b = lm_scan_point(got, k);
			double ra = lm_scan_range(want, k), rb = lm_scan_range(got, k);

			ck_assert_int_eq(lm_scan_status(got, k), lm_scan_status(want, k));
			ck_assert_msg(memcmp(&ra, &rb, sizeof(ra)) == 0 &&
				      memcmp(&a, &b, sizeof(a)) == 0,
				      "view %zu ray %zu: %.17g (%.17g, %.17g), not %.17g (%.17g, %.17g)",
				      t, k, rb, b.x, b.y, ra, a.x, a.y);
			taken += lm_scan_status(got, k) == LM_RAY_VALID;
		}
		{
			lm_pose gp = lm_scan_pose(got);

			ck_assert(memcmp(&gp, &at, sizeof(at)) == 0);
		}
		lm_scan_free(want);
		lm_scan_free(got);
		for (i = 0; i < ns; i++)
			lm_scan_free(sc[i]);
	}
	ck_assert_uint_gt(taken, 10000);
	free(pts);
}
END_TEST

static Suite *scan_suite(void)
{
	Suite *s = suite_create("scan");
	TCase *core = tcase_create("core"), *io = tcase_create("io");

	tcase_add_test(core, test_polar_to_cartesian);
	tcase_add_test(core, test_round_away_is_lround);
	tcase_add_test(core, test_ray_status);
	tcase_add_test(core, test_range_limit);
	tcase_add_test(core, test_bad_geometry);
	tcase_add_test(core, test_transforms);
	tcase_add_test(core, test_reset_and_copy);
	tcase_add_test(core, test_empty_bbox);
	tcase_add_test(core, test_trim);
	tcase_add_test(core, test_projection_filter);
	tcase_add_test(core, test_view);
	tcase_add_test(core, test_view_rays_as_libm);
	tcase_add_test(core, test_view_many_points);
	tcase_add_test(core, test_view_of_scans_as_gathered);
	suite_add_tcase(s, core);
	tcase_add_test(io, test_points_roundtrip);
	tcase_add_test(io, test_append);
	tcase_add_test(io, test_polar_roundtrip);
	tcase_add_test(io, test_malformed);
	tcase_add_test(io, test_too_many_points);
	tcase_add_test(io, test_missing_file);
	tcase_add_test(io, test_nul_byte);
	tcase_add_test(io, test_format_mismatch);
	tcase_add_test(io, test_gzip_and_crlf);
	tcase_add_test(io, test_locale_independent);
	tcase_add_test(io, test_failed_write_keeps_old_file);
	suite_add_tcase(s, io);
	return s;
}

int main(void)
{
	return tu_run(scan_suite());
}
