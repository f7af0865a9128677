/* Ray casting: hand-computed ranges in small synthetic maps, a brute-force
 * reference, and the accelerated caster against the plain traversal. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "test-util.h"

#define RES 0.25 /* exact in binary, so hand-computed distances are exact */

static lm_world *empty_world(size_t w, size_t h, double res, const lm_pose *o)
{
	static const lm_pose zero = { 0, 0, 0 };
	lm_world *world;

	ck_assert_int_eq(lm_world_new(&world, w, h, res, o ? o : &zero), 0);
	return world;
}

static void fill(lm_world *w, long x0, long y0, long x1, long y1, lm_cell c)
{
	long x, y;

	for (y = y0; y <= y1; y++)
		for (x = x0; x <= x1; x++)
			ck_assert_int_eq(lm_world_set_cell(w, x, y, c), 0);
}

static lm_raycaster *caster(const lm_world *w, int accelerate, unsigned threads)
{
	lm_raycast_options o = LM_RAYCAST_OPTIONS_INIT;
	lm_raycaster *rc;

	o.accelerate = accelerate;
	o.threads = threads;
	ck_assert_int_eq(lm_raycaster_new(&rc, w, &o), 0);
	return rc;
}

/* An accelerated and a plain caster over the same world. */
static void casters(lm_raycaster *rc[2], const lm_world *w)
{
	rc[0] = caster(w, 1, 1);
	rc[1] = caster(w, 0, 1);
}

static void casters_free(lm_raycaster *rc[2])
{
	lm_raycaster_free(rc[0]);
	lm_raycaster_free(rc[1]);
}

/* Both casters give the expected distance (inf for no echo). */
static void expect(lm_raycaster *const rc[2], double x, double y, double deg,
		   double maxr, double want)
{
	int k;

	for (k = 0; k < 2; k++) {
		double got = lm_raycast(rc[k], x, y, LM_DEG2RAD(deg), maxr);

		if (isinf(want))
			ck_assert_msg(isinf(got), "(%g, %g) at %g deg: %.17g, expected no echo",
				      x, y, deg, got);
		else
			ck_assert_msg(fabs(got - want) < 1e-9,
				      "(%g, %g) at %g deg: %.17g, expected %.17g", x, y,
				      deg, got, want);
	}
}

/* A 10 m x 10 m room of 0.25 m cells with walls at known places. */
START_TEST(test_walls_at_known_distances)
{
	lm_world *w = empty_world(40, 40, RES, NULL);
	lm_raycaster *rc[2];

	fill(w, 30, 0, 30, 39, LM_CELL_OCCUPIED); /* x in [7.5, 7.75) */
	fill(w, 2, 0, 2, 39, LM_CELL_OCCUPIED);   /* x in [0.5, 0.75) */
	fill(w, 0, 35, 39, 35, LM_CELL_OCCUPIED); /* y in [8.75, 9) */
	fill(w, 0, 4, 39, 4, LM_CELL_OCCUPIED);   /* y in [1, 1.25) */
	casters(rc, w);
	expect(rc, 1.125, 5.125, 0, 20, 7.5 - 1.125);
	expect(rc, 1.125, 5.125, 180, 20, 1.125 - 0.75);
	expect(rc, 1.125, 5.125, 90, 20, 8.75 - 5.125);
	expect(rc, 1.125, 5.125, -90, 20, 5.125 - 1.25);
	/* 45 degrees: the column at x = 7.5 comes before the row at 8.75. */
	expect(rc, 1.125, 1.625, 45, 20, (7.5 - 1.125) * M_SQRT2);
	/* atan(0.5): the far wall at x = 7.5, 3.1875 m higher. */
	expect(rc, 1.125, 5.125, LM_RAD2DEG(atan(0.5)), 20,
	       hypot(7.5 - 1.125, (7.5 - 1.125) * 0.5));
	/* Range limits: "within" is strict. */
	expect(rc, 1.125, 5.125, 0, 6.0, INFINITY);
	expect(rc, 1.125, 5.125, 0, 6.375, INFINITY);
	expect(rc, 1.125, 5.125, 0, 6.4, 6.375);
	/* Starting inside an obstacle. */
	expect(rc, 7.6, 5.125, 0, 20, 0.0);
	/* From outside the map, the ray is traced from where it enters. */
	expect(rc, -1.0, 5.125, 0, 20, 1.5);
	expect(rc, -1.0, 5.125, 0, 1.4, INFINITY);
	expect(rc, -1.0, 5.125, 180, 20, INFINITY);
	expect(rc, 20.0, 20.0, 45, 20, INFINITY);
	/* Non-finite input is no echo, never a crash. */
	expect(rc, NAN, 5.125, 0, 20, INFINITY);
	expect(rc, 1.125, 5.125, 0, NAN, INFINITY);
	casters_free(rc);
	lm_world_free(w);
}
END_TEST

