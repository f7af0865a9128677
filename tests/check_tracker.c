/* The tracker (lasmap/tracker.h): global localization over a simulated
 * drive in the office demo world, an honest "ambiguous" in a world that
 * looks the same turned half round, recovery from a kidnapping, and its
 * arguments. */
#include "config.h"

#include <check.h>
#include <math.h>
#include <stdlib.h>
#include <stdio.h>
#include <string.h>

#include <lasmap.h>
#include <lasmap/tracker.h>

#include "pca-sim.h"
#include "test-util.h"

#define TOL_M 0.5
#define TOL_DEG 10.0

typedef struct env {
	lm_world *world;
	lm_raycaster *rc;
	lm_pca *pca;
	lm_lms_model m;
} env;

static lm_lms_model model181(void)
{
	lm_lms_model m = LM_LMS_MODEL_INIT;

	m.beams = 181;
	m.units = LM_LMS_CM;
	m.noise_m = 0.01;
	return m;
}

/* The world and the PCA of a grid simulated in it. */
static void env_open(env *e, lm_world *w, double step_m, double heading_deg)
{
	lm_pca_options o = LM_PCA_OPTIONS_INIT;
	lm_scanset_info g;
	lm_pose *poses;
	float *r;
	size_t n;

	memset(e, 0, sizeof(*e));
	e->world = w;
	e->m = model181();
	ck_assert_int_eq(lm_raycaster_new(&e->rc, w, NULL), 0);
	n = tu_grid_poses(w, step_m, heading_deg, 0.3, &poses);
	ck_assert_uint_gt(n, 100);
	ck_assert_int_eq(lm_lms_model_geometry(&g, &e->m), 0);
	r = malloc(n * g.rays * sizeof(*r));
	ck_assert(r != NULL);
	ck_assert_int_eq(lm_lms_simulate(&e->m, e->rc, poses, n, 1000000, r), 0);
	ck_assert_int_eq(lm_pca_build_rows(&e->pca, r, poses, n, &g, &o), 0);
	free(r);
	free(poses);
}

static void env_close(env *e)
{
	lm_pca_free(e->pca);
	lm_raycaster_free(e->rc);
	lm_world_free(e->world);
}

static lm_world *office(void)
{
	lm_world *w = NULL;

	ck_assert_int_eq(lm_world_load(&w, TOP_SRCDIR "/data/office.yaml", NULL), 0);
	return w;
}

/* A drive: the robot goes ahead 0.4 m a step while the way is clear and
 * turns 30 degrees a step (one way, chosen at random) while it is not.
 * truth[i] is the pose of scan i; the odometry step into scan i is the
 * true one scaled by 1.02, drifting 0.5 degree and noisy. */
typedef struct drive {
	size_t n;
	lm_pose truth[200];
	lm_pose step[200];
} drive;

static lm_pose odometry(const lm_pose *a, const lm_pose *b)
{
	lm_pose s = lm_pose_between(a, b);

	s.x = 1.02 * s.x + tu_gauss(0.02);
	s.y = 1.02 * s.y + tu_gauss(0.02);
	s.theta += LM_DEG2RAD(0.5 + tu_gauss(1.5));
	return s;
}

static void drive_from(drive *d, const env *e, lm_pose p, size_t steps)
{
	int turning = 0;
	double sign = 1.0;
	size_t i;

	ck_assert_uint_le(d->n + steps, 200);
	for (i = 0; i < steps; i++) {
		lm_pose next = p;

		if (!turning) {
			double ahead = lm_raycast(e->rc, p.x, p.y, p.theta, 20.0);

			next.x += 0.4 * cos(p.theta);
			next.y += 0.4 * sin(p.theta);
			next.theta = lm_angle_wrap(p.theta + LM_DEG2RAD(tu_gauss(5.0)));
			if (ahead < 1.2 || lm_world_clearance(e->world, next.x, next.y, 1.0) < 0.35) {
				turning = 3 + (int)tu_uniform(0.0, 4.0);
				sign = tu_uniform(0.0, 1.0) < 0.5 ? -1.0 : 1.0;
				next = p;
			}
		}
		if (turning) {
			next.theta = lm_angle_wrap(p.theta + sign * LM_DEG2RAD(30.0));
			turning--;
		}
		d->step[d->n] = d->n ? odometry(&d->truth[d->n - 1], &next) : (lm_pose){ 0, 0, 0 };
		d->truth[d->n++] = next;
		p = next;
	}
}

static int right(const lm_pose *a, const lm_pose *b)
{
	return hypot(a->x - b->x, a->y - b->y) <= TOL_M &&
	       fabs(LM_RAD2DEG(lm_angle_wrap(a->theta - b->theta))) <= TOL_DEG;
}

