/* Alignment on synthetic indoor scenes: accuracy over random cases, the
 * ambiguous-peak case of section 4.1.3, curves, options and errors. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "align-private.h"
#include "scan-private.h"
#include "surface-lanes.h"
#include "scene.h"
#include "test-util.h"

#define NOISE_M 0.01

typedef struct stats {
	int cases, ok;
	double worst_xy, worst_th;
} stats;

static int within(const lm_pose *got, const lm_pose *want, double tol_m,
		  double tol_deg)
{
	return hypot(got->x - want->x, got->y - want->y) <= tol_m &&
	       fabs(LM_RAD2DEG(lm_angle_wrap(got->theta - want->theta))) <= tol_deg;
}

/* One random case: a free reference pose, a motion of up to ±50° and
 * 0.8 m, both scans simulated with noise, aligned from a zero estimate. */
static void random_case(const tu_scene *sc, size_t beams, lm_aligner *al,
			stats *st)
{
	lm_pose ref, cur, motion;
	lm_scan *a, *b;
	lm_align_result r;
	int rc;

	do {
		double d = 0.8 * sqrt(tu_uniform(0, 1)), phi = tu_uniform(-M_PI, M_PI);

		ref = tu_scene_random_pose(sc, 0.4);
		motion.x = d * cos(phi);
		motion.y = d * sin(phi);
		motion.theta = LM_DEG2RAD(tu_uniform(-50, 50));
		cur = lm_pose_compose(&ref, &motion);
	} while (!tu_scene_is_free(sc, cur.x, cur.y, 0.4));
	a = tu_scene_scan(sc, &ref, beams, 180, 8.191, NOISE_M);
	b = tu_scene_scan(sc, &cur, beams, 180, 8.191, NOISE_M);
	rc = lm_aligner_run(al, &r, a, b, NULL);
	st->cases++;
	if (rc == 0) {
		double exy = hypot(r.pose.x - motion.x, r.pose.y - motion.y);
		double eth = fabs(LM_RAD2DEG(lm_angle_wrap(r.pose.theta - motion.theta)));

		if (exy <= 0.02 && eth <= 0.5)
			st->ok++;
		if (exy > st->worst_xy)
			st->worst_xy = exy;
		if (eth > st->worst_th)
			st->worst_th = eth;
	}
	lm_scan_free(a);
	lm_scan_free(b);
}

static void run_cases(lm_align_method method, stats *total, int per_combo,
		      int verbose)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al;
	tu_scene scenes[3];
	size_t beams[2] = { 181, 361 };
	int i, j, k;

	o.method = method;
	ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
	tu_scene_room(&scenes[0]);
	tu_scene_corridor(&scenes[1]);
	tu_scene_clutter(&scenes[2], 42);
	tu_seed(2005);
	for (i = 0; i < 3; i++)
		for (j = 0; j < 2; j++) {
			stats st = { 0, 0, 0, 0 };

			for (k = 0; k < per_combo; k++)
				random_case(&scenes[i], beams[j], al, &st);
			if (verbose)
				printf("  %-9s %s %3zu beams: %3d/%3d within 2 cm and 0.5 deg "
				       "(worst %.3f m, %.2f deg)\n",
				       method == LM_ALIGN_REFINED ? "refined" : "histogram",
				       scenes[i].name, beams[j], st.ok, st.cases, st.worst_xy,
				       st.worst_th);
			total->cases += st.cases;
			total->ok += st.ok;
		}
	lm_aligner_free(al);
}

START_TEST(test_synthetic_accuracy)
{
	stats refined = { 0 }, hist = { 0 };

	/* 3 scenes × 2 beam counts × 36 = 216 random cases. */
	run_cases(LM_ALIGN_REFINED, &refined, 36, 1);
	run_cases(LM_ALIGN_HISTOGRAM, &hist, 36, 1);
	printf("  refined: %d/%d (%.1f %%), histogram: %d/%d (%.1f %%)\n",
	       refined.ok, refined.cases, 100.0 * refined.ok / refined.cases,
	       hist.ok, hist.cases, 100.0 * hist.ok / hist.cases);
	ck_assert_int_ge(refined.cases, 200);
	ck_assert_msg(refined.ok >= 0.95 * refined.cases,
		      "refined method: only %d of %d within 2 cm and 0.5°",
		      refined.ok, refined.cases);
}
END_TEST

/* Section 4.1.3: in a rectangular room a turn of θ and of θ - 90° give
 * the same wall directions, so the angle correlation has two peaks and
 * the larger one can be the wrong one; the estimate decides. */
START_TEST(test_ambiguous_peak)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al;
	tu_scene sc;
	lm_align_result r;
	lm_curve cv;
	int found = 0, tries;

	o.method = LM_ALIGN_HISTOGRAM;
	ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
	tu_scene_room(&sc);
	tu_seed(33);
	for (tries = 0; tries < 400 && !found; tries++) {
		lm_pose ref = tu_scene_random_pose(&sc, 0.6);
		lm_pose motion = { tu_uniform(-0.2, 0.2), tu_uniform(-0.2, 0.2),
				   LM_DEG2RAD(33) };
		lm_pose cur = lm_pose_compose(&ref, &motion);
		lm_scan *a, *b;
		size_t i, imax = 0;
		double peak_deg;

		if (!tu_scene_is_free(&sc, cur.x, cur.y, 0.6))
			continue;
		a = tu_scene_scan(&sc, &ref, 361, 180, 8.191, NOISE_M);
		b = tu_scene_scan(&sc, &cur, 361, 180, 8.191, NOISE_M);
		/* Is the absolute maximum the wrong peak here, near 33 - 90? */
		ck_assert_int_eq(lm_aligner_run(al, &r, a, b, NULL), 0);
		ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_ANGLE_XCORR), 0);
		for (i = 1; i < cv.n; i++)
			if (cv.values[i] > cv.values[imax])
				imax = i;
		peak_deg = cv.x0 + (double)imax * cv.dx;
		if (fabs(peak_deg - (33 - 90)) <= 2.0) {
			lm_pose cw = { 0, 0, LM_DEG2RAD(20) }, ccw = { 0, 0, LM_DEG2RAD(-50) };

			found = 1;
			/* Known to have turned counter-clockwise: the peak at +33. */
			ck_assert_int_eq(lm_aligner_run(al, &r, a, b, &cw), 0);
			ck_assert_msg(fabs(LM_RAD2DEG(r.rotation_peak) - 33) <= 1.0,
				      "estimate +20°: chose %g°", LM_RAD2DEG(r.rotation_peak));
			/* Told the other way, it follows the estimate to -57°. */
			ck_assert_int_eq(lm_aligner_run(al, &r, a, b, &ccw), 0);
			ck_assert_msg(fabs(LM_RAD2DEG(r.rotation_peak) + 57) <= 2.0,
				      "estimate -50°: chose %g°", LM_RAD2DEG(r.rotation_peak));
			/* The refined method checks both and finds the truth even
			 * from a zero estimate. */
			{
				lm_align_result rr;

				ck_assert_int_eq(lm_align(&rr, a, b, NULL, NULL), 0);
				ck_assert_msg(within(&rr.pose, &motion, 0.02, 0.5),
					      "refined: %g %g %g°", rr.pose.x, rr.pose.y,
					      LM_RAD2DEG(rr.pose.theta));
			}
		}
		lm_scan_free(a);
		lm_scan_free(b);
	}
	ck_assert_msg(found, "no pose pair with the wrong absolute maximum was found");
	lm_aligner_free(al);
}
END_TEST

/* Scans of the room from p and from p ⊕ m. */
static void room_pair(const lm_pose *p, const lm_pose *m, size_t beams,
		      unsigned long long seed, lm_scan **a, lm_scan **b)
{
	tu_scene sc;
	lm_pose q = lm_pose_compose(p, m);

	tu_scene_room(&sc);
	tu_seed(seed);
	ck_assert(tu_scene_is_free(&sc, q.x, q.y, 0.3));
	*a = tu_scene_scan(&sc, p, beams, 180, 8.191, NOISE_M);
	*b = tu_scene_scan(&sc, &q, beams, 180, 8.191, NOISE_M);
}

START_TEST(test_identity_and_curves)
{
	tu_scene sc;
	lm_pose p = { 3.0, 2.0, 0.4 };
	lm_scan *a;
	lm_aligner *al;
	lm_align_result r;
	lm_curve cv;
	int which;

	tu_scene_room(&sc);
	tu_seed(1);
	a = tu_scene_scan(&sc, &p, 361, 180, 8.191, 0.0);
	ck_assert_int_eq(lm_aligner_new(&al, NULL), 0);
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_ANGLE_XCORR), LM_ENOTFOUND);
	ck_assert_int_eq(lm_aligner_run(al, &r, a, a, NULL), 0);
	ck_assert_double_eq_tol(r.pose.x, 0.0, 1e-3);
	ck_assert_double_eq_tol(r.pose.y, 0.0, 1e-3);
	ck_assert_double_eq_tol(r.pose.theta, 0.0, 1e-4);
	ck_assert_double_ge(r.score, 0.99);
	ck_assert_uint_eq(r.points, lm_scan_valid_count(a));
	for (which = 0; which < LM_CURVE_COUNT; which++) {
		ck_assert_int_eq(lm_aligner_curve(&cv, al, which), 0);
		ck_assert_uint_gt(cv.n, 0);
		ck_assert(cv.dx > 0);
	}
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_ANGLE_HIST_REF), 0);
	ck_assert_uint_eq(cv.n, 180);
	ck_assert_double_eq(cv.x0, -90.0);
	/* The rotation curve spans the ±60° window around the estimate. */
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_ANGLE_XCORR), 0);
	ck_assert_uint_eq(cv.n, 121);
	ck_assert_double_eq_tol(cv.x0, -60.0, 1e-9);
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_X_XCORR), 0);
	ck_assert_uint_eq(cv.n, 201);
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_COUNT), LM_EINVAL);
	lm_aligner_free(al);
	lm_scan_free(a);
}
END_TEST