START_TEST(test_leaving_and_unknown)
{
	lm_world *w = empty_world(40, 40, RES, NULL);
	lm_raycaster *rc[2];

	fill(w, 30, 10, 30, 12, LM_CELL_OCCUPIED);
	/* An unknown patch between the scanner and the wall. */
	fill(w, 10, 0, 20, 39, LM_CELL_UNKNOWN);
	casters(rc, w);
	expect(rc, 1.125, 2.625, 0, 20, 7.5 - 1.125);
	/* Past the wall's end the ray leaves the map: no echo, at any range. */
	expect(rc, 1.125, 5.125, 0, 100, INFINITY);
	expect(rc, 1.125, 5.125, 90, 100, INFINITY);
	expect(rc, 5.0, 5.0, 200, 100, INFINITY);
	casters_free(rc);
	lm_world_free(w);
}
END_TEST

/* A ray exactly on a grid line travels in the row above it (the column
 * to its right): coordinates are floored. */
START_TEST(test_ray_along_cell_edge)
{
	lm_world *w = empty_world(40, 40, RES, NULL);
	lm_raycaster *rc[2];

	lm_world_set_cell(w, 12, 19, LM_CELL_OCCUPIED); /* below y = 5 */
	lm_world_set_cell(w, 16, 20, LM_CELL_OCCUPIED); /* above it */
	lm_world_set_cell(w, 11, 10, LM_CELL_OCCUPIED); /* left of x = 3 */
	lm_world_set_cell(w, 12, 14, LM_CELL_OCCUPIED); /* right of it */
	casters(rc, w);
	expect(rc, 1.0, 5.0, 0, 20, 3.0);
	expect(rc, 3.0, 1.0, 90, 20, 2.5);
	/* The other way along the same line: the cell is entered at its
	 * right edge, x = 4.25. */
	expect(rc, 6.0, 5.0, 180, 20, 6.0 - 4.25);
	casters_free(rc);
	lm_world_free(w);
}
END_TEST

START_TEST(test_diagonal_walls)
{
	lm_world *w = empty_world(40, 40, RES, NULL);
	lm_raycaster *rc[2];
	const double a = LM_DEG2RAD(30.0), nx = -sin(a), ny = cos(a);
	long i, j;

	/* A staircase along ix + iy = 30. */
	for (i = 0; i <= 30; i++)
		lm_world_set_cell(w, i, 30 - i, LM_CELL_OCCUPIED);
	casters(rc, w);
	/* Along x = y through cell corners: the first occupied cell is
	 * (15, 15), entered at its corner. */
	expect(rc, 1.375, 1.375, 45, 20, (15.0 - 5.5) * RES * M_SQRT2);
	expect(rc, 1.375, 1.375, 0, 20, (25.0 - 5.5) * RES);
	expect(rc, 1.375, 1.375, 90, 20, (25.0 - 5.5) * RES);
	casters_free(rc);
	lm_world_free(w);

	/* A wall 0.3 m thick through (5, 2) at 30 degrees, seen square on
	 * from 3 m: the distance is 3 - 0.15 m to within a cell. */
	w = empty_world(400, 400, 0.025, NULL);
	for (j = 0; j < 400; j++)
		for (i = 0; i < 400; i++) {
			lm_point c = lm_world_cell_center(w, i, j);

			if (fabs(nx * (c.x - 5.0) + ny * (c.y - 2.0)) <= 0.15)
				lm_world_set_cell(w, i, j, LM_CELL_OCCUPIED);
		}
	casters(rc, w);
	for (i = -5; i <= 5; i++) {
		double px = 5.0 + 3.0 * nx + 0.3 * (double)i * ny;
		double py = 2.0 + 3.0 * ny - 0.3 * (double)i * nx;
		double d0 = lm_raycast(rc[0], px, py, atan2(-ny, -nx), 20);
		double d1 = lm_raycast_plain(rc[1], px, py, atan2(-ny, -nx), 20);

		ck_assert_double_eq(d0, d1);
		ck_assert_double_eq_tol(d0, 2.85, 0.025 * M_SQRT2);
	}
	casters_free(rc);
	lm_world_free(w);
}
END_TEST