/* Run the tracker over the drive; est[i] the answer for scan i. */
static void track(const env *e, const drive *d, lm_tracker_estimate *est)
{
	lm_tracker *t = NULL;
	size_t i;

	ck_assert_msg(lm_tracker_new(&t, e->pca, e->world, NULL) == 0, "%s", lm_error_detail());
	for (i = 0; i < d->n; i++) {
		lm_scan *s = NULL;

		ck_assert_int_eq(lm_lms_simulate_scan(&s, &e->m, e->rc, &d->truth[i], i), 0);
		ck_assert_msg(lm_tracker_add(t, &est[i], s, i ? &d->step[i] : NULL) == 0, "%s",
			      lm_error_detail());
		lm_scan_free(s);
	}
	lm_tracker_free(t);
}

START_TEST(converges_in_the_office)
{
	lm_tracker_estimate est[200];
	size_t i, first = 0, good = 0, after = 0, run;
	drive d = { 0 };
	env e;

	env_open(&e, office(), 0.5, 5.0);
	for (run = 0; run < 3; run++) {
		tu_seed(11 + run);
		d.n = 0;
		drive_from(&d, &e, tu_free_pose(e.world, 0.5), 60);
		track(&e, &d, est);
		for (i = 0; i < d.n && est[i].state != LM_TRACKER_LOCALIZED; i++)
			;
		ck_assert_msg(i < 10, "drive %zu: not localized within 10 scans (%zu)", run, i);
		first = i;
		for (i = first; i < d.n; i++) {
			after++;
			good += right(&est[i].pose, &d.truth[i]);
		}
	}
	ck_assert_msg(good >= 0.97 * (double)after, "%zu of %zu right", good, after);
	env_close(&e);
}
END_TEST

/* A room that looks the same turned half round about its centre: the
 * tracker cannot tell the two places apart and must say so. */
START_TEST(says_ambiguous_when_the_world_is_symmetric)
{
	lm_tracker_estimate est[200];
	lm_world *w = NULL;
	lm_pose origin = { 0.0, 0.0, 0.0 };
	size_t i, ambiguous = 0, wrong_localized = 0;
	long x, y;
	drive d = { 0 };
	env e;

	ck_assert_int_eq(lm_world_new(&w, 160, 80, 0.05, &origin), 0);
	for (x = 0; x < 160; x++)
		for (y = 0; y < 80; y++)
			if (x < 2 || y < 2 || x >= 158 || y >= 78 ||
			    /* two pillars, each the other's twin */
			    (x >= 30 && x < 36 && y >= 20 && y < 26) ||
			    (x >= 124 && x < 130 && y >= 54 && y < 60))
				lm_world_set_cell(w, x, y, LM_CELL_OCCUPIED);
	env_open(&e, w, 0.5, 10.0);
	tu_seed(5);
	drive_from(&d, &e, (lm_pose){ 2.0, 1.0, 0.3 }, 40);
	track(&e, &d, est);
	for (i = 3; i < d.n; i++) {
		if (getenv("TRACK_DEBUG"))
			fprintf(stderr, "%zu %s %.2f %.2f %.1f share %.3f fit %.2f n %zu | %.2f %.2f %.1f\n", i,
				lm_tracker_state_name(est[i].state), est[i].pose.x, est[i].pose.y,
				LM_RAD2DEG(est[i].pose.theta), est[i].share, est[i].fit, est[i].hypotheses,
				d.truth[i].x, d.truth[i].y, LM_RAD2DEG(d.truth[i].theta));
		ambiguous += est[i].state == LM_TRACKER_AMBIGUOUS;
		wrong_localized += est[i].state == LM_TRACKER_LOCALIZED &&
				   !right(&est[i].pose, &d.truth[i]);
		ck_assert(est[i].share <= 1.0 && est[i].share >= 0.0);
	}
	ck_assert_msg(ambiguous >= 0.8 * (double)(d.n - 3), "ambiguous %zu of %zu", ambiguous,
		      d.n - 3);
	ck_assert_uint_eq(wrong_localized, 0);
	env_close(&e);
}
END_TEST

/* The robot carried elsewhere: the log cut and spliced, the odometry
 * none the wiser. */
