/* The incremental mapper: a drive of two laps of a room with biased
 * odometry, with and without odometry, loop closing as it goes, the same
 * trajectory with and without the loop worker thread, the grid over the
 * poses against a brute-force search, the progress callback, errors;
 * without odometry, a corridor drive with looks aside and outdoor steps
 * that nothing aligns. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>

#include "align-private.h"
#include "lazy-lib.h" /* internal: is CHOLMOD in the process */
#include "mapper-private.h"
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

/* Odometry o moved by the true step a → t through biased, noisy wheels:
 * 5 % long, 2° a step to the left (scale times that), noise to match. */
static lm_pose wheels(const lm_pose *o, lm_pose a, lm_pose t, double scale)
{
	lm_pose z = lm_pose_between(&a, &t);

	z.x = 1.05 * z.x + tu_gauss(0.01 * scale);
	z.y += tu_gauss(0.01 * scale);
	z.theta += LM_DEG2RAD(2.0 * scale) + tu_gauss(LM_DEG2RAD(0.5 * scale));
	return lm_pose_compose(o, &z);
}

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
		if (i > 0)
			o = wheels(&o, true_pose(i - 1), t, 1.0);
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
	ck_assert_uint_ge(c.loops, 1);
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
	/* Loops were closed along the way, before any finish, at most once
	 * every 20 scans. */
	ck_assert_uint_ge(c.loops, 1);
	ck_assert_uint_le(c.loops, N / 20);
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

/* Dense scans (four times as many a lap, a quarter of the bias a step):
 * loops are searched from keyframes only, far fewer than the scans, and
 * still close the loop around the room. */
enum { DLAP = 4 * LAP, DN = 2 * DLAP };

/* The same ellipse as true_pose(), DLAP scans a lap. */
static lm_pose dense_pose(size_t i)
{
	double a = 2.0 * M_PI * (double)i / DLAP;
	lm_pose p = { 3.2 + 1.3 * cos(a), 2.2 + 0.8 * sin(a), 0.0 };

	p.theta = lm_angle_wrap(atan2(0.8 * cos(a), -1.3 * sin(a)));
	return p;
}

/* Maps the dense drive with o (the mapper keeps copies of the scans);
 * the worst errors a lap apart. */
/* The dense drive's scans into a new mapper with o, not finished. */
static lm_mapper *dense_drive(const lm_mapper_options *o)
{
	tu_scene scene;
	lm_mapper *m;
	lm_pose odo = { 10.0, -4.0, 1.0 };
	size_t i;

	tu_seed(17);
	tu_scene_room(&scene);
	ck_assert_int_eq(lm_mapper_new(&m, o), 0);
	for (i = 0; i < DN; i++) {
		lm_pose t = dense_pose(i);
		lm_scan *scan = tu_scene_scan(&scene, &t, 181, 180.0, 30.0, 0.01);

		ck_assert_ptr_nonnull(scan);
		if (i > 0)
			odo = wheels(&odo, dense_pose(i - 1), t, 0.25);
		ck_assert_int_eq(lm_mapper_add(m, scan, &odo), 0);
		lm_scan_free(scan);
	}
	return m;
}

static lm_mapper *dense_run(const lm_mapper_options *o, double *et, double *er)
{
	lm_mapper *m = dense_drive(o);
	lm_mapper_stats st;
	lm_pose a, b, zt, zm;
	size_t i;

	ck_assert_int_eq(lm_mapper_finish(m), 0);
	lm_mapper_get_stats(&st, m);
	ck_assert_uint_eq(st.failed, 0);
	ck_assert_uint_gt(st.loops, 0);
	*et = *er = 0.0;
	for (i = 0; i + DLAP < DN; i++) {
		lm_pose ta = dense_pose(i), tb = dense_pose(i + DLAP);

		ck_assert_int_eq(lm_mapper_pose(&a, m, i), 0);
		ck_assert_int_eq(lm_mapper_pose(&b, m, i + DLAP), 0);
		zm = lm_pose_between(&a, &b);
		zt = lm_pose_between(&ta, &tb);
		*et = fmax(*et, hypot(zm.x - zt.x, zm.y - zt.y));
		*er = fmax(*er, fabs(lm_angle_wrap(zm.theta - zt.theta)));
	}
	return m;
}

START_TEST(test_dense_drive_keyframes)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	double et, er;

	m = dense_run(&o, &et, &er);
	/* A keyframe a 0.9 m or 20° of travel: some 0.045 m and 2.25° a
	 * scan here, so about one scan in nine searches (every fourth
	 * without keyframes, while loops come). */
	ck_assert_uint_gt(m->searches, 0);
	ck_assert_uint_le(m->searches, DN / 6);
	/* A lap apart: the odometry is off by metres, the map by centimetres. */
	ck_assert_double_lt(et, 0.08);
	ck_assert_double_lt(er, LM_DEG2RAD(2.0));
	lm_mapper_free(m);
}
END_TEST

/* Solves far apart: between them, the loop searches of the second lap
 * predict from the newest strong loop edge into the solved first lap,
 * not from the chain's drifting poses, and close the loop as well. */
START_TEST(test_rare_solves_predict_from_the_map)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	double et, er;

	o.loop_every = DLAP / 2;
	m = dense_run(&o, &et, &er);
	ck_assert_uint_gt(m->refixes, 0);
	ck_assert_uint_le(m->wide_searches, m->searches / 4);
	ck_assert_double_lt(et, 0.08);
	ck_assert_double_lt(er, LM_DEG2RAD(2.0));
	lm_mapper_free(m);
}
END_TEST

/* a and b within a nanometre (and nanoradian). */
static void near_pose(const lm_pose *a, const lm_pose *b)
{
	ck_assert_double_eq_tol(a->x, b->x, 1e-9);
	ck_assert_double_eq_tol(a->y, b->y, 1e-9);
	ck_assert_double_eq_tol(lm_angle_wrap(a->theta - b->theta), 0.0, 1e-9);
}

/* The fix from a loop edge carries the chain rigidly: the edge's scan
 * lands where the edge puts it, a later scan keeps its motion from it,
 * and the drift starts again at the edge's scan. */
START_TEST(test_fix_carries_the_chain)
{
	drive d;
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	lm_pose off = { 0.4, -0.25, LM_DEG2RAD(7.0) }, g, p, want, z;
	size_t i, k = LAP / 2, later = LAP - 3;
	double before;

	make_drive(&d);
	o.loop_every = 1000; /* no solve in the way */
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < LAP; i++)
		ck_assert_int_eq(lm_mapper_add(m, d.scan[i], &d.odom[i]), 0);
	p = lm__loop_predicted(m, later);
	ck_assert_double_eq(p.x, m->traj[later].pose.x);
	before = m->cov[later][0];
	g = lm_pose_compose(&m->traj[k].pose, &off);
	lm__loop_refix(m, k, &g);
	p = lm__loop_predicted(m, k);
	near_pose(&p, &g);
	z = lm_pose_between(&m->traj[k].pose, &m->traj[later].pose);
	want = lm_pose_compose(&g, &z);
	p = lm__loop_predicted(m, later);
	near_pose(&p, &want);
	for (i = 0; i < 9; i++)
		ck_assert_double_eq(m->cov[k][i], 0.0);
	ck_assert_double_gt(m->cov[later][0], 0.0);
	ck_assert_double_lt(m->cov[later][0], before);
	lm_mapper_free(m);
	free_drive(&d);
}
END_TEST