/* The origin's offset and yaw move the map, not the answers. */
START_TEST(test_origin_transform)
{
	const lm_pose o = { 10.0, -3.0, M_PI / 2 };
	lm_world *a = empty_world(60, 40, RES, NULL), *b = empty_world(60, 40, RES, &o);
	lm_raycaster *ra, *rb;
	int k;

	tu_seed(11);
	for (k = 0; k < 40; k++) {
		long x = (long)tu_uniform(0, 60), y = (long)tu_uniform(0, 40);

		lm_world_set_cell(a, x, y, LM_CELL_OCCUPIED);
		lm_world_set_cell(b, x, y, LM_CELL_OCCUPIED);
	}
	ra = caster(a, 1, 1);
	rb = caster(b, 1, 1);
	for (k = 0; k < 500; k++) {
		lm_pose p = { tu_uniform(0, 15), tu_uniform(0, 10), tu_uniform(-M_PI, M_PI) };
		lm_pose q = lm_pose_compose(&o, &p);
		double da = lm_raycast(ra, p.x, p.y, p.theta, 30);
		double db = lm_raycast(rb, q.x, q.y, q.theta, 30);

		if (isinf(da))
			ck_assert(isinf(db));
		else
			ck_assert_double_eq_tol(da, db, 1e-9);
	}
	lm_raycaster_free(ra);
	lm_raycaster_free(rb);
	lm_world_free(a);
	lm_world_free(b);
}
END_TEST

/* Where the ray first touches the closed square of an occupied cell, by
 * testing every one of them: an answer that owes nothing to the
 * traversal. Exact ties (grazing a corner) have probability zero. */
static double brute_force_res(const lm_world *w, double res, double x,
			      double y, double ang, double maxr)
{
	double dx = cos(ang), dy = sin(ang), best = INFINITY;
	long i, j;

	for (j = 0; j < (long)lm_world_height(w); j++)
		for (i = 0; i < (long)lm_world_width(w); i++) {
			double lo[2], hi[2], o[2] = { x, y }, d[2] = { dx, dy };
			double t0 = 0.0, t1 = INFINITY;
			int k;

			if (lm_world_cell(w, i, j) != LM_CELL_OCCUPIED)
				continue;
			lo[0] = (double)i * res;
			lo[1] = (double)j * res;
			hi[0] = lo[0] + res;
			hi[1] = lo[1] + res;
			for (k = 0; k < 2; k++) {
				double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];

				t0 = fmax(t0, fmin(a, b));
				t1 = fmin(t1, fmax(a, b));
			}
			if (t0 <= t1 && t0 < best)
				best = t0;
		}
	return best < maxr ? best : INFINITY;
}

static double brute_force(const lm_world *w, double x, double y, double ang,
			  double maxr)
{
	return brute_force_res(w, RES, x, y, ang, maxr);
}

START_TEST(test_brute_force_reference)
{
	lm_world *w = empty_world(60, 40, RES, NULL);
	lm_raycaster *rc[2];
	int k;

	tu_seed(5);
	for (k = 0; k < 150; k++)
		lm_world_set_cell(w, (long)tu_uniform(0, 60), (long)tu_uniform(0, 40),
				  LM_CELL_OCCUPIED);
	fill(w, 20, 10, 24, 13, LM_CELL_OCCUPIED);
	casters(rc, w);
	for (k = 0; k < 20000; k++) {
		double x = tu_uniform(-2, 17), y = tu_uniform(-2, 12);
		double a = tu_uniform(-M_PI, M_PI), maxr = tu_uniform(0.5, 25);
		double want = brute_force(w, x, y, a, maxr);
		double got = lm_raycast(rc[0], x, y, a, maxr);

		ck_assert_double_eq(got, lm_raycast_plain(rc[1], x, y, a, maxr));
		if (isinf(want))
			ck_assert_msg(isinf(got), "ray %d: %.17g, expected no echo", k, got);
		else
			ck_assert_msg(fabs(got - want) < 1e-9, "ray %d: %.17g, expected %.17g",
				      k, got, want);
	}
	casters_free(rc);
	lm_world_free(w);
}
END_TEST

