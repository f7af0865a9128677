/* Pose graphs: loop closing, robust edges, ordering, errors. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "lazy-cholmod.h" /* internal: CHOLMOD opened on first use */
#include "lazy-lib.h"
#include "mapper-private.h"
#include "test-util.h"

static const double ODO_INFO[9] = { 100, 0, 0, 0, 100, 0, 0, 0, 400 };
static const double LOOP_INFO[9] = { 1e4, 0, 0, 0, 1e4, 0, 0, 0, 1e5 };

/* A square loop of 4 × n steps of 0.5 m, turning 90° at the corners. */
static lm_pose true_pose(size_t i, size_t n)
{
	lm_pose p = { 0, 0, 0 };
	size_t k;

	for (k = 0; k < i; k++) {
		lm_pose step = { 0.5, 0.0, (k + 1) % n == 0 ? M_PI / 2 : 0.0 };

		p = lm_pose_compose(&p, &step);
	}
	return p;
}

/* The true step to node i on a square of the given side, as an odometry
 * measures it: bias_m too far (with 1 cm of noise) and turn_deg too much. */
static lm_pose odometry_step(size_t i, size_t side, double bias_m, double turn_deg)
{
	lm_pose a = true_pose(i - 1, side), b = true_pose(i, side);
	lm_pose z = lm_pose_between(&a, &b);

	z.x += bias_m + tu_gauss(0.01);
	z.theta += LM_DEG2RAD(turn_deg);
	return z;
}

/* Nodes 0..n of a and b within tol (m, rad) of each other. */
static void assert_same_poses(const lm_graph *a, const lm_graph *b, size_t n, double tol)
{
	size_t k;

	for (k = 0; k <= n; k++) {
		lm_pose u = lm_graph_pose(a, k), v = lm_graph_pose(b, k);

		ck_assert_double_eq_tol(u.x, v.x, tol);
		ck_assert_double_eq_tol(u.y, v.y, tol);
		ck_assert_double_eq_tol(lm_angle_wrap(u.theta - v.theta), 0.0, tol);
	}
}

START_TEST(test_loop_closing)
{
	enum { SIDE = 10, N = 4 * SIDE };
	lm_graph *g;
	lm_graph_report rep;
	lm_pose drift = { 0, 0, 0 };
	double before = 0, after = 0;
	size_t i;

	tu_seed(4);
	ck_assert_int_eq(lm_graph_new(&g, N + 1), 0);
	lm_graph_set_pose(g, 0, &drift);
	for (i = 1; i <= N; i++) {
		lm_pose a = true_pose(i - 1, SIDE), b = true_pose(i, SIDE);
		lm_pose z = lm_pose_between(&a, &b);

		/* Biased, noisy odometry. */
		z.x += 0.02 + tu_gauss(0.01);
		z.y += tu_gauss(0.01);
		z.theta += LM_DEG2RAD(0.5) + tu_gauss(LM_DEG2RAD(0.3));
		drift = lm_pose_compose(&drift, &z);
		lm_graph_set_pose(g, i, &drift);
		ck_assert_int_eq(lm_graph_add_edge(g, i - 1, i, &z, ODO_INFO, 0), 0);
	}
	{
		/* The robot sees its start again: node N is at node 0. */
		lm_pose a = true_pose(0, SIDE), b = true_pose(N, SIDE);
		lm_pose z = lm_pose_between(&a, &b);

		ck_assert_int_eq(lm_graph_add_edge(g, 0, N, &z, LOOP_INFO, 1), 0);
	}
	for (i = 0; i <= N; i++) {
		lm_pose t = true_pose(i, SIDE), p = lm_graph_pose(g, i);

		before = fmax(before, hypot(p.x - t.x, p.y - t.y));
	}
	ck_assert_int_eq(lm_graph_optimize(g, &rep, NULL), 0);
	for (i = 0; i <= N; i++) {
		lm_pose t = true_pose(i, SIDE), p = lm_graph_pose(g, i);

		after = fmax(after, hypot(p.x - t.x, p.y - t.y));
	}
	ck_assert_msg(before > 0.8, "the odometry should drift (%g m)", before);
	/* Biased odometry bends the whole square; closing the loop takes out
	 * most of the error, not all of it. */
	ck_assert_msg(after < before / 4, "worst error: %g m before, %g m after", before,
		      after);
	ck_assert_double_lt(rep.chi2_after, rep.chi2_before);
	ck_assert_uint_eq(rep.outliers, 0);
	/* A ring ordered by RCM has a small band. */
	ck_assert_uint_le(rep.bandwidth, 3);
	ck_assert_double_eq(lm_graph_pose(g, 0).x, 0.0);
	lm_graph_free(g);
}
END_TEST

/* n nodes on a straight line, 0.5 m steps measured well, and a loop
 * closure from node 2 to node n - 3 that contradicts it; the last node's
 * pose into *end. */
static lm_graph *line_with_false_loop(size_t n, lm_pose *end)
{
	lm_graph *g;
	lm_pose z = { 0.5, 0, 0 }, p = { 0, 0, 0 }, wrong = { 3.0, 2.0, 1.0 };
	size_t i;

	ck_assert_int_eq(lm_graph_new(&g, n), 0);
	for (i = 1; i < n; i++) {
		p = lm_pose_compose(&p, &z);
		lm_graph_set_pose(g, i, &p);
		lm_graph_add_edge(g, i - 1, i, &z, LOOP_INFO, 0);
	}
	lm_graph_add_edge(g, 2, n - 3, &wrong, LOOP_INFO, 1);
	*end = p;
	return g;
}

