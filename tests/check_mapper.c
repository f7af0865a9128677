/* The incremental mapper: a drive of two laps of a room with biased
 * odometry, with and without odometry, loop closing as it goes, the
 * progress callback, errors. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include <lasmap.h>

#include "scene.h"
#include "test-util.h"

enum { LAP = 40, N = 2 * LAP };

/* Two laps of an ellipse in the room's free middle, facing along it. */
static lm_pose true_pose(size_t i)
{
	double a = 2.0 * M_PI * (double)i / LAP;
	lm_pose p = { 3.2 + 1.3 * cos(a), 2.2 + 0.8 * sin(a), 0.0 };

	p.theta = lm_angle_wrap(atan2(0.8 * cos(a), -1.3 * sin(a)));
	return p;
}

typedef struct drive {
	tu_scene scene;
	lm_scan *scan[N];
	lm_pose odom[N];
} drive;

static void make_drive(drive *d)
{
	lm_pose o = { 10.0, -4.0, 1.0 }; /* any frame */
	size_t i;

	tu_seed(13);
	tu_scene_room(&d->scene);
	for (i = 0; i < N; i++) {
		lm_pose t = true_pose(i);

		ck_assert(tu_scene_is_free(&d->scene, t.x, t.y, 0.2));
		d->scan[i] = tu_scene_scan(&d->scene, &t, 181, 180.0, 30.0, 0.01);
		ck_assert_ptr_nonnull(d->scan[i]);
		if (i > 0) {
			lm_pose a = true_pose(i - 1), z = lm_pose_between(&a, &t);

			/* Biased, noisy wheels: 5 % long, 2° a step to the left. */
			z.x = 1.05 * z.x + tu_gauss(0.01);
			z.y += tu_gauss(0.01);
			z.theta += LM_DEG2RAD(2.0) + tu_gauss(LM_DEG2RAD(0.5));
			o = lm_pose_compose(&o, &z);
		}
		d->odom[i] = o;
	}
}

static void free_drive(drive *d)
{
	size_t i;

	for (i = 0; i < N; i++)
		lm_scan_free(d->scan[i]);
}

/* The worst error of the mapped relative motions i → i + gap. */
static void worst(const lm_mapper *m, size_t gap, double *et, double *er)
{
	size_t i;

	*et = *er = 0.0;
	for (i = 0; i + gap < N; i++) {
		lm_pose a, b, ta = true_pose(i), tb = true_pose(i + gap);
		lm_pose zm, zt;

		ck_assert_int_eq(lm_mapper_pose(&a, m, i), 0);
		ck_assert_int_eq(lm_mapper_pose(&b, m, i + gap), 0);
		zm = lm_pose_between(&a, &b);
		zt = lm_pose_between(&ta, &tb);
		*et = fmax(*et, hypot(zm.x - zt.x, zm.y - zt.y));
		*er = fmax(*er, fabs(lm_angle_wrap(zm.theta - zt.theta)));
	}
}

typedef struct counts {
	size_t steps, loops, last_scans;
} counts;

static void on_progress(lm_mapper_stage stage, const lm_mapper_stats *st, void *payload)
{
	counts *c = payload;

	if (stage == LM_MAPPER_STAGE_STEP) {
		c->steps++;
		ck_assert_uint_eq(st->scans, c->last_scans + 1);
		c->last_scans = st->scans;
	} else {
		c->loops++;
	}
}