START_TEST(recovers_after_a_kidnapping)
{
	lm_tracker_estimate est[200];
	size_t i, cut = 40, recovered = 0, run = 0, tries;
	drive d = { 0 };
	env e;

	env_open(&e, office(), 0.5, 5.0);
	for (tries = 0; tries < 3; tries++) {
		lm_pose a, b;

		tu_seed(21 + tries);
		d.n = 0;
		a = tu_free_pose(e.world, 0.5);
		do
			b = tu_free_pose(e.world, 0.5);
		while (hypot(a.x - b.x, a.y - b.y) < 5.0);
		drive_from(&d, &e, a, cut);
		drive_from(&d, &e, b, 50);
		/* The splice: the odometry saw a small step, not the carry. */
		d.step[cut] = odometry(&d.truth[cut - 1], &d.truth[cut - 1]);
		track(&e, &d, est);
		ck_assert_msg(est[cut - 1].state == LM_TRACKER_LOCALIZED &&
			      right(&est[cut - 1].pose, &d.truth[cut - 1]),
			      "try %zu: not localized before the splice", tries);
		for (i = cut, run = 0; i < d.n && run < 5; i++)
			run = est[i].state == LM_TRACKER_LOCALIZED && right(&est[i].pose, &d.truth[i])
			      ? run + 1 : 0;
		ck_assert_msg(run == 5 && i - 5 - cut <= 20,
			      "try %zu: not recovered within 20 scans of the splice (%zu)", tries,
			      i - 5 - cut);
		recovered++;
	}
	ck_assert_uint_eq(recovered, 3);
	env_close(&e);
}
END_TEST

START_TEST(refuses_bad_arguments)
{
	lm_tracker_options o = LM_TRACKER_OPTIONS_INIT;
	lm_tracker_estimate est;
	lm_tracker *t = NULL;
	lm_pose bad = { NAN, 0.0, 0.0 };
	float r[181];
	size_t i;
	env e;

	env_open(&e, office(), 1.0, 30.0);
	ck_assert_int_eq(lm_tracker_new(&t, NULL, e.world, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, NULL, NULL), LM_EINVAL);
	o.version = 99;
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, &o), LM_EINVAL);
	o.version = LM_TRACKER_OPTIONS_VERSION;
	o.keep_seeds = o.seeds + 1;
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, &o), LM_EINVAL);
	o.keep_seeds = 1;
	o.sigma_m = 0.0;
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, &o), LM_EINVAL);
	o.sigma_m = 0.1;
	o.localized_share = 1.5;
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, &o), LM_EINVAL);
	ck_assert_ptr_null(t);
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, NULL), 0);
	for (i = 0; i < 181; i++)
		r[i] = 3.0f;
	ck_assert_int_eq(lm_tracker_add_ranges(t, &est, r, &bad), LM_EINVAL);
	ck_assert_int_eq(lm_tracker_add_ranges(t, NULL, r, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_tracker_add_ranges(t, &est, NULL, NULL), LM_EINVAL);
	/* Every ray without echo: nothing to go by, but no failure. */
	for (i = 0; i < 181; i++)
		r[i] = INFINITY;
	ck_assert_int_eq(lm_tracker_add_ranges(t, &est, r, NULL), 0);
	ck_assert_int_ne(est.state, LM_TRACKER_LOCALIZED);
	lm_tracker_reset(t);
	lm_tracker_free(t);
	lm_tracker_free(NULL);
	ck_assert_str_eq(lm_tracker_state_name(LM_TRACKER_LOST), "lost");
	ck_assert_str_eq(lm_tracker_state_name(LM_TRACKER_AMBIGUOUS), "ambiguous");
	ck_assert_str_eq(lm_tracker_state_name(LM_TRACKER_LOCALIZED), "localized");
	env_close(&e);
}
END_TEST

START_TEST(refuses_a_scan_of_another_geometry)
{
	lm_tracker_estimate est;
	lm_tracker *t = NULL;
	lm_lms_model m = LM_LMS_MODEL_INIT; /* 361 beams */
	lm_pose p = { 5.0, 3.0, 0.0 };
	lm_scan *s = NULL;
	env e;

	env_open(&e, office(), 1.0, 30.0);
	ck_assert_int_eq(lm_tracker_new(&t, e.pca, e.world, NULL), 0);
	ck_assert_int_eq(lm_lms_simulate_scan(&s, &m, e.rc, &p, 0), 0);
	ck_assert_int_eq(lm_tracker_add(t, &est, s, NULL), LM_EMISMATCH);
	lm_scan_free(s);
	lm_tracker_free(t);
	env_close(&e);
}
END_TEST

int main(void)
{
	Suite *s = suite_create("tracker");
	TCase *tc = tcase_create("core");
	SRunner *sr;
	int failed;

	tcase_set_timeout(tc, 300);
	tcase_add_test(tc, converges_in_the_office);
	tcase_add_test(tc, says_ambiguous_when_the_world_is_symmetric);
	tcase_add_test(tc, recovers_after_a_kidnapping);
	tcase_add_test(tc, refuses_bad_arguments);
	tcase_add_test(tc, refuses_a_scan_of_another_geometry);
	suite_add_tcase(s, tc);
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	return failed ? EXIT_FAILURE : EXIT_SUCCESS;
}