START_TEST(test_false_loop_is_discarded)
{
	enum { N = 30 };
	lm_graph_report rep;
	lm_pose p;
	lm_graph *g = line_with_false_loop(N, &p);

	ck_assert_int_eq(lm_graph_optimize(g, &rep, NULL), 0);
	ck_assert_uint_eq(rep.outliers, 1);
	p = lm_graph_pose(g, N - 1);
	ck_assert_double_eq_tol(p.x, 0.5 * (N - 1), 0.05);
	ck_assert_double_eq_tol(p.y, 0.0, 0.05);
	lm_graph_free(g);
}
END_TEST

START_TEST(test_consistent_graph_stays)
{
	lm_graph *g;
	lm_pose a = { 0, 0, 0 }, b = { 1, 2, 0.3 }, z = lm_pose_between(&a, &b), p;

	ck_assert_int_eq(lm_graph_new(&g, 2), 0);
	lm_graph_set_pose(g, 1, &b);
	lm_graph_add_edge(g, 0, 1, &z, ODO_INFO, 0);
	ck_assert_int_eq(lm_graph_optimize(g, NULL, NULL), 0);
	p = lm_graph_pose(g, 1);
	ck_assert_double_eq_tol(p.x, 1.0, 1e-9);
	ck_assert_double_eq_tol(p.theta, 0.3, 1e-9);
	lm_graph_free(g);
}
END_TEST

/* A graph grown node by node optimizes to the graph made whole. */
START_TEST(test_grown_graph)
{
	enum { SIDE = 6, N = 4 * SIDE };
	lm_graph *whole, *grown;
	lm_pose p = { 0, 0, 0 }, bad = { 0, NAN, 0 };
	size_t i;

	tu_seed(9);
	ck_assert_int_eq(lm_graph_new(&whole, N + 1), 0);
	ck_assert_int_eq(lm_graph_new(&grown, 1), 0);
	ck_assert_int_eq(lm_graph_add_node(grown, &bad), LM_EINVAL);
	for (i = 1; i <= N; i++) {
		lm_pose z = odometry_step(i, SIDE, 0.03, 1.0);
		p = lm_pose_compose(&p, &z);
		lm_graph_set_pose(whole, i, &p);
		ck_assert_int_eq(lm_graph_add_node(grown, &p), 0);
		ck_assert_uint_eq(lm_graph_size(grown), i + 1);
		ck_assert_int_eq(lm_graph_add_edge(whole, i - 1, i, &z, ODO_INFO, 0), 0);
		ck_assert_int_eq(lm_graph_add_edge(grown, i - 1, i, &z, ODO_INFO, 0), 0);
	}
	{
		lm_pose a = true_pose(0, SIDE), b = true_pose(N, SIDE);
		lm_pose z = lm_pose_between(&a, &b);

		ck_assert_int_eq(lm_graph_add_edge(whole, 0, N, &z, LOOP_INFO, 1), 0);
		ck_assert_int_eq(lm_graph_add_edge(grown, 0, N, &z, LOOP_INFO, 1), 0);
	}
	ck_assert_int_eq(lm_graph_optimize(whole, NULL, NULL), 0);
	ck_assert_int_eq(lm_graph_optimize(grown, NULL, NULL), 0);
	for (i = 0; i <= N; i++) {
		lm_pose u = lm_graph_pose(whole, i), v = lm_graph_pose(grown, i);

		ck_assert_double_eq(u.x, v.x);
		ck_assert_double_eq(u.y, v.y);
		ck_assert_double_eq(u.theta, v.theta);
	}
	/* Closed: the end is back at the start. */
	ck_assert_double_lt(hypot(lm_graph_pose(grown, N).x, lm_graph_pose(grown, N).y), 0.05);
	lm_graph_free(whole);
	lm_graph_free(grown);
}
END_TEST


/* Edges given twice and both ways round, and many loops into a few nodes
 * (several neighbours per unknown, node 0 among them): every edge agrees
 * with the true poses, so from a scrambled start both graphs (this and
 * each edge once with its information doubled) reach them, in fewer than
 * the iterations allowed. Fails when an entry of the normal equations goes
 * to another's slot. */