/* A fix made while a partial solve is in flight, into the nodes that
 * solve holds, of a scan it moves rigidly, outlasts the solve's answer:
 * the fix's scan stays where the fix put it, the drift counts from it.
 * The dense drive with solves far apart; whenever a partial solve is in
 * flight without a fix, one is made (the newest scan 0.3 m and 4° off,
 * by an edge into node 0), and each answer with a fix in flight checked
 * (unless the same call made a newer fix). */
START_TEST(test_fix_kept_across_partial_solves)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	tu_scene scene;
	lm_mapper *m;
	lm_pose odo = { 10.0, -4.0, 1.0 }, off = { 0.3, 0.0, LM_DEG2RAD(4.0) };
	size_t i, checked = 0;

	o.loop_every = 16;
	tu_seed(17);
	tu_scene_room(&scene);
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < DN; i++) {
		lm_pose t = dense_pose(i), g = { 0.0, 0.0, 0.0 };
		lm_scan *scan = tu_scene_scan(&scene, &t, 181, 180.0, 30.0, 0.01);
		size_t solves = m->solves, fix_i = m->fix_i, carried = m->carried;
		int can = m->pending && m->fixed && m->pending_fixed > 1 &&
			  m->fix_j < m->pending_fixed && m->fix_i > m->pending_at;

		ck_assert_ptr_nonnull(scan);
		if (can)
			g = lm__loop_predicted(m, m->fix_i);
		if (i > 0)
			odo = wheels(&odo, dense_pose(i - 1), t, 0.25);
		ck_assert_int_eq(lm_mapper_add(m, scan, &odo), 0);
		lm_scan_free(scan);
		if (m->solves != solves && can && m->fix_i == fix_i) {
			lm_pose p = lm__loop_predicted(m, fix_i);
			size_t k;

			ck_assert_uint_eq(m->carried, carried + 1);
			ck_assert(m->fixed);
			near_pose(&p, &g);
			for (k = 0; k < 9; k++)
				ck_assert_double_eq(m->cov[fix_i][k], 0.0);
			ck_assert_double_gt(m->cov[i][0], 0.0);
			checked++;
		}
		if (m->pending && m->pending_fixed > 1 && !m->fixed && i > m->pending_at) {
			g = lm_pose_compose(&m->traj[i].pose, &off);
			lm__loop_refix(m, i, &g);
			m->fix_j = 0;
		}
	}
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_uint_ge(checked, 2);
	lm_mapper_free(m);
}
END_TEST

/* Each solve's answer, held nodes and moved ones, lands in the
 * trajectory, the map, the loop index and the graph: the dense drive
 * with solves far apart (partial ones among them) on the calling
 * thread, each solve in flight redone on a copy with the mapper's
 * options and compared, pose by pose and bit for bit, once applied.
 * And each solve's copy, the last one's refreshed, solves as a fresh
 * copy of the graph does. */
START_TEST(test_solve_answer_everywhere)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	tu_scene scene;
	lm_mapper *m;
	lm_pose odo = { 10.0, -4.0, 1.0 };
	size_t i, partial = 0, full = 0, refreshed = 0;

	o.loop_every = 16;
	o.loop_thread = 0;
	tu_seed(17);
	tu_scene_room(&scene);
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < DN; i++) {
		lm_pose t = dense_pose(i);
		lm_scan *scan = tu_scene_scan(&scene, &t, 181, 180.0, 30.0, 0.01);
		size_t solves = m->solves, at = 0, held = 0, k;
		lm_graph *copy = NULL;

		ck_assert_ptr_nonnull(scan);
		if (m->pending) {
			lm_graph_options go = LM_GRAPH_OPTIONS_INIT;

			ck_assert(!m->pending_threaded);
			ck_assert_int_eq(lm__graph_copy(&copy, m->pending), 0);
			go.tolerance = LM__LOOP_SOLVE_TOLERANCE;
			go.cost_tolerance = LM__LOOP_SOLVE_COST_TOLERANCE;
			go.fixed_nodes = held = m->pending_fixed;
			at = m->pending_at;
			ck_assert_int_eq(lm_graph_optimize(copy, NULL, &go), 0);
		}
		if (i > 0)
			odo = wheels(&odo, dense_pose(i - 1), t, 0.25);
		ck_assert_int_eq(lm_mapper_add(m, scan, &odo), 0);
		lm_scan_free(scan);
		if (copy && m->solves != solves) {
			const lm__pindex *ix = &m->index;

			for (k = 0; k <= at; k++) {
				lm_pose want = lm_graph_pose(copy, k), g = lm_graph_pose(m->graph, k);
				lm_pose mp = lm_map_pose(m->map, k);
				const lm__pindex_entry *e =
					&ix->slot[ix->node[k].slot].e[ix->node[k].at];

				ck_assert(m->traj[k].pose.x == want.x && m->traj[k].pose.y == want.y &&
					  m->traj[k].pose.theta == want.theta);
				ck_assert(g.x == want.x && g.y == want.y && g.theta == want.theta);
				ck_assert(mp.x == want.x && mp.y == want.y && mp.theta == want.theta);
				ck_assert(e->x == want.x && e->y == want.y);
			}
			partial += held > 1;
			full += held <= 1;
		}
		lm_graph_free(copy);
		/* A solve started here, from the last one's copy refreshed:
		 * the graph's copy as a fresh one is (the same solve). */
		if (m->pending && m->pending_at == i && m->solves > 0) {
			lm_graph *a, *b;
			lm_graph_options go = LM_GRAPH_OPTIONS_INIT;

			ck_assert_int_eq(lm__graph_copy(&a, m->pending), 0);
			ck_assert_int_eq(lm__graph_copy(&b, m->graph), 0);
			ck_assert_uint_eq(lm_graph_edges(a), lm_graph_edges(b));
			go.fixed_nodes = m->pending_fixed;
			ck_assert_int_eq(lm_graph_optimize(a, NULL, &go), 0);
			ck_assert_int_eq(lm_graph_optimize(b, NULL, &go), 0);
			for (k = 0; k < lm_graph_size(b); k++) {
				lm_pose u = lm_graph_pose(a, k), v = lm_graph_pose(b, k);

				ck_assert(u.x == v.x && u.y == v.y && u.theta == v.theta);
			}
			refreshed++;
			lm_graph_free(a);
			lm_graph_free(b);
		}
	}
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_uint_ge(partial, 2);
	ck_assert_uint_ge(full, 2);
	ck_assert_uint_ge(refreshed, 2);
	lm_mapper_free(m);
}
END_TEST

