/* Automatic mapping (LasmapAutomap) without a display: live scans of two
 * laps of a room with biased odometry go to the incremental mapper, its
 * keyframes into the session's map at the mapper's poses, moved when
 * loops close; Stop applies the pending closings; Delete map starts it
 * afresh; a robot standing still adds nothing. The session's side of
 * it (moving scans, the map's epoch) is check_session's. */
#include "config.h"

#include <math.h>

#include <lasmap.h>

#include "lasmap-automap.h"
#include "lasmap-session.h"
#include "scene.h"
#include "test-util.h"

/* Two laps of an ellipse in the room's free middle, facing along it, in
 * steps of some 8 cm (the live feed is faster than the mapper's). */
enum { LAP = 80, N = 2 * LAP };

static lm_pose true_pose(size_t i)
{
	double a = 2.0 * M_PI * (double)i / LAP;
	lm_pose p = { 3.2 + 1.3 * cos(a), 2.2 + 0.8 * sin(a), 0.0 };

	p.theta = lm_angle_wrap(atan2(0.8 * cos(a), -1.3 * sin(a)));
	return p;
}

/* Odometry that runs 5 % long and turns 1° a step to the left. */
static lm_pose wheels(const lm_pose *o, size_t i)
{
	lm_pose a = true_pose(i - 1), t = true_pose(i);
	lm_pose z = lm_pose_between(&a, &t);

	z.x = 1.05 * z.x + tu_gauss(0.005);
	z.y += tu_gauss(0.005);
	z.theta += LM_DEG2RAD(1.0) + tu_gauss(LM_DEG2RAD(0.2));
	return lm_pose_compose(o, &z);
}

/* Until the scan (or Stop's closing) in flight is mapped. */
static void settle(LasmapAutomap *am)
{
	while (lasmap_automap_busy(am))
		g_main_context_iteration(NULL, TRUE);
}

typedef struct {
	tu_scene scene;
	lm_pose odom;
	size_t i;
	guint moves; /* "changed" with the map's scans moved, none added */
	guint last_count;
} drive;

static void on_changed(LasmapSession *s, guint what, gpointer data)
{
	drive *d = data;
	guint n = (guint)lm_map_count(lasmap_session_map(s));

	if ((what & LASMAP_SESSION_MAP) && n == d->last_count && n > 0)
		d->moves++;
	d->last_count = n;
}

/* The worst error of the map's poses, each against the truth of the
 * drive step it was taken at (the map's frame is the first scan's). */
static double worst_error(LasmapSession *s, const size_t *step, guint n)
{
	const lm_map *m = lasmap_session_map(s);
	lm_pose t0 = true_pose(step[0]);
	double worst = 0.0;
	guint k;

	for (k = 0; k < n; k++) {
		lm_pose t = true_pose(step[k]), want = lm_pose_between(&t0, &t);
		lm_pose got = lm_map_pose(m, k);

		worst = fmax(worst, hypot(got.x - want.x, got.y - want.y));
	}
	return worst;
}

/* The drive step each map scan was taken at: its timestamp (stamped()). */
static guint steps_of(LasmapSession *s, size_t *step, guint max)
{
	const lm_map *m = lasmap_session_map(s);
	guint n = (guint)lm_map_count(m), k;

	ck_assert_uint_le(n, max);
	for (k = 0; k < n; k++)
		step[k] = (size_t)lm_scan_timestamp(lm_map_scan(m, k));
	return n;
}

static lm_scan *stamped(const tu_scene *scene, size_t i)
{
	lm_pose t = true_pose(i);
	lm_scan *s = tu_scene_scan(scene, &t, 181, 180.0, 30.0, 0.01);

	ck_assert_ptr_nonnull(s);
	lm_scan_set_timestamp(s, (double)i);
	return s;
}

/* Steps up to @to of the drive fed live, each scan stamped by its step
 * and waited for. */
static void feed_stamped(drive *d, LasmapAutomap *am, size_t to)
{
	for (; d->i < to; d->i++) {
		lm_scan *s = stamped(&d->scene, d->i);

		if (d->i > 0)
			d->odom = wheels(&d->odom, d->i);
		lasmap_automap_feed(am, s, &d->odom);
		settle(am);
		lm_scan_free(s);
	}
}