START_TEST(test_repeated_edges)
{
	enum { SIDE = 5, N = 4 * SIDE };
	lm_graph *twice, *once;
	lm_graph_report rep;
	double two[9];
	size_t i, k;

	for (k = 0; k < 9; k++)
		two[k] = 2.0 * LOOP_INFO[k];
	tu_seed(3);
	ck_assert_int_eq(lm_graph_new(&twice, N + 1), 0);
	ck_assert_int_eq(lm_graph_new(&once, N + 1), 0);
	for (i = 1; i <= N; i++) {
		lm_pose p = true_pose(i, SIDE), a = true_pose(i - 1, SIDE);
		lm_pose z = lm_pose_between(&a, &p);

		p.x += tu_gauss(0.2);
		p.y += tu_gauss(0.2);
		p.theta += tu_gauss(0.1);
		lm_graph_set_pose(twice, i, &p);
		lm_graph_set_pose(once, i, &p);
		ck_assert_int_eq(lm_graph_add_edge(twice, i - 1, i, &z, ODO_INFO, 0), 0);
		ck_assert_int_eq(lm_graph_add_edge(once, i - 1, i, &z, ODO_INFO, 0), 0);
	}
	/* Loops from every third node into nodes 0, 1, 2 and 7. */
	for (i = 3; i <= N; i += 3) {
		static const size_t to[] = { 0, 1, 2, 7 };

		for (k = 0; k < 4; k++) {
			lm_pose a = true_pose(to[k], SIDE), b = true_pose(i, SIDE);
			lm_pose z = lm_pose_between(&a, &b), back = lm_pose_between(&b, &a);

			if (to[k] + 2 > i)
				continue;
			ck_assert_int_eq(lm_graph_add_edge(twice, to[k], i, &z, LOOP_INFO, 0), 0);
			ck_assert_int_eq(lm_graph_add_edge(twice, to[k], i, &z, LOOP_INFO, 0), 0);
			/* and from the other end (every edge agrees with the truth,
			 * so any information leaves the answer there) */
			ck_assert_int_eq(lm_graph_add_edge(twice, i, to[k], &back, ODO_INFO, 0), 0);
			ck_assert_int_eq(lm_graph_add_edge(once, to[k], i, &z, two, 0), 0);
		}
	}
	{
		lm_graph_options go = LM_GRAPH_OPTIONS_INIT;

		go.tolerance = 1e-10;
		ck_assert_int_eq(lm_graph_optimize(twice, &rep, &go), 0);
		ck_assert_uint_lt(rep.iterations, go.iterations);
		ck_assert_int_eq(lm_graph_optimize(once, &rep, &go), 0);
		ck_assert_uint_lt(rep.iterations, go.iterations);
	}
	assert_same_poses(twice, once, N, 1e-8);
	for (i = 0; i <= N; i++) {
		lm_pose t = true_pose(i, SIDE), v = lm_graph_pose(once, i);

		ck_assert_double_eq_tol(v.x, t.x, 1e-6);
		ck_assert_double_eq_tol(v.y, t.y, 1e-6);
		ck_assert_double_eq_tol(lm_angle_wrap(v.theta - t.theta), 0.0, 1e-6);
	}
	lm_graph_free(twice);
	lm_graph_free(once);
}
END_TEST

/* Step i of two laps of the square of the given side: its odometry edge
 * z, and on the second lap, every third step, an exact loop edge to the
 * same place on the first. */
static void add_lap_edges(lm_graph *g, size_t i, const lm_pose *z, size_t side)
{
	size_t lap = 4 * side;

	ck_assert_int_eq(lm_graph_add_edge(g, i - 1, i, z, ODO_INFO, 0), 0);
	if (i >= lap && i % 3 == 0) {
		lm_pose s = true_pose(i - lap, side), t = true_pose(i, side);
		lm_pose l = lm_pose_between(&s, &t);

		ck_assert_int_eq(lm_graph_add_edge(g, i - lap, i, &l, LOOP_INFO, 0), 0);
	}
}

/* A graph solved again and again as it grows, as a mapper does (each
 * solve from the last one's poses), answers as the graph made whole and
 * solved once. */
START_TEST(test_solved_as_it_grows)
{
	enum { SIDE = 8, LAP = 4 * SIDE, N = 2 * LAP };
	lm_graph *grown, *whole;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_pose p = { 0, 0, 0 };
	size_t i;

	go.tolerance = 1e-10;
	tu_seed(5);
	ck_assert_int_eq(lm_graph_new(&grown, 1), 0);
	ck_assert_int_eq(lm_graph_new(&whole, N + 1), 0);
	for (i = 1; i <= N; i++) {
		lm_pose z = odometry_step(i, SIDE, 0.02, 0.7);
		p = lm_pose_compose(&p, &z);
		ck_assert_int_eq(lm_graph_add_node(grown, &p), 0);
		lm_graph_set_pose(whole, i, &p);
		/* The second lap sees the first every few steps. */
		add_lap_edges(grown, i, &z, SIDE);
		add_lap_edges(whole, i, &z, SIDE);
		/* Solved every few nodes, as a mapper does. */
		if (i >= LAP && i % 2 == 0)
			ck_assert_int_eq(lm_graph_optimize(grown, NULL, &go), 0);
	}
	ck_assert_int_eq(lm_graph_optimize(grown, NULL, &go), 0);
	ck_assert_int_eq(lm_graph_optimize(whole, NULL, &go), 0);
	assert_same_poses(grown, whole, N, 1e-7);
	lm_graph_free(grown);
	lm_graph_free(whole);
}
END_TEST

/* cost_tolerance stops the solve once a step barely lowers the cost:
 * fewer iterations than the step tolerance alone takes, near the same
 * answer; 0 leaves the step tolerance alone to decide; a negative one is
 * refused. */
START_TEST(test_cost_tolerance)
{
	enum { SIDE = 8, LAP = 4 * SIDE, N = 2 * LAP };
	lm_graph *a, *b;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report ra, rb;
	lm_pose p = { 0, 0, 0 };
	size_t i;

	ck_assert_double_eq(go.cost_tolerance, 0.0);
	go.tolerance = 1e-12;
	tu_seed(7);
	ck_assert_int_eq(lm_graph_new(&a, N + 1), 0);
	ck_assert_int_eq(lm_graph_new(&b, N + 1), 0);
	for (i = 1; i <= N; i++) {
		lm_pose z = odometry_step(i, SIDE, 0.02, 0.7);

		p = lm_pose_compose(&p, &z);
		lm_graph_set_pose(a, i, &p);
		lm_graph_set_pose(b, i, &p);
		add_lap_edges(a, i, &z, SIDE);
		add_lap_edges(b, i, &z, SIDE);
	}
	ck_assert_int_eq(lm_graph_optimize(a, &ra, &go), 0);
	go.cost_tolerance = 1e-3;
	ck_assert_int_eq(lm_graph_optimize(b, &rb, &go), 0);
	ck_assert_uint_lt(rb.iterations, ra.iterations);
	ck_assert_uint_ge(rb.iterations, 1);
	ck_assert_double_le(rb.chi2_after, 1.01 * ra.chi2_after);
	assert_same_poses(a, b, N, 0.05);
	go.cost_tolerance = -1.0;
	ck_assert_int_eq(lm_graph_optimize(b, NULL, &go), LM_EINVAL);
	go.cost_tolerance = NAN;
	ck_assert_int_eq(lm_graph_optimize(b, NULL, &go), LM_EINVAL);
	lm_graph_free(a);
	lm_graph_free(b);
}
END_TEST