/* The drift between two scans from cov[] as it is (cov[i] less cov[j]
 * carried to i) against cov[] propagated afresh from zero at j (a fix
 * made at j starts it there); none once j is before cov[]'s start. */
START_TEST(test_drift_between_as_propagated)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m = dense_drive(&o);
	double R[9], scale = 0.0;
	size_t i = m->n - 1, j, k;

	ck_assert_uint_ge(i, m->cov_from + 20);
	j = m->cov_from + (i - m->cov_from) / 2;
	ck_assert_int_eq(lm__loop_drift_between(R, m, j, i), 1);
	ck_assert_int_eq(lm__loop_drift_between(R + 0, m, i, j), 0);
	/* Less than the drift since cov[]'s start, and some. */
	ck_assert_double_le(R[0], m->cov[i][0]);
	ck_assert_double_gt(R[0] + R[4], 0.0);
	lm__loop_refix(m, j, &m->traj[j].pose);
	ck_assert_uint_eq(m->cov_from, j);
	for (k = 0; k < 9; k++)
		scale = fmax(scale, fabs(m->cov[i][k]));
	for (k = 0; k < 9; k++)
		ck_assert_double_eq_tol(R[k], m->cov[i][k], 1e-9 * scale);
	ck_assert_int_eq(lm__loop_drift_between(R, m, j - 1, i), 0);
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	lm_mapper_free(m);
}
END_TEST

/* Progress that takes its time at random, so that the worker thread is
 * now ahead of the chain, now behind it. */
static void dawdle(lm_mapper_stage stage, const lm_mapper_stats *st, void *payload)
{
	struct timespec ts = { 0, 0 };

	(void)stage;
	(void)st;
	(void)payload;
	ts.tv_nsec = (long)tu_uniform(0.0, 3e6);
	nanosleep(&ts, NULL);
}

/* late: the loop edges' information made by apply(), none by the
 * worker; how many into *made_late. no_lend: the loop jobs build their
 * scan's view; the jobs lent the chain's into *lent (NULL: not asked). */
static void map_drive_lent(const drive *d, int thread, int slow, int late, int no_lend,
			   lm_stamped_pose *traj, lm_mapper_stats *st, size_t *made_late,
			   size_t *lent)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	size_t i;

	o.loop_thread = thread;
	o.loop_every = 10;
	if (slow)
		o.progress = dawdle;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	m->infos_late = late;
	m->no_lend = no_lend;
	for (i = 0; i < N; i++)
		ck_assert_int_eq(lm_mapper_add(m, d->scan[i], &d->odom[i]), 0);
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_int_eq(lm_mapper_trajectory(traj, N, m), 0);
	lm_mapper_get_stats(st, m);
	*made_late = m->late_infos;
	if (lent)
		*lent = m->lent;
	lm_mapper_free(m);
}

static void map_drive(const drive *d, int thread, int slow, int late, lm_stamped_pose *traj,
		      lm_mapper_stats *st, size_t *made_late)
{
	map_drive_lent(d, thread, slow, late, 0, traj, st, made_late, NULL);
}

/* The drive mapped with the loop worker, the caller helping it after
 * every add until nothing is queued (help) or never: the pieces done. */
static size_t map_drive_helped(const drive *d, int help, lm_stamped_pose *traj,
			       lm_mapper_stats *st)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	size_t i, helped = 0;

	o.loop_thread = 1;
	o.loop_every = 10;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < N; i++) {
		ck_assert_int_eq(lm_mapper_add(m, d->scan[i], &d->odom[i]), 0);
		while (help && lm_mapper_help(m))
			helped++;
	}
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_int_eq(lm_mapper_help(m), 0); /* nothing left */
	ck_assert_int_eq(lm_mapper_trajectory(traj, N, m), 0);
	lm_mapper_get_stats(st, m);
	lm_mapper_free(m);
	return helped;
}

/* The caller's help with the loop worker's queue (lm_mapper_help())
 * changes nothing but who computes: bit for bit the same trajectory and
 * stats, with pieces of it done; no mapper, or none with loop closing,
 * has none to give. */
START_TEST(test_same_when_the_caller_helps)
{
	static drive d;
	static lm_stamped_pose alone[N], helped[N];
	lm_mapper_stats s0, s1;
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;

	make_drive(&d);
	ck_assert_uint_eq(map_drive_helped(&d, 0, alone, &s0), 0);
	ck_assert_uint_gt(map_drive_helped(&d, 1, helped, &s1), 0);
	ck_assert_uint_gt(s0.loops, 0);
	ck_assert_mem_eq(alone, helped, sizeof(alone));
	ck_assert_mem_eq(&s0, &s1, sizeof(s0));
	ck_assert_int_eq(lm_mapper_help(NULL), 0);
	o.loop_closure = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	ck_assert_int_eq(lm_mapper_add(m, d.scan[0], &d.odom[0]), 0);
	ck_assert_int_eq(lm_mapper_help(m), 0);
	lm_mapper_free(m);
	free_drive(&d);
}
END_TEST

/* Up to the first loop search: the scans added. */
static size_t up_to_a_search(lm_mapper *m, const drive *d)
{
	size_t i;

	for (i = 0; i < N && m->searches == 0; i++) {
		ck_assert(!lm__lazy_present(LM_CHOLMOD_SONAME));
		ck_assert_int_eq(lm_mapper_add(m, d->scan[i], &d->odom[i]), 0);
	}
	return i;
}

/* A mapper that starts looking for loops has its loop worker open
 * CHOLMOD then, before any solve, so that the first solve does not wait
 * for it; one without the worker leaves it to the first solve. */
START_TEST(test_cholmod_opened_ahead)
{
	static drive d;
	const char *f = getenv("CK_FORK");
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	struct timespec ts = { 0, 1000000 };
	lm_mapper *m;
	int waited;

	if (f && strcmp(f, "no") == 0)
		return; /* one process for every test: CHOLMOD may be loaded */
	make_drive(&d);
	o.loop_thread = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	ck_assert_uint_lt(up_to_a_search(m, &d), N);
	ck_assert(!m->pending && m->solves == 0);
	ck_assert(!lm__lazy_present(LM_CHOLMOD_SONAME));
	lm_mapper_free(m);
	o.loop_thread = 1;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	ck_assert_uint_lt(up_to_a_search(m, &d), N);
	ck_assert(!m->pending && m->solves == 0);
	for (waited = 0; waited < 3000 && !lm__lazy_present(LM_CHOLMOD_SONAME); waited++)
		nanosleep(&ts, NULL);
	ck_assert(lm__lazy_present(LM_CHOLMOD_SONAME));
	lm_mapper_free(m);
}
END_TEST