START_TEST(test_histogram_curves_peak_at_result)
{
	tu_scene sc;
	lm_pose p = { 3.0, 2.0, 0.0 }, m = { 0.3, -0.2, LM_DEG2RAD(12) }, q;
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *a, *b;
	lm_aligner *al;
	lm_align_result r;
	lm_curve cv;
	size_t i, best = 0;

	tu_scene_room(&sc);
	tu_seed(5);
	q = lm_pose_compose(&p, &m);
	a = tu_scene_scan(&sc, &p, 361, 180, 8.191, NOISE_M);
	b = tu_scene_scan(&sc, &q, 361, 180, 8.191, NOISE_M);
	o.method = LM_ALIGN_HISTOGRAM;
	ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
	ck_assert_int_eq(lm_aligner_run(al, &r, a, b, NULL), 0);
	ck_assert_msg(within(&r.pose, &m, 0.05, 1.0), "histogram: %g %g %g°",
		      r.pose.x, r.pose.y, LM_RAD2DEG(r.pose.theta));
	ck_assert_int_eq(lm_aligner_curve(&cv, al, LM_CURVE_ANGLE_XCORR), 0);
	for (i = 1; i < cv.n; i++)
		if (cv.values[i] > cv.values[best])
			best = i;
	ck_assert_double_eq_tol(cv.x0 + (double)best * cv.dx, LM_RAD2DEG(r.rotation_peak),
				1e-9);
	lm_aligner_free(al);
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

START_TEST(test_estimate_moves_windows)
{
	/* The windows are centred on the estimate: a motion outside them is
	 * found only when the estimate is near it. */
	lm_pose p = { 1.2, 0.9, 0.5 }, m = { 1.4, -0.3, LM_DEG2RAD(25) };
	lm_pose est = { 1.3, -0.2, LM_DEG2RAD(20) };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *a, *b;
	lm_align_result r;

	room_pair(&p, &m, 361, 9, &a, &b);
	o.window_m = 0.3;
	o.window_deg = 15;
	ck_assert_int_eq(lm_align(&r, a, b, &est, &o), 0);
	ck_assert_msg(within(&r.pose, &m, 0.02, 0.5), "got %g %g %g°", r.pose.x,
		      r.pose.y, LM_RAD2DEG(r.pose.theta));
	/* The histogram method searches only the windows: it finds the motion
	 * from the estimate, and not from zero. */
	o.method = LM_ALIGN_HISTOGRAM;
	ck_assert_int_eq(lm_align(&r, a, b, &est, &o), 0);
	ck_assert_msg(within(&r.pose, &m, 0.05, 1.0), "got %g %g %g°", r.pose.x,
		      r.pose.y, LM_RAD2DEG(r.pose.theta));
	if (lm_align(&r, a, b, NULL, &o) == 0)
		ck_assert(!within(&r.pose, &m, 0.05, 1.0));
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

START_TEST(test_projection_filter_option)
{
	lm_pose p = { 3.0, 2.5, 0.0 }, m = { 0.4, 0.1, LM_DEG2RAD(-20) };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *a, *b;
	lm_align_result r;
	size_t va, vb;

	room_pair(&p, &m, 181, 11, &a, &b);
	va = lm_scan_valid_count(a);
	vb = lm_scan_valid_count(b);
	o.projection_filter = 1;
	ck_assert_int_eq(lm_align(&r, a, b, &m, &o), 0);
	ck_assert(within(&r.pose, &m, 0.02, 0.5));
	/* The filter works on copies: the inputs keep their rays. */
	ck_assert_uint_eq(lm_scan_valid_count(a), va);
	ck_assert_uint_eq(lm_scan_valid_count(b), vb);
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

START_TEST(test_point_scans)
{
	/* Point-format scans (no polar geometry) align too. */
	tu_scene sc;
	lm_pose p = { 4.0, 3.0, 2.0 }, m = { -0.3, 0.25, LM_DEG2RAD(15) }, q;
	lm_point pa[361], pb[361];
	lm_scan *a, *b, *ta, *tb;
	lm_align_result r;
	size_t i, na = 0, nb = 0;

	tu_scene_room(&sc);
	tu_seed(13);
	q = lm_pose_compose(&p, &m);
	ta = tu_scene_scan(&sc, &p, 361, 180, 8.191, NOISE_M);
	tb = tu_scene_scan(&sc, &q, 361, 180, 8.191, NOISE_M);
	for (i = 0; i < 361; i++) {
		if (lm_scan_status(ta, i) == LM_RAY_VALID)
			pa[na++] = lm_scan_point(ta, i);
		if (lm_scan_status(tb, i) == LM_RAY_VALID)
			pb[nb++] = lm_scan_point(tb, i);
	}
	ck_assert_int_eq(lm_scan_new_points(&a, pa, na), 0);
	ck_assert_int_eq(lm_scan_new_points(&b, pb, nb), 0);
	ck_assert_int_eq(lm_align(&r, a, b, NULL, NULL), 0);
	ck_assert_msg(within(&r.pose, &m, 0.02, 0.5), "got %g %g %g°", r.pose.x,
		      r.pose.y, LM_RAD2DEG(r.pose.theta));
	lm_scan_free(a);
	lm_scan_free(b);
	lm_scan_free(ta);
	lm_scan_free(tb);
}
END_TEST

/* A view made ahead (lm__made_view) is the view made in place, array
 * for array, its normals aside until asked for; given to a slot, its
 * pool's buffers go with it. */
static void same_made_view(const lm_scan *s)
{
	lm__made_view mv;
	lm__view v, w;
	lm__pool slot = { 0 }, pool = { 0 };
	const lm__surface *a = &v.surf, *b = &w.surf;
	size_t n = lm_scan_size(s), pad = LM__RAY_PAD;

	ck_assert_int_eq(lm__made_view_build(&mv, s), 0);
	ck_assert_uint_eq(mv.key, lm__scan_key(s));
	lm__made_view_give(&mv, s, &v, &slot);
	lm__made_view_free(&mv);
	ck_assert_ptr_eq(v.scan, s);
	ck_assert_ptr_null(v.surf.normal);
	ck_assert_ptr_nonnull(v.surf.normal_ahead);
	ck_assert_int_eq(lm__surface_normals(&v.surf), 0);
	ck_assert_ptr_null(v.surf.normal_ahead);
	ck_assert_int_eq(lm__view_build(&w, s, &pool), 0);
	ck_assert_int_eq(lm__surface_normals(&w.surf), 0);
	ck_assert_int_eq(v.polar, w.polar);
	ck_assert_uint_eq(v.npts, w.npts);
	ck_assert_mem_eq(v.pts, w.pts, w.npts * sizeof(*w.pts));
	ck_assert_mem_eq(v.width, w.width, w.npts * sizeof(*w.width));
	ck_assert_uint_eq(a->n, b->n);
	ck_assert_mem_eq(a->p, b->p, b->n * sizeof(*b->p));
	ck_assert_mem_eq(a->link, b->link, n);
	ck_assert_mem_eq(a->ray_pt - pad, b->ray_pt - pad, (n + 2 * pad) * sizeof(*b->ray_pt));
	ck_assert_mem_eq(a->ray_xy - pad, b->ray_xy - pad, (n + 2 * pad) * sizeof(*b->ray_xy));
	ck_assert_mem_eq(a->normal, b->normal, b->n * sizeof(*b->normal));
	ck_assert(a->tol_m == b->tol_m && a->tol_per_m == b->tol_per_m &&
		  a->spacing == b->spacing && a->projective == b->projective);
	ck_assert_ptr_eq(a->pool, &slot);
	if (w.polar) {
		ck_assert_mem_eq(v.rays, w.rays, n * sizeof(*w.rays));
	} else {
		ck_assert_ptr_eq(a->near, slot.near);
		ck_assert(a->nx == b->nx && a->ny == b->ny && a->x0 == b->x0 && a->cell == b->cell);
		ck_assert_mem_eq(a->near, b->near, (size_t)(b->nx * b->ny) * sizeof(*b->near));
	}
	lm__view_free(&v);
	lm__view_free(&w);
	lm__pool_free(&slot);
	lm__pool_free(&pool);
}

START_TEST(test_view_made_ahead)
{
	tu_scene sc;
	lm_pose p = { 4.0, 3.0, 2.0 };
	lm_point pts[361];
	lm_scan *polar, *points;
	size_t i, n = 0;

	tu_scene_room(&sc);
	tu_seed(5);
	polar = tu_scene_scan(&sc, &p, 361, 180, 8.191, NOISE_M);
	for (i = 0; i < 361; i++)
		if (lm_scan_status(polar, i) == LM_RAY_VALID)
			pts[n++] = lm_scan_point(polar, i);
	ck_assert_int_eq(lm_scan_new_points(&points, pts, n), 0);
	same_made_view(polar);  /* the pool unused */
	same_made_view(points); /* the nearest-point map in the pool */
	lm_scan_free(polar);
	lm_scan_free(points);
}
END_TEST

START_TEST(test_errors)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al = (lm_aligner *)0x1;
	lm_align_result r = { .score = 7 };
	lm_scan *a, *b;
	lm_pose nanpose = { NAN, 0, 0 };
	size_t i;

	o.window_deg = 95;
	ck_assert_int_eq(lm_aligner_new(&al, &o), LM_EINVAL);
	o = (lm_align_options)LM_ALIGN_OPTIONS_INIT;
	o.angle_bin_deg = 0.7;   /* does not divide 180 */
	ck_assert_int_eq(lm_aligner_new(&al, &o), LM_EINVAL);
	o = (lm_align_options)LM_ALIGN_OPTIONS_INIT;
	o.k = 0;
	ck_assert_int_eq(lm_aligner_new(&al, &o), LM_EINVAL);
	o = (lm_align_options)LM_ALIGN_OPTIONS_INIT;
	o.version = 99;
	ck_assert_int_eq(lm_aligner_new(&al, &o), LM_EINVAL);
	ck_assert_ptr_eq(al, (lm_aligner *)0x1);

	/* Too few valid points. */
	lm_scan_new(&a, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1), 8.191);
	lm_scan_new(&b, 181, LM_DEG2RAD(-90), LM_DEG2RAD(1), 8.191);
	for (i = 0; i < 5; i++) {
		lm_scan_set_range(a, i, 1.0);
		lm_scan_set_range(b, i, 1.0);
	}
	ck_assert_int_eq(lm_align(&r, a, b, NULL, NULL), LM_EEMPTY);
	ck_assert_double_eq(r.score, 7);
	ck_assert_int_eq(lm_align(&r, a, b, &nanpose, NULL), LM_EINVAL);
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

/* Issue 15: a far point became an x/y histogram index unchecked (heap
 * overflow, or hundreds of GB), and a far estimate overflowed the lags.
 * Scans as read cannot hold far points any more; a caller's scan moved
 * far apart must still get an error, not a crash. */
START_TEST(test_far_scans)
{
	tu_scene sc;
	lm_pose p = { 4.0, 3.0, 2.0 }, m = { -0.3, 0.25, LM_DEG2RAD(15) }, q;
	lm_pose far_est = { 1e19, 0.0, 0.0 }, edge = { 0.0, -1e5, 0.0 };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_align_result r = { .score = 7 };
	lm_scan *a, *b, *c;
	int k, rc;

	tu_scene_room(&sc);
	tu_seed(17);
	q = lm_pose_compose(&p, &m);
	a = tu_scene_scan(&sc, &p, 361, 180, 8.191, NOISE_M);
	b = tu_scene_scan(&sc, &q, 361, 180, 8.191, NOISE_M);
	for (k = 0; k < 2; k++) {
		o.method = k ? LM_ALIGN_REFINED : LM_ALIGN_HISTOGRAM;
		ck_assert_int_eq(lm_align(&r, a, b, &far_est, &o), LM_EINVAL);
		ck_assert(strstr(lm_error_detail(), "lies beyond 100000 m") != NULL);
		/* At the bound: taken; the scans overlap there or not. */
		rc = lm_align(&r, a, b, &edge, &o);
		ck_assert_msg(rc == 0 || rc == LM_ENOTFOUND, "%d: %s", rc, lm_error_detail());
		/* The current scan moved 1e9 m away: its histogram would start
		 * 1e11 bins out. */
		ck_assert_int_eq(lm_scan_copy(&c, b), 0);
		lm_scan_translate(c, 1e9, 1e9);
		r.score = 7;
		ck_assert_int_eq(lm_align(&r, a, c, NULL, &o), LM_ERANGE);
		ck_assert_double_eq(r.score, 7);
		lm_scan_translate(c, 1e11, -1e11);
		ck_assert_int_eq(lm_align(&r, c, a, NULL, &o), LM_ERANGE);
		lm_scan_free(c);
	}
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

START_TEST(test_overlap)
{
	tu_scene sc;
	lm_pose p = { 3.0, 2.0, 0.0 }, far = { 3.0, 0.0, 1.0 }, zero = { 0, 0, 0 };
	lm_scan *a;
	double ov;

	tu_scene_room(&sc);
	a = tu_scene_scan(&sc, &p, 181, 180, 8.191, 0.0);
	ck_assert_int_eq(lm_align_overlap(&ov, a, a, &zero, 0.05), 0);
	ck_assert_double_eq_tol(ov, 1.0, 1e-12);
	ck_assert_int_eq(lm_align_overlap(&ov, a, a, &far, 0.05), 0);
	ck_assert_double_lt(ov, 0.3);
	ck_assert_int_eq(lm_align_overlap(&ov, a, a, &zero, 0.0), LM_EINVAL);
	lm_scan_free(a);
}
END_TEST

/* The score is the two-way visibility score of lasmap/align.h, not the
 * one-way overlap: on the README's pair about 0.93 where the overlap is
 * about 0.91 (the exact figures move with the matcher);
 * matched / points is that overlap; and a current scan that sees through
 * the reference's walls (a conflict weighs three landings) scores lower
 * than its overlap says. */
static void add_wall(tu_scene *s, double x0, double y0, double x1, double y1)
{
	tu_segment *g = &s->seg[s->nseg++];

	g->x0 = x0;
	g->y0 = y0;
	g->x1 = x1;
	g->y1 = y1;
}

/* A large hall (44 m × 30 m, a few pillars and a slanted wall) scanned
 * with 181 beams to 50 m, its ranges rounded to 5 cm as the Edmonton
 * scanner's are: the refinement, started from an odometry-like estimate
 * 15 cm and 3° off, must recover the motion within 3 cm and 0.3°. */
START_TEST(test_sparse_quantized)
{
	tu_scene sc;
	lm_pose ref = { 12.0, 9.0, 0.2 }, motion = { 0.9, 0.25, LM_DEG2RAD(8.0) };
	lm_pose cur = lm_pose_compose(&ref, &motion);
	lm_pose est = { motion.x + 0.12, motion.y - 0.09, motion.theta + LM_DEG2RAD(3.0) };
	lm_scan *a, *b, *s[2];
	lm_align_result r;
	size_t i, k;
	int p;

	memset(&sc, 0, sizeof(sc));
	add_wall(&sc, 0, 0, 44, 0);
	add_wall(&sc, 44, 0, 44, 22);
	add_wall(&sc, 44, 22, 36, 30);
	add_wall(&sc, 36, 30, 0, 30);
	add_wall(&sc, 0, 30, 0, 0);
	sc.outer_end = sc.nseg;
	for (p = 0; p < 6; p++) {
		double x = 6.0 + 6.5 * p, y = p % 2 ? 18.0 : 4.0;

		add_wall(&sc, x, y, x + 0.6, y);
		add_wall(&sc, x + 0.6, y, x + 0.6, y + 0.6);
		add_wall(&sc, x + 0.6, y + 0.6, x, y + 0.6);
		add_wall(&sc, x, y + 0.6, x, y);
	}
	tu_seed(13);
	a = tu_scene_scan(&sc, &ref, 181, 180, 50.0, 0.01);
	b = tu_scene_scan(&sc, &cur, 181, 180, 50.0, 0.01);
	s[0] = a;
	s[1] = b;
	for (k = 0; k < 2; k++)
		for (i = 0; i < lm_scan_size(s[k]); i++)
			if (lm_scan_status(s[k], i) == LM_RAY_VALID)
				ck_assert_int_eq(lm_scan_set_range(s[k], i,
					0.05 * floor(lm_scan_range(s[k], i) / 0.05 + 0.5)), 0);
	ck_assert_int_eq(lm_align(&r, a, b, &est, NULL), 0);
	ck_assert_msg(within(&r.pose, &motion, 0.03, 0.3),
		      "got %.4f %.4f %.3f°, want %.4f %.4f %.3f°", r.pose.x, r.pose.y,
		      LM_RAD2DEG(r.pose.theta), motion.x, motion.y, LM_RAD2DEG(motion.theta));
	ck_assert(r.information[0] > 0.0 && r.information[4] > 0.0 && r.information[8] > 0.0);
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

/* Two walls 2 m apart and 80 m long, seen to 8 m: nothing pins the
 * position along the corridor. The alignment must not fail, and its
 * information must say so: along the axis under a hundredth of across
 * it (the walls alone leave only the normals' noise: about 0.3 %). */
/* lm__refine() straight: from starts up to 0.25 m and 6° off, a 361-beam
 * pair (coarse to fine: the first iterations on every 2nd point) and
 * a 181-beam one (all points) end on the true motion. */
START_TEST(test_refine_from_far_starts)
{
	tu_scene sc;
	lm_pose ref = { 0.0, 0.0, 0.0 }, motion = { 0.30, -0.12, LM_DEG2RAD(7.0) };
	size_t beams[2] = { 361, 181 }, b, k, ok = 0, tried = 0;

	tu_scene_room(&sc);
	tu_seed(11);
	ref = tu_scene_random_pose(&sc, 0.6);
	for (b = 0; b < 2; b++) {
		lm_pose cur = lm_pose_compose(&ref, &motion);
		lm_scan *a = tu_scene_scan(&sc, &ref, beams[b], 180, 8.191, NOISE_M);
		lm_scan *c = tu_scene_scan(&sc, &cur, beams[b], 180, 8.191, NOISE_M);
		lm__view vr, vc;

		ck_assert_int_eq(lm__view_build(&vr, a, NULL), 0);
		ck_assert_int_eq(lm__view_build(&vc, c, NULL), 0);
		ck_assert_int_eq(lm__surface_normals(&vr.surf), 0);
		for (k = 0; k < 8; k++) {
			double ang = 2.0 * M_PI * (double)k / 8.0, off = 0.25 * (double)(k % 2 + 1) / 2.0;
			lm_pose p = { motion.x + off * cos(ang), motion.y + off * sin(ang),
				      motion.theta + LM_DEG2RAD(k % 2 ? 6.0 : -4.0) };
			unsigned int it = lm__refine(&vr.surf, vc.pts, vc.npts, &p, LM__NEAR_REACH, 20);

			tried++;
			ck_assert_uint_ge(it, 1);
			if (within(&p, &motion, 0.01, 0.2))
				ok++;
			else
				printf("  %zu beams, start %zu: %.4f %.4f %.3f° after %u iterations\n",
				       beams[b], k, p.x, p.y, LM_RAD2DEG(p.theta), it);
		}
		lm__view_free(&vr);
		lm__view_free(&vc);
		lm_scan_free(a);
		lm_scan_free(c);
	}
	ck_assert_uint_ge(ok, tried - 2);
}
END_TEST

/* lm__refine()'s stop: from close starts (odometry's few centimetres and
 * a degree), on noisy scans of the room, it ends on the motion in few
 * iterations, and none runs to max_iter (a point trading pairs each
 * iteration is a cycle, stopped at its middle). */
START_TEST(test_refine_stops_soon_on_the_motion)
{
	tu_scene sc;
	size_t beams[2] = { 361, 181 }, b, k, total_it = 0, calls = 0;

	tu_scene_room(&sc);
	tu_seed(23);
	for (b = 0; b < 2; b++) {
		for (k = 0; k < 40; k++) {
			lm_pose ref = tu_scene_random_pose(&sc, 0.6);
			lm_pose motion = { 0.1 * tu_uniform(-1.0, 1.0), 0.1 * tu_uniform(-1.0, 1.0),
					   LM_DEG2RAD(5.0 * tu_uniform(-1.0, 1.0)) };
			lm_pose cur = lm_pose_compose(&ref, &motion);
			lm_scan *a = tu_scene_scan(&sc, &ref, beams[b], 180, 8.191, NOISE_M);
			lm_scan *c = tu_scene_scan(&sc, &cur, beams[b], 180, 8.191, NOISE_M);
			lm_pose p = { motion.x + tu_uniform(-0.03, 0.03),
				      motion.y + tu_uniform(-0.03, 0.03),
				      motion.theta + LM_DEG2RAD(tu_uniform(-1.0, 1.0)) };
			lm__view vr, vc;
			unsigned int it;

			ck_assert_int_eq(lm__view_build(&vr, a, NULL), 0);
			ck_assert_int_eq(lm__view_build(&vc, c, NULL), 0);
			ck_assert_int_eq(lm__surface_normals(&vr.surf), 0);
			it = lm__refine(&vr.surf, vc.pts, vc.npts, &p, LM__NEAR_REACH, 20);
			ck_assert_uint_lt(it, 20);
			total_it += it;
			calls++;
			ck_assert_msg(within(&p, &motion, 0.02, 0.5),
				      "%zu beams, pair %zu: ended %.4f m %.3f° from the motion",
				      beams[b], k, hypot(p.x - motion.x, p.y - motion.y),
				      LM_RAD2DEG(fabs(p.theta - motion.theta)));
			lm__view_free(&vr);
			lm__view_free(&vc);
			lm_scan_free(a);
			lm_scan_free(c);
		}
	}
	ck_assert_msg((double)total_it / (double)calls <= 5.0, "%.2f iterations a call",
		      (double)total_it / (double)calls);
}
END_TEST

/* The normals (half-angle formulas) are unit and across their surface
 * whatever its direction: walls at every 7.5° all round. */
START_TEST(test_normals_every_direction)
{
	lm_point pts[21];
	size_t d, i;

	for (d = 0; d < 48; d++) {
		double a = LM_DEG2RAD(7.5 * (double)d) + 1e-3;
		lm_scan *s;
		lm__surface sf;

		for (i = 0; i < 21; i++) {
			double t = -0.5 + 0.05 * (double)i;

			pts[i].x = 2.0 + t * cos(a);
			pts[i].y = 1.0 + t * sin(a);
		}
		ck_assert_int_eq(lm_scan_new_points(&s, pts, 21), 0);
		ck_assert_int_eq(lm__surface_build(&sf, s, NULL), 0);
		ck_assert_int_eq(lm__surface_normals(&sf), 0);
		for (i = 0; i < sf.n; i++) {
			lm_point n = sf.normal[i];

			ck_assert_double_eq_tol(hypot(n.x, n.y), 1.0, 1e-12);
			ck_assert_double_le(fabs(n.x * cos(a) + n.y * sin(a)), 1e-9);
		}
		lm__surface_free(&sf);
		lm_scan_free(s);
	}
}
END_TEST

START_TEST(test_corridor_information)
{
	tu_scene sc;
	lm_pose ref = { 40.0, 1.0, 0.0 }, motion = { 0.4, 0.05, LM_DEG2RAD(2.0) };
	lm_pose cur = lm_pose_compose(&ref, &motion);
	lm_pose est = { motion.x + 0.1, motion.y + 0.04, motion.theta - LM_DEG2RAD(1.5) };
	lm_scan *a, *b;
	lm_align_result r;

	memset(&sc, 0, sizeof(sc));
	add_wall(&sc, 0, 0, 80, 0);
	add_wall(&sc, 0, 2, 80, 2);
	sc.outer_end = sc.nseg;
	tu_seed(5);
	a = tu_scene_scan(&sc, &ref, 361, 180, 8.191, 0.01);
	b = tu_scene_scan(&sc, &cur, 361, 180, 8.191, 0.01);
	ck_assert_int_eq(lm_align(&r, a, b, &est, NULL), 0);
	/* Across the corridor and in angle it is pinned. */
	ck_assert_msg(fabs(r.pose.y - motion.y) < 0.02 &&
		      fabs(LM_RAD2DEG(lm_angle_wrap(r.pose.theta - motion.theta))) < 0.3,
		      "across %.4f (want %.4f), %.3f° (want %.3f°)", r.pose.y, motion.y,
		      LM_RAD2DEG(r.pose.theta), LM_RAD2DEG(motion.theta));
	ck_assert_msg(r.information[4] > 0.0 && r.information[0] < 1e-2 * r.information[4],
		      "information along %g, across %g", r.information[0], r.information[4]);
	lm_scan_free(a);
	lm_scan_free(b);
}
END_TEST

START_TEST(test_score_definition)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *ref, *cur;
	lm_align_result r;
	double ov;

	ck_assert_int_eq(lm_scan_load(&ref, TOP_SRCDIR "/data/room-ref.scan", LM_SCAN_FORMAT_AUTO), 0);
	ck_assert_int_eq(lm_scan_load(&cur, TOP_SRCDIR "/data/room-cur.scan", LM_SCAN_FORMAT_AUTO), 0);
	ck_assert_int_eq(lm_align(&r, ref, cur, NULL, &o), 0);
	ck_assert_int_eq(lm_align_overlap(&ov, ref, cur, &r.pose, o.match_distance_m), 0);
	ck_assert_double_gt(r.score, 0.9);
	ck_assert_double_gt(ov, 0.85);
	ck_assert_double_gt(r.score - ov, 0.005);
	ck_assert_double_eq_tol((double)r.matched / (double)r.points, ov, 1e-12);
	lm_scan_free(cur);
	{
		/* The reference seen from its own pose but through a wall: a
		 * point 1 m nearer than every reading of the middle rays. */
		size_t i, n = lm_scan_size(ref);
		lm_pose zero = { 0.0, 0.0, 0.0 };

		ck_assert_int_eq(lm_scan_copy(&cur, ref), 0);
		for (i = n / 3; i < 2 * n / 3; i++)
			if (lm_scan_range(ref, i) > 2.0)
				lm_scan_set_range(cur, i, lm_scan_range(ref, i) - 1.0);
		ck_assert_int_eq(lm_align_overlap(&ov, ref, cur, &zero, o.match_distance_m), 0);
		{
			lm_aligner *al;

			o.window_deg = 1.0;
			o.window_m = 0.05;
			ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
			ck_assert_int_eq(lm_aligner_run(al, &r, ref, cur, &zero), 0);
			lm_aligner_free(al);
		}
		ck_assert_double_lt(r.score, (double)r.matched / (double)r.points - 0.1);
	}
	lm_scan_free(cur);
	lm_scan_free(ref);
}
END_TEST

/* A wall 10 m ahead seen by a scan of 1° rays; a point 5 m ahead between
 * two of its rays: seeing past it is a free-space conflict only when the
 * point lies on something wider than the rays' gap there (8.7 cm). */
START_TEST(test_narrow_objects_fall_between_rays)
{
	lm_scan *wall;
	lm__view v;
	lm__check ck;
	lm_pose zero = { 0.0, 0.0, 0.0 };
	lm_point pole = { 5.0 * cos(LM_DEG2RAD(0.5)), 5.0 * sin(LM_DEG2RAD(0.5)) };
	float narrow = 0.0f, wide = 0.5f;
	size_t i;

	ck_assert_int_eq(lm_scan_new(&wall, 181, -M_PI / 2, LM_DEG2RAD(1.0), 30.0), 0);
	for (i = 0; i < 181; i++)
		ck_assert_int_eq(lm_scan_set_range(wall, i, 10.0 / fmax(cos(lm_scan_angle(wall, i)),
								       0.4)), 0);
	ck_assert_int_eq(lm__view_build(&v, wall, NULL), 0);
	lm__view_check(&v, &pole, &narrow, 1, 1, &zero, 0.05, &ck);
	ck_assert_uint_eq(ck.conflicts, 0);
	ck_assert_uint_eq(ck.matched, 0);
	lm__view_check(&v, &pole, &wide, 1, 1, &zero, 0.05, &ck);
	ck_assert_uint_eq(ck.conflicts, 1);
	lm__view_check(&v, &pole, NULL, 1, 1, &zero, 0.05, &ck);
	ck_assert_uint_eq(ck.conflicts, 1);
	/* The widths a view gives its own points: a lone point 0, a wall
	 * its span. */
	ck_assert_uint_eq(v.npts, 181);
	ck_assert_double_gt(v.width[90], 15.0);
	lm_scan_set_range(wall, 90, 3.0);
	lm__view_free(&v);
	ck_assert_int_eq(lm__view_build(&v, wall, NULL), 0);
	ck_assert_double_eq(v.width[90], 0.0);
	ck_assert_double_gt(v.width[89], 5.0);
	lm__view_free(&v);
	lm_scan_free(wall);
}
END_TEST

/* A local-only run's least squares with a floor on their pairs: each
 * answer is the run's without the floor bit for bit, or, given up at the
 * floor's iteration, scores 0 with nothing matched; share 0 never gives
 * up, and a share above 1 gives up every fit still running then. */
START_TEST(test_fit_floor)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *full, *floored;
	tu_scene sc;
	int gave_up = 0, kept = 0, all_up = 0, k;

	tu_seed(33);
	tu_scene_clutter(&sc, 7);
	o.threads = 1;
	ck_assert_int_eq(lm_aligner_new(&full, &o), 0);
	ck_assert_int_eq(lm_aligner_new(&floored, &o), 0);
	lm__aligner_local_only(full, 1);
	lm__aligner_local_only(floored, 1);
	for (k = 0; k < 24; k++) {
		lm_pose a = tu_scene_random_pose(&sc, 0.5), est;
		lm_align_result rf, rg;
		lm_scan *ref, *cur;
		double off = 0.15 * (double)(k % 12);
		int v;

		ref = tu_scene_scan(&sc, &a, 181, 180.0, 30.0, 0.01);
		cur = tu_scene_scan(&sc, &a, 181, 180.0, 30.0, 0.01);
		est.x = off;
		est.y = -0.5 * off;
		est.theta = LM_DEG2RAD(k < 12 ? 3.0 : 25.0);
		ck_assert_int_eq(lm_aligner_run(full, &rf, ref, cur, &est), 0);
		for (v = 0; v < 3; v++) {
			static const double share[3] = { 0.0, 0.4, 1.01 };

			lm__aligner_fit_floor(floored, 8, share[v]);
			ck_assert_int_eq(lm_aligner_run(floored, &rg, ref, cur, &est), 0);
			if (rg.iterations != rf.iterations ||
			    (rg.score == 0.0 && rg.matched == 0 && rf.matched > 0)) {
				/* Given up: the fit ran on without the floor (to
				 * iteration 8 at least: one that stopped there
				 * had paired first). */
				ck_assert_int_ne(v, 0);
				ck_assert_double_eq(rg.score, 0.0);
				ck_assert_uint_eq(rg.matched, 0);
				ck_assert_uint_eq(rg.iterations, 8);
				ck_assert_uint_ge(rf.iterations, 8);
				gave_up += v == 1;
				all_up += v == 2;
				continue;
			}
			if (v == 2)
				ck_assert_uint_le(rf.iterations, 8);
			ck_assert_mem_eq(&rg.pose, &rf.pose, sizeof(rf.pose));
			ck_assert_double_eq(rg.score, rf.score);
			ck_assert_uint_eq(rg.matched, rf.matched);
			ck_assert_uint_eq(rg.iterations, rf.iterations);
			kept += v == 1;
		}
		lm_scan_free(ref);
		lm_scan_free(cur);
	}
	ck_assert_int_ge(gave_up, 1);
	ck_assert_int_ge(kept, 1);
	ck_assert_int_ge(all_up, gave_up);
	lm_aligner_free(full);
	lm_aligner_free(floored);
}
END_TEST

/* The rotation sweep: from an estimate 35° off, in a cluttered hall,
 * least squares started every 2.5° finds the pose. */
START_TEST(test_rotation_sweep)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al;
	lm_align_result r;
	tu_scene sc;
	int found = 0, landed = 0, k;

	tu_seed(21);
	tu_scene_clutter(&sc, 5);
	ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
	for (k = 0; k < 10; k++) {
		lm_pose a, b, z, est;
		lm_scan *ref, *cur;
		double s0;

		do {
			lm_pose d = { tu_uniform(0.3, 0.8), tu_uniform(-0.2, 0.2),
				      LM_DEG2RAD(tu_uniform(-30.0, 30.0)) };

			a = tu_scene_random_pose(&sc, 0.5);
			b = lm_pose_compose(&a, &d);
		} while (!tu_scene_is_free(&sc, b.x, b.y, 0.5));
		z = lm_pose_between(&a, &b);
		est = z;
		est.theta += LM_DEG2RAD(k % 2 ? 35.0 : -35.0);
		ref = tu_scene_scan(&sc, &a, 181, 180.0, 30.0, 0.01);
		cur = tu_scene_scan(&sc, &b, 181, 180.0, 30.0, 0.01);
		ck_assert_int_eq(lm__aligner_sweep(al, &r, ref, cur, &est, o.window_deg), 0);
		ck_assert_uint_eq(r.hypotheses, 49);
		ck_assert_double_ge(r.score, 0.0);
		ck_assert_int_eq(lm__aligner_score(&s0, al, ref, cur, &r.pose), 0);
		ck_assert_double_eq_tol(s0, r.score, 1e-12);
		if (hypot(r.pose.x - z.x, r.pose.y - z.y) < 0.02 &&
		    fabs(lm_angle_wrap(r.pose.theta - z.theta)) < LM_DEG2RAD(0.5))
			found++;
		{
			/* The landing sweep from no motion and from the estimate's
			 * drive, as the mapper guesses a step nothing aligned. */
			lm_pose starts[2] = { { 0.0, 0.0, 0.0 }, { est.x, est.y, 0.0 } }, p;
			double land;

			ck_assert_int_eq(lm__aligner_land_sweep(al, &p, &land, ref, cur, starts, 2,
								1.8), 0);
			ck_assert(land > 0.0 && land <= 1.0);
			if (hypot(p.x - z.x, p.y - z.y) < 0.02 &&
			    fabs(lm_angle_wrap(p.theta - z.theta)) < LM_DEG2RAD(0.5))
				landed++;
		}
		lm_scan_free(ref);
		lm_scan_free(cur);
	}
	ck_assert_int_ge(found, 9);
	ck_assert_int_ge(landed, 9);
	{
		/* A narrower sweep (the mapper's, within the turn the odometry
		 * allows): ±20° in 2.5° steps; never wider than the window. */
		lm_scan *s = tu_scene_scan(&sc, &(lm_pose){ 4.0, 4.0, 0.0 }, 181, 180.0, 30.0, 0.01);
		lm_pose zero = { 0.0, 0.0, 0.0 }, turned = { 0.0, 0.0, LM_DEG2RAD(10.0) };

		ck_assert_int_eq(lm__aligner_sweep(al, &r, s, s, &turned, 20.0), 0);
		ck_assert_uint_eq(r.hypotheses, 17);
		ck_assert_double_lt(fabs(r.pose.theta), LM_DEG2RAD(0.1));
		ck_assert_int_eq(lm__aligner_sweep(al, &r, s, s, &zero, 0.0), 0);
		ck_assert_uint_eq(r.hypotheses, 1);
		ck_assert_int_eq(lm__aligner_sweep(al, &r, s, s, &zero, 80.0), 0);
		ck_assert_uint_eq(r.hypotheses, 49);
		ck_assert_int_eq(lm__aligner_sweep(al, &r, s, s, &zero, -1.0), LM_EINVAL);
		ck_assert_int_eq(lm__aligner_sweep(al, &r, s, s, &zero, NAN), LM_EINVAL);
		lm_scan_free(s);
	}
	ck_assert_int_eq(lm__aligner_land_sweep(al, NULL, NULL, NULL, NULL, NULL, 0, 1.0),
			 LM_EINVAL);
	{
		lm_align_options h = LM_ALIGN_OPTIONS_INIT;
		lm_aligner *ha;
		lm_scan *s = tu_scene_scan(&sc, &(lm_pose){ 4.0, 4.0, 0.0 }, 181, 180.0, 30.0, 0.0);
		lm_pose zero = { 0.0, 0.0, 0.0 };

		h.method = LM_ALIGN_HISTOGRAM;
		ck_assert_int_eq(lm_aligner_new(&ha, &h), 0);
		ck_assert_int_eq(lm__aligner_sweep(ha, &r, s, s, &zero, 60.0), LM_EINVAL);
		lm_aligner_free(ha);
		lm_scan_free(s);
	}
	lm_aligner_free(al);
}
END_TEST

/* A CARMEN fixture's scans and odometry (at most max); how many. */
static size_t read_log(lm_scan **scan, lm_pose *odom, size_t max, const char *name)
{
	lm_carmen_reader *rd;
	lm_carmen_record rec;
	size_t n = 0;
	int rc;

	ck_assert_int_eq(lm_carmen_open(&rd, tu_data(name), NULL), 0);
	while ((rc = lm_carmen_next(rd, &rec)) == 1)
		if (rec.scan && n < max) {
			ck_assert_int_eq(lm_scan_copy(&scan[n], rec.scan), 0);
			odom[n++] = rec.odom;
		}
	ck_assert_int_eq(rc, 0);
	lm_carmen_close(rd);
	return n;
}

/* The consecutive scan pairs of both Freiburg fixtures (searched steps
 * and others): their scans into scan[] (*nscan of them, to be freed),
 * pair p from scan[at[p]] to scan[at[p] + 1], its odometry's estimate
 * est[p]; how many pairs. */
#define FR_SCANS 32
static size_t freiburg_pairs(lm_scan *scan[FR_SCANS], size_t *nscan, size_t at[FR_SCANS],
			     lm_pose est[FR_SCANS])
{
	static const char *logs[] = { "map/freiburg-searched.log", "map/freiburg-1652.log" };
	lm_pose odom[FR_SCANS];
	size_t f, k, n = 0, np = 0;

	for (f = 0; f < 2; f++) {
		size_t got = read_log(scan + n, odom + n, FR_SCANS / 2, logs[f]);

		ck_assert_uint_ge(got, 4);
		for (k = 0; k + 1 < got; k++) {
			at[np] = n + k;
			est[np++] = lm_pose_between(&odom[n + k], &odom[n + k + 1]);
		}
		n += got;
	}
	*nscan = n;
	return np;
}

/* The two searched Freiburg steps (map/freiburg-searched.*): four scans,
 * their odometry and their ground truth. */
static void searched_fixture(lm_scan *scan[4], lm_pose odom[4], lm_pose gt[4])
{
	FILE *f;
	char line[256];
	size_t n = 0;

	ck_assert_ptr_nonnull(f = fopen(tu_data("map/freiburg-searched.gt"), "r"));
	while (n < 4 && fgets(line, sizeof(line), f))
		if (line[0] != '#' && sscanf(line, "%*f %lf %lf %lf", &gt[n].x, &gt[n].y,
					     &gt[n].theta) == 3)
			n++;
	fclose(f);
	ck_assert_uint_eq(n, 4);
	ck_assert_uint_eq(read_log(scan, odom, 4, "map/freiburg-searched.log"), 4);
}

/* Outdoors a right fit often lands fewer than half its points (far
 * readings, foliage, the two scans seeing different things), so least
 * squares from the odometry scores below 0.5 and the hypotheses are
 * searched. The search stops once least squares from two starts ends in
 * one place. Two steps of the Freiburg campus run: at 14 the odometry's
 * fit is wrong and the first two hypotheses agree on the true pose; at 34
 * it is right and the first hypothesis comes back to it. Each is within
 * 5 cm and 0.5° of the corrected solution, after at most two hypotheses
 * (the whole search refines five). */
START_TEST(test_search_stops_when_starts_agree)
{
	lm_scan *scan[4] = { NULL };
	lm_pose odom[4], gt[4];
	lm_aligner *al;
	size_t k;

	searched_fixture(scan, odom, gt);
	ck_assert_int_eq(lm_aligner_new(&al, NULL), 0);
	for (k = 0; k < 4; k += 2) {
		lm_pose est = lm_pose_between(&odom[k], &odom[k + 1]);
		lm_pose z = lm_pose_between(&gt[k], &gt[k + 1]);
		lm_align_result r;

		ck_assert_int_eq(lm_aligner_run(al, &r, scan[k], scan[k + 1], &est), 0);
		/* More than the estimate's own fit: the search ran. */
		ck_assert_msg(r.hypotheses >= 2 && r.hypotheses <= 3,
			      "pair %zu: %u hypotheses", k, r.hypotheses);
		ck_assert_msg(hypot(r.pose.x - z.x, r.pose.y - z.y) < 0.05 &&
			      fabs(lm_angle_wrap(r.pose.theta - z.theta)) < LM_DEG2RAD(0.5),
			      "pair %zu: (%.3f, %.3f, %.2f°), truth (%.3f, %.3f, %.2f°)", k,
			      r.pose.x, r.pose.y, LM_RAD2DEG(r.pose.theta), z.x, z.y,
			      LM_RAD2DEG(z.theta));
		ck_assert_double_gt(r.score, 0.3);
	}
	lm_aligner_free(al);
	for (k = 0; k < 4; k++)
		lm_scan_free(scan[k]);
}
END_TEST


static void same_result(const lm_align_result *a, const lm_align_result *b)
{
	ck_assert_mem_eq(&a->pose, &b->pose, sizeof(a->pose));
	ck_assert_mem_eq(&a->score, &b->score, sizeof(a->score));
	ck_assert_uint_eq(a->matched, b->matched);
	ck_assert_uint_eq(a->points, b->points);
	ck_assert_mem_eq(&a->main_direction, &b->main_direction, sizeof(a->main_direction));
	ck_assert_mem_eq(&a->rotation_peak, &b->rotation_peak, sizeof(a->rotation_peak));
	ck_assert_uint_eq(a->hypotheses, b->hypotheses);
	ck_assert_uint_eq(a->iterations, b->iterations);
	ck_assert_mem_eq(a->information, b->information, sizeof(a->information));
}

/* Refined ahead on helper threads, the search's candidates are taken in
 * its order and the sweeps' fits ranked in theirs: every answer the same,
 * bit for bit, on one, two and three threads. Freiburg's steps, where
 * the odometry's fit scores low and the hypotheses are searched (and
 * stopped early), and the same without an estimate; the sweeps from the
 * odometry. Then the aligners are freed with their helpers asleep. */
START_TEST(test_same_answers_on_any_threads)
{
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *al[3];
	lm_scan *scans[FR_SCANS];
	lm_pose ests[FR_SCANS];
	size_t at[FR_SCANS], nscan, np, p, t, searched = 0, stopped = 0;

	for (t = 0; t < 3; t++) {
		o.threads = (unsigned int)(t + 1);
		ck_assert_int_eq(lm_aligner_new(&al[t], &o), 0);
	}
	np = freiburg_pairs(scans, &nscan, at, ests);
	for (p = 0; p < np; p++) {
		const lm_scan *ref = scans[at[p]], *cur = scans[at[p] + 1];
		lm_pose est = ests[p];
		lm_pose starts[2] = { { 0.0, 0.0, 0.0 }, { est.x, est.y, 0.0 } };
		lm_align_result r[3];
		lm_pose land_at[3];
		double land[3];

		for (t = 0; t < 3; t++)
			ck_assert_int_eq(lm_aligner_run(al[t], &r[t], ref, cur, &est), 0);
		same_result(&r[0], &r[1]);
		same_result(&r[0], &r[2]);
		if (r[0].hypotheses > 1)
			searched++;
		if (r[0].hypotheses > 1 && r[0].hypotheses < 6)
			stopped++;
		for (t = 0; t < 3; t++)
			ck_assert_int_eq(lm_aligner_run(al[t], &r[t], ref, cur, NULL), 0);
		same_result(&r[0], &r[1]);
		same_result(&r[0], &r[2]);
		for (t = 0; t < 3; t++)
			ck_assert_int_eq(lm__aligner_sweep(al[t], &r[t], ref, cur, &est, 22.5), 0);
		same_result(&r[0], &r[1]);
		same_result(&r[0], &r[2]);
		for (t = 0; t < 3; t++)
			ck_assert_int_eq(lm__aligner_land_sweep(al[t], &land_at[t], &land[t], ref,
								cur, starts, 2, 1.8), 0);
		for (t = 1; t < 3; t++) {
			ck_assert_mem_eq(&land[0], &land[t], sizeof(land[0]));
			ck_assert_mem_eq(&land_at[0], &land_at[t], sizeof(land_at[0]));
		}
	}
	for (p = 0; p < nscan; p++)
		lm_scan_free(scans[p]);
	/* The search ran from the odometry, and stopped early, both. */
	ck_assert_uint_ge(searched, 3);
	ck_assert_uint_ge(stopped, 2);
	for (t = 0; t < 3; t++)
		lm_aligner_free(al[t]);
	o.threads = LM_ALIGN_MAX_THREADS + 1;
	ck_assert_int_eq(lm_aligner_new(&al[0], &o), LM_EINVAL);
}
END_TEST

/* A search bounded as the mapper bounds it (answers beyond 0.5 m or 20°
 * of the odometry are rejected) leaves hypotheses out, and still finds
 * the searched Freiburg steps' corrected solutions; a bound wider than
 * the search's window leaves every answer as it was. */
START_TEST(test_search_bounded)
{
	lm_aligner *free_al, *bounded, *wide;
	lm_scan *scans[FR_SCANS];
	lm_pose ests[FR_SCANS];
	size_t at[FR_SCANS], nscan, np, p, k, fewer = 0;

	ck_assert_int_eq(lm_aligner_new(&free_al, NULL), 0);
	ck_assert_int_eq(lm_aligner_new(&bounded, NULL), 0);
	ck_assert_int_eq(lm_aligner_new(&wide, NULL), 0);
	lm__aligner_bound(bounded, 0.0, 0.0);
	lm__aligner_bound(wide, 100.0, 180.0);
	np = freiburg_pairs(scans, &nscan, at, ests);
	for (p = 0; p < np; p++) {
		const lm_scan *ref = scans[at[p]], *cur = scans[at[p] + 1];
		lm_align_result r, b, w;

		ck_assert_int_eq(lm_aligner_run(free_al, &r, ref, cur, &ests[p]), 0);
		ck_assert_int_eq(lm_aligner_run(bounded, &b, ref, cur, &ests[p]), 0);
		ck_assert_int_eq(lm_aligner_run(wide, &w, ref, cur, &ests[p]), 0);
		same_result(&w, &r);
		fewer += b.hypotheses < r.hypotheses;
	}
	for (p = 0; p < nscan; p++)
		lm_scan_free(scans[p]);
	ck_assert_msg(fewer > 0, "no search of %zu was bounded", np);
	/* The searched steps' truth, as test_search_stops_when_starts_agree. */
	{
		lm_scan *scan[4] = { NULL };
		lm_pose odom[4], gt[4];

		searched_fixture(scan, odom, gt);
		lm__aligner_bound(bounded, 0.5, 20.0);
		for (k = 0; k < 4; k += 2) {
			lm_pose est = lm_pose_between(&odom[k], &odom[k + 1]);
			lm_pose z = lm_pose_between(&gt[k], &gt[k + 1]);
			lm_align_result b;

			ck_assert_int_eq(lm_aligner_run(bounded, &b, scan[k], scan[k + 1], &est), 0);
			ck_assert_msg(hypot(b.pose.x - z.x, b.pose.y - z.y) < 0.05 &&
				      fabs(lm_angle_wrap(b.pose.theta - z.theta)) < LM_DEG2RAD(0.5),
				      "pair %zu: (%.3f, %.3f, %.2f°), truth (%.3f, %.3f, %.2f°)", k,
				      b.pose.x, b.pose.y, LM_RAD2DEG(b.pose.theta), z.x, z.y,
				      LM_RAD2DEG(z.theta));
		}
		for (k = 0; k < 4; k++)
			lm_scan_free(scan[k]);
	}
	lm_aligner_free(free_al);
	lm_aligner_free(bounded);
	lm_aligner_free(wide);
}
END_TEST

/* lm__scan_key() written plainly: the FNV-1a of the geometry; four
 * FNV-1a chains from it over the rays, word by word, ray i in chain
 * i % 4; the chains folded into the first, in order. */
static unsigned long long ref_scan_key(const lm_scan *s)
{
	unsigned long long h = 1469598103934665603ULL, w, lane[4];
	size_t i;
	int k;

	w = (unsigned long long)s->n * 2u + (unsigned long long)(s->polar != 0);
	h = (h ^ w) * 1099511628211ULL;
	memcpy(&w, &s->start_angle, 8);
	h = (h ^ w) * 1099511628211ULL;
	memcpy(&w, &s->step, 8);
	h = (h ^ w) * 1099511628211ULL;
	for (k = 0; k < 4; k++)
		lane[k] = (h ^ (unsigned long long)(k + 1)) * 1099511628211ULL;
	for (i = 0; i < s->n; i++) {
		unsigned long long *l = &lane[i % 4];

		*l = (*l ^ s->status[i]) * 1099511628211ULL;
		if (s->range) {
			memcpy(&w, &s->range[i], 8);
			*l = (*l ^ w) * 1099511628211ULL;
		}
		memcpy(&w, &s->point[i].x, 8);
		*l = (*l ^ w) * 1099511628211ULL;
		memcpy(&w, &s->point[i].y, 8);
		*l = (*l ^ w) * 1099511628211ULL;
	}
	for (k = 0; k < 4; k++)
		h = (h ^ lane[k]) * 1099511628211ULL;
	return h;
}

/* lm__scan_key() is its plain definition (four FNV-1a chains): polar
 * scans of odd and even ray counts, invalid rays, and point scans (no
 * readings); and a changed reading changes it. */
START_TEST(test_scan_key_as_fnv)
{
	size_t n, i;
	lm_point pts[40];

	tu_seed(73);
	for (n = 1; n <= 40; n++) {
		lm_scan *s, *p;
		unsigned long long k;

		ck_assert_int_eq(lm_scan_new(&s, n, -1.2, 0.05, 20.0), 0);
		for (i = 0; i < n; i++) {
			ck_assert_int_eq(lm_scan_set_range(s, i, i % 5 == 3 ? 0.0 : tu_uniform(0.2, 19.0)),
					 0);
			pts[i].x = tu_uniform(-9, 9);
			pts[i].y = tu_uniform(-9, 9);
		}
		ck_assert_int_eq(lm_scan_new_points(&p, pts, n), 0);
		ck_assert(lm__scan_key(s) == ref_scan_key(s));
		ck_assert(lm__scan_key(p) == ref_scan_key(p));
		k = lm__scan_key(s);
		ck_assert_int_eq(lm_scan_set_range(s, n - 1, 3.25), 0);
		ck_assert(lm__scan_key(s) == ref_scan_key(s));
		ck_assert(lm__scan_key(s) != k);
		lm_scan_free(s);
		lm_scan_free(p);
	}
}
END_TEST

/* Runs told the scans' keys (lm__aligner_run_keyed(), as the mapper
 * runs them) answer as runs that hash the scans, bit for bit, views reused
 * or not: chain steps, steps over a scan, a key for one side only, with
 * and without the projection filter (whose copies hash their own). */
START_TEST(test_keyed_runs_as_unkeyed)
{
	static const char *logs[] = { "map/freiburg-searched.log", "map/freiburg-1652.log" };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	size_t f, k, runs = 0;
	int filt;

	for (filt = 0; filt < 2; filt++)
		for (f = 0; f < 2; f++) {
			lm_scan *scan[16] = { NULL };
			unsigned long long key[16];
			lm_pose odom[16];
			lm_aligner *plain, *keyed;
			size_t n = read_log(scan, odom, 16, logs[f]);

			o.projection_filter = filt;
			ck_assert_int_eq(lm_aligner_new(&plain, &o), 0);
			ck_assert_int_eq(lm_aligner_new(&keyed, &o), 0);
			for (k = 0; k < n; k++)
				key[k] = lm__scan_key(scan[k]);
			for (k = 0; k + 1 < n; k++) {
				size_t from = k % 3 == 2 && k > 0 ? k - 1 : k;
				lm_pose est = lm_pose_between(&odom[from], &odom[k + 1]);
				lm_align_result want, got;
				int rw = lm_aligner_run(plain, &want, scan[from], scan[k + 1], &est);
				int rg = lm__aligner_run_keyed(keyed, &got, scan[from],
							       k % 4 == 3 ? NULL : &key[from],
							       scan[k + 1], &key[k + 1], &est);

				ck_assert_int_eq(rw, rg);
				if (rw == 0)
					same_result(&want, &got);
				runs += rw == 0;
			}
			lm_aligner_free(plain);
			lm_aligner_free(keyed);
			for (k = 0; k < n; k++)
				lm_scan_free(scan[k]);
		}
	ck_assert_uint_ge(runs, 20);
}
END_TEST

/* Every curve of a's last run as b's (drawn from the views' normals). */
static void same_curves(const lm_aligner *a, const lm_aligner *b)
{
	int which;

	for (which = 0; which < LM_CURVE_COUNT; which++) {
		lm_curve ca, cb;
		int rc = lm_aligner_curve(&ca, a, (lm_align_curve)which);

		ck_assert_int_eq(lm_aligner_curve(&cb, b, (lm_align_curve)which), rc);
		if (rc < 0)
			continue;
		ck_assert_uint_eq(ca.n, cb.n);
		ck_assert(ca.x0 == cb.x0 && ca.dx == cb.dx);
		ck_assert_mem_eq(ca.values, cb.values, ca.n * sizeof(*ca.values));
	}
}

/* Runs of one aligner with (lent) and one without (built) a view shared
 * by another aligner: the same answers, the lent view as either scan,
 * from an estimate and searched, and the same information. */
static size_t lent_runs(lm_aligner *lent, lm_aligner *built, lm__made_view *mv,
			const lm_scan *other, const lm_scan *shared, const lm_pose *est)
{
	lm_align_result want, got;
	double iw[9], ig[9];
	size_t k, same = 0;

	lm__aligner_lend(lent, mv);
	for (k = 0; k < 4; k++) {
		const lm_scan *ref = k % 2 ? shared : other, *cur = k % 2 ? other : shared;
		const lm_pose *e = k < 2 ? est : NULL;
		int rw = lm_aligner_run(built, &want, ref, cur, e);

		ck_assert_int_eq(lm_aligner_run(lent, &got, ref, cur, e), rw);
		if (rw < 0)
			continue;
		same_result(&want, &got);
		same_curves(built, lent);
		ck_assert_int_eq(lm__aligner_information(iw, built, ref, cur, e, &want.pose), 0);
		ck_assert_int_eq(lm__aligner_information(ig, lent, ref, cur, e, &want.pose), 0);
		ck_assert_mem_eq(iw, ig, sizeof(iw));
		same++;
	}
	lm__aligner_lend(lent, NULL);
	/* The lent view made by neither run of the lent aligner. */
	ck_assert_uint_lt(lent->views_made, built->views_made);
	return same;
}

/* A view one aligner made, shared (lm__aligner_share()) and lent to
 * another's runs, answers as the view that one would build; the sharer's
 * own runs answer as before (its normals made for sharing stay aside
 * until asked). Freiburg's steps, the sharer lean and from the
 * odometry, as the mapper's chain; the views let go of in any order,
 * before and after the aligners holding them are freed (the sanitizer
 * build). Views that cannot be shared are not. */
START_TEST(test_shared_views_lent)
{
	static const char *logs[] = { "map/freiburg-searched.log", "map/freiburg-1652.log" };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT, wide = LM_ALIGN_OPTIONS_INIT;
	lm__made_view *kept[16], *again;
	size_t f, k, shared = 0, same = 0, nkept;

	wide.window_m = 2.0;
	for (f = 0; f < 2; f++) {
		lm_scan *scan[16] = { NULL };
		lm_pose odom[16];
		lm_aligner *chain, *plain, *lent, *built;
		size_t n = read_log(scan, odom, 16, logs[f]);

		ck_assert_uint_ge(n, 4);
		ck_assert_int_eq(lm_aligner_new(&chain, &o), 0);
		ck_assert_int_eq(lm_aligner_new(&plain, &o), 0);
		ck_assert_int_eq(lm_aligner_new(&lent, &wide), 0);
		ck_assert_int_eq(lm_aligner_new(&built, &wide), 0);
		lm__aligner_lean(chain, 1);
		lm__aligner_lean(plain, 1);
		/* Lean as the mapper's loop aligner, or drawing every curve. */
		lm__aligner_lean(lent, f == 0);
		lm__aligner_lean(built, f == 0);
		nkept = 0;
		for (k = 0; k + 1 < n; k++) {
			lm_pose est = lm_pose_between(&odom[k], &odom[k + 1]);
			lm_pose back = lm_pose_between(&odom[(k + 3) % n], &odom[k + 1]);
			unsigned long long key = lm__scan_key(scan[k + 1]);
			lm_align_result want, got;
			int rw = lm_aligner_run(plain, &want, scan[k], scan[k + 1], &est);
			lm__made_view *mv;

			ck_assert_int_eq(lm_aligner_run(chain, &got, scan[k], scan[k + 1], &est), rw);
			if (rw == 0)
				same_result(&want, &got);
			if (lm__aligner_share(&mv, chain, key) != 0)
				continue;
			shared++;
			ck_assert_uint_eq(mv->key, key);
			/* Shared twice: the same view. */
			ck_assert_int_eq(lm__aligner_share(&again, chain, key), 0);
			ck_assert_ptr_eq(again, mv);
			lm__made_view_release(again);
			same += lent_runs(lent, built, mv, scan[(k + 3) % n], scan[k + 1], &back);
			if (k % 2)
				lm__made_view_release(mv);
			else
				kept[nkept++] = mv;
		}
		ck_assert_int_eq(lm__aligner_share(&again, chain, 12345ULL), LM_ENOTFOUND);
		lm_aligner_free(chain);
		lm_aligner_free(plain);
		lm_aligner_free(lent);
		lm_aligner_free(built);
		for (k = 0; k < nkept; k++)
			lm__made_view_release(kept[k]);
		for (k = 0; k < n; k++)
			lm_scan_free(scan[k]);
	}
	ck_assert_uint_ge(shared, 10);
	ck_assert_uint_ge(same, 20);
	{
		/* Neither the histogram method's views (its score changes
		 * them) nor a point scan's (its map is in the aligner's pool). */
		lm_align_options h = LM_ALIGN_OPTIONS_INIT;
		lm_point pts[361];
		lm_scan *a, *b, *pa;
		lm_aligner *al;
		lm_align_result r;
		lm_pose p = { 4.0, 3.0, 2.0 }, q = { 4.1, 3.0, 2.05 };
		tu_scene sc;
		size_t i, np = 0;

		tu_scene_room(&sc);
		tu_seed(5);
		a = tu_scene_scan(&sc, &p, 361, 180, 8.191, NOISE_M);
		b = tu_scene_scan(&sc, &q, 361, 180, 8.191, NOISE_M);
		for (i = 0; i < 361; i++)
			if (lm_scan_status(b, i) == LM_RAY_VALID)
				pts[np++] = lm_scan_point(b, i);
		ck_assert_int_eq(lm_scan_new_points(&pa, pts, np), 0);
		h.method = LM_ALIGN_HISTOGRAM;
		ck_assert_int_eq(lm_aligner_new(&al, &h), 0);
		ck_assert_int_eq(lm_aligner_run(al, &r, a, b, NULL), 0);
		ck_assert_int_eq(lm__aligner_share(&again, al, lm__scan_key(b)), LM_ENOTFOUND);
		lm_aligner_free(al);
		ck_assert_int_eq(lm_aligner_new(&al, &o), 0);
		ck_assert_int_eq(lm_aligner_run(al, &r, pa, a, NULL), 0);
		ck_assert_int_eq(lm__aligner_share(&again, al, lm__scan_key(pa)), LM_ENOTFOUND);
		ck_assert_int_eq(lm__aligner_share(&again, al, lm__scan_key(a)), 0);
		lm_aligner_free(al);
		lm__made_view_release(again);
		lm__made_view_release(NULL);
		lm_scan_free(a);
		lm_scan_free(b);
		lm_scan_free(pa);
	}
}
END_TEST

/* An aligner keeps the views of the scans of its last runs, three of
 * them: a chain's step that skips a scan (i-2 to i after i-1 to i)
 * makes none again, nor does the next step's skip; the view made first
 * goes first. The answers as a fresh aligner's. */
START_TEST(test_views_kept_for_a_skip)
{
	static const char *log = "map/freiburg-1652.log";
	static const size_t run[][2] = { { 0, 1 }, { 1, 2 }, { 0, 2 }, { 2, 3 },
					 { 1, 3 }, { 0, 3 }, { 0, 1 }, { 2, 3 } };
	static const size_t made[] = { 2, 3, 3, 4, 4, 5, 6, 7 };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *scan[16] = { NULL };
	lm_pose odom[16];
	lm_aligner *kept;
	size_t n = read_log(scan, odom, 16, log), k;

	ck_assert_uint_ge(n, 4);
	ck_assert_int_eq(lm_aligner_new(&kept, &o), 0);
	lm__aligner_lean(kept, 1);
	for (k = 0; k < sizeof(run) / sizeof(run[0]); k++) {
		const lm_scan *ref = scan[run[k][0]], *cur = scan[run[k][1]];
		lm_pose est = lm_pose_between(&odom[run[k][0]], &odom[run[k][1]]);
		lm_align_result want, got;
		lm_aligner *fresh;
		int rw;

		ck_assert_int_eq(lm_aligner_new(&fresh, &o), 0);
		lm__aligner_lean(fresh, 1);
		rw = lm_aligner_run(fresh, &want, ref, cur, &est);
		ck_assert_int_eq(lm_aligner_run(kept, &got, ref, cur, &est), rw);
		if (rw == 0)
			same_result(&want, &got);
		ck_assert_uint_eq(kept->views_made, made[k]);
		lm_aligner_free(fresh);
	}
	lm_aligner_free(kept);
	for (k = 0; k < n; k++)
		lm_scan_free(scan[k]);
}
END_TEST

/* A lean aligner (the mapper's) makes no angle curves for an answer its
 * local fit gives: that answer the same bit for bit but for the rotation
 * peak and the main direction (NaN) and nothing to draw; a searched one
 * the same in every field. Freiburg's steps (searched, some of them) and
 * a room's (local fits), on one and two threads. Fails when a lean run
 * searches without the angle curves it skipped. */
START_TEST(test_lean_same_answers)
{
	static const char *logs[] = { "map/freiburg-searched.log", "map/freiburg-1652.log" };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_aligner *full, *lean[2];
	size_t f, k, t, local = 0, searched = 0;
	tu_scene sc;
	lm_curve cv;

	ck_assert_int_eq(lm_aligner_new(&full, &o), 0);
	for (t = 0; t < 2; t++) {
		o.threads = (unsigned int)(t + 1);
		ck_assert_int_eq(lm_aligner_new(&lean[t], &o), 0);
		lm__aligner_lean(lean[t], 1);
	}
	tu_seed(3);
	tu_scene_room(&sc);
	for (f = 0; f < 3; f++) {
		lm_scan *scan[16] = { NULL };
		lm_pose odom[16];
		size_t n;

		if (f < 2) {
			n = read_log(scan, odom, 16, logs[f]);
		} else {
			for (n = 0; n < 6; n++) {
				lm_pose step = { 0.05 * (double)n, 0.02, 0.03 * (double)n };

				odom[n] = step;
				scan[n] = tu_scene_scan(&sc, &odom[n], 361, 180.0, 8.0, 0.01);
			}
		}
		ck_assert_uint_ge(n, 4);
		for (k = 0; k + 1 < n; k++) {
			lm_pose est = lm_pose_between(&odom[k], &odom[k + 1]);
			lm_align_result want, got;

			ck_assert_int_eq(lm_aligner_run(full, &want, scan[k], scan[k + 1], &est), 0);
			{
				/* The information is the answer's, however
				 * the search came by it (the pin test's
				 * reused). */
				double info[9];

				lm__information(info, &full->view[full->vref].surf, full->pc,
						full->nc, &want.pose);
				ck_assert_mem_eq(info, want.information, sizeof(info));
			}
			int no_peak[2];

			for (t = 0; t < 2; t++) {
				ck_assert_int_eq(lm_aligner_run(lean[t], &got, scan[k], scan[k + 1],
								&est), 0);
				/* A local answer has no peak, on any number of
				 * threads: also where the search was likely
				 * (after a searched step) and its set-up begun
				 * beside the local fit. */
				no_peak[t] = isnan(got.rotation_peak);
				if (isnan(got.rotation_peak)) {
					ck_assert_uint_eq(want.hypotheses, 1);
					ck_assert(isnan(got.main_direction));
					ck_assert_int_eq(lm_aligner_curve(&cv, lean[t],
									  LM_CURVE_ANGLE_XCORR),
							 LM_ENOTFOUND);
					got.rotation_peak = want.rotation_peak;
					got.main_direction = want.main_direction;
					local++;
				} else {
					ck_assert_int_eq(lm_aligner_curve(&cv, lean[t],
									  LM_CURVE_ANGLE_XCORR), 0);
				}
				same_result(&want, &got);
			}
			ck_assert_int_eq(no_peak[0], no_peak[1]);
			if (want.hypotheses > 1)
				searched++;
		}
		for (k = 0; k < n; k++)
			lm_scan_free(scan[k]);
	}
	ck_assert_uint_ge(local, 3);
	ck_assert_uint_ge(searched, 3);
	lm_aligner_free(full);
	lm_aligner_free(lean[0]);
	lm_aligner_free(lean[1]);
}
END_TEST

/* A run told to leave out the information of answers scoring below a
 * least (the loop worker's, lm__aligner_info_least()) gives every other
 * field as before, the information zero below it and the same doubles
 * at it or above; lm__aligner_information() afterwards, on an aligner
 * that has seen other scans since, gives the run's information bit for
 * bit: the loop edge the worker left it out of gets the same. Searched
 * and local-only runs (the loop worker's), with the projection filter
 * and without. */
/* One step's checks for test_information_left_out; 1. */
static size_t left_out_once(lm_aligner *full, lm_aligner *cut, lm_aligner *late,
			    const lm_scan *ref, const lm_scan *cur, const lm_pose *est)
{
	static const double zero9[9] = { 0 };
	lm_align_result want, got;
	double info[9];

	ck_assert_int_eq(lm_aligner_run(full, &want, ref, cur, est), 0);
	/* Just above the score: left out. */
	lm__aligner_info_least(cut, nextafter(want.score, INFINITY));
	ck_assert_int_eq(lm_aligner_run(cut, &got, ref, cur, est), 0);
	ck_assert_mem_eq(got.information, zero9, sizeof(zero9));
	memcpy(got.information, want.information, sizeof(got.information));
	got.rotation_peak = want.rotation_peak;
	got.main_direction = want.main_direction;
	same_result(&want, &got);
	/* At the score: made. */
	lm__aligner_info_least(cut, want.score);
	ck_assert_int_eq(lm_aligner_run(cut, &got, ref, cur, est), 0);
	ck_assert_mem_eq(got.information, want.information, sizeof(want.information));
	/* Made afterwards, by an aligner whose views were others. */
	ck_assert_int_eq(lm__aligner_information(info, late, cur, ref, est, &want.pose), 0);
	ck_assert_int_eq(lm__aligner_information(info, late, ref, cur, est, &want.pose), 0);
	ck_assert_mem_eq(info, want.information, sizeof(info));
	return 1;
}

/* A run told to leave out the information of answers scoring below a
 * least (the loop worker's, lm__aligner_info_least()) gives every other
 * field as before, the information zero below it and the same doubles
 * at it or above; lm__aligner_information() afterwards, on an aligner
 * that has seen other scans since, gives the run's information bit for
 * bit: the loop edge the worker left it out of gets the same. Searched
 * and local-only runs (the loop worker's), with the projection filter
 * and without. */
START_TEST(test_information_left_out)
{
	static const char *logs[] = { "map/freiburg-searched.log", "map/freiburg-1652.log" };
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_scan *scan[2][16] = { { NULL } };
	lm_pose odom[2][16];
	size_t n[2], f, k, run, checked = 0;
	lm_aligner *a;
	double info[9];

	for (f = 0; f < 2; f++) {
		n[f] = read_log(scan[f], odom[f], 16, logs[f]);
		ck_assert_uint_ge(n[f], 4);
	}
	/* Run 0..3: local-only or not, the projection filter or not. */
	for (run = 0; run < 4; run++) {
		lm_aligner *full, *cut, *late;

		o.projection_filter = (int)(run / 2);
		ck_assert_int_eq(lm_aligner_new(&full, &o), 0);
		ck_assert_int_eq(lm_aligner_new(&cut, &o), 0);
		ck_assert_int_eq(lm_aligner_new(&late, &o), 0);
		lm__aligner_lean(cut, 1);
		lm__aligner_lean(late, 1);
		lm__aligner_local_only(full, (int)(run % 2));
		lm__aligner_local_only(cut, (int)(run % 2));
		for (f = 0; f < 2; f++)
			for (k = 0; k + 1 < n[f]; k++) {
				lm_pose est = lm_pose_between(&odom[f][k], &odom[f][k + 1]);

				checked += left_out_once(full, cut, late, scan[f][k],
							 scan[f][k + 1], &est);
			}
		lm_aligner_free(full);
		lm_aligner_free(cut);
		lm_aligner_free(late);
	}
	ck_assert_uint_ge(checked, 12);
	for (f = 0; f < 2; f++)
		for (k = 0; k < n[f]; k++)
			lm_scan_free(scan[f][k]);
	ck_assert_int_eq(lm_aligner_new(&a, &o), 0);
	ck_assert_int_eq(lm__aligner_information(NULL, a, NULL, NULL, NULL, &odom[0][0]),
			 LM_EINVAL);
	ck_assert_int_eq(lm__aligner_information(info, a, NULL, NULL, NULL, &odom[0][0]),
			 LM_EINVAL);
	lm_aligner_free(a);
}
END_TEST

/* The refined search never clears its shift histograms whole (it zeroes
 * only the bins its votes went to, of 16,000 over an outdoor scan's
 * 160 m); the curves drawn for lm_aligner_curve() are cleared and kept.
 * Both must give the same doubles, whichever ran before (the buffers a
 * drawing leaves are cleared once by the search). */
START_TEST(test_search_shift_curves_are_exact)
{
	lm_aligner *al;
	lm_align_result r;
	tu_scene sc;
	int k, t;

	tu_seed(5);
	tu_scene_clutter(&sc, 9);
	ck_assert_int_eq(lm_aligner_new(&al, NULL), 0);
	for (k = 0; k < 4; k++) {
		lm_pose a = tu_scene_random_pose(&sc, 0.5), d = { 0.4, 0.1, 0.2 };
		lm_pose b = lm_pose_compose(&a, &d);
		lm_scan *ref = tu_scene_scan(&sc, &a, 361, 180.0, 30.0, 0.01);
		lm_scan *cur = tu_scene_scan(&sc, &b, 361, 180.0, 30.0, 0.01);
		lm__view *vr, *vc;

		ck_assert_int_eq(lm_aligner_run(al, &r, ref, cur, &d), 0);
		vr = &al->view[al->vref];
		vc = &al->view[al->vcur];
		for (t = -2; t <= 2; t++) {
			double th = d.theta + 0.3 * t, mu = 0.1 * k;
			double *cx, *cy, x0, y0;
			size_t nx, ny;

			al->have_curves = 0; /* as in a run's search */
			ck_assert_int_eq(lm__shift_curves(al, &al->sh, th, mu, &d, vr->surf.normal,
							  vc->surf.normal), 0);
			nx = al->sh.cx.n;
			ny = al->sh.cy.n;
			x0 = al->sh.cx_x0;
			y0 = al->sh.cy_x0;
			ck_assert_ptr_nonnull(cx = malloc(nx * sizeof(*cx)));
			ck_assert_ptr_nonnull(cy = malloc(ny * sizeof(*cy)));
			memcpy(cx, al->sh.cx.v, nx * sizeof(*cx));
			memcpy(cy, al->sh.cy.v, ny * sizeof(*cy));
			al->have_curves = 1; /* as lm_aligner_curve() draws them */
			ck_assert_int_eq(lm__shift_curves(al, &al->sh, th, mu, &d, vr->surf.normal,
							  vc->surf.normal), 0);
			ck_assert_uint_eq(al->sh.cx.n, nx);
			ck_assert_uint_eq(al->sh.cy.n, ny);
			ck_assert(al->sh.cx_x0 == x0 && al->sh.cy_x0 == y0);
			ck_assert(memcmp(cx, al->sh.cx.v, nx * sizeof(*cx)) == 0);
			ck_assert(memcmp(cy, al->sh.cy.v, ny * sizeof(*cy)) == 0);
			/* Something to agree on: the curves are not flat. */
			ck_assert(lm__local_maxima(&(peak){ 0 }, 1, cx, nx, x0, 0.01, 0) == 1);
			free(cx);
			free(cy);
		}
		lm_scan_free(ref);
		lm_scan_free(cur);
	}
	lm_aligner_free(al);
}
END_TEST

/* The block placement (lm__place(), vectorized) gives every point the
 * values the scalar expressions give it, to the bit: the pairings and the
 * views depend on it for the same answers. Points on the axes, at the
 * origin, on both sides of the turn's wrap, at every stride and at
 * lengths across a block. */
START_TEST(test_place_as_scalar)
{
	static const size_t strides[] = { 1, 2, 3, 4 };
	lm_point pts[3 * LM__PLACE_BLOCK + 7];
	lm__surface s;
	lm__placed b;
	size_t n = sizeof(pts) / sizeof(pts[0]), i, k, t, lanes = 0;

	memset(&s, 0, sizeof(s));
	tu_seed(13);
	for (i = 0; i < n; i++) {
		pts[i].x = tu_uniform(-30.0, 30.0);
		pts[i].y = tu_uniform(-30.0, 30.0);
	}
	pts[0].x = pts[0].y = 0.0;
	pts[1].x = 0.0; pts[1].y = 2.0;
	pts[2].x = -3.0; pts[2].y = 0.0;
	pts[3].x = -3.0; pts[3].y = -0.0;
	pts[4].x = 1.0; pts[4].y = 1.0;
	pts[5].x = -1e-300; pts[5].y = 5.0;
	for (k = 0; k < 4; k++) {
		lm_pose pose = { k ? tu_uniform(-2, 2) : 0.0, k ? tu_uniform(-2, 2) : 0.0,
				 k ? tu_uniform(-M_PI, M_PI) : 0.0 };
		double c = cos(pose.theta), sn = sin(pose.theta);
		size_t stride = strides[k], base;

		s.start_angle = k % 2 ? -M_PI / 2 : -M_PI;
		for (base = 0; base < n; base += LM__PLACE_BLOCK * stride) {
			size_t cnt = (n - base + stride - 1) / stride;

			if (cnt > LM__PLACE_BLOCK)
				cnt = LM__PLACE_BLOCK;
			lm__place(&b, &s, pts + base, cnt, stride, &pose, c, sn);
			for (t = 0; t < cnt; t++) {
				const lm_point *v = &pts[base + t * stride];
				double x = pose.x + c * v->x - sn * v->y;
				double y = pose.y + sn * v->x + c * v->y;
				double rho = sqrt(x * x + y * y), a = lm__atan2(y, x) - s.start_angle;

				ck_assert_msg(memcmp(&b.x[t], &x, sizeof(x)) == 0 &&
					      memcmp(&b.y[t], &y, sizeof(y)) == 0,
					      "point %zu stride %zu", base + t * stride, stride);
				ck_assert_msg(memcmp(&b.rho[t], &rho, sizeof(rho)) == 0,
					      "range of point %zu", base + t * stride);
				ck_assert_msg(memcmp(&b.a[t], &a, sizeof(a)) == 0,
					      "bearing of point %zu: %.17g, not %.17g",
					      base + t * stride, b.a[t], a);
				lanes++;
			}
		}
	}
	ck_assert_uint_eq(lanes, n + (n + 1) / 2 + (n + 2) / 3 + (n + 3) / 4);
}
END_TEST

/* lm__segment_distance2() without its division beyond the ends is the
 * clamped projection's value, to the bit: ends, beyond them, across the
 * segment, and a segment of no length. */
START_TEST(test_segment_distance_as_projection)
{
	int i;

	tu_seed(29);
	for (i = 0; i < 200000; i++) {
		lm_point a = { tu_uniform(-5, 5), tu_uniform(-5, 5) }, b, q;
		double vx, vy, wx, wy, l2, t, want, got;

		b.x = i % 7 == 0 ? a.x : a.x + tu_uniform(-1, 1);
		b.y = i % 7 == 0 ? a.y : a.y + tu_uniform(-1, 1);
		switch (i % 5) {
		case 0: q = a; break;
		case 1: q = b; break;
		default:
			q.x = a.x + tu_uniform(-3, 3);
			q.y = a.y + tu_uniform(-3, 3);
		}
		vx = b.x - a.x;
		vy = b.y - a.y;
		wx = q.x - a.x;
		wy = q.y - a.y;
		l2 = vx * vx + vy * vy;
		t = l2 > 0 ? (wx * vx + wy * vy) / l2 : 0;
		if (t < 0) t = 0;
		if (t > 1) t = 1;
		wx -= t * vx;
		wy -= t * vy;
		want = wx * wx + wy * wy;
		got = lm__segment_distance2(a, b, q);
		ck_assert_msg(memcmp(&got, &want, sizeof(got)) == 0,
			      "case %d: %.17g, not %.17g", i, got, want);
	}
}
END_TEST

/* The block pairing (lm__pair_rays(), in lanes) gives every point the
 * pair and squared distance of the scalar lm__surface_ray() and
 * lm__surface_pair_ray(), to the bit: ties between rays (neighbours made
 * to coincide) won by the same ray, bearings out of the field and across
 * the turn's wrap, rays without an echo, every block length; and the
 * refinement's records of them (lm__pair_full()) as lm__pairs_add()
 * makes them, and their normal equations in lanes as the scalar sums
 * make them. */
START_TEST(test_pair_rays_as_scalar)
{
	static const struct { size_t n; double start_deg, step_deg; } cfg[] = {
		{ 181, -90.0, 1.0 }, { 361, -90.0, 0.5 }, { 360, -180.0, 1.0 }, { 541, -135.0, 0.5 },
	};
	static const double reach_m[] = { 0.05, 0.2, 1.0, 30.0 };
	lm_point pts[2 * LM__PLACE_BLOCK + 9];
	size_t npts = sizeof(pts) / sizeof(pts[0]), c, i, t, paired = 0, unpaired = 0, ties = 0;
	size_t smalls = 0, bigs = 0, lines = 0;
	/* lm__pair_full()'s records (got) and those of the scalar pairs
	 * added one by one (want_full): 7 arrays and the residuals each. */
	double got_v[8 * (LM__PLACE_BLOCK + 3)], want_v[8 * (LM__PLACE_BLOCK + 3)];
	lm__pairs got, want_full;

	tu_seed(41);
	for (c = 0; c < sizeof(cfg) / sizeof(cfg[0]); c++) {
		lm_scan *scan;
		lm__surface sf;
		size_t q;

		ck_assert_int_eq(lm_scan_new(&scan, cfg[c].n, LM_DEG2RAD(cfg[c].start_deg),
					     LM_DEG2RAD(cfg[c].step_deg), 30.0), 0);
		for (i = 0; i < cfg[c].n; i++)
			ck_assert_int_eq(lm_scan_set_range(scan, i, i % 7 == 3 ? 0.0 :
							  tu_uniform(0.5, 8.0)), 0);
		ck_assert_int_eq(lm__surface_build(&sf, scan, NULL), 0);
		/* Neighbours at one place: their distances tie. */
		for (i = 10; i + 1 < cfg[c].n; i += 9)
			if (sf.ray_pt[i] >= 0 && sf.ray_pt[i + 1] >= 0) {
				sf.ray_xy[i + 1] = sf.ray_xy[i];
				sf.p[sf.ray_pt[i + 1]] = sf.p[sf.ray_pt[i]];
			}
		ck_assert_int_eq(lm__surface_normals(&sf), 0);
		for (q = 0; q < 4; q++) {
			lm_pose pose = { tu_uniform(-1, 1), tu_uniform(-1, 1), tu_uniform(-M_PI, M_PI) };
			double cs = cos(pose.theta), sn = sin(pose.theta);
			lm__placed blk;
			lm__paired bp;
			size_t base, cnt;

			/* Points near the rays' points (and on them), and anywhere. */
			for (i = 0; i < npts; i++) {
				lm_point g;
				double dx, dy;

				if (i % 3 == 2) {
					g.x = tu_uniform(-10, 10);
					g.y = tu_uniform(-10, 10);
				} else {
					g = sf.p[(size_t)(tu_uniform(0, 1) * (double)(sf.n - 1))];
					if (i % 3 == 1) {
						g.x += tu_uniform(-0.3, 0.3);
						g.y += tu_uniform(-0.3, 0.3);
					}
				}
				/* into the frame the pose places from */
				dx = g.x - pose.x;
				dy = g.y - pose.y;
				pts[i].x = cs * dx + sn * dy;
				pts[i].y = -sn * dx + cs * dy;
			}
			sf.projective = 1;
			for (base = 0; base < npts; base += cnt) {
				double dmax = reach_m[(base / 7) % 4], half_gap = 0.5 * sf.spacing;

				/* every block length: 1 .. LM__PLACE_BLOCK */
				cnt = base == 0 ? LM__PLACE_BLOCK : 1 + (base * 7) % LM__PLACE_BLOCK;
				if (cnt > npts - base)
					cnt = npts - base;
				lm__place(&blk, &sf, pts + base, cnt, 1, &pose, cs, sn);
				lm__pair_rays(&bp, &sf, &blk, cnt, dmax, half_gap);
				lm__pairs_on(&got, got_v, LM__PLACE_BLOCK + 3, 0.02);
				lm__pairs_on(&want_full, want_v, LM__PLACE_BLOCK + 3, 0.02);
				lm__pair_full(&got, &sf, &blk, cnt, dmax, half_gap);
				for (t = 0; t < cnt; t++) {
					lm_point p = { blk.x[t], blk.y[t] };
					long k = lm__surface_ray(&sf, blk.a[t]), want = -1;
					double r = dmax + half_gap * blk.rho[t], d2 = -1.0;

					if (k != LM__NO_RAY) {
						int a, b, tie = 0;

						want = lm__surface_pair_ray(&sf, p, k, r * r, &d2);
						for (a = 0; a < 4; a++)
							for (b = a + 1; b < 4; b++) {
								lm_point u = sf.ray_xy[k - 1 + a], v = sf.ray_xy[k - 1 + b];

								tie |= u.x == v.x && u.y == v.y && sf.ray_pt[k - 1 + a] >= 0 &&
								       (u.x - p.x) * (u.x - p.x) + (u.y - p.y) * (u.y - p.y) <= r * r;
							}
						ties += tie;
					}
					ck_assert_msg(bp.j[t] == want, "point %zu of scan %zu: %ld, not %ld",
						      base + t, c, bp.j[t], want);
					if (want >= 0) {
						ck_assert_msg(memcmp(&bp.d2[t], &d2, sizeof(d2)) == 0,
							      "point %zu: %.17g, not %.17g", base + t, bp.d2[t], d2);
						lm__pairs_add(&want_full, p, sf.p[want], sf.normal[want], d2);
						paired++;
					} else {
						unpaired++;
					}
				}
				/* The refinement's records of the same pairs. */
				ck_assert_uint_eq(got.m, want_full.m);
				ck_assert_uint_eq(got.small, want_full.small);
				ck_assert_uint_eq(got.big, want_full.big);
				ck_assert(memcmp(got.res, want_full.res, got.big * sizeof(double)) == 0);
				for (i = 0; i < 7; i++)
					ck_assert_msg(memcmp(got_v + i * (LM__PLACE_BLOCK + 3),
							     want_v + i * (LM__PLACE_BLOCK + 3),
							     got.m * sizeof(double)) == 0,
						      "record %zu of a block of %zu", i, cnt);
				smalls += got.small;
				bigs += got.big;
				/* Their centroid and normal equations, with kernels
				 * from every weight 1 (ik2 = 0) to most near 0. */
				{
					static const double keeps[] = { 0.004, 0.03, 0.5, INFINITY };
					double ab[9], want_ab[9], cw[3], want_cw[3];
					double cx = tu_uniform(-3, 3), cy = tu_uniform(-3, 3);
					double keep = keeps[(cnt + c) % 4], ik2 = 1.0 / (keep * keep);

					for (i = 0; i < got.m; i++)
						lines += got.nx[i] != 0.0 || got.ny[i] != 0.0;
					lm__pairs_centroid(cw, &got, keep);
					lm__pairs_centroid_scalar(want_cw, &got, keep);
					ck_assert_msg(memcmp(cw, want_cw, sizeof(cw)) == 0,
						      "centroid of %zu pairs", got.m);
					lm__pairs_normal_equations(ab, &got, ik2, cx, cy);
					lm__pairs_normal_equations_scalar(want_ab, &got, ik2, cx, cy);
					ck_assert_msg(memcmp(ab, want_ab, sizeof(ab)) == 0,
						      "normal equations of %zu pairs", got.m);
				}
			}
		}
		lm__surface_free(&sf);
		lm_scan_free(scan);
	}
	/* The cases were there to compare. */
	ck_assert_uint_gt(smalls, 100);
	ck_assert_uint_gt(bigs, 100);
	/* point to line and point to point */
	ck_assert_uint_gt(lines, 100);
	ck_assert_uint_gt(paired - lines, 100);
	ck_assert_uint_gt(paired, 1000);
	ck_assert_uint_gt(unpaired, 100);
	ck_assert_uint_gt(ties, 20);
}
END_TEST

/* The view check as it was written before its lanes (align-view.c at
 * ba2c2b8), point by point: the two rays about the bearing, the
 * segments reaching into them, the readings that bracket it. */
static int ref_bracket(const lm_scan *s, long k, double *lo, double *hi)
{
	long j;

	*lo = INFINITY;
	*hi = -INFINITY;
	for (j = k; j <= k + 1; j++) {
		double r;

		if (j < 0 || j >= (long)s->n || s->status[j] != LM_RAY_VALID)
			return 0;
		r = s->range[j];
		if (r < *lo) *lo = r;
		if (r > *hi) *hi = r;
	}
	return 1;
}

static double ref_projective(const lm__surface *s, lm_point q, long k)
{
	double best, e, dx, dy;
	long j;

	dx = s->ray_xy[k].x - q.x;
	dy = s->ray_xy[k].y - q.y;
	best = dx * dx + dy * dy;
	dx = s->ray_xy[k + 1].x - q.x;
	dy = s->ray_xy[k + 1].y - q.y;
	e = dx * dx + dy * dy;
	if (e < best)
		best = e;
	for (j = k - 1; j <= k + 1; j++) {
		long i = s->ray_pt[j];

		if (i >= 0 && s->link[i]) {
			e = lm__segment_distance2(s->p[i], s->p[i + 1], q);
			if (e < best)
				best = e;
		}
	}
	return best;
}

static void ref_view_check(const lm__view *v, const lm_point *pts, const float *width, size_t n,
			   size_t stride, const lm_pose *pose, double d, lm__check *out)
{
	const lm_scan *s = v->scan;
	double c = cos(pose->theta), sn = sin(pose->theta);
	double top = (double)s->n - 0.5, step = s->step;
	size_t i;

	memset(out, 0, sizeof(*out));
	for (i = 0; i < n; i += stride) {
		double x = pose->x + c * pts[i].x - sn * pts[i].y;
		double y = pose->y + sn * pts[i].x + c * pts[i].y;
		lm_point q = { x, y };
		double rho = sqrt(x * x + y * y), a = lm__atan2(y, x) - v->surf.start_angle;
		double dd = d + v->surf.tol_per_m * rho, u = a / step, e2, lo, hi;
		long k;

		if (u < -0.5 || u > top)
			continue;
		k = lm__ifloor(u);
		e2 = ref_projective(&v->surf, q, k);
		if (e2 <= dd * dd) {
			double w = 1.0 - e2 / (dd * dd);

			out->matched++;
			out->comparable++;
			out->closeness += w * w;
			continue;
		}
		if (!ref_bracket(s, k, &lo, &hi))
			continue;
		if (rho < lo - 2.0 * dd) {
			if (!width || (double)width[i] >= rho * fabs(step))
				out->conflicts++;
		} else if (rho <= hi + dd) {
			out->comparable++;
		}
	}
}

/* Six scans of sc from random poses; how many. */
static size_t scattered_scans(lm_scan **scan, lm_pose *pose, const tu_scene *sc)
{
	size_t n;

	for (n = 0; n < 6; n++) {
		pose[n] = tu_scene_random_pose(sc, 0.4);
		scan[n] = tu_scene_scan(sc, &pose[n], 361, 180, 8.191, NOISE_M);
	}
	return n;
}

/* The view check, four points at a time and one by one, is the scalar
 * code's, to the bit: real outdoor and indoor scans and a simulated
 * cluttered room, at their odometry, near it and far off, every stride
 * the searches use, with and without the objects' widths. */
START_TEST(test_view_check_as_scalar)
{
	static const char *logs[] = { "map/freiburg-searched.log", "carmen/intel-head.log" };
	size_t f, k, cases = 0, landed = 0, conflicts = 0, seen = 0;
	tu_scene sc;

	tu_seed(41);
	tu_scene_clutter(&sc, 5);
	for (f = 0; f < 3; f++) {
		lm_scan *scan[16] = { NULL };
		lm_pose odom[16];
		size_t n = f < 2 ? read_log(scan, odom, 16, logs[f]) : scattered_scans(scan, odom, &sc);

		ck_assert_uint_ge(n, 4);
		for (k = 0; k + 1 < n; k++) {
			lm_pose est = lm_pose_between(&odom[k], &odom[k + 1]);
			lm__view vr, vc;
			size_t t;

			ck_assert_int_eq(lm__view_build(&vr, scan[k], NULL), 0);
			ck_assert_int_eq(lm__view_build(&vc, scan[k + 1], NULL), 0);
			ck_assert(vr.polar && vc.polar);
			for (t = 0; t < 24; t++) {
				lm_pose p = est;
				size_t stride = t % 4 + 1;
				double d = t % 3 ? 0.05 : 0.1;
				const float *w = t % 5 ? vc.width : NULL;
				lm__check want, got[2];
				int lanes;

				if (t == 1) {
					p.x = p.y = p.theta = 0.0; /* the view's own points */
				} else if (t > 1) {
					double r = t < 12 ? 0.3 : 3.0;

					p.x += tu_uniform(-r, r);
					p.y += tu_uniform(-r, r);
					p.theta += tu_uniform(-r, r) / 3.0;
				}
				if (t == 1)
					ref_view_check(&vr, vr.pts, vr.width, vr.npts, 1, &p, d, &want);
				else
					ref_view_check(&vr, vc.pts, w, vc.npts, stride, &p, d, &want);
				for (lanes = 0; lanes < 2; lanes++) {
					if (t == 1)
						lm__view_check_lanes(&vr, vr.pts, vr.width, vr.npts, 1, &p, d,
								     &got[lanes], lanes);
					else
						lm__view_check_lanes(&vr, vc.pts, w, vc.npts, stride, &p, d,
								     &got[lanes], lanes);
					ck_assert_msg(got[lanes].matched == want.matched &&
						      got[lanes].comparable == want.comparable &&
						      got[lanes].conflicts == want.conflicts,
						      "log %zu pair %zu case %zu lanes %d: counts %zu %zu %zu, "
						      "not %zu %zu %zu", f, k, t, lanes, got[lanes].matched,
						      got[lanes].comparable, got[lanes].conflicts, want.matched,
						      want.comparable, want.conflicts);
					ck_assert_msg(memcmp(&got[lanes].closeness, &want.closeness,
							     sizeof(want.closeness)) == 0,
						      "log %zu pair %zu case %zu lanes %d: closeness %.17g, "
						      "not %.17g", f, k, t, lanes, got[lanes].closeness,
						      want.closeness);
				}
				cases++;
				landed += want.matched;
				conflicts += want.conflicts;
				seen += want.comparable - want.matched;
			}
			lm__view_free(&vr);
			lm__view_free(&vc);
		}
		for (k = 0; k < n; k++)
			lm_scan_free(scan[k]);
	}
	/* Every branch taken, many times over. */
	ck_assert_uint_ge(cases, 250);
	ck_assert_uint_ge(landed, 4000);
	ck_assert_uint_ge(conflicts, 4000);
	ck_assert_uint_ge(seen, 800);
	if (!lm__view_block_lanes())
		printf("  (no AVX2 here: the view check's lanes were not run)\n");
}
END_TEST

/* align-surface.c's fit_normal() as it was, one point at a time: what
 * the normals' lanes (surface-lanes.c) must give, bit for bit. */
static void scalar_normal(lm_point *out, const lm__surface *s, size_t i, size_t first,
			  size_t last)
{
	double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0, span2 = 16.0 * s->tol_m * s->tol_m;
	double r = sqrt(s->p[i].x * s->p[i].x + s->p[i].y * s->p[i].y);
	double tol = s->tol_m + s->tol_per_m * r, h, lmin, c2, s2, rr, ca, sa;
	size_t lo, hi, j, m, half = 2;

	for (;;) {
		double dx, dy;

		lo = i - first > half ? i - half : first;
		hi = last - i > half ? i + half : last;
		dx = s->p[hi].x - s->p[lo].x;
		dy = s->p[hi].y - s->p[lo].y;
		if (half >= 5 || dx * dx + dy * dy >= span2 || (i - lo < half && hi - i < half))
			break;
		half++;
	}
	m = hi - lo + 1;
	out->x = out->y = 0.0;
	if (m < 2)
		return;
	for (j = lo; j <= hi; j++) {
		mx += s->p[j].x;
		my += s->p[j].y;
	}
	mx /= (double)m;
	my /= (double)m;
	for (j = lo; j <= hi; j++) {
		double dx = s->p[j].x - mx, dy = s->p[j].y - my;

		sxx += dx * dx;
		sxy += dx * dy;
		syy += dy * dy;
	}
	h = 0.5 * (sxx - syy);
	lmin = 0.5 * (sxx + syy) - sqrt(h * h + sxy * sxy);
	if (m >= 3 && lmin > (double)m * tol * tol / 4.0)
		return;
	c2 = sxx - syy;
	s2 = 2.0 * sxy;
	rr = sqrt(c2 * c2 + s2 * s2);
	if (!(rr > 0.0)) {
		ca = 1.0;
		sa = 0.0;
	} else if (c2 >= 0.0) {
		ca = sqrt(0.5 * (1.0 + c2 / rr));
		sa = s2 / (2.0 * rr * ca);
	} else {
		sa = copysign(sqrt(0.5 * (1.0 - c2 / rr)), s2);
		ca = s2 / (2.0 * rr * sa);
	}
	out->x = -sa;
	out->y = ca;
}

/* Surfaces of every kind of run (points alone, short runs that end
 * before the fit's window, lines in every direction, repeated points,
 * quantized and cluttered ones): each normal the scalar one's. */
START_TEST(test_normals_as_scalar)
{
	enum { N = 700 };
	lm_point p[N];
	unsigned char link[N];
	size_t t, i, checked = 0, zero = 0;

	tu_seed(29);
	for (t = 0; t < 60; t++) {
		lm__surface s;
		double q = t % 3 == 0 ? 0.05 : t % 3 == 1 ? 0.001 : 0.0;
		size_t n = 1 + (size_t)tu_uniform(0, N - 1), first, last;

		memset(&s, 0, sizeof(s));
		for (i = 0; i < n; i++) {
			double a = tu_uniform(-M_PI, M_PI), r = tu_uniform(0.2, 40.0);
			int kind = (int)tu_uniform(0, 5);

			if (i > 0 && kind < 3) {
				/* On along a line, or the same point again. */
				double d = kind == 2 ? 0.0 : tu_uniform(0.0, 0.1);

				a = kind == 0 ? 0.3 * (double)(t % 12) : atan2(p[i - 1].y, p[i - 1].x);
				p[i].x = p[i - 1].x + d * cos(a) + tu_gauss(0.3 * q);
				p[i].y = p[i - 1].y + d * sin(a) + tu_gauss(0.3 * q);
			} else {
				p[i].x = r * cos(a);
				p[i].y = r * sin(a);
			}
			if (q > 0.0) {
				p[i].x = q * round(p[i].x / q);
				p[i].y = q * round(p[i].y / q);
			}
			link[i] = i + 1 < n && tu_uniform(0, 1) < (t % 4 == 0 ? 0.5 : 0.93);
		}
		s.n = n;
		s.p = p;
		s.link = link;
		s.tol_m = t % 5 == 0 ? 0.0 : tu_uniform(0.005, 0.1);
		s.tol_per_m = t % 2 ? tu_uniform(0.0, 0.01) : 0.0;
		ck_assert_int_eq(lm__surface_normals(&s), 0);
		for (first = 0; first < n; first = last + 1) {
			for (last = first; last + 1 < n && link[last]; last++)
				;
			for (i = first; i <= last; i++) {
				lm_point want;

				scalar_normal(&want, &s, i, first, last);
				ck_assert_msg(memcmp(&want, &s.normal[i], sizeof(want)) == 0,
					      "surface %zu point %zu: (%.17g, %.17g), not (%.17g, %.17g)",
					      t, i, s.normal[i].x, s.normal[i].y, want.x, want.y);
				checked++;
				zero += want.x == 0.0 && want.y == 0.0;
			}
		}
		free(s.normal);
	}
	/* Both kinds of answer were met. */
	ck_assert_uint_gt(zero, 100);
	ck_assert_uint_gt(checked - zero, 5000);
}
END_TEST

/* lm__range_quantum() as it was, one reading at a time. */
static double scalar_quantum(const lm_scan *scan)
{
	static const double q[] = { 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001 };
	size_t i, k, valid = 0, n = lm_scan_size(scan);

	for (i = 0; i < n; i++)
		valid += lm_scan_status(scan, i) == LM_RAY_VALID;
	if (valid < 10)
		return 0.0;
	for (k = 0; k < sizeof(q) / sizeof(q[0]); k++) {
		size_t on = 0, seen = 0;

		for (i = 0; i < n; i++) {
			double u;

			if (lm_scan_status(scan, i) != LM_RAY_VALID)
				continue;
			if ((double)(on + (valid - seen)) < 0.6 * (double)valid)
				break;
			seen++;
			u = lm_scan_range(scan, i) / q[k];
			on += fabs(u - floor(u + 0.5)) < 1e-3;
		}
		if ((double)on >= 0.6 * (double)valid)
			return q[k];
	}
	return 0.0;
}

/* The range quantum of scans on each quantum, of mixtures about the
 * "most" of it and of none, and the lanes' count of readings on a
 * quantum at the edges of its test: the scalar answers. */
START_TEST(test_quantum_as_scalar)
{
	static const double qs[] = { 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 0.0 };
	double r[200];
	size_t t, i, k, hits[8] = { 0 };

	tu_seed(31);
	for (t = 0; t < 400; t++) {
		size_t n = 5 + (size_t)tu_uniform(0, 356);
		double q = qs[t % 8], share = tu_uniform(0.5, 0.7);
		lm__surface sf;
		lm_scan *s;

		ck_assert_int_eq(lm_scan_new(&s, n, -M_PI / 2, M_PI / (double)n, 81.0), 0);
		for (i = 0; i < n; i++) {
			double v = tu_uniform(0.0, 85.0);

			if (q > 0.0 && tu_uniform(0, 1) < share)
				v = q * round(v / q) + (t % 3 ? 0.0 : tu_uniform(-2e-3, 2e-3) * q);
			if (tu_uniform(0, 1) < 0.05)
				v = t % 2 ? NAN : 0.0;
			lm_scan_set_range(s, i, v);
		}
		for (k = 0; k < 8 && scalar_quantum(s) != qs[k]; k++)
			;
		hits[k]++;
		ck_assert_msg(lm__range_quantum(s) == scalar_quantum(s),
			      "scan %zu: %g, not %g", t, lm__range_quantum(s), scalar_quantum(s));
		/* The surface finds it from the readings it gathers. */
		ck_assert_int_eq(lm__surface_build(&sf, s, NULL), 0);
		q = qs[k];
		ck_assert_msg(sf.tol_m == 3.0 * sqrt(LM__RANGE_NOISE * LM__RANGE_NOISE + q * q / 12.0),
			      "scan %zu: tolerance %.17g for quantum %g", t, sf.tol_m, q);
		lm__surface_free(&sf);
		lm_scan_free(s);
	}
	for (k = 0; k < 8; k++)
		ck_assert_msg(hits[k] > 0, "no scan on quantum %g", qs[k]);
	/* Readings on and just off the test's edges: u - floor(u + 0.5) near
	 * ±1e-3 and u near a half. */
	for (k = 0; k < 7; k++)
		for (t = 0; t < 50; t++) {
			size_t want = 0;

			for (i = 0; i < 200; i++) {
				double m = floor(tu_uniform(1, 8000)), u;
				int steps = (int)(i % 9) - 4;

				/* A few ulps either side of the edge: a quotient off by
				 * one ulp (a product by 1/q, say) tips some. */
				r[i] = (i % 4 == 0 ? m + 0.5 : i % 2 ? m + 1e-3 : m - 1e-3) * qs[k];
				for (; steps != 0; steps += steps < 0 ? 1 : -1)
					r[i] = nextafter(r[i], steps < 0 ? 0.0 : INFINITY);
				u = r[i] / qs[k];
				want += fabs(u - floor(u + 0.5)) < 1e-3;
			}
			ck_assert_uint_eq(lm__quantum_count(r, 200, qs[k]), want);
		}
}
END_TEST

/* The links between neighbours from the lanes against the scalar test of
 * lm__surface_build() of old, for polar scans of several steps (gaps
 * about the limits, rays missed) and for point scans. */
START_TEST(test_links_as_scalar)
{
	enum { N = 500 };
	double xy[2 * N], r[N], ray[N];
	unsigned char link[N];
	size_t t, i, on = 0, off = 0;

	tu_seed(41);
	for (t = 0; t < 40; t++) {
		int polar = t % 4 != 0;
		double step = polar ? LM_DEG2RAD(t % 3 == 0 ? 1.0 : t % 3 == 1 ? 0.5 : 0.25) : 0.0;
		size_t n = 1 + (size_t)tu_uniform(0, N - 1), k = 0;

		for (i = 0; i < n; i++) {
			double a = tu_uniform(-M_PI, M_PI), gap = tu_uniform(0.0, 1.2);

			r[i] = tu_uniform(0.1, 60.0);
			k += tu_uniform(0, 1) < 0.8 ? 1 : tu_uniform(0, 1) < 0.5 ? 2 : 3;
			ray[i] = (double)k;
			xy[2 * i] = i ? xy[2 * i - 2] + gap * cos(a) : r[i];
			xy[2 * i + 1] = i ? xy[2 * i - 1] + gap * sin(a) : 0.0;
		}
		memset(link, 0xaa, sizeof(link));
		lm__surface_links(link, xy, r, ray, n, polar, step);
		for (i = 0; i + 1 < n; i++) {
			double dx = xy[2 * i + 2] - xy[2 * i], dy = xy[2 * i + 3] - xy[2 * i + 1];
			double g = polar ? 6.0 * r[i] * step : 0.0;
			int want;

			if (g < 0.2)
				g = 0.2;
			g = g > 1.0 ? 1.0 : g;
			want = (!polar || (size_t)ray[i + 1] - (size_t)ray[i] <= 2) &&
			       dx * dx + dy * dy <= g * g;
			ck_assert_msg(link[i] == want, "case %zu link %zu: %d, not %d", t, i,
				      link[i], want);
			on += want;
			off += !want;
		}
		ck_assert_uint_eq(link[n - 1], 0xaa); /* the last point has none */
	}
	ck_assert_uint_gt(on, 1000);
	ck_assert_uint_gt(off, 1000);
}
END_TEST

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* lm__select_kth() against the sorted values: residuals drawn freely, in
 * a few quantized levels (ties with the pivot), all equal, zero, sorted
 * and reversed; every rank of the short ones. */
START_TEST(test_select_kth_is_sorted_kth)
{
	static const size_t sizes[] = { 1, 2, 3, 11, 12, 13, 40, 257, 768, 1500 };
	double *v = malloc(1500 * sizeof(*v)), *s = malloc(1500 * sizeof(*s));
	double *t1 = malloc(1500 * sizeof(*t1)), *t2 = malloc(1500 * sizeof(*t2));
	size_t z, i, k;
	int kind;

	ck_assert_ptr_nonnull(v);
	ck_assert_ptr_nonnull(s);
	ck_assert_ptr_nonnull(t1);
	ck_assert_ptr_nonnull(t2);
	tu_seed(97);
	for (z = 0; z < sizeof(sizes) / sizeof(sizes[0]); z++) {
		size_t n = sizes[z];

		for (kind = 0; kind < 6; kind++) {
			for (i = 0; i < n; i++) {
				double u = tu_uniform(0.0, 0.3);

				s[i] = kind == 0 ? u
				     : kind == 1 ? floor(u * 30.0) / 100.0
				     : kind == 2 ? 0.0125
				     : kind == 3 ? 0.0
				     : kind == 4 ? (double)i * 1e-3
						 : (double)(n - i) * 1e-3;
			}
			for (k = 0; k < n; k += n <= 40 ? 1 : 1 + n / 17) {
				double want, got;

				memcpy(v, s, n * sizeof(*v));
				qsort(v, n, sizeof(*v), cmp_double);
				want = v[k];
				memcpy(v, s, n * sizeof(*v));
				got = lm__select_kth(v, n, k, t1, t2);
				ck_assert_msg(got == want, "n %zu kind %d k %zu: %.17g, sorted %.17g",
					      n, kind, k, got, want);
			}
		}
	}
	free(v);
	free(s);
	free(t1);
	free(t2);
}
END_TEST

/* lm__split() (lanes) against lm__split_scalar(): the same counts and
 * the same values in the same order, bit for bit, for every length up to
 * 67 and a long one, pivots inside, below and above the values, ties,
 * NaN (neither below nor above) and -0 against +0. */
START_TEST(test_split_as_scalar)
{
	enum { N = 1030 };
	double *x = malloc(N * sizeof(*x)), *l1 = malloc(N * sizeof(*l1));
	double *h1 = malloc(N * sizeof(*h1)), *l2 = malloc(N * sizeof(*l2));
	double *h2 = malloc(N * sizeof(*h2));
	size_t n, i, a1, a2, b1, b2;
	int kind, pi;

	ck_assert_ptr_nonnull(x);
	ck_assert_ptr_nonnull(l1);
	ck_assert_ptr_nonnull(h1);
	ck_assert_ptr_nonnull(l2);
	ck_assert_ptr_nonnull(h2);
	tu_seed(41);
	for (n = 0; n < N; n = n < 67 ? n + 1 : N) {
		for (kind = 0; kind < 4; kind++) {
			for (i = 0; i < n; i++) {
				double u = tu_uniform(0.0, 0.3);

				x[i] = kind == 0 ? u
				     : kind == 1 ? floor(u * 30.0) / 100.0
				     : kind == 2 ? (i % 7 == 3 ? NAN : u)
						 : (i % 2 ? -0.0 : 0.0);
			}
			for (pi = 0; pi < 4; pi++) {
				double p = pi == 0 ? 0.1 : pi == 1 ? -1.0 : pi == 2 ? 1.0
				     : (n ? x[n / 2] : 0.0);

				if (kind == 3 && pi == 0)
					p = -0.0;
				memset(l1, 0, N * sizeof(*l1));
				memset(h1, 0, N * sizeof(*h1));
				memset(l2, 0xff, N * sizeof(*l2));
				memset(h2, 0xff, N * sizeof(*h2));
				a1 = lm__split_scalar(l1, h1, x, n, p, &b1);
				a2 = lm__split(l2, h2, x, n, p, &b2);
				ck_assert_uint_eq(a1, a2);
				ck_assert_uint_eq(b1, b2);
				ck_assert_msg(memcmp(l1, l2, a1 * sizeof(*l1)) == 0 &&
						      memcmp(h1, h2, b1 * sizeof(*h1)) == 0,
					      "n %zu kind %d pivot %d", n, kind, pi);
			}
		}
	}
	free(x);
	free(l1);
	free(h1);
	free(l2);
	free(h2);
}
END_TEST

/* The refinement's centroid and normal equations in lanes against their
 * scalar expressions, bit for bit, on pairs drawn freely: any count up
 * to 67 and a long run, point-to-line pairs mixed with point-to-point
 * ones (none, some, all), kernels from every weight 1 to most near 0. */
START_TEST(test_pairs_sums_as_scalar)
{
	enum { N = 900 };
	static const double keeps[] = { 0.004, 0.03, 0.5, INFINITY };
	double *v = malloc(8 * (N + 3) * sizeof(*v));
	size_t m, i, kk;
	int mix;

	ck_assert_ptr_nonnull(v);
	tu_seed(53);
	for (m = 0; m < N; m = m < 67 ? m + 1 : N) {
		for (mix = 0; mix < 3; mix++) {
			for (kk = 0; kk < 4; kk++) {
				lm__pairs o;
				double ab[9], want_ab[9], cw[3], want_cw[3];
				double keep = keeps[kk], ik2 = 1.0 / (keep * keep);
				double cx = tu_uniform(-3, 3), cy = tu_uniform(-3, 3);

				lm__pairs_on(&o, v, N + 3, 0.0);
				for (i = 0; i < m; i++) {
					double a = tu_uniform(-M_PI, M_PI);
					int line = mix == 0 ? 1 : mix == 1 ? i % 3 != 1 : 0;

					o.px[i] = tu_uniform(-20, 20);
					o.py[i] = tu_uniform(-20, 20);
					o.qx[i] = o.px[i] + tu_uniform(-0.3, 0.3);
					o.qy[i] = o.py[i] + tu_uniform(-0.3, 0.3);
					o.nx[i] = line ? cos(a) : 0.0;
					o.ny[i] = line ? sin(a) : 0.0;
					o.r[i] = i % 11 == 5 ? 0.0 : tu_uniform(0.0, 0.3);
				}
				o.m = m;
				lm__pairs_centroid(cw, &o, keep);
				lm__pairs_centroid_scalar(want_cw, &o, keep);
				ck_assert_msg(memcmp(cw, want_cw, sizeof(cw)) == 0,
					      "centroid: m %zu mix %d keep %g", m, mix, keep);
				lm__pairs_normal_equations(ab, &o, ik2, cx, cy);
				lm__pairs_normal_equations_scalar(want_ab, &o, ik2, cx, cy);
				ck_assert_msg(memcmp(ab, want_ab, sizeof(ab)) == 0,
					      "normal equations: m %zu mix %d keep %g", m, mix, keep);
			}
		}
	}
	free(v);
}
END_TEST

/* The information's reference: its scalar code of old, point by point
 * (each placed, paired and tested, the sums entry by entry). */
static double ref_corr(const lm__surface *s, double range)
{
	double gap = s->spacing > 0.0 ? range * s->spacing : LM__POINT_GAP_M;
	double f = gap / LM__CORRELATION_M;

	return f < 1.0 ? f : 1.0;
}

static void ref_add_outer(double A[9], const double J[3], double w, double v)
{
	int a, b;

	for (a = 0; a < 3; a++)
		for (b = 0; b < 3; b++)
			A[3 * a + b] += w * J[a] * J[b] / v;
}

static void ref_information(double A[9], const lm__surface *s, const lm_point *pts, size_t n,
			    const lm_pose *pose)
{
	double c = cos(pose->theta), sn = sin(pose->theta), sigma = 0.0, keep = 0.0;
	double *res = malloc((3 * n + 1) * sizeof(*res)), *d2 = malloc((n + 1) * sizeof(*d2));
	lm_point *p = malloc((n + 1) * sizeof(*p));
	long *pj = malloc((n + 1) * sizeof(*pj));
	size_t i, m = 0;
	int pass, k;

	ck_assert(res && d2 && p && pj);
	memset(A, 0, 9 * sizeof(*A));
	for (i = 0; i < n; i++) {
		p[i].x = pose->x + c * pts[i].x - sn * pts[i].y;
		p[i].y = pose->y + sn * pts[i].x + c * pts[i].y;
		if (s->projective) {
			double r = 0.2 + 0.5 * s->spacing * sqrt(p[i].x * p[i].x + p[i].y * p[i].y);

			pj[i] = lm__surface_pair_projective(s, p[i], r, &d2[i]);
		} else {
			pj[i] = lm__surface_nearest(s, p[i], 0.2, &d2[i]);
		}
	}
	for (pass = 0; pass < 2; pass++) {
		if (pass == 1) {
			sigma = m >= 3 ? 1.4826 * lm__select_kth(res, m, m / 2, res + n, res + 2 * n)
				       : 0.0;
			sigma = fmax(sigma, s->tol_m / 3.0);
			keep = 3.0 * sigma;
		}
		for (i = 0; i < n; i++) {
			long j = pj[i];
			lm_point nn, q;
			double r, J[3];

			if (j < 0)
				continue;
			nn = s->normal[j];
			q = s->p[j];
			if (nn.x == 0.0 && nn.y == 0.0) {
				double ux = p[i].x - pose->x, uy = p[i].y - pose->y;
				double Jp[2][3] = { { 0.5, 0.0, -0.5 * uy }, { 0.0, 0.5, 0.5 * ux } };
				double range, gap, v;

				if (pass == 0)
					continue;
				/* The range as the information takes it (no hypot()). */
				range = sqrt(q.x * q.x + q.y * q.y);
				gap = 0.5 * s->spacing * range;
				v = sigma * sigma + gap * gap / 3.0;
				if (sqrt(d2[i]) > 3.0 * sqrt(v))
					continue;
				for (k = 0; k < 2; k++)
					ref_add_outer(A, Jp[k], ref_corr(s, range), v);
				continue;
			}
			r = fabs(nn.x * (p[i].x - q.x) + nn.y * (p[i].y - q.y));
			if (pass == 0) {
				res[m++] = r;
				continue;
			}
			if (r > keep)
				continue;
			J[0] = nn.x;
			J[1] = nn.y;
			J[2] = -nn.x * (p[i].y - pose->y) + nn.y * (p[i].x - pose->x);
			ref_add_outer(A, J, ref_corr(s, sqrt(q.x * q.x + q.y * q.y)), sigma * sigma);
		}
	}
	free(res);
	free(d2);
	free(p);
	free(pj);
}

/* lm__information() against its scalar code of old, bit for bit:
 * projective scans and point scans of a room and of clutter (points
 * with no normal: point-to-point pairs), from far and near poses (few
 * pairs to all), an empty point set and one of more than 768 points. */
START_TEST(test_information_as_scalar)
{
	static const size_t beams[] = { 181, 361, 1081 };
	tu_scene scenes[2];
	size_t sc, b, t, ppairs = 0, lpairs = 0, cases = 0, big = 0;

	tu_scene_room(&scenes[0]);
	tu_scene_clutter(&scenes[1], 7);
	tu_seed(61);
	for (sc = 0; sc < 2; sc++)
		for (b = 0; b < 3; b++)
			for (t = 0; t < 6; t++) {
				const tu_scene *scene = &scenes[sc];
				lm_pose pa = tu_scene_random_pose(scene, 0.4), pb, d;
				lm_scan *a, *c, *pa_s = NULL;
				lm_point *cur = malloc(LM_SCAN_MAX_RAYS * sizeof(*cur));
				lm__view v;
				size_t i, n = 0;
				int points = t % 3 == 2, k;

				ck_assert_ptr_nonnull(cur);
				do {
					pb = pa;
					pb.x += tu_uniform(-0.3, 0.3);
					pb.y += tu_uniform(-0.3, 0.3);
					pb.theta += tu_uniform(-0.2, 0.2);
				} while (!tu_scene_is_free(scene, pb.x, pb.y, 0.3));
				a = tu_scene_scan(scene, &pa, beams[b], b == 2 ? 270 : 180, 8.191,
						  0.01);
				c = tu_scene_scan(scene, &pb, beams[b], b == 2 ? 270 : 180, 8.191,
						  0.01);
				for (i = 0; i < beams[b]; i++)
					if (lm_scan_status(c, i) == LM_RAY_VALID)
						cur[n++] = lm_scan_point(c, i);
				if (points) {
					lm_point *pts = malloc(LM_SCAN_MAX_RAYS * sizeof(*pts));
					size_t na = 0;

					ck_assert_ptr_nonnull(pts);
					for (i = 0; i < beams[b]; i++)
						if (lm_scan_status(a, i) == LM_RAY_VALID)
							pts[na++] = lm_scan_point(a, i);
					ck_assert_int_eq(lm_scan_new_points(&pa_s, pts, na), 0);
					free(pts);
				}
				ck_assert_int_eq(lm__view_build(&v, points ? pa_s : a, NULL), 0);
				ck_assert_int_eq(lm__surface_normals(&v.surf), 0);
				ck_assert_int_eq(v.surf.projective, !points);
				d = lm_pose_between(&pa, &pb);
				big += n > 768; /* the heap's arrays */
				for (k = 0; k < 4; k++) {
					/* the answer, near it, off it, and no points */
					lm_pose q = d;
					double got[9], want[9];
					size_t m = k == 3 ? 0 : n;

					if (k == 1) {
						q.x += 0.02;
						q.theta -= 0.01;
					} else if (k == 2) {
						q.x -= 0.15;
						q.y += 0.1;
						q.theta += 0.05;
					}
					ref_information(want, &v.surf, cur, m, &q);
					memset(got, 0xff, sizeof(got));
					lm__information(got, &v.surf, cur, m, &q);
					ck_assert_msg(memcmp(got, want, sizeof(got)) == 0,
						      "scene %zu beams %zu case %zu pose %d: %.17g, not %.17g",
						      sc, beams[b], t, k, got[8], want[8]);
					cases += want[0] != 0.0;
				}
				for (i = 0; i < v.surf.n; i++) {
					int line = v.surf.normal[i].x != 0.0 || v.surf.normal[i].y != 0.0;

					lpairs += line;
					ppairs += !line;
				}
				lm__view_free(&v);
				lm_scan_free(a);
				lm_scan_free(c);
				lm_scan_free(pa_s);
				free(cur);
			}
	/* Both kinds of points were there to pair with, and most cases had
	 * some information. */
	ck_assert_uint_gt(ppairs, 100);
	ck_assert_uint_gt(lpairs, 1000);
	ck_assert_uint_gt(cases, 2 * 3 * 6 * 3 / 2);
	ck_assert_uint_gt(big, 3);
}
END_TEST

/* lm__info_rows_add() (lanes) against lm__info_rows_add_scalar(), bit for
 * bit: every row count up to 67 and a long one, added to sums that are
 * not zero, rows with zero entries, weights and variances of every size. */
START_TEST(test_info_rows_as_scalar)
{
	enum { N = 600 };
	double *v = malloc(5 * (N + 3) * sizeof(*v));
	size_t n, i, z;

	ck_assert_ptr_nonnull(v);
	tu_seed(67);
	for (n = 0; n < N; n = n < 67 ? n + 1 : N) {
		lm__info_rows r = { v, v + (N + 3), v + 2 * (N + 3), v + 3 * (N + 3),
				    v + 4 * (N + 3), NULL, NULL, n };
		double got[9], want[9];

		for (i = 0; i < n; i++) {
			double a = tu_uniform(-M_PI, M_PI);
			int pp = i % 5 == 2;

			r.j0[i] = pp ? (i % 2 ? 0.5 : 0.0) : cos(a);
			r.j1[i] = pp ? (i % 2 ? 0.0 : 0.5) : sin(a);
			r.j2[i] = tu_uniform(-20, 20);
			r.w[i] = i % 7 == 3 ? 1.0 : tu_uniform(1e-4, 1.0);
			r.v[i] = exp(tu_uniform(-18, 0));
		}
		for (z = 0; z < 9; z++)
			want[z] = got[z] = n % 2 ? tu_uniform(-1, 1) : 0.0;
		lm__info_rows_add(got, &r);
		lm__info_rows_add_scalar(want, &r);
		ck_assert_msg(memcmp(got, want, sizeof(got)) == 0, "rows %zu", n);
	}
	free(v);
}
END_TEST

/* lm__info_lines() and lm__info_line_residuals() (lanes) against their
 * scalar code, bit for bit: pairs drawn freely, point-to-point ones none,
 * a few, most; residuals above, at, below the kernel and NaN; walked as
 * lm__information() walks them (a point-to-point pair passed over, the
 * rows emptied when full) with little room and with much. */
START_TEST(test_info_lines_as_scalar)
{
	enum { N = 300, ROOM = 40 };
	double *v = malloc(8 * (N + 3) * sizeof(*v)), rv[2][7][ROOM + 3];
	double got_res[N + 3], want_res[N + 3];
	size_t m, i, lines, runs = 0;
	int mix, rm;

	ck_assert_ptr_nonnull(v);
	tu_seed(71);
	for (m = 0; m < N; m = m < 40 ? m + 1 : m + 37) {
		for (mix = 0; mix < 3; mix++) {
			lm__pairs o;
			double keep = 0.05, x0 = tu_uniform(-3, 3), y0 = tu_uniform(-3, 3);

			lm__pairs_on(&o, v, N + 3, INFINITY);
			for (i = 0; i < m; i++) {
				double a = tu_uniform(-M_PI, M_PI);
				int line = mix == 0 ? 1 : mix == 1 ? i % 9 != 4 : i % 4 == 0;

				o.px[i] = tu_uniform(-20, 20);
				o.py[i] = tu_uniform(-20, 20);
				o.qx[i] = o.px[i] + tu_uniform(-0.3, 0.3);
				o.qy[i] = o.py[i] + tu_uniform(-0.3, 0.3);
				o.nx[i] = line ? cos(a) : 0.0;
				o.ny[i] = line ? (i % 13 == 6 ? 0.0 : sin(a)) : i % 8 == 2 ? -0.0 : 0.0;
				o.r[i] = i % 11 == 5 ? keep : i % 17 == 3 ? NAN : tu_uniform(0.0, 0.1);
			}
			o.m = m;
			memset(got_res, 0, sizeof(got_res));
			memset(want_res, 0, sizeof(want_res));
			lines = lm__info_line_residuals(got_res, &o);
			ck_assert_uint_eq(lines, lm__info_line_residuals_scalar(want_res, &o));
			ck_assert(memcmp(got_res, want_res, lines * sizeof(*got_res)) == 0);
			for (rm = 0; rm < 2; rm++) {
				size_t room = rm ? ROOM : 6, ig = 0, iw = 0;
				lm__info_rows g = { rv[0][0], rv[0][1], rv[0][2], rv[0][3], rv[0][4],
						    rv[0][5], rv[0][6], 0 };
				lm__info_rows w = { rv[1][0], rv[1][1], rv[1][2], rv[1][3], rv[1][4],
						    rv[1][5], rv[1][6], 0 };

				while (ig < m) {
					ig = lm__info_lines(&g, &o, ig, room, keep, x0, y0);
					iw = lm__info_lines_scalar(&w, &o, iw, room, keep, x0, y0);
					ck_assert_uint_eq(ig, iw);
					ck_assert_uint_eq(g.n, w.n);
					ck_assert_msg(memcmp(g.j0, w.j0, g.n * sizeof(double)) == 0 &&
							      memcmp(g.j1, w.j1, g.n * sizeof(double)) == 0 &&
							      memcmp(g.j2, w.j2, g.n * sizeof(double)) == 0 &&
							      memcmp(g.qx, w.qx, g.n * sizeof(double)) == 0 &&
							      memcmp(g.qy, w.qy, g.n * sizeof(double)) == 0,
						      "m %zu mix %d room %zu at %zu", m, mix, room, ig);
					if (g.n + 2 > room)
						g.n = w.n = 0;
					if (ig < m && o.nx[ig] == 0.0 && o.ny[ig] == 0.0)
						ig = ++iw;
					runs++;
				}
			}
		}
	}
	ck_assert_uint_gt(runs, 1000);
	free(v);
}
END_TEST

/* lm__local_maxima() against every maximum sorted stably, strongest
 * first (what it did before it kept only the strongest): curves with
 * plateaus, equal peaks, negative stretches; each bound on the count. */
START_TEST(test_local_maxima_as_sorted)
{
	enum { N = 281 };
	double c[N];
	peak got[70], all[N];
	static const size_t maxes[] = { 1, 3, 7, 64 };
	int round;

	tu_seed(5);
	for (round = 0; round < 300; round++) {
		size_t i, j, m = 0, z, n = round % 3 ? N : 1 + (size_t)round % 17;
		int subbin = round & 1;

		for (i = 0; i < n; i++) {
			double u = tu_uniform(-1.0, 3.0);

			/* A few levels: equal peaks and plateaus. */
			c[i] = round % 4 == 0 ? floor(u * 2.0) / 2.0 : u;
		}
		for (i = 0; i < n; i++) {
			int up = i == 0 || c[i] > c[i - 1];
			int down = i + 1 == n || c[i] >= c[i + 1];

			if (c[i] > 0.0 && up && down) {
				peak p = { 0.5 + ((double)i + (subbin ? lm_xcorr_peak_offset(c, n, i) : 0.0)) *
							 0.01,
					   c[i] };

				for (j = m++; j > 0 && all[j - 1].value < p.value; j--)
					all[j] = all[j - 1];
				all[j] = p;
			}
		}
		for (z = 0; z < sizeof(maxes) / sizeof(maxes[0]); z++) {
			size_t k = lm__local_maxima(got, maxes[z], c, n, 0.5, 0.01, subbin);
			size_t want = m < maxes[z] ? m : maxes[z];

			ck_assert_uint_eq(k, want);
			for (i = 0; i < k; i++) {
				ck_assert_msg(got[i].x == all[i].x && got[i].value == all[i].value,
					      "round %d max %zu peak %zu: %.17g %.17g, sorted %.17g %.17g",
					      round, maxes[z], i, got[i].x, got[i].value, all[i].x,
					      all[i].value);
			}
		}
	}
}
END_TEST

static Suite *align_suite(void)
{
	Suite *s = suite_create("align");
	TCase *acc = tcase_create("accuracy"), *core = tcase_create("core");

	tcase_set_timeout(acc, 300);
	tcase_add_test(acc, test_synthetic_accuracy);
	tcase_add_test(acc, test_ambiguous_peak);
	suite_add_tcase(s, acc);
	tcase_add_test(core, test_identity_and_curves);
	tcase_add_test(core, test_score_definition);
	tcase_add_test(core, test_histogram_curves_peak_at_result);
	tcase_add_test(core, test_estimate_moves_windows);
	tcase_add_test(core, test_projection_filter_option);
	tcase_add_test(core, test_point_scans);
	tcase_add_test(core, test_view_made_ahead);
	tcase_add_test(core, test_errors);
	tcase_add_test(core, test_overlap);
	tcase_add_test(core, test_far_scans);
	tcase_add_test(core, test_sparse_quantized);
	tcase_add_test(core, test_corridor_information);
	tcase_add_test(core, test_narrow_objects_fall_between_rays);
	tcase_add_test(core, test_rotation_sweep);
	tcase_add_test(core, test_search_stops_when_starts_agree);
	tcase_add_test(core, test_refine_from_far_starts);
	tcase_add_test(core, test_refine_stops_soon_on_the_motion);
	tcase_add_test(core, test_normals_every_direction);
	tcase_add_test(core, test_search_shift_curves_are_exact);
	tcase_add_test(core, test_same_answers_on_any_threads);
	tcase_add_test(core, test_place_as_scalar);
	tcase_add_test(core, test_segment_distance_as_projection);
	tcase_add_test(core, test_lean_same_answers);
	tcase_add_test(core, test_keyed_runs_as_unkeyed);
	tcase_add_test(core, test_shared_views_lent);
	tcase_add_test(core, test_views_kept_for_a_skip);
	tcase_add_test(core, test_scan_key_as_fnv);
	tcase_add_test(core, test_information_left_out);
	tcase_add_test(core, test_pair_rays_as_scalar);
	tcase_add_test(core, test_view_check_as_scalar);
	tcase_add_test(core, test_normals_as_scalar);
	tcase_add_test(core, test_quantum_as_scalar);
	tcase_add_test(core, test_links_as_scalar);
	tcase_add_test(core, test_select_kth_is_sorted_kth);
	tcase_add_test(core, test_split_as_scalar);
	tcase_add_test(core, test_pairs_sums_as_scalar);
	tcase_add_test(core, test_information_as_scalar);
	tcase_add_test(core, test_info_rows_as_scalar);
	tcase_add_test(core, test_info_lines_as_scalar);
	tcase_add_test(core, test_local_maxima_as_sorted);
	tcase_add_test(core, test_fit_floor);
	tcase_add_test(core, test_search_bounded);
	suite_add_tcase(s, core);
	return s;
}

int main(void)
{
	return tu_run(align_suite());
}