/* Nodes held where they are (fixed_nodes): held at the whole graph's
 * optimum, the rest solved alone lands on that optimum too; the held
 * ones do not move by a bit; holding every node moves nothing. */
START_TEST(test_held_nodes)
{
	enum { SIDE = 8, LAP = 4 * SIDE, N = 2 * LAP };
	lm_graph *whole, *held;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report rep;
	lm_pose p = { 0, 0, 0 }, odo[N + 1];
	size_t i;

	go.tolerance = 1e-10;
	tu_seed(6);
	ck_assert_int_eq(lm_graph_new(&whole, N + 1), 0);
	ck_assert_int_eq(lm_graph_new(&held, N + 1), 0);
	odo[0] = p;
	for (i = 1; i <= N; i++) {
		lm_pose z = odometry_step(i, SIDE, 0.02, 0.7);

		p = lm_pose_compose(&p, &z);
		odo[i] = p;
		lm_graph_set_pose(whole, i, &p);
		add_lap_edges(whole, i, &z, SIDE);
		add_lap_edges(held, i, &z, SIDE);
	}
	ck_assert_int_eq(lm_graph_optimize(whole, NULL, &go), 0);
	/* The first lap where the whole solve put it, the second where the
	 * odometry did. */
	for (i = 0; i <= N; i++) {
		lm_pose q = i <= LAP ? lm_graph_pose(whole, i) : odo[i];

		lm_graph_set_pose(held, i, &q);
	}
	go.fixed_nodes = LAP + 1;
	ck_assert_int_eq(lm_graph_optimize(held, &rep, &go), 0);
	ck_assert_uint_gt(rep.iterations, 1);
	assert_same_poses(held, whole, N, 1e-7);
	for (i = 0; i <= LAP; i++) {
		lm_pose a = lm_graph_pose(held, i), b = lm_graph_pose(whole, i);

		ck_assert(a.x == b.x && a.y == b.y && a.theta == b.theta);
	}
	/* Every node held: nothing to move. */
	lm_graph_set_pose(held, N, &odo[N]);
	go.fixed_nodes = N + 1;
	ck_assert_int_eq(lm_graph_optimize(held, &rep, &go), 0);
	p = lm_graph_pose(held, N);
	ck_assert(p.x == odo[N].x && p.y == odo[N].y && p.theta == odo[N].theta);
	lm_graph_free(whole);
	lm_graph_free(held);
}
END_TEST

/* A solve that holds the nodes of a false loop closure still counts it
 * as an outlier once the weights of the solve that found it are taken
 * back (as the mapper does with its copies). */
START_TEST(test_held_outlier_counted)
{
	enum { N = 30, MORE = 10 };
	lm_graph *c;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report rep;
	lm_pose z = { 0.5, 0, 0 }, p;
	lm_graph *g = line_with_false_loop(N, &p);
	size_t i;

	ck_assert_int_eq(lm__graph_copy(&c, g), 0);
	ck_assert_int_eq(lm_graph_optimize(c, &rep, NULL), 0);
	ck_assert_uint_eq(rep.outliers, 1);
	lm__graph_take_weights(g, c);
	lm_graph_free(c);
	for (i = N; i < N + MORE; i++) {
		p = lm_pose_compose(&p, &z);
		ck_assert_int_eq(lm_graph_add_node(g, &p), 0);
		ck_assert_int_eq(lm_graph_add_edge(g, i - 1, i, &z, LOOP_INFO, 0), 0);
	}
	ck_assert_int_eq(lm__graph_copy(&c, g), 0);
	go.fixed_nodes = N;
	ck_assert_int_eq(lm_graph_optimize(c, &rep, &go), 0);
	ck_assert_uint_eq(rep.outliers, 1);
	lm_graph_free(c);
	lm_graph_free(g);
}
END_TEST

/* Σ eᵀΩe over the edges at the graph's poses, from their definition (b
 * in a's frame less z), for the report to be checked against. */
static double graph_chi2(const lm_graph *g, size_t ne, const size_t (*ends)[2],
			 const lm_pose *z, const double (*info)[9])
{
	double sum = 0.0;
	size_t k;

	for (k = 0; k < ne; k++) {
		lm_pose a = lm_graph_pose(g, ends[k][0]), b = lm_graph_pose(g, ends[k][1]);
		lm_pose d = lm_pose_between(&a, &b);
		double r[3] = { d.x - z[k].x, d.y - z[k].y, lm_angle_wrap(d.theta - z[k].theta) };
		int i, j;

		for (i = 0; i < 3; i++)
			for (j = 0; j < 3; j++)
				sum += r[i] * info[k][3 * i + j] * r[j];
	}
	return sum;
}