START_TEST(test_same_with_and_without_the_thread)
{
	static drive d;
	static lm_stamped_pose alone[N], beside[N], slow[N], late[N], late_alone[N];
	lm_mapper_stats s0, s1, s2, s3, s4;
	size_t made[5];

	make_drive(&d);
	map_drive(&d, 0, 0, 0, alone, &s0, &made[0]);
	map_drive(&d, 1, 0, 0, beside, &s1, &made[1]);
	map_drive(&d, 1, 1, 0, slow, &s2, &made[2]);
	ck_assert_uint_gt(s0.loops, 0);
	/* Bit for bit: the worker's answers are applied at fixed scans. */
	ck_assert_mem_eq(alone, beside, sizeof(alone));
	ck_assert_mem_eq(alone, slow, sizeof(alone));
	ck_assert_mem_eq(&s0, &s1, sizeof(s0));
	ck_assert_mem_eq(&s0, &s2, sizeof(s0));
	/* The worker makes the information of the tries scoring the job's
	 * least only; should the least fall by the time a try is applied,
	 * apply() makes it: every edge's made that way here, the same map. */
	map_drive(&d, 1, 0, 1, late, &s3, &made[3]);
	map_drive(&d, 0, 0, 1, late_alone, &s4, &made[4]);
	ck_assert_uint_eq(made[0], 0);
	ck_assert_uint_ge(made[3], s0.loops);
	ck_assert_uint_eq(made[3], made[4]);
	ck_assert_mem_eq(alone, late, sizeof(alone));
	ck_assert_mem_eq(alone, late_alone, sizeof(alone));
	ck_assert_mem_eq(&s0, &s3, sizeof(s0));
	free_drive(&d);
}
END_TEST

/* The loop jobs' runs lent the chain's view of their scan (shared
 * across the threads, lm__aligner_share()) answer as those that build
 * it: bit for bit the same map, with the worker or without, ahead or
 * behind, and with the information made late (by apply(), after the
 * job let go of the view). */
START_TEST(test_same_with_views_lent)
{
	static drive d;
	static lm_stamped_pose built[N], lent[N];
	lm_mapper_stats s0, s1;
	size_t made[2], nlent[2];
	int thread, slow, late;

	make_drive(&d);
	for (thread = 0; thread <= 1; thread++)
		for (slow = 0; slow <= thread; slow++)
			for (late = 0; late <= 1; late++) {
				map_drive_lent(&d, thread, slow, late, 1, built, &s0, &made[0],
					       &nlent[0]);
				map_drive_lent(&d, thread, slow, late, 0, lent, &s1, &made[1],
					       &nlent[1]);
				ck_assert_uint_gt(s0.loops, 0);
				ck_assert_uint_eq(nlent[0], 0);
				ck_assert_uint_gt(nlent[1], 0);
				ck_assert_uint_eq(made[0], made[1]);
				ck_assert_mem_eq(built, lent, sizeof(built));
				ck_assert_mem_eq(&s0, &s1, sizeof(s0));
			}
	free_drive(&d);
}
END_TEST

/* A mapper freed mid-run, stopped at points of the second lap (where
 * loop searches are queued and graph solves run on their thread): no
 * hang, no leak (the sanitizer build), and the poses so far finite. */
START_TEST(test_freed_with_a_solve_in_flight)
{
	static drive d;
	size_t stop, i;

	make_drive(&d);
	for (stop = N / 2; stop < N; stop += N / 7) {
		lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
		lm_mapper *m;

		o.loop_thread = 1;
		o.loop_every = 10;
		ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
		for (i = 0; i < stop; i++)
			ck_assert_int_eq(lm_mapper_add(m, d.scan[i], &d.odom[i]), 0);
		for (i = 0; i < stop; i++) {
			lm_pose p;

			ck_assert_int_eq(lm_mapper_pose(&p, m, i), 0);
			ck_assert(isfinite(p.x) && isfinite(p.y) && isfinite(p.theta));
		}
		lm_mapper_free(m);
	}
	free_drive(&d);
}
END_TEST

/* lm__pindex_oldest()'s visitor for the test: the ids into out, until
 * max of them. */
typedef struct collect {
	size_t *out, max, n;
} collect;

static int collect_id(void *ctx, size_t id)
{
	collect *c = ctx;

	if (c->n > 0)
		ck_assert_uint_gt(id, c->out[c->n - 1]);
	c->out[c->n++] = id;
	return c->n < c->max;
}

/* The grid over the poses hands out exactly the poses a brute-force
 * search finds, oldest first, after the poses moved, for small and huge
 * discs. */
START_TEST(test_index_against_brute_force)
{
	enum { NP = 3000, NQ = 400 };
	static double x[NP], y[NP];
	static size_t got[NP], want[NP];
	lm__pindex ix;
	size_t i, q;

	tu_seed(21);
	lm__pindex_init(&ix, 3.0);
	for (i = 0; i < NP; i++) {
		/* Clusters (places visited again and again) and a wide spread. */
		if (i % 3 == 0) {
			x[i] = tu_uniform(-200.0, 200.0);
			y[i] = tu_uniform(-200.0, 200.0);
		} else {
			x[i] = 10.0 * (double)(i % 7) + tu_gauss(1.5);
			y[i] = -5.0 * (double)(i % 5) + tu_gauss(1.5);
		}
		if (i == 17)
			x[i] = -1e15; /* nonsense far away stays findable */
		ck_assert_int_eq(lm__pindex_add(&ix, x[i], y[i]), 0);
	}
	for (q = 0; q < NQ; q++) {
		double qx, qy, r = q % 10 == 0 ? tu_uniform(100.0, 500.0) : tu_uniform(0.0, 8.0);
		size_t limit = (size_t)tu_uniform(0.0, NP + 10.0), nb = 0;

		if (q % 50 == 25) {
			/* The poses move, as the pose graph corrects them. */
			for (i = 0; i < NP; i += 1 + (size_t)tu_uniform(0.0, 3.0)) {
				x[i] += tu_gauss(4.0);
				y[i] += tu_gauss(4.0);
				ck_assert_int_eq(lm__pindex_move(&ix, i, x[i], y[i]), 0);
			}
		}
		if (q % 2) {
			i = (size_t)tu_uniform(0.0, NP - 1.0);
			qx = x[i];
			qy = y[i];
		} else {
			qx = tu_uniform(-210.0, 210.0);
			qy = tu_uniform(-210.0, 210.0);
		}
		if (q % 7 == 3) {
			/* A disc whose edge passes through a pose, or an ulp
			 * inside or outside it: hypot() decides there. */
			i = (size_t)tu_uniform(0.0, NP - 1.0);
			r = hypot(x[i] - qx, y[i] - qy);
			if (q % 3 == 1)
				r = nextafter(r, 0.0);
			else if (q % 3 == 2)
				r = nextafter(r, INFINITY);
		}
		for (i = 0; i < NP && i < limit; i++)
			if (hypot(x[i] - qx, y[i] - qy) <= r)
				want[nb++] = i;
		/* Oldest first: the same nodes, by number; and a visitor that
		 * stops early has seen the oldest ones. */
		{
			collect c = { got, NP, 0 };
			size_t stop = nb / 3;

			ck_assert_int_eq(lm__pindex_oldest(&ix, qx, qy, r, limit, collect_id, &c), 0);
			ck_assert_uint_eq(c.n, nb);
			ck_assert_mem_eq(got, want, nb * sizeof(*got));
			c.n = 0;
			c.max = stop + 1;
			ck_assert_int_eq(lm__pindex_oldest(&ix, qx, qy, r, limit, collect_id, &c), 0);
			ck_assert_uint_eq(c.n, nb < stop + 1 ? nb : stop + 1);
			ck_assert_mem_eq(got, want, c.n * sizeof(*got));
		}
	}
	{
		size_t one;
		collect c = { &one, 1, 0 };

		ck_assert_int_eq(lm__pindex_oldest(&ix, x[17], y[17], 1.0, NP, collect_id, &c), 0);
		ck_assert_uint_eq(c.n, 1);
		ck_assert_uint_eq(one, 17);
	}
	lm__pindex_free(&ix);
}
END_TEST