/* A cluttered 15 m x 10 m map at 5 cm: rooms, boxes and discs. */
static lm_world *clutter_world(void)
{
	lm_world *w = empty_world(300, 200, 0.05, NULL);
	int k;
	long i, j;

	tu_seed(99);
	fill(w, 0, 0, 299, 1, LM_CELL_OCCUPIED);
	fill(w, 0, 0, 1, 150, LM_CELL_OCCUPIED);
	fill(w, 100, 0, 101, 120, LM_CELL_OCCUPIED);
	fill(w, 200, 60, 260, 61, LM_CELL_UNKNOWN);
	for (k = 0; k < 60; k++) {
		long x = (long)tu_uniform(0, 290), y = (long)tu_uniform(0, 190);
		long sx = (long)tu_uniform(1, 12), sy = (long)tu_uniform(1, 12);

		fill(w, x, y, x + sx < 299 ? x + sx : 299, y + sy < 199 ? y + sy : 199,
		     LM_CELL_OCCUPIED);
	}
	for (k = 0; k < 20; k++) {
		double cx = tu_uniform(0, 300), cy = tu_uniform(0, 200), r = tu_uniform(1, 8);

		for (j = 0; j < 200; j++)
			for (i = 0; i < 300; i++)
				if (hypot((double)i + 0.5 - cx, (double)j + 0.5 - cy) <= r)
					lm_world_set_cell(w, i, j, LM_CELL_OCCUPIED);
	}
	return w;
}

static int same(double a, double b)
{
	return a == b || (isinf(a) && isinf(b));
}

/* Many small random maps at resolutions that are not exact in binary,
 * with rays from grid points along 16 directions (exactly along grid
 * lines, through corners, and pi versus -pi) as well as random ones. */
START_TEST(test_random_maps)
{
	static const double res[3] = { 0.05, 0.1, 0.03 };
	long differ = 0, wrong = 0, rays = 0;
	int m, k;

	for (m = 0; m < 60; m++) {
		size_t w, h;
		lm_world *world;
		lm_raycaster *acc, *plain;
		double r = res[m % 3];
		int n;

		tu_seed(1000 + (unsigned long long)m);
		w = 20 + (size_t)tu_uniform(0, 80);
		h = 20 + (size_t)tu_uniform(0, 80);
		world = empty_world(w, h, r, NULL);
		n = (int)tu_uniform(0, (double)(w * h) * 0.1);
		for (k = 0; k < n; k++)
			lm_world_set_cell(world, (long)tu_uniform(0, (double)w),
					  (long)tu_uniform(0, (double)h), LM_CELL_OCCUPIED);
		acc = caster(world, 1, 1);
		plain = caster(world, 0, 1);
		for (k = 0; k < 3000; k++) {
			double x, y, a, maxr = tu_uniform(0.01, (double)w * r * 1.5), d;

			if (k % 3 == 0) {
				x = floor(tu_uniform(-2, (double)w + 2)) * r;
				y = floor(tu_uniform(-2, (double)h + 2)) * r;
				a = floor(tu_uniform(-8, 8)) * M_PI / 8;
			} else {
				x = tu_uniform(-1, (double)w * r + 1);
				y = tu_uniform(-1, (double)h * r + 1);
				a = tu_uniform(-4, 4);
			}
			d = lm_raycast_plain(plain, x, y, a, maxr);
			differ += !same(lm_raycast(acc, x, y, a, maxr), d);
			if (k % 30 == 1 && r == 0.05) {
				double b = brute_force_res(world, r, x, y, a, maxr);

				wrong += !(same(b, d) || fabs(b - d) < 1e-9);
			}
			rays++;
		}
		lm_raycaster_free(acc);
		lm_raycaster_free(plain);
		lm_world_free(world);
	}
	ck_assert_int_eq(rays, 180000);
	ck_assert_int_eq(differ, 0);
	ck_assert_int_eq(wrong, 0);
}
END_TEST

/* The jumps over free space never change an answer, not even in the last
 * bit: random rays, rays from cell corners along the diagonals and axes,
 * rays from outside the map, short and long ranges. */