/* The report's χ² before and after count every edge, those between held
 * nodes too (their residuals found once, as the poses they join stay):
 * a lap of odometry with loops, its first half held and off its solved
 * place (so the held edges' χ² is far from 0), against the sums made
 * from the edges' definition; with no iteration, before and after alike. */
START_TEST(test_report_counts_held_edges)
{
	enum { SIDE = 6, LAP = 4 * SIDE, NE = 2 * LAP };
	lm_graph *g;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report rep;
	lm_pose p = { 0, 0, 0 }, z[NE];
	size_t ends[NE][2], ne = 0, i, held = LAP / 2;
	double info[NE][9], before, after, held_part = 0.0;
	unsigned int iters;

	tu_seed(23);
	ck_assert_int_eq(lm_graph_new(&g, LAP + 1), 0);
	for (i = 1; i <= LAP; i++) {
		lm_pose step = odometry_step(i, SIDE, 0.03, 1.5);

		p = lm_pose_compose(&p, &step);
		lm_graph_set_pose(g, i, &p);
		ends[ne][0] = i - 1;
		ends[ne][1] = i;
		z[ne] = odometry_step(i, SIDE, 0.0, 0.0);
		memcpy(info[ne], ODO_INFO, sizeof(ODO_INFO));
		ck_assert_int_eq(lm_graph_add_edge(g, i - 1, i, &z[ne], info[ne], 0), 0);
		ne++;
		/* A loop back to the held half from every fourth node. */
		if (i % 4 == 0 && i > 4) {
			size_t j = (i / 2) % held;
			lm_pose a = true_pose(j, SIDE), b = true_pose(i, SIDE);

			ends[ne][0] = j;
			ends[ne][1] = i;
			z[ne] = lm_pose_between(&a, &b);
			memcpy(info[ne], LOOP_INFO, sizeof(LOOP_INFO));
			ck_assert_int_eq(lm_graph_add_edge(g, j, i, &z[ne], info[ne], 0), 0);
			ne++;
		}
	}
	for (i = 0; i < ne; i++)
		if (ends[i][0] < held && ends[i][1] < held)
			held_part += graph_chi2(g, 1, (const size_t (*)[2])&ends[i], &z[i], (const double (*)[9])&info[i]);
	ck_assert_double_gt(held_part, 1.0);
	for (iters = 0; iters <= 1; iters++) {
		lm_graph *c;

		ck_assert_int_eq(lm__graph_copy(&c, g), 0);
		before = graph_chi2(c, ne, (const size_t (*)[2])ends, z, (const double (*)[9])info);
		go.fixed_nodes = held;
		go.iterations = iters ? 20 : 0;
		ck_assert_int_eq(lm_graph_optimize(c, &rep, &go), 0);
		after = graph_chi2(c, ne, (const size_t (*)[2])ends, z, (const double (*)[9])info);
		ck_assert_double_eq_tol(rep.chi2_before, before, 1e-9 * before);
		ck_assert_double_eq_tol(rep.chi2_after, after, 1e-9 * before);
		if (iters) {
			ck_assert_uint_gt(rep.iterations, 1);
			/* The solve lowered what it could move, not the held part. */
			ck_assert_double_lt(after, before);
			ck_assert_double_gt(after, held_part);
		} else {
			ck_assert_uint_eq(rep.iterations, 0);
			ck_assert(rep.chi2_after == rep.chi2_before);
		}
		lm_graph_free(c);
	}
	lm_graph_free(g);
}
END_TEST

/* more nodes after g's last, at *p on: 0.5 m steps that wobble, a
 * robust loop 20 nodes back from every seventh node, a false one from
 * every 21st. */
static void grow_line(lm_graph *g, lm_pose *p, size_t more)
{
	const lm_pose z = { 0.5, 0, 0 }, wrong = { 2.0, -1.0, 0.7 };
	size_t i, n0 = lm_graph_size(g);

	for (i = n0; i < n0 + more; i++) {
		*p = lm_pose_compose(p, &z);
		p->y += 0.01 * (double)(i % 3);
		ck_assert_int_eq(lm_graph_add_node(g, p), 0);
		ck_assert_int_eq(lm_graph_add_edge(g, i - 1, i, &z, ODO_INFO, 0), 0);
		if (i % 7 == 0)
			ck_assert_int_eq(lm_graph_add_edge(g, i - 20, i, i % 21 ? &z : &wrong,
							   LOOP_INFO, 1), 0);
	}
}

/* A solved copy, its weights taken back, refreshed from the graph that
 * grew since (nodes, chain and robust loop edges, one of them false, and
 * poses moved) is the graph's copy as lm__graph_copy() makes it: the two
 * solve to the same poses and report, bit for bit, twice over. */