/* The loop candidates' choice as it was first written: for every choice,
 * the oldest candidate not within LOOP_GAP of those chosen, then the
 * nearest of its visit, looking through all of them each time. */
static int near_one_chosen(size_t j, const size_t *chosen, size_t nchosen)
{
	size_t c;

	for (c = 0; c < nchosen; c++)
		if ((j > chosen[c] ? j - chosen[c] : chosen[c] - j) < LM__LOOP_GAP)
			return 1;
	return 0;
}

static size_t choose_by_scanning(size_t *chosen, size_t tries, const size_t *cand,
				 size_t n, const lm_pose *ti, const lm_stamped_pose *traj)
{
	size_t nchosen = 0, k;

	while (nchosen < tries) {
		size_t first = (size_t)-1, best = (size_t)-1;
		double bd = INFINITY;

		for (k = 0; k < n; k++)
			if (cand[k] < first && !near_one_chosen(cand[k], chosen, nchosen))
				first = cand[k];
		if (first == (size_t)-1)
			break;
		for (k = 0; k < n; k++) {
			size_t j = cand[k];
			double d = hypot(ti->x - traj[j].pose.x, ti->y - traj[j].pose.y);

			if (j - first >= LM__LOOP_GAP || j < first ||
			    near_one_chosen(j, chosen, nchosen))
				continue;
			if (d < bd || (d == bd && j < best)) {
				bd = d;
				best = j;
			}
		}
		chosen[nchosen++] = best;
	}
	return nchosen;
}

/* The chooser, fed the candidates by number, chooses what the first
 * version chose from the set in any order, in the same order: visits of
 * every length, gaps around LOOP_GAP, and ties (poses on a lattice, so
 * that distances repeat exactly); and where it stops taking them, the
 * candidates it saw choose the same. */
START_TEST(test_loop_choice_as_first_written)
{
	enum { NT = 4000, NC = 600 };
	static lm_stamped_pose traj[NT];
	static size_t cand[NC], shuffled[NC];
	size_t round, i;

	tu_seed(5);
	for (i = 0; i < NT; i++) {
		traj[i].pose.x = 0.5 * (double)(int)tu_uniform(-8.0, 8.0);
		traj[i].pose.y = 0.5 * (double)(int)tu_uniform(-8.0, 8.0);
	}
	for (round = 0; round < 300; round++) {
		size_t n = 0, j = (size_t)tu_uniform(0.0, 50.0), want[LM__LOOP_MAX_TRIES],
		       got[LM__LOOP_MAX_TRIES], nw, ng, tries = 1 + round % LM__LOOP_MAX_TRIES;
		lm_pose ti = { tu_uniform(-4.0, 4.0), tu_uniform(-4.0, 4.0), 0.0 };

		if (round % 3 == 0)
			ti.x = ti.y = 0.5; /* on the lattice: exact ties */
		while (n < NC && j < NT) {
			cand[n++] = j;
			/* Within a visit, or a jump of about LOOP_GAP. */
			j += round % 2 ? 1 + (size_t)tu_uniform(0.0, 3.0)
				       : (size_t)tu_uniform(1.0, 2.5 * LM__LOOP_GAP);
		}
		memcpy(shuffled, cand, n * sizeof(*cand));
		for (i = n; i > 1; i--) {
			size_t r = (size_t)tu_uniform(0.0, (double)i - 1e-9), t = shuffled[i - 1];

			shuffled[i - 1] = shuffled[r];
			shuffled[r] = t;
		}
		nw = choose_by_scanning(want, tries, shuffled, n, &ti, traj);
		/* The chooser takes them by number, as the index hands them;
		 * once it says the choice is made, no later one may change it. */
		{
			lm__loop_chooser ch;
			size_t fed = 0;

			lm__loop_chooser_start(&ch, got, tries, &ti, traj);
			while (fed < n && lm__loop_chooser_take(&ch, cand[fed]))
				fed++;
			ng = lm__loop_chooser_end(&ch);
			if (fed < n) {
				size_t again[LM__LOOP_MAX_TRIES];

				ck_assert_uint_eq(ng, tries);
				ck_assert_uint_eq(choose_by_scanning(again, tries, cand, fed + 1,
								     &ti, traj), ng);
				ck_assert_mem_eq(again, got, ng * sizeof(*got));
			}
		}
		ck_assert_uint_eq(ng, nw);
		ck_assert_mem_eq(got, want, ng * sizeof(*got));
	}
}
END_TEST

/* The loop searches' options: their own windows, one thread, and no more
 * than LOOP_ROTATIONS and LOOP_SHIFTS hypotheses (fewer if the chain's
 * take fewer). */
START_TEST(test_loop_align_options)
{
	lm_align_options chain = LM_ALIGN_OPTIONS_INIT, loop;

	chain.threads = 2;
	lm__loop_align_options(&loop, &chain);
	ck_assert_uint_eq(loop.rotation_hypotheses, LM__LOOP_ROTATIONS);
	ck_assert_uint_eq(loop.shift_hypotheses, LM__LOOP_SHIFTS);
	ck_assert_uint_lt(loop.rotation_hypotheses, chain.rotation_hypotheses);
	ck_assert_uint_lt(loop.shift_hypotheses, chain.shift_hypotheses);
	ck_assert_uint_eq(loop.threads, 1);
	ck_assert_double_eq(loop.window_m, LM__LOOP_WINDOW_M);
	ck_assert_double_eq(loop.window_deg, LM__LOOP_WINDOW_DEG);
	ck_assert_double_eq(loop.match_distance_m, chain.match_distance_m);
	chain.rotation_hypotheses = 1;
	chain.shift_hypotheses = 1;
	lm__loop_align_options(&loop, &chain);
	ck_assert_uint_eq(loop.rotation_hypotheses, 1);
	ck_assert_uint_eq(loop.shift_hypotheses, 1);
}
END_TEST