START_TEST(automap_two_laps_close_loops)
{
	LasmapSession *s = lasmap_session_new();
	LasmapAutomap *am = lasmap_automap_new(s);
	drive d = { .odom = { 10.0, -4.0, 1.0 } };
	size_t step[N];
	guint n, moves_driving;
	double during, after;

	tu_seed(21);
	tu_scene_room(&d.scene);
	g_signal_connect(s, "changed", G_CALLBACK(on_changed), &d);
	lasmap_automap_set_active(am, TRUE);
	feed_stamped(&d, am, N);
	n = steps_of(s, step, N);
	/* A keyframe every 0.5 m of some 13 m (or 20° of the turns). */
	ck_assert_uint_ge(n, 20);
	ck_assert_uint_eq(n, lasmap_automap_added(am));
	ck_assert_uint_eq(step[0], 0);
	moves_driving = d.moves;
	during = worst_error(s, step, n);
	/* Stop: the closings still pending are applied, the keyframes moved. */
	lasmap_automap_set_active(am, FALSE);
	settle(am);
	after = worst_error(s, step, n);
	ck_assert_uint_ge(lasmap_automap_loops(am), 1);
	ck_assert_uint_ge(d.moves, moves_driving + 1);
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), n);
	/* The odometry alone is off by metres after two laps (1° a step);
	 * the closings at Stop bring the keyframes nearer the truth. */
	ck_assert_msg(after < 0.05 && after < during,
		      "worst map pose error %.3f m after Stop (%.3f m before)", after, during);
	/* The reference photoscan followed the last keyframe. */
	{
		lm_pose r = lasmap_session_photoscan_pose(s, 0), last;

		ck_assert(lasmap_session_robot_pose(s, &last));
		ck_assert_double_eq_tol(r.x, last.x, 1e-12);
		ck_assert_double_eq_tol(r.theta, last.theta, 1e-12);
	}
	g_object_unref(am);
	g_object_unref(s);
}
END_TEST

START_TEST(automap_standing_still_adds_nothing)
{
	LasmapSession *s = lasmap_session_new();
	LasmapAutomap *am = lasmap_automap_new(s);
	tu_scene scene;
	lm_pose o = { 1, 2, 0.3 };
	lm_scan *sc;
	int k;

	tu_scene_room(&scene);
	sc = stamped(&scene, 0);
	lasmap_automap_set_active(am, TRUE);
	for (k = 0; k < 20; k++) {
		lasmap_automap_feed(am, sc, &o);
		settle(am);
	}
	/* The first scan only, at the origin. */
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 1);
	ck_assert_uint_eq(lasmap_automap_added(am), 1);
	ck_assert_uint_eq(lasmap_automap_refused(am), 0);
	/* Not active: nothing at all. */
	lasmap_automap_set_active(am, FALSE);
	settle(am);
	lasmap_session_clear(s);
	lasmap_automap_feed(am, sc, &o);
	ck_assert(!lasmap_automap_busy(am));
	ck_assert_uint_eq(lm_map_count(lasmap_session_map(s)), 0);
	lm_scan_free(sc);
	g_object_unref(am);
	g_object_unref(s);
}
END_TEST

START_TEST(automap_delete_map_starts_afresh)
{
	LasmapSession *s = lasmap_session_new();
	LasmapAutomap *am = lasmap_automap_new(s);
	drive d = { .odom = { 0.0, 0.0, 0.0 } };
	size_t step[N];
	guint n;

	tu_seed(5);
	tu_scene_room(&d.scene);
	lasmap_automap_set_active(am, TRUE);
	feed_stamped(&d, am, LAP / 2);
	ck_assert_uint_ge(lm_map_count(lasmap_session_map(s)), 4);
	/* Delete map while driving: the next scan is the new origin, the
	 * keyframes before are no longer the automap's to move. */
	lasmap_session_clear(s);
	feed_stamped(&d, am, LAP);
	n = steps_of(s, step, N);
	ck_assert_uint_ge(n, 4);
	ck_assert_uint_ge(step[0], LAP / 2);
	{
		lm_pose p0 = lm_map_pose(lasmap_session_map(s), 0);

		ck_assert_double_eq_tol(p0.x, 0.0, 1e-12);
		ck_assert_double_eq_tol(p0.theta, 0.0, 1e-12);
	}
	ck_assert_double_lt(worst_error(s, step, n), 0.05);
	g_object_unref(am);
	g_object_unref(s);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("automap");
	TCase *t = tcase_create("core");

	tcase_set_timeout(t, 120);
	tcase_add_test(t, automap_two_laps_close_loops);
	tcase_add_test(t, automap_standing_still_adds_nothing);
	tcase_add_test(t, automap_delete_map_starts_afresh);
	suite_add_tcase(s, t);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