START_TEST(test_refreshed_copy)
{
	enum { N = 30, MORE = 40 };
	lm_graph *c, *fresh;
	lm_graph_report ra, rb;
	lm_pose p;
	lm_graph *g = line_with_false_loop(N, &p);
	size_t k, round;

	ck_assert_int_eq(lm__graph_copy(&c, g), 0);
	for (round = 0; round < 2; round++) {
		size_t n0 = lm_graph_size(g);

		ck_assert_int_eq(lm_graph_optimize(c, &ra, NULL), 0);
		lm__graph_take_weights(g, c);
		/* The solved poses back, some of them moved again. */
		for (k = 0; k < n0; k++) {
			lm_pose q = lm_graph_pose(c, k);

			if (k % 5 == 3)
				q.x += 0.05;
			lm_graph_set_pose(g, k, &q);
		}
		grow_line(g, &p, MORE);
		ck_assert_int_eq(lm__graph_refresh(c, g), 0);
		ck_assert_int_eq(lm__graph_copy(&fresh, g), 0);
		ck_assert_uint_eq(lm_graph_size(c), lm_graph_size(g));
		ck_assert_uint_eq(lm_graph_edges(c), lm_graph_edges(g));
		ck_assert_int_eq(lm_graph_optimize(c, &ra, NULL), 0);
		ck_assert_int_eq(lm_graph_optimize(fresh, &rb, NULL), 0);
		ck_assert_uint_eq(ra.iterations, rb.iterations);
		ck_assert_uint_eq(ra.outliers, rb.outliers);
		ck_assert(ra.chi2_before == rb.chi2_before && ra.chi2_after == rb.chi2_after);
		for (k = 0; k < lm_graph_size(g); k++) {
			lm_pose u = lm_graph_pose(c, k), v = lm_graph_pose(fresh, k);

			ck_assert(u.x == v.x && u.y == v.y && u.theta == v.theta);
		}
		lm_graph_free(fresh);
	}
	lm_graph_free(c);
	lm_graph_free(g);
}
END_TEST

/* Nodes 0..n of a and b the same, bit for bit. */
static void assert_equal_poses(const lm_graph *a, const lm_graph *b)
{
	size_t k;

	ck_assert_uint_eq(lm_graph_size(a), lm_graph_size(b));
	for (k = 0; k < lm_graph_size(a); k++) {
		lm_pose u = lm_graph_pose(a, k), v = lm_graph_pose(b, k);

		ck_assert(u.x == v.x && u.y == v.y && u.theta == v.theta);
	}
}

/* g solved twice on copies, with lm__graph_optimize_planned(plan,
 * report_chi2) into *ra and lm_graph_optimize() into *rb: the same poses,
 * bit for bit, in as many iterations (more than one), the same outliers
 * and bandwidth. */
static void solve_both_ways(const lm_graph *g, const lm_graph_options *go, lm__graph_plan *plan,
			    int report_chi2, lm_graph_report *ra, lm_graph_report *rb)
{
	lm_graph *a, *b;

	ck_assert_int_eq(lm__graph_copy(&a, g), 0);
	ck_assert_int_eq(lm__graph_copy(&b, g), 0);
	ck_assert_int_eq(lm__graph_optimize_planned(a, ra, go, plan, report_chi2), 0);
	ck_assert_int_eq(lm_graph_optimize(b, rb, go), 0);
	ck_assert_uint_gt(ra->iterations, 1);
	ck_assert_uint_eq(ra->iterations, rb->iterations);
	ck_assert_uint_eq(ra->outliers, rb->outliers);
	ck_assert_uint_eq(ra->bandwidth, rb->bandwidth);
	assert_equal_poses(a, b);
	lm_graph_free(a);
	lm_graph_free(b);
}

/* A solve with its plan made beforehand, of the graph's shape, before
 * its poses moved (as the mapper makes the last solve's while the one
 * in flight ends): the same poses and report, bit for bit, as a solve
 * making its own. A plan of another shape (an edge added since, other
 * nodes held) is ignored; a graph with nothing to solve has no plan. */
START_TEST(test_planned_solve)
{
	enum { SIDE = 8, N = 8 * SIDE };
	lm_graph *g, *e;
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report ra, rb;
	lm__graph_plan *plan;
	lm_pose p = { 0, 0, 0 }, z = { 0.5, 0, 0 };
	size_t i, round;

	tu_seed(29);
	ck_assert_int_eq(lm_graph_new(&g, N + 1), 0);
	for (i = 1; i <= N; i++) {
		lm_pose step = odometry_step(i, SIDE, 0.02, 0.7);

		p = lm_pose_compose(&p, &step);
		add_lap_edges(g, i, &step, SIDE);
	}
	for (round = 0; round < 3; round++) {
		go.fixed_nodes = round == 2 ? 5 : 1;
		ck_assert_int_eq(lm__graph_plan_new(&plan, g, 1), 0);
		if (round == 1) /* the shape changes after the plan */
			ck_assert_int_eq(lm_graph_add_edge(g, 3, N - 3, &z, LOOP_INFO, 1), 0);
		/* The poses move after the plan. */
		for (i = 1, p.x = p.y = p.theta = 0.0; i <= N; i++) {
			p = lm_pose_compose(&p, &z);
			p.theta += 0.01 * (double)round;
			lm_graph_set_pose(g, i, &p);
		}
		solve_both_ways(g, &go, plan, 1, &ra, &rb);
		ck_assert(ra.chi2_before == rb.chi2_before && ra.chi2_after == rb.chi2_after);
	}
	ck_assert_int_eq(lm__graph_plan_new(&plan, g, N + 1), LM_EINVAL);
	ck_assert_int_eq(lm_graph_new(&e, 3), 0);
	ck_assert_int_eq(lm__graph_plan_new(&plan, e, 1), LM_EINVAL);
	ck_assert_int_eq(lm__graph_plan_new(NULL, g, 1), LM_EINVAL);
	/* Taken even when the call fails. */
	ck_assert_int_eq(lm__graph_plan_new(&plan, g, 1), 0);
	ck_assert_int_eq(lm__graph_optimize_planned(NULL, NULL, NULL, plan, 1), LM_EINVAL);
	lm__graph_plan_free(NULL);
	lm_graph_free(e);
	lm_graph_free(g);
}
END_TEST