/* A loop try whose least squares from the prediction found nothing to
 * pair is not searched further: the rule's cases, then the local-only
 * runs it reads, a room's corner seen from near its pose (pairs: a search
 * when it scores too low) and from 5 m off (none). */
START_TEST(test_loop_search_after)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_align_result r;
	lm_aligner *al;
	lm_scan *ref, *cur;
	lm_point pts[120];
	lm_pose near = { 0.05, -0.03, 0.01 }, off = { 0.0, 5.0, 0.0 };
	size_t k;

	memset(&r, 0, sizeof(r));
	ck_assert_int_eq(lm__loop_search_after(LM_ENOTFOUND, &r, 0.7), 1);
	r.score = 0.7;
	r.iterations = 6;
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 0);
	r.score = 0.69;
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 1);
	r.iterations = 0;
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 0);
	r.matched = 1; /* a pose least squares need not move */
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 1);
	r.iterations = 20;
	r.matched = 0;
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 1);

	/* Two walls 4 m ahead and 2 m to the left, 5 cm apart. */
	for (k = 0; k < 60; k++) {
		pts[k].x = 4.0;
		pts[k].y = -1.5 + 0.05 * (double)k;
		pts[60 + k].x = 1.0 + 0.05 * (double)k;
		pts[60 + k].y = 2.0;
	}
	ck_assert_int_eq(lm_scan_new_points(&ref, pts, 120), 0);
	ck_assert_int_eq(lm_scan_new_points(&cur, pts, 120), 0);
	o.threads = 1;
	ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
	lm__aligner_local_only(al, 1);
	ck_assert_int_eq(lm_aligner_run(al, &r, ref, cur, &near), 0);
	ck_assert_uint_gt(r.iterations, 0);
	ck_assert_double_gt(r.score, 0.5);
	ck_assert_int_eq(lm__loop_search_after(0, &r, 1.01), 1);
	ck_assert_int_eq(lm_aligner_run(al, &r, ref, cur, &off), 0);
	ck_assert_uint_eq(r.iterations, 0);
	ck_assert_uint_eq(r.matched, 0);
	ck_assert_int_eq(lm__loop_search_after(0, &r, 0.7), 0);
	lm_aligner_free(al);
	lm_scan_free(ref);
	lm_scan_free(cur);
}
END_TEST

/* The worst error of the mapped steps against the true poses truth[n]. */
static void worst_step(const lm_mapper *m, const lm_pose *truth, size_t n, double *et,
		       double *er)
{
	size_t i;

	*et = *er = 0.0;
	for (i = 1; i < n; i++) {
		lm_pose a, b, zm, zt;

		ck_assert_int_eq(lm_mapper_pose(&a, m, i - 1), 0);
		ck_assert_int_eq(lm_mapper_pose(&b, m, i), 0);
		zm = lm_pose_between(&a, &b);
		zt = lm_pose_between(&truth[i - 1], &truth[i]);
		*et = fmax(*et, hypot(zm.x - zt.x, zm.y - zt.y));
		*er = fmax(*er, fabs(lm_angle_wrap(zm.theta - zt.theta)));
	}
}

/* No odometry down a corridor, a robot that drives 1.3 m (beyond the
 * search window about no motion), looks left (45° in place) and back,
 * and drives on: after each look back, going on as it went says "turn
 * again" where the truth is "drive"; every step must still be found. */
enum { CN = 22 };

static lm_pose corridor_pose(size_t i)
{
	lm_pose p = { 0.6 + 1.3 * (double)((i + 2) / 3), 1.0, 0.0 };

	if (i % 3 == 1)
		p.theta = LM_DEG2RAD(45.0);
	return p;
}

START_TEST(test_corridor_looks_without_odometry)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_mapper *m;
	lm_mapper_stats st;
	tu_scene sc;
	lm_pose truth[CN];
	double et, er;
	size_t i;

	tu_seed(17);
	tu_scene_corridor(&sc);
	o.loop_closure = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	for (i = 0; i < CN; i++) {
		lm_pose t = corridor_pose(i);
		lm_scan *s = tu_scene_scan(&sc, &t, 181, 180.0, 30.0, 0.01);

		ck_assert(tu_scene_is_free(&sc, t.x, t.y, 0.3));
		ck_assert_ptr_nonnull(s);
		ck_assert_int_eq(lm_mapper_add(m, s, NULL), 0);
		lm_scan_free(s);
	}
	lm_mapper_get_stats(&st, m);
	ck_assert_uint_eq(st.failed, 0);
	for (i = 0; i < CN; i++)
		truth[i] = corridor_pose(i);
	worst_step(m, truth, CN, &et, &er);
	ck_assert_msg(et < 0.03 && er < LM_DEG2RAD(1.0),
		      "worst step %.3f m, %.2f deg", et, LM_RAD2DEG(er));
	lm_mapper_free(m);
}
END_TEST

/* Outdoors, a scan often contradicts the one before it at the true pose
 * (the scanner sees through foliage, things move), so that nothing aligns
 * the step; without odometry its motion must still come from the scans.
 * Ten scans of the Freiburg campus run: the robot turns 11° in a step that
 * nothing aligns, then drives straight on through two more; going on as
 * it went turned it 11° a step too many (0.9 m, 11° off each). */
enum { FR_N = 10 };

static size_t read_gt(lm_pose *out, size_t max, const char *path)
{
	FILE *f = fopen(path, "r");
	char line[256];
	size_t n = 0;
	double t;

	ck_assert_ptr_nonnull(f);
	while (n < max && fgets(line, sizeof(line), f))
		if (line[0] != '#' && sscanf(line, "%lf %lf %lf %lf", &t, &out[n].x, &out[n].y,
					     &out[n].theta) == 4)
			n++;
	fclose(f);
	return n;
}

START_TEST(test_outdoor_steps_nothing_aligns)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_mapper *m;
	lm_mapper_stats st;
	lm_pose gt[FR_N];
	double et, er;
	size_t n = 0;
	int rc;

	ck_assert_uint_eq(read_gt(gt, FR_N, tu_data("map/freiburg-1652.gt")), FR_N);
	o.loop_closure = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	ck_assert_int_eq(lm_carmen_open(&r, tu_data("map/freiburg-1652.log"), NULL), 0);
	while ((rc = lm_carmen_next(r, &rec)) == 1)
		if (rec.scan) {
			ck_assert_int_eq(lm_mapper_add(m, rec.scan, NULL), 0);
			n++;
		}
	ck_assert_int_eq(rc, 0);
	lm_carmen_close(r);
	ck_assert_uint_eq(n, FR_N);
	lm_mapper_get_stats(&st, m);
	ck_assert_uint_eq(st.failed, 0);
	ck_assert_uint_ge(st.rejected, 2); /* the steps this is about */
	worst_step(m, gt, FR_N, &et, &er);
	/* The steps that align are within 7 cm and 0.2° of the truth. */
	ck_assert_msg(et < 0.15 && er < LM_DEG2RAD(1.0),
		      "worst step %.3f m, %.2f deg", et, LM_RAD2DEG(er));
	lm_mapper_free(m);
}
END_TEST