START_TEST(test_drive_with_odometry)
{
	static drive d;
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	lm_mapper_stats st;
	lm_stamped_pose traj[N];
	counts c = { 0, 0, 0 };
	double et, er;
	size_t i;

	make_drive(&d);
	o.progress = on_progress;
	o.payload = &c;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < N; i++)
		ck_assert_int_eq(lm_mapper_add(m, d.scan[i], &d.odom[i]), 0);
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_uint_eq(lm_mapper_size(m), N);
	lm_mapper_get_stats(&st, m);
	ck_assert_uint_eq(st.scans, N);
	ck_assert_uint_eq(st.aligned + st.rejected + st.failed, N - 1);
	ck_assert_uint_eq(st.failed, 0);
	ck_assert_uint_ge(st.aligned, N - 3);
	ck_assert_uint_gt(st.loops, 0);
	ck_assert_uint_eq(c.steps, N);
	ck_assert_uint_eq(c.loops, 1);
	worst(m, 1, &et, &er);
	ck_assert_double_lt(et, 0.03);
	ck_assert_double_lt(er, LM_DEG2RAD(1.0));
	/* A lap apart: the odometry is off by metres, the map by centimetres. */
	worst(m, LAP, &et, &er);
	ck_assert_double_lt(et, 0.08);
	ck_assert_double_lt(er, LM_DEG2RAD(2.0));
	ck_assert_int_eq(lm_mapper_trajectory(traj, N, m), 0);
	ck_assert_double_eq(traj[0].pose.x, 0.0);
	ck_assert_double_eq(traj[5].t, lm_scan_timestamp(d.scan[5]));
	ck_assert_uint_eq(lm_map_count(lm_mapper_map(m)), N);
	{
		lm_pose p = lm_map_pose(lm_mapper_map(m), N - 1);

		ck_assert_double_eq(p.x, traj[N - 1].pose.x);
		ck_assert_double_eq(p.theta, traj[N - 1].pose.theta);
	}
	lm_mapper_free(m);
	free_drive(&d);
}
END_TEST

START_TEST(test_drive_without_odometry_loops_as_it_goes)
{
	static drive d;
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	lm_mapper_stats st;
	counts c = { 0, 0, 0 };
	double et, er;
	size_t i;

	make_drive(&d);
	o.loop_every = 20;
	o.progress = on_progress;
	o.payload = &c;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < N; i++)
		ck_assert_int_eq(lm_mapper_add(m, d.scan[i], NULL), 0);
	/* Loops were closed along the way, before any finish. */
	ck_assert_uint_eq(c.loops, N / 20);
	lm_mapper_get_stats(&st, m);
	ck_assert_uint_gt(st.loops, 0);
	ck_assert_uint_eq(st.failed, 0);
	worst(m, 1, &et, &er);
	ck_assert_double_lt(et, 0.03);
	ck_assert_double_lt(er, LM_DEG2RAD(1.0));
	lm_mapper_free(m);
	free_drive(&d);
}
END_TEST

START_TEST(test_errors)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m = NULL;
	lm_pose p, bad = { NAN, 0.0, 0.0 };
	lm_stamped_pose t[1];
	tu_scene room;
	lm_pose at = { 3.0, 2.0, 0.0 };
	lm_scan *s;

	ck_assert_int_eq(lm_mapper_new(NULL, NULL), LM_EINVAL);
	o.version = 99;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.version = LM_MAPPER_OPTIONS_VERSION;
	o.window = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.window = 10;
	o.loop_radius_m = -1.0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.loop_radius_m = 3.0;
	o.align.k = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	ck_assert_ptr_null(m);
	ck_assert_int_eq(lm_mapper_new(&m, NULL), 0);
	tu_scene_room(&room);
	s = tu_scene_scan(&room, &at, 181, 180.0, 30.0, 0.0);
	ck_assert_int_eq(lm_mapper_add(m, NULL, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_add(m, s, &bad), LM_EINVAL);
	ck_assert_uint_eq(lm_mapper_size(m), 0);
	ck_assert_int_eq(lm_mapper_pose(&p, m, 0), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_int_eq(lm_mapper_add(m, s, NULL), 0);
	ck_assert_int_eq(lm_mapper_pose(&p, m, 0), 0);
	ck_assert_double_eq(p.x, 0.0);
	ck_assert_int_eq(lm_mapper_trajectory(t, 0, m), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_trajectory(t, 1, m), 0);
	lm_scan_free(s);
	lm_mapper_free(m);
	lm_mapper_free(NULL);
}
END_TEST

static Suite *mapper_suite(void)
{
	Suite *s = suite_create("mapper");
	TCase *tc = tcase_create("core");

	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, test_drive_with_odometry);
	tcase_add_test(tc, test_drive_without_odometry_loops_as_it_goes);
	tcase_add_test(tc, test_errors);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(mapper_suite());
}