/* A solve that leaves the χ² report out moves the poses as one that
 * makes it, bit for bit, in as many iterations and with the same
 * outliers (the cost tolerance deciding, robust edges, held nodes or
 * none); its χ² are NAN. */
START_TEST(test_solve_without_chi2)
{
	enum { N = 40, MORE = 30 };
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph_report ra, rb;
	lm_pose p;
	lm_graph *g = line_with_false_loop(N, &p);
	size_t held;

	grow_line(g, &p, MORE);
	go.cost_tolerance = 1e-4;
	for (held = 1; held <= N; held += N - 1) {
		go.fixed_nodes = held;
		solve_both_ways(g, &go, NULL, 0, &ra, &rb);
		ck_assert(isnan(ra.chi2_before) && isnan(ra.chi2_after));
		ck_assert(rb.chi2_after < rb.chi2_before);
	}
	ck_assert_uint_ge(rb.outliers, 1);
	lm_graph_free(g);
}
END_TEST

START_TEST(test_errors)
{
	lm_graph *g = (lm_graph *)0x1;
	lm_pose z = { 1, 0, 0 }, nan = { NAN, 0, 0 };
	double bad[9] = { 1, 0, 0, 0, 1, 0, 0, 0, INFINITY };

	ck_assert_int_eq(lm_graph_new(&g, 0), LM_EINVAL);
	ck_assert_ptr_eq(g, (lm_graph *)0x1);
	ck_assert_int_eq(lm_graph_new(&g, 4), 0);
	ck_assert_int_eq(lm_graph_optimize(g, NULL, NULL), LM_EEMPTY);
	ck_assert_int_eq(lm_graph_add_edge(g, 1, 1, &z, ODO_INFO, 0), LM_EINVAL);
	ck_assert_int_eq(lm_graph_add_edge(g, 0, 4, &z, ODO_INFO, 0), LM_EINVAL);
	ck_assert_int_eq(lm_graph_add_edge(g, 0, 1, &nan, ODO_INFO, 0), LM_EINVAL);
	ck_assert_int_eq(lm_graph_add_edge(g, 0, 1, &z, bad, 0), LM_EINVAL);
	ck_assert_int_eq(lm_graph_set_pose(g, 2, &nan), LM_EINVAL);
	/* Nodes 2 and 3 hang on their own: not connected to node 0. */
	ck_assert_int_eq(lm_graph_add_edge(g, 0, 1, &z, ODO_INFO, 0), 0);
	ck_assert_int_eq(lm_graph_add_edge(g, 2, 3, &z, ODO_INFO, 0), 0);
	ck_assert_int_eq(lm_graph_optimize(g, NULL, NULL), LM_ENOTFOUND);
	ck_assert_uint_eq(lm_graph_edges(g), 2);
	lm_graph_free(g);
}
END_TEST

/* ------------------------------------------- libraries on first use */

/* Check forks each test from a runner that never solved: a test sees
 * the process as a program starts, unless CK_FORK=no runs them in one. */
static int fresh_process(void)
{
	const char *f = getenv("CK_FORK");

	return !f || strcmp(f, "no") != 0;
}

/* The analysis as CHOLMOD makes it by itself (AMD over the 3N unknowns,
 * main's path), standing in for the one given the blocks' order. */
static cholmod_factor *(*given_analyze)(cholmod_sparse *, int *, int *, size_t,
					cholmod_common *);
static double fill_given, fill_own;

static cholmod_factor *own_order(cholmod_sparse *A, int *perm, int *fset, size_t fsize,
				 cholmod_common *cc)
{
	cholmod_factor *L;

	(void)perm;
	(void)fset;
	(void)fsize;
	cc->nmethods = 0;
	cc->method[0].ordering = CHOLMOD_GIVEN;
	L = lm__cholmod.analyze(A, cc);
	fill_own = cc->lnz;
	return L;
}

static cholmod_factor *counted_order(cholmod_sparse *A, int *perm, int *fset,
				     size_t fsize, cholmod_common *cc)
{
	cholmod_factor *L = given_analyze(A, perm, fset, fsize, cc);

	fill_given = cc->lnz;
	return L;
}

/* A random chain with loops across it: solved under the blocks' order,
 * the same poses (1e-9) as under CHOLMOD's own order, and a factor about
 * as sparse. */