/* The Freiburg steps mapped with the chain's alignments on `threads`
 * threads, from the odometry or without it (where every step searches
 * and some sweep). */
static void map_freiburg(unsigned threads, int odometry, lm_stamped_pose *traj,
			 lm_mapper_stats *st)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_mapper *m;
	size_t n = 0, i;
	int rc;

	o.align.threads = threads;
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	ck_assert_int_eq(lm_carmen_open(&r, tu_data("map/freiburg-1652.log"), NULL), 0);
	while ((rc = lm_carmen_next(r, &rec)) == 1)
		if (rec.scan) {
			ck_assert_int_eq(lm_mapper_add(m, rec.scan, odometry ? &rec.odom : NULL), 0);
			n++;
		}
	ck_assert_int_eq(rc, 0);
	lm_carmen_close(r);
	ck_assert_uint_eq(n, FR_N);
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_int_eq(lm_mapper_trajectory(traj, FR_N, m), 0);
	lm_mapper_get_stats(st, m);
	/* The keys the runs were told, made once: the map's copies' own. */
	for (i = 0; i < n; i++)
		ck_assert(m->key[i] == lm__scan_key(lm_map_scan(m->map, i)));
	lm_mapper_free(m);
}

/* The chain's alignments spread over helper threads: the same
 * trajectory, bit for bit, as on the caller's thread alone. */
START_TEST(test_same_with_any_align_threads)
{
	lm_stamped_pose one[FR_N], two[FR_N], three[FR_N];
	lm_mapper_stats s1, s2, s3;
	int odometry;

	for (odometry = 0; odometry <= 1; odometry++) {
		map_freiburg(1, odometry, one, &s1);
		map_freiburg(2, odometry, two, &s2);
		map_freiburg(3, odometry, three, &s3);
		ck_assert_mem_eq(one, two, sizeof(one));
		ck_assert_mem_eq(one, three, sizeof(one));
		ck_assert_mem_eq(&s1, &s2, sizeof(s1));
		ck_assert_mem_eq(&s1, &s3, sizeof(s1));
	}
}
END_TEST

/* The Freiburg steps through lm_mapper_add_with_view(): each scan's own
 * view (ahead 1), the scan before's (2: of no use), or none (0). */
/* ahead: 0 no views, 1 each scan's own, 2 the scan before's; 3 an
 * lm_mapper_ahead's, its steps aligned, 4 an lm_mapper_ahead's given the
 * scans one late (views and steps of the scan before: none serves); 5
 * an lm_mapper_ahead's read first, their steps aligned afterwards, last
 * first, by its two aligners in turn; 6 read and never aligned.
 * *taken (when given): the steps answered ahead. */
static void map_freiburg_views_taken(int ahead, int odometry, lm_stamped_pose *traj,
				     lm_mapper_stats *st, size_t *taken)
{
	lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_scan *scan[FR_N];
	lm_pose odom[FR_N];
	lm_mapper *m;
	lm_mapper_ahead *ah = NULL;
	lm_mapper_view *read[FR_N];
	size_t n = 0, i;
	int rc;

	ck_assert_int_eq(lm_carmen_open(&r, tu_data("map/freiburg-1652.log"), NULL), 0);
	while ((rc = lm_carmen_next(r, &rec)) == 1)
		if (rec.scan) {
			ck_assert_uint_lt(n, FR_N);
			ck_assert_int_eq(lm_scan_copy(&scan[n], rec.scan), 0);
			odom[n++] = rec.odom;
		}
	ck_assert_int_eq(rc, 0);
	lm_carmen_close(r);
	ck_assert_uint_eq(n, FR_N);
	ck_assert_int_eq(lm_mapper_new(&m, &o), 0);
	if (ahead >= 3)
		ck_assert_int_eq(lm_mapper_ahead_new(&ah, &o), 0);
	if (ahead >= 5) {
		for (i = 0; i < n; i++) {
			ck_assert_int_eq(lm_mapper_ahead_read(&read[i], ah, scan[i],
							      odometry ? &odom[i] : NULL), 0);
			ck_assert_int_eq(lm_mapper_view_pending(read[i]), odometry && i > 0);
		}
		for (i = n; ahead == 5 && i-- > 0;) {
			ck_assert_int_eq(lm_mapper_ahead_step(ah, read[i], (unsigned int)(i % 2)), 0);
			ck_assert_int_eq(lm_mapper_view_pending(read[i]), 0);
		}
	}
	for (i = 0; i < n; i++) {
		lm_mapper_view *v = ahead >= 5 ? read[i] : NULL;

		if (ahead == 1 || (ahead == 2 && i > 0))
			ck_assert_int_eq(lm_mapper_view_new(&v, scan[ahead == 1 ? i : i - 1]), 0);
		if (ahead == 3 || (ahead == 4 && i > 0)) {
			size_t k = ahead == 3 ? i : i - 1;

			ck_assert_int_eq(lm_mapper_ahead_view(&v, ah, scan[k],
							      odometry ? &odom[k] : NULL), 0);
		}
		ck_assert_int_eq(lm_mapper_add_with_view(m, scan[i], odometry ? &odom[i] : NULL, v),
				 0);
	}
	ck_assert_int_eq(lm_mapper_finish(m), 0);
	ck_assert_int_eq(lm_mapper_trajectory(traj, FR_N, m), 0);
	lm_mapper_get_stats(st, m);
	if (taken)
		*taken = m->ahead_taken;
	lm_mapper_ahead_free(ah);
	/* The keys the runs were told, made once: the map's copies' own. */
	for (i = 0; i < n; i++)
		ck_assert(m->key[i] == lm__scan_key(lm_map_scan(m->map, i)));
	lm_mapper_free(m);
	for (i = 0; i < n; i++)
		lm_scan_free(scan[i]);
}

static void map_freiburg_views(int ahead, int odometry, lm_stamped_pose *traj,
			       lm_mapper_stats *st)
{
	map_freiburg_views_taken(ahead, odometry, traj, st, NULL);
}

/* Steps aligned ahead (lm_mapper_ahead) change nothing but where the
 * work is done: bit for bit the same trajectory and stats; with the
 * odometry every step but the first is answered ahead, without it none
 * (the mapper's first try is not from the odometry then), and an ahead
 * given the wrong scans answers no step. */