START_TEST(test_accelerated_equals_plain)
{
	lm_world *w = clutter_world(), *office;
	lm_raycaster *acc = caster(w, 1, 1), *plain = caster(w, 0, 1);
	char path[4096];
	long k, differ = 0, hits = 0;

	tu_seed(2024);
	for (k = 0; k < 300000; k++) {
		double x, y, a, maxr = k % 3 ? tu_uniform(0.05, 9) : tu_uniform(5, 40);
		double d;

		if (k % 4 == 0) {
			/* exactly on cell corners, at multiples of 45 degrees */
			x = floor(tu_uniform(0, 300)) * 0.05;
			y = floor(tu_uniform(0, 200)) * 0.05;
			a = floor(tu_uniform(-4, 4)) * M_PI / 4;
		} else {
			x = tu_uniform(-1, 16);
			y = tu_uniform(-1, 11);
			a = tu_uniform(-M_PI, M_PI);
		}
		d = lm_raycast(acc, x, y, a, maxr);
		differ += !same(d, lm_raycast_plain(plain, x, y, a, maxr));
		hits += isfinite(d);
	}
	ck_assert_int_eq(differ, 0);
	ck_assert_int_gt(hits, 100000); /* the test is not all misses */
	lm_raycaster_free(acc);
	lm_raycaster_free(plain);
	lm_world_free(w);

	snprintf(path, sizeof(path), "%s/data/office.yaml", TOP_SRCDIR);
	ck_assert_int_eq(lm_world_load(&office, path, NULL), 0);
	acc = caster(office, 1, 1);
	plain = caster(office, 0, 1);
	for (k = 0; k < 100000; k++) {
		double x = tu_uniform(0, 20), y = tu_uniform(0, 15);
		double a = tu_uniform(-M_PI, M_PI), maxr = tu_uniform(0.1, 30);

		differ += !same(lm_raycast(acc, x, y, a, maxr),
				lm_raycast_plain(plain, x, y, a, maxr));
	}
	ck_assert_int_eq(differ, 0);
	lm_raycaster_free(acc);
	lm_raycaster_free(plain);
	lm_world_free(office);
}
END_TEST

/* Fans: accelerated or plain, one thread or several, the same floats;
 * and each ray of a fan is the single ray at that bearing. */
START_TEST(test_fans)
{
	enum { POSES = 400, RAYS = 361 };
	lm_world *w = clutter_world();
	lm_raycaster *a1 = caster(w, 1, 1), *a3 = caster(w, 1, 3), *p1 = caster(w, 0, 1);
	float *r1 = malloc(sizeof(float) * POSES * RAYS);
	float *r3 = malloc(sizeof(float) * POSES * RAYS);
	float *rp = malloc(sizeof(float) * POSES * RAYS);
	const double start = -M_PI / 2, step = M_PI / 360;
	lm_pose poses[POSES];
	int k, i, near = 0;

	ck_assert_uint_eq(lm_raycaster_threads(a3), 3);
	tu_seed(3);
	for (k = 0; k < POSES; k++) {
		poses[k].x = tu_uniform(0, 15);
		poses[k].y = tu_uniform(0, 10);
		poses[k].theta = tu_uniform(-M_PI, M_PI);
	}
	ck_assert_int_eq(lm_raycast_fans(a1, poses, POSES, RAYS, start, step, 8.191, r1), 0);
	ck_assert_int_eq(lm_raycast_fans(a3, poses, POSES, RAYS, start, step, 8.191, r3), 0);
	ck_assert_int_eq(lm_raycast_fans(p1, poses, POSES, RAYS, start, step, 8.191, rp), 0);
	ck_assert_mem_eq(r1, r3, sizeof(float) * POSES * RAYS);
	ck_assert_mem_eq(r1, rp, sizeof(float) * POSES * RAYS);
	for (k = 0; k < 40; k++)
		for (i = 0; i < RAYS; i++) {
			double d = lm_raycast(a1, poses[k].x, poses[k].y,
					      poses[k].theta + start + i * step, 8.191);

			near += isinf(d) ? isinf(r1[k * RAYS + i])
					 : fabs(d - r1[k * RAYS + i]) < 1e-5;
		}
	/* Bearings rounded differently may graze a corner differently. */
	ck_assert_int_ge(near, 40 * RAYS - 3);
	ck_assert_int_eq(lm_raycast_fans(a1, poses, 1, 0, start, step, 8, r1), LM_EINVAL);
	ck_assert_int_eq(lm_raycast_fans(a1, poses, 1, 2000, start, step, 8, r1), LM_EINVAL);
	ck_assert_int_eq(lm_raycast_fans(a1, poses, 1, 10, start, step, 0, r1), LM_EINVAL);
	free(r1);
	free(r3);
	free(rp);
	lm_raycaster_free(a1);
	lm_raycaster_free(a3);
	lm_raycaster_free(p1);
	lm_world_free(w);
}
END_TEST

static Suite *raycast_suite(void)
{
	Suite *s = suite_create("raycast");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_walls_at_known_distances);
	tcase_add_test(tc, test_leaving_and_unknown);
	tcase_add_test(tc, test_ray_along_cell_edge);
	tcase_add_test(tc, test_diagonal_walls);
	tcase_add_test(tc, test_origin_transform);
	tcase_add_test(tc, test_brute_force_reference);
	tcase_add_test(tc, test_accelerated_equals_plain);
	tcase_add_test(tc, test_random_maps);
	tcase_add_test(tc, test_fans);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(raycast_suite());
}