START_TEST(test_block_order)
{
	lm_graph_options go = LM_GRAPH_OPTIONS_INIT;
	lm_graph *g = NULL, *h = NULL;
	lm_pose truth[300];
	size_t n = 300, k, fixed;

	tu_seed(20261218);
	for (k = 0; k < n; k++) {
		lm_pose step = { 0.5 + tu_gauss(0.1), tu_gauss(0.05), tu_gauss(0.3) };

		truth[k] = k ? lm_pose_compose(&truth[k - 1], &step) : (lm_pose){ 0, 0, 0 };
	}
	ck_assert_int_eq(lm_graph_new(&g, 1), 0);
	for (k = 1; k < n; k++) {
		lm_pose z = lm_pose_between(&truth[k - 1], &truth[k]), prev, p;

		z.x += tu_gauss(0.02);
		z.theta += tu_gauss(0.01);
		prev = lm_graph_pose(g, k - 1);
		p = lm_pose_compose(&prev, &z);
		ck_assert_int_eq(lm_graph_add_node(g, &p), 0);
		ck_assert_int_eq(lm_graph_add_edge(g, k - 1, k, &z, ODO_INFO, 0), 0);
	}
	for (k = 0; k < 60; k++) {
		size_t a = (size_t)tu_uniform(0.0, (double)n), b = (size_t)tu_uniform(0.0, (double)n);
		lm_pose z;

		if (a >= n || b >= n || a == b)
			continue;
		z = lm_pose_between(&truth[a], &truth[b]);
		ck_assert_int_eq(lm_graph_add_edge(g, a, b, &z, LOOP_INFO, 0), 0);
	}
	go.tolerance = 1e-13;
	go.iterations = 200;
	ck_assert_int_eq(lm__cholmod_load(), 0);
	given_analyze = lm__cholmod.analyze_p;
	for (fixed = 1; fixed <= 100; fixed += 99) {
		go.fixed_nodes = fixed;
		ck_assert_int_eq(lm__graph_copy(&h, g), 0);
		lm__cholmod.analyze_p = counted_order;
		ck_assert_int_eq(lm_graph_optimize(g, NULL, &go), 0);
		lm__cholmod.analyze_p = own_order;
		ck_assert_int_eq(lm_graph_optimize(h, NULL, &go), 0);
		lm__cholmod.analyze_p = given_analyze;
		assert_same_poses(g, h, n - 1, 1e-9);
		ck_assert(fill_given > 0.0 && fill_own > 0.0);
		ck_assert(fill_given <= 1.25 * fill_own);
		lm_graph_free(h);
		h = NULL;
	}
	lm_graph_free(g);
}
END_TEST

START_TEST(test_cholmod_on_first_solve)
{
	lm_graph *g = NULL;
	lm_pose z = { 1, 0, 0 };

	/* Not linked: the program starts without CHOLMOD's chain. */
	if (fresh_process())
		ck_assert(!lm__lazy_present(LM_CHOLMOD_SONAME));
	ck_assert_int_eq(lm_graph_new(&g, 3), 0);
	ck_assert_int_eq(lm_graph_add_edge(g, 0, 1, &z, ODO_INFO, 0), 0);
	ck_assert_int_eq(lm_graph_add_edge(g, 1, 2, &z, ODO_INFO, 0), 0);
	ck_assert_int_eq(lm_graph_optimize(g, NULL, NULL), 0);
	ck_assert(lm__lazy_present(LM_CHOLMOD_SONAME));
	ck_assert_ptr_nonnull(lm__cholmod.solve);
	ck_assert_int_eq(lm__cholmod_load(), 0);
	lm_graph_free(g);
}
END_TEST

typedef struct two_fns {
	int (*start)(cholmod_common *);
	int (*absent)(void);
} two_fns;

START_TEST(test_lazy_load_failures)
{
	static const lm__lazy_sym present[] = {
		LM__LAZY_SYM(two_fns, start, cholmod_start),
		LM__LAZY_OPT(two_fns, absent, lm_no_such_function),
	};
	static const lm__lazy_sym absent[] = {
		LM__LAZY_SYM(two_fns, start, cholmod_start),
		LM__LAZY_SYM(two_fns, absent, lm_no_such_function),
	};
	static two_fns gone_table;
	static lm__lazy_lib gone = LM__LAZY_LIB_INIT("Nothing", "liblasmap-no-such.so.9",
						     present, &gone_table, NULL);
	two_fns t;
	int i;

	/* A library that is not there: an error naming it, no crash. */
	memset(&t, 0, sizeof(t));
	ck_assert_int_eq(lm__lazy_open(&t, "Nothing", "liblasmap-no-such.so.9", present, 2),
			 LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "cannot load Nothing"));
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "liblasmap-no-such.so.9"));
	ck_assert_ptr_null(t.start);
	/* A library without an entry point it must have. */
	ck_assert_int_eq(lm__lazy_open(&t, "CHOLMOD", LM_CHOLMOD_SONAME, absent, 2),
			 LM_EEXTERNAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "no lm_no_such_function"));
	/* An optional one missing: left NULL, the rest found. */
	ck_assert_int_eq(lm__lazy_open(&t, "CHOLMOD", LM_CHOLMOD_SONAME, present, 2), 0);
	ck_assert_ptr_nonnull(t.start);
	ck_assert_ptr_null(t.absent);
	/* The once-only loader gives every caller the first failure. */
	for (i = 0; i < 2; i++) {
		lm_error_clear();
		ck_assert_int_eq(lm__lazy_load(&gone), LM_EEXTERNAL);
		ck_assert_ptr_nonnull(strstr(lm_error_detail(), "liblasmap-no-such.so.9"));
	}
	ck_assert_ptr_null(gone_table.start);
}
END_TEST

static Suite *graph_suite(void)
{
	Suite *s = suite_create("graph");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_loop_closing);
	tcase_add_test(tc, test_false_loop_is_discarded);
	tcase_add_test(tc, test_consistent_graph_stays);
	tcase_add_test(tc, test_grown_graph);
	tcase_add_test(tc, test_repeated_edges);
	tcase_add_test(tc, test_solved_as_it_grows);
	tcase_add_test(tc, test_cost_tolerance);
	tcase_add_test(tc, test_held_nodes);
	tcase_add_test(tc, test_held_outlier_counted);
	tcase_add_test(tc, test_report_counts_held_edges);
	tcase_add_test(tc, test_refreshed_copy);
	tcase_add_test(tc, test_planned_solve);
	tcase_add_test(tc, test_solve_without_chi2);
	tcase_add_test(tc, test_errors);
	tcase_add_test(tc, test_cholmod_on_first_solve);
	tcase_add_test(tc, test_block_order);
	tcase_add_test(tc, test_lazy_load_failures);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(graph_suite());
}