START_TEST(test_same_with_steps_aligned_ahead)
{
	lm_stamped_pose none[FR_N], ahead[FR_N], late[FR_N];
	lm_mapper_stats s0, s1, s2;
	lm_mapper_ahead *ah = (lm_mapper_ahead *)0x1;
	lm_mapper_view *v = (lm_mapper_view *)0x1;
	lm_pose bad = { NAN, 0.0, 0.0 };
	size_t taken, taken_late;
	int odometry;

	for (odometry = 0; odometry <= 1; odometry++) {
		map_freiburg_views_taken(0, odometry, none, &s0, NULL);
		map_freiburg_views_taken(3, odometry, ahead, &s1, &taken);
		map_freiburg_views_taken(4, odometry, late, &s2, &taken_late);
		ck_assert_mem_eq(none, ahead, sizeof(none));
		ck_assert_mem_eq(none, late, sizeof(none));
		ck_assert_mem_eq(&s0, &s1, sizeof(s0));
		ck_assert_mem_eq(&s0, &s2, sizeof(s0));
		ck_assert_uint_eq(taken, odometry ? FR_N - 1 : 0);
		ck_assert_uint_eq(taken_late, 0);
		/* Read first, aligned afterwards by both aligners, out of order. */
		map_freiburg_views_taken(5, odometry, late, &s2, &taken_late);
		ck_assert_mem_eq(none, late, sizeof(none));
		ck_assert_mem_eq(&s0, &s2, sizeof(s0));
		ck_assert_uint_eq(taken_late, odometry ? FR_N - 1 : 0);
		/* Read, never aligned: the mapper aligns every step itself. */
		map_freiburg_views_taken(6, odometry, late, &s2, &taken_late);
		ck_assert_mem_eq(none, late, sizeof(none));
		ck_assert_mem_eq(&s0, &s2, sizeof(s0));
		ck_assert_uint_eq(taken_late, 0);
	}
	ck_assert_int_eq(lm_mapper_ahead_new(NULL, NULL), LM_EINVAL);
	{
		lm_mapper_options o = LM_MAPPER_OPTIONS_INIT;

		o.window = 0;
		ck_assert_int_eq(lm_mapper_ahead_new(&ah, &o), LM_EINVAL);
		ck_assert_ptr_eq(ah, (lm_mapper_ahead *)0x1);
	}
	ck_assert_int_eq(lm_mapper_ahead_new(&ah, NULL), 0);
	ck_assert_int_eq(lm_mapper_ahead_view(&v, NULL, NULL, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_ahead_read(&v, NULL, NULL, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_ahead_step(NULL, NULL, 0), LM_EINVAL);
	ck_assert_int_eq(lm_mapper_view_pending(NULL), 0);
	{
		lm_scan *s;

		ck_assert_int_eq(lm_scan_new(&s, 5, -1.0, 0.5, 8.0), 0);
		ck_assert_int_eq(lm_mapper_ahead_view(&v, ah, s, &bad), LM_EINVAL);
		ck_assert_ptr_eq(v, (lm_mapper_view *)0x1);
		ck_assert_int_eq(lm_mapper_ahead_read(&v, ah, s, &bad), LM_EINVAL);
		ck_assert_ptr_eq(v, (lm_mapper_view *)0x1);
		/* No third aligner. */
		ck_assert_int_eq(lm_mapper_ahead_read(&v, ah, s, NULL), 0);
		ck_assert_int_eq(lm_mapper_ahead_step(ah, v, 2), LM_EINVAL);
		lm_mapper_view_free(v);
		lm_scan_free(s);
	}
	lm_mapper_ahead_free(ah);
	lm_mapper_ahead_free(NULL);
}
END_TEST

/* Views made ahead change nothing: bit for bit the same trajectory from
 * the odometry (lean runs) and without it (searches, sweeps), whether
 * the view is the scan's or another's. */
START_TEST(test_same_with_views_made_ahead)
{
	lm_stamped_pose none[FR_N], own[FR_N], wrong[FR_N];
	lm_mapper_stats s0, s1, s2;
	lm_mapper_view *v = (lm_mapper_view *)0x1;
	int odometry;

	for (odometry = 0; odometry <= 1; odometry++) {
		map_freiburg_views(0, odometry, none, &s0);
		map_freiburg_views(1, odometry, own, &s1);
		map_freiburg_views(2, odometry, wrong, &s2);
		ck_assert_mem_eq(none, own, sizeof(none));
		ck_assert_mem_eq(none, wrong, sizeof(none));
		ck_assert_mem_eq(&s0, &s1, sizeof(s0));
		ck_assert_mem_eq(&s0, &s2, sizeof(s0));
	}
	ck_assert_int_eq(lm_mapper_view_new(&v, NULL), LM_EINVAL);
	ck_assert_ptr_eq(v, (lm_mapper_view *)0x1);
	lm_mapper_view_free(NULL);
	/* No mapper: an error, and the view still freed (the leak check). */
	{
		lm_scan *s;

		ck_assert_int_eq(lm_scan_new(&s, 5, -1.0, 0.5, 8.0), 0);
		ck_assert_int_eq(lm_mapper_view_new(&v, s), 0);
		ck_assert_int_eq(lm_mapper_add_with_view(NULL, s, NULL, v), LM_EINVAL);
		lm_scan_free(s);
	}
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
	o.loop_tries = 0;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.loop_tries = LM__LOOP_MAX_TRIES + 1;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.loop_tries = 2;
	o.loop_thread = 2;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.loop_thread = -1;
	o.align.threads = LM_ALIGN_MAX_THREADS + 1;
	ck_assert_int_eq(lm_mapper_new(&m, &o), LM_EINVAL);
	o.align.threads = 0;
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
	tcase_add_test(tc, test_same_with_and_without_the_thread);
	tcase_add_test(tc, test_same_with_views_lent);
	tcase_add_test(tc, test_cholmod_opened_ahead);
	tcase_add_test(tc, test_freed_with_a_solve_in_flight);
	tcase_add_test(tc, test_dense_drive_keyframes);
	tcase_add_test(tc, test_rare_solves_predict_from_the_map);
	tcase_add_test(tc, test_fix_carries_the_chain);
	tcase_add_test(tc, test_fix_kept_across_partial_solves);
	tcase_add_test(tc, test_solve_answer_everywhere);
	tcase_add_test(tc, test_drift_between_as_propagated);
	tcase_add_test(tc, test_index_against_brute_force);
	tcase_add_test(tc, test_loop_choice_as_first_written);
	tcase_add_test(tc, test_loop_align_options);
	tcase_add_test(tc, test_loop_search_after);
	tcase_add_test(tc, test_corridor_looks_without_odometry);
	tcase_add_test(tc, test_outdoor_steps_nothing_aligns);
	tcase_add_test(tc, test_same_with_any_align_threads);
	tcase_add_test(tc, test_same_with_views_made_ahead);
	tcase_add_test(tc, test_same_with_steps_aligned_ahead);
	tcase_add_test(tc, test_same_when_the_caller_helps);
	tcase_add_test(tc, test_errors);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(mapper_suite());
}
