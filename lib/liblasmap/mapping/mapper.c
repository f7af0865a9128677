/* Incremental mapper: options, the steps (aligning each scan to the
 * previous one or to the local map, and what to make of the result), and
 * the API. Loop closing is in mapper-loops.c. */
#include "config.h"

#include <math.h>
#include <stdatomic.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "mapper-private.h"
#include "align-private.h"
#include "scan-private.h"

static const lm_pose zero_pose = { 0.0, 0.0, 0.0 };

void lm__reframe_info(double out[9], const double in[9], double angle)
{
	double c = cos(angle), s = sin(angle);
	double D[3][3] = { { c, -s, 0 }, { s, c, 0 }, { 0, 0, 1 } }, t[3][3];
	int i, j, k;

	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			t[i][j] = 0.0;
			for (k = 0; k < 3; k++)
				t[i][j] += in[3 * i + k] * D[k][j];
		}
	for (i = 0; i < 3; i++)
		for (j = 0; j < 3; j++) {
			out[3 * i + j] = 0.0;
			for (k = 0; k < 3; k++)
				out[3 * i + j] += D[k][i] * t[k][j];
		}
}

int lm__view_of(lm_scan **out, const lm_scan *const *scans, const lm_pose *poses,
		size_t n_scans, const lm_pose *at, double max_range)
{
	/* Half-degree rays all round: the map behind the robot counts too.
	 * The scans' points are placed and viewed a block at a time (a loop
	 * try's view is thousands of points). */
	return lm__scan_new_view_of(out, scans, poses, n_scans, at, 720, -M_PI, M_PI / 360.0,
				    max_range);
}

int lm__local_view(lm_scan **out, const lm_map *map, const size_t *idx,
		   size_t nidx, const lm_pose *at, double max_range)
{
	const lm_scan **scans = malloc((nidx ? nidx : 1) * sizeof(*scans));
	lm_pose *poses = malloc((nidx ? nidx : 1) * sizeof(*poses));
	size_t i;
	int rc;

	if (!scans || !poses) {
		free(scans);
		free(poses);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (i = 0; i < nidx; i++) {
		scans[i] = lm_map_scan(map, idx[i]);
		poses[i] = lm_map_pose(map, idx[i]);
	}
	rc = lm__view_of(out, scans, poses, nidx, at, max_range);
	free(scans);
	free(poses);
	return rc;
}

/* ------------------------------------------------------------ steps */

static const lm_scan *scan_at(const lm_mapper *m, size_t i)
{
	return lm_map_scan(m->map, i);
}

static void start_attempt(lm__attempt *out, const lm_pose *est)
{
	memset(out, 0, sizeof(*out));
	out->score = -1.0;
	out->est = *est;
}

/* Whether an answer lies where its aligner was told to look: its shift
 * hypotheses are within window_m of the estimate on each axis, least
 * squares reaches LM__NEAR_REACH beyond them. An answer farther away came
 * from least squares sliding off along what the scans do not pin down (a
 * street, a row of trees), and is no answer. */
static double reach_m(double window_m)
{
	return M_SQRT2 * window_m + LM__NEAR_REACH;
}

static int within_reach(const lm_pose *correction, double window_m)
{
	return hypot(correction->x, correction->y) <= reach_m(window_m);
}

/* An attempt whose answer lies beyond reach scores as none. */
static void keep_within_reach(lm__attempt *a, double window_m)
{
	if (a->rc == 0 && !within_reach(&a->correction, window_m))
		a->score = -1.0;
}

static double window_of(const lm_mapper *m, const lm_aligner *al)
{
	return al == m->wide ? fmax(LM__RETRY_WINDOW_M, m->o.align.window_m)
			     : m->o.align.window_m;
}

/* The attempt from an alignment of scan i-1 and scan i (rc its answer). */
static void chain_attempt(lm__attempt *out, int rc, const lm_align_result *r)
{
	out->rc = rc;
	if (rc < 0)
		return;
	out->motion = r->pose;
	out->correction = lm_pose_between(&out->est, &r->pose);
	/* motion = est ⊕ correction: δmotion = D(est.θ) δcorrection. */
	out->score = r->score;
	lm__reframe_info(out->info, r->information, out->est.theta);
}

/* Whether the step aligned ahead is this one's: the same scans (by
 * content) and the same estimate, bit for bit. */
static int ahead_answers(const lm_mapper *m, size_t i, const lm_pose *est)
{
	const lm__step_ahead *st = m->ahead;

	return st && st->kprev == m->key[i - 1] && st->kcur == m->key[i] &&
	       memcmp(&st->est, est, sizeof(*est)) == 0;
}

/* trusted: est is a prior worth refining (odometry, the last motion);
 * else the aligner is told there is none and searches. A step aligned
 * ahead answers the chain aligner's first try at it. */
static void try_align(lm_mapper *m, size_t i, lm_mapper_mode mode, const lm_pose *est,
		      int trusted, lm_aligner *al, lm__attempt *out)
{
	lm_align_result r;

	start_attempt(out, est);
	if (mode == LM_MAPPER_CHAIN) {
		if (al == m->al && trusted && ahead_answers(m, i, est)) {
			chain_attempt(out, 0, &m->ahead->r);
			m->ahead = NULL; /* once: a retry aligns here */
			m->ahead_taken++;
		} else {
			chain_attempt(out, lm__aligner_run_keyed(al, &r, scan_at(m, i - 1),
								 &m->key[i - 1], scan_at(m, i),
								 &m->key[i], trusted ? est : NULL),
				      &r);
		}
		keep_within_reach(out, window_of(m, al));
		return;
	} else {
		size_t first = m->ngood > m->o.window ? m->ngood - m->o.window : 0;
		lm_pose predicted = lm_pose_compose(&m->traj[i - 1].pose, est);
		lm_scan *view = NULL;

		/* The map as the scanner would see it where the estimate puts it. */
		out->rc = lm__local_view(&view, m->map, m->good + first, m->ngood - first,
					 &predicted, lm_scan_max_range(scan_at(m, i)));
		if (out->rc == 0)
			out->rc = lm__aligner_run_keyed(al, &r, view, NULL, scan_at(m, i),
							&m->key[i], trusted ? &zero_pose : NULL);
		lm_scan_free(view);
		if (out->rc < 0)
			return;
		out->correction = r.pose;
		out->motion = lm_pose_compose(est, &r.pose);
	}
	out->score = r.score;
	memcpy(out->info, r.information, sizeof(out->info));
	keep_within_reach(out, window_of(m, al));
}

/* Scan i against scan i-2, from est composed with the step to scan i-1,
 * for when scan i-1 is the trouble (a person in front, a view that shares
 * little): the motion from scan i-1 follows. */
static void try_skip(lm_mapper *m, size_t i, const lm_pose *est, lm__attempt *out)
{
	lm_pose prev = lm_pose_between(&m->traj[i - 2].pose, &m->traj[i - 1].pose);
	lm_pose est2 = lm_pose_compose(&prev, est);
	lm_align_result r;

	start_attempt(out, est);
	out->rc = lm__aligner_run_keyed(m->al, &r, scan_at(m, i - 2), &m->key[i - 2], scan_at(m, i),
					&m->key[i], &est2);
	if (out->rc < 0)
		return;
	{
		lm_pose g = lm_pose_compose(&m->traj[i - 2].pose, &r.pose);

		out->motion = lm_pose_between(&m->traj[i - 1].pose, &g);
	}
	out->correction = lm_pose_between(est, &out->motion);
	out->score = r.score;
	{
		lm_pose c2 = lm_pose_between(&est2, &r.pose);

		if (!within_reach(&c2, m->o.align.window_m))
			out->score = -1.0;
	}
	{
		/* Its information is over the pose from scan i-2: motion =
		 * prev⁻¹ ⊕ r, so δmotion = D(-prev.θ) δr, and δr = D(prev.θ)
		 * D(est.θ) δcorrection. */
		double mid[9];

		lm__reframe_info(mid, r.information, prev.theta);
		lm__reframe_info(out->info, mid, est->theta);
	}
}

/* Scan i against scan i-1 by the rotation sweep from est: for the steps
 * every other way of aligning gave up on. */
static void try_sweep(lm_mapper *m, size_t i, const lm_pose *est, double half_deg,
		      lm__attempt *out)
{
	lm_align_result r;

	start_attempt(out, est);
	chain_attempt(out, lm__aligner_sweep(m->al, &r, scan_at(m, i - 1), scan_at(m, i), est,
					     half_deg),
		      &r);
	keep_within_reach(out, m->o.align.window_m);
}

/* Whether the aligner can sweep. */
static int sweeps(const lm_mapper *m)
{
	return m->o.align.method == LM_ALIGN_REFINED && !m->o.align.projection_filter;
}

/* Whether an attempt's motion is within the deviation allowed from the
 * odometry's. */
static int acceptable_pose(const lm_mapper *m, const lm__attempt *a, const lm_pose *est)
{
	lm_pose dev = lm_pose_between(est, &a->motion);

	return hypot(dev.x, dev.y) <= m->o.max_deviation_m &&
	       fabs(LM_RAD2DEG(dev.theta)) <= m->o.max_deviation_deg;
}

static int acceptable(const lm_mapper *m, const lm__attempt *a, const lm_pose *est,
		      int odometry)
{
	if (a->rc < 0 || a->score < m->o.min_score)
		return 0;
	if (!odometry)
		return 1;
	return acceptable_pose(m, a, est);
}

/* Blend the alignment's correction with the odometry's "no correction"
 * by their information, so that the odometry decides only where the
 * scans leave the pose free. */
static lm_pose fuse_odometry(const lm_mapper *m, const lm__attempt *a, const lm_pose *est,
			     int odometry, double info_out[9])
{
	double sm = m->o.odometry_sigma_m, sr = LM_DEG2RAD(m->o.odometry_sigma_deg);
	double odo[9] = { 1.0 / (sm * sm), 0, 0, 0, 1.0 / (sm * sm), 0, 0, 0, 1.0 / (sr * sr) };
	double info[9];
	lm_pose c;
	int k;

	for (k = 0; k < 9; k++)
		info[k] = a->info[k] / LM__INFO_DISCOUNT;
	if (info[0] == 0.0 && info[4] == 0.0 && info[8] == 0.0) {
		/* The histogram method gives no information: take its answer at
		 * 5 cm and 1°, far surer than the odometry in every direction. */
		memset(info, 0, sizeof(info));
		info[0] = info[4] = 1.0 / (0.05 * 0.05);
		info[8] = 1.0 / (LM_DEG2RAD(1.0) * LM_DEG2RAD(1.0));
	}
	for (k = 0; k < 9; k++)
		info_out[k] = info[k] + (odometry ? odo[k] : 0.0);
	if (!odometry)
		return a->motion;
	if (lm_pose_fuse(&c, &a->correction, info, &zero_pose, odo) < 0)
		return a->motion;
	return lm_pose_compose(est, &c);
}

/* The information of a step that fell back to the odometry (or, with no
 * odometry, to a guess): the odometry's, or next to nothing. */
static void fallback_info(const lm_mapper *m, int odometry, double info[9])
{
	double sm = odometry ? m->o.odometry_sigma_m : 1.0;
	double sr = LM_DEG2RAD(odometry ? m->o.odometry_sigma_deg : 30.0);

	memset(info, 0, 9 * sizeof(*info));
	info[0] = info[4] = 1.0 / (sm * sm);
	info[8] = 1.0 / (sr * sr);
}

static int same_pose(const lm_pose *a, const lm_pose *b)
{
	return a->x == b->x && a->y == b->y && a->theta == b->theta;
}

/* Without odometry, the ways a robot moves from one scan to the next,
 * from the last two motions: either of them, or only its drive, or only
 * its turn (a robot that turns in place, then drives), and the last drive
 * (it stopped driving to turn, and drives on); each once, none of them no
 * motion. Returns how many went into model[8]. */
static size_t motion_models(const lm_mapper *m, lm_pose model[8])
{
	const lm_pose *src[2] = { &m->last_motion, &m->prev_motion };
	lm_pose all[8];
	size_t n = 0, nall = 0, k, j;

	for (k = 0; k < 2; k++) {
		lm_pose drive = { src[k]->x, src[k]->y, 0.0 };
		lm_pose turn = { 0.0, 0.0, src[k]->theta };

		all[nall++] = *src[k];
		all[nall++] = drive;
		all[nall++] = turn;
	}
	all[nall].x = m->last_drive.x;
	all[nall].y = m->last_drive.y;
	all[nall++].theta = 0.0;
	for (k = 0; k < nall; k++) {
		for (j = 0; j < n && !same_pose(&model[j], &all[k]); j++)
			;
		if (j == n && !same_pose(&all[k], &zero_pose))
			model[n++] = all[k];
	}
	return n;
}

/* When neither going on as it went nor the search about no motion fits:
 * the other motion models. The best fit into *best when it fits better. */
static void try_motion_models(lm_mapper *m, size_t i, lm__attempt *best)
{
	lm_pose model[8];
	size_t n = motion_models(m, model), k;
	lm__attempt b;

	for (k = 0; k < n; k++) {
		if (same_pose(&model[k], &m->last_motion))
			continue; /* tried first */
		try_align(m, i, m->o.mode, &model[k], 1, m->al, &b);
		if (b.score > best->score)
			*best = b;
	}
}

/* Without odometry, a step nothing aligned still needs a motion, and the
 * last one is a poor guess where the robot changed what it did (stopped,
 * turned, drove on). Outdoors the true pose often scores below zero, the
 * scanners seeing through foliage and past things that moved, while least
 * squares still settles on it when started near enough (far points leave
 * its reach with a few degrees of turn): so the guess is least squares
 * from the drive of each motion model and from no motion, each turned
 * through the rotation window, the answer whose points land best, the
 * conflicts aside. The last motion when none stays within reach. */
static lm_pose guess_motion(lm_mapper *m, size_t i)
{
	lm_pose model[8], start[9], best = m->last_motion;
	size_t n = motion_models(m, model), ns = 0, k, j;
	double land;

	start[ns++] = zero_pose;
	for (k = 0; k < n; k++) {
		/* The sweep turns each start: only its drive matters. */
		for (j = 0; j < ns && (start[j].x != model[k].x || start[j].y != model[k].y); j++)
			;
		if (j == ns)
			start[ns++] = model[k];
	}
	if (lm__aligner_land_sweep(m->al, &best, &land, scan_at(m, i - 1), scan_at(m, i), start,
				   ns, reach_m(m->o.align.window_m)) < 0 ||
	    land < 0.0)
		return m->last_motion;
	return best;
}

/* Decide the step to scan i (already in the map) and place it. */
/* With odometry, answers beyond the deviation allowed are rejected: the
 * chain aligner's search need not look there. */
static void bound_search(lm_aligner *al, const lm_mapper_options *o, int odometry)
{
	if (odometry)
		lm__aligner_bound(al, o->max_deviation_m, o->max_deviation_deg);
	else
		lm__aligner_bound(al, INFINITY, INFINITY);
}

static void place(lm_mapper *m, size_t i)
{
	int odometry = m->o.use_odometry && m->has_odom[i - 1] && m->has_odom[i];
	lm_pose est = odometry ? lm_pose_between(&m->odom[i - 1], &m->odom[i]) : zero_pose;
	lm_pose motion;
	lm__attempt a, b;
	int ok;

	if (!odometry) {
		/* No odometry: the robot goes on as it went (the last motion,
		 * refined, searched around when it does not fit). */
		est = m->last_motion;
	}
	bound_search(m->al, &m->o, odometry);
	try_align(m, i, m->o.mode, &est, 1, m->al, &a);
	if (!odometry) {
		/* It may have turned or stopped: the search around no motion
		 * competes. */
		try_align(m, i, m->o.mode, &zero_pose, 0, m->al, &b);
		if (b.score > a.score)
			a = b;
	}
	if (!odometry && a.score < LM__RETRY_SCORE)
		try_motion_models(m, i, &a);
	if (!odometry && a.score < LM__RETRY_SCORE) {
		/* Nothing fits: a wider search. */
		try_align(m, i, m->o.mode, &zero_pose, 0, m->wide, &b);
		if (b.score > a.score)
			a = b;
		m->st.retried++;
	}
	ok = acceptable(m, &a, &est, odometry);
	if (odometry && !ok && sweeps(m)) {
		/* No fit from the odometry: it may be too far off for least
		 * squares and the hypotheses (clutter hides the walls). Only
		 * turns the odometry allows: an answer turned further is
		 * rejected, and least squares turns back a few degrees at
		 * most (outdoors, where far points leave its reach), so the
		 * starts go one sweep step beyond the allowed deviation. */
		try_sweep(m, i, &est, m->o.max_deviation_deg + LM__SWEEP_STEP_DEG, &b);
		if (b.score > a.score) {
			a = b; /* else the better of the poor ones, for the last resort */
			ok = acceptable(m, &a, &est, odometry);
		}
	}
	if (!ok && m->o.mode == LM_MAPPER_MAP) {
		/* The local map may be what is wrong: the previous scan alone. */
		try_align(m, i, LM_MAPPER_CHAIN, &est, 1, m->al, &b);
		if (acceptable(m, &b, &est, odometry)) {
			a = b;
			ok = 1;
		}
	}
	if (!ok && i >= 2) {
		try_skip(m, i, &est, &b);
		if (acceptable(m, &b, &est, odometry)) {
			a = b;
			ok = 1;
		}
	}
	if (!ok && !odometry && sweeps(m)) {
		try_sweep(m, i, &est, m->o.align.window_deg, &b);
		if (acceptable(m, &b, &est, odometry)) {
			a = b;
			ok = 1;
		}
	}
	if (!ok && a.rc == 0 && a.score > 0.0 && m->o.mode == LM_MAPPER_CHAIN &&
	    (!odometry || acceptable_pose(m, &a, &est))) {
		/* Nothing fits well, but the odometry (or the last motion)
		 * fits worse: it puts points where the scanner saw through,
		 * the alignment's pose does not. */
		double so;

		ok = lm__aligner_score(&so, m->al, scan_at(m, i - 1), scan_at(m, i), &est) == 0 &&
		     so <= 0.0;
	}
	if (a.rc < 0)
		m->st.failed++;
	else if (!ok)
		m->st.rejected++;
	else
		m->st.aligned++;
	if (!ok) {
		double info_c[9];

		motion = odometry ? est : sweeps(m) ? guess_motion(m, i) : m->last_motion;
		fallback_info(m, odometry, info_c);
		lm__reframe_info(m->step_info[i], info_c, -motion.theta);
	} else {
		double info_c[9];

		motion = fuse_odometry(m, &a, &a.est, odometry, info_c);
		/* Over the motion's parameters: δcorrection = D(-est.θ) δmotion. */
		lm__reframe_info(m->step_info[i], info_c, -a.est.theta);
	}
	/* A floor, so that no direction is left without any. */
	m->step_info[i][0] += 1e-2;
	m->step_info[i][4] += 1e-2;
	m->step_info[i][8] += 1e-2;
	m->step[i] = motion;
	if (ok) {
		m->prev_motion = m->last_motion;
		m->last_motion = motion;
		if (hypot(motion.x, motion.y) >= LM__DRIVE_M)
			m->last_drive = motion;
	}
	m->traj[i].pose = lm_pose_compose(&m->traj[i - 1].pose, &motion);
	lm_map_set_pose(m->map, i, &m->traj[i].pose);
	if (ok) {
		m->good[m->ngood++] = i;
		m->step_scores += a.score;
	}
}

/* -------------------------------------------------------------- API */

static int check_options(const lm_mapper_options *o)
{
	if (o->version != LM_MAPPER_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "mapper options version %u, expected %u",
				    o->version, LM_MAPPER_OPTIONS_VERSION);
	if (o->mode != LM_MAPPER_CHAIN && o->mode != LM_MAPPER_MAP)
		return lm_error_set(LM_EINVAL, "unknown mapper mode %d", (int)o->mode);
	if (o->window < 1 || o->window > 10000)
		return lm_error_set(LM_EINVAL, "the window must be 1..10000 scans, not %u",
				    o->window);
	if (!(o->min_score >= 0.0 && o->min_score <= 1.0))
		return lm_error_set(LM_EINVAL, "the minimum score must be 0..1");
	if (!(o->max_deviation_m > 0.0) || !(o->max_deviation_deg > 0.0) ||
	    !(o->odometry_sigma_m > 0.0) || !(o->odometry_sigma_deg > 0.0) ||
	    !(o->loop_radius_m > 0.0) || !isfinite(o->max_deviation_m) ||
	    !isfinite(o->max_deviation_deg) || !isfinite(o->odometry_sigma_m) ||
	    !isfinite(o->odometry_sigma_deg) || !isfinite(o->loop_radius_m))
		return lm_error_set(LM_EINVAL,
				    "deviations, odometry sigmas and the loop radius must be "
				    "positive and finite");
	if (o->loop_tries < 1 || o->loop_tries > LM__LOOP_MAX_TRIES)
		return lm_error_set(LM_EINVAL, "the loop tries must be 1..%d, not %u",
				    LM__LOOP_MAX_TRIES, o->loop_tries);
	if (o->loop_thread < -1 || o->loop_thread > 1)
		return lm_error_set(LM_EINVAL, "loop_thread must be -1, 0 or 1, not %d",
				    o->loop_thread);
	return 0;
}

/* *o, or the defaults for NULL, checked: 0 or LM_EINVAL. */
static int options_or_defaults(const lm_mapper_options **o)
{
	static const lm_mapper_options defaults = LM_MAPPER_OPTIONS_INIT;

	if (!*o)
		*o = &defaults;
	return check_options(*o);
}

/* The chain's aligner: it reads no answer's rotation peak, so no angle
 * curves for local fits. An ahead's is made alike, to answer alike. */
static int chain_aligner_new(lm_aligner **out, const lm_align_options *o)
{
	int rc = lm_aligner_new(out, o);

	if (rc == 0)
		lm__aligner_lean(*out, 1);
	return rc;
}

int lm_mapper_new(lm_mapper **out, const lm_mapper_options *options)
{
	lm_align_options wide, loop;
	lm_mapper *m;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "no output given");
	if ((rc = options_or_defaults(&options)) < 0)
		return rc;
	m = calloc(1, sizeof(*m));
	if (!m)
		return lm_error_set(LM_ENOMEM, "out of memory");
	m->o = *options;
	wide = options->align;
	wide.window_m = fmax(LM__RETRY_WINDOW_M, options->align.window_m);
	lm__loop_align_options(&loop, &options->align);
	if ((rc = chain_aligner_new(&m->al, &options->align)) < 0 ||
	    (rc = lm_aligner_new(&m->wide, &wide)) < 0 ||
	    (rc = lm_aligner_new(&m->loop, &loop)) < 0 ||
	    (rc = lm_map_new(&m->map)) < 0 ||
	    (options->loop_closure && (rc = lm__loops_init(m)) < 0)) {
		lm_mapper_free(m);
		return rc;
	}
	/* They read no answer's rotation peak: no angle curves for local fits. */
	lm__aligner_lean(m->wide, 1);
	lm__aligner_lean(m->loop, 1);
	*out = m;
	return 0;
}

void lm_mapper_free(lm_mapper *m)
{
	if (!m)
		return;
	lm__loops_free(m);
	lm_aligner_free(m->al);
	lm_aligner_free(m->wide);
	lm_aligner_free(m->loop);
	lm_map_free(m->map);
	free(m->traj);
	free(m->odom);
	free(m->has_odom);
	free(m->good);
	free(m->step);
	free(m->step_info);
	free(m->key);
	free(m->cov);
	free(m);
}

#define GROW(p, cap) do { \
		void *q_ = realloc((p), (cap) * sizeof(*(p))); \
		if (!q_) \
			return lm_error_set(LM_ENOMEM, "out of memory"); \
		(p) = q_; \
	} while (0)

static int reserve(lm_mapper *m)
{
	size_t cap;

	if (m->n < m->cap)
		return 0;
	cap = m->cap ? 2 * m->cap : 256;
	GROW(m->traj, cap);
	GROW(m->odom, cap);
	GROW(m->has_odom, cap);
	GROW(m->good, cap);
	GROW(m->step, cap);
	GROW(m->step_info, cap);
	GROW(m->cov, cap);
	GROW(m->key, cap);
	m->cap = cap;
	return 0;
}

static void report(lm_mapper *m, lm_mapper_stage stage)
{
	if (m->o.progress)
		m->o.progress(stage, &m->st, m->o.payload);
}

int lm_mapper_add(lm_mapper *m, const lm_scan *scan, const lm_pose *odometry)
{
	size_t i;
	int rc;

	if (!m || !scan)
		return lm_error_set(LM_EINVAL, "no mapper or scan given");
	if (odometry && (!isfinite(odometry->x) || !isfinite(odometry->y) ||
			 !isfinite(odometry->theta)))
		return lm_error_set(LM_EINVAL, "the odometry is not finite");
	if ((rc = reserve(m)) < 0)
		return rc;
	i = m->n;
	/* In the map first (at the previous pose): the map's copy, in the
	 * sensor frame, is the one aligned. */
	if ((rc = lm_map_add(m->map, scan, i ? &m->traj[i - 1].pose : &zero_pose)) < 0)
		return rc;
	m->key[i] = lm__scan_key(scan_at(m, i));
	m->n++;
	m->traj[i].t = lm_scan_timestamp(scan);
	m->traj[i].pose = zero_pose;
	m->odom[i] = odometry ? *odometry : zero_pose;
	m->has_odom[i] = odometry != NULL;
	m->step[i] = zero_pose;
	memset(m->step_info[i], 0, sizeof(m->step_info[i]));
	m->st.scans = m->n;
	if (i == 0)
		m->good[m->ngood++] = 0;
	else
		place(m, i);
	report(m, LM_MAPPER_STAGE_STEP);
	if (m->o.loop_closure) {
		if ((rc = lm__loops_added(m, i)) < 0)
			return rc;
		if (rc > 0)
			report(m, LM_MAPPER_STAGE_LOOPS);
	}
	return 0;
}

/* A copy of a scan the steps ahead share: the current scan of one step,
 * the scan before of the next, which may be aligned later and on another
 * thread. */
typedef struct ahead_scan {
	lm_scan *s;
	atomic_int refs;
} ahead_scan;

static ahead_scan *ahead_scan_get(ahead_scan *h)
{
	atomic_fetch_add_explicit(&h->refs, 1, memory_order_relaxed);
	return h;
}

static void ahead_scan_put(ahead_scan *h)
{
	if (!h || atomic_fetch_sub_explicit(&h->refs, 1, memory_order_acq_rel) != 1)
		return;
	lm_scan_free(h->s);
	free(h);
}

struct lm_mapper_view {
	lm__made_view mv;
	int given;              /* mv went to the ahead's aligner */
	int stepped;            /* step: the step to this scan, aligned ahead */
	lm__step_ahead step;
	/* A step noted (lm_mapper_ahead_read()), not yet aligned: its two
	 * scans. */
	int pending;
	ahead_scan *prev, *cur;
};

#define AHEAD_ALIGNERS 2

struct lm_mapper_ahead {
	lm_mapper_options o;
	lm_aligner *al[AHEAD_ALIGNERS]; /* one per thread aligning steps */
	ahead_scan *prev;       /* the scan before, or NULL */
	unsigned long long kprev;
	lm_pose odom_prev;
	int has_odom_prev;
};

int lm_mapper_view_new(lm_mapper_view **out, const lm_scan *scan)
{
	lm_mapper_view *v;
	int rc;

	if (!out || !scan)
		return lm_error_set(LM_EINVAL, "no view or scan given");
	if (!(v = malloc(sizeof(*v))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = lm__made_view_build(&v->mv, scan)) < 0) {
		free(v);
		return rc;
	}
	v->given = 0;
	v->stepped = 0;
	v->pending = 0;
	v->prev = v->cur = NULL;
	*out = v;
	return 0;
}

int lm_mapper_ahead_new(lm_mapper_ahead **out, const lm_mapper_options *options)
{
	lm_align_options align;
	lm_mapper_ahead *ah;
	int rc, k;

	if (!out)
		return lm_error_set(LM_EINVAL, "no output given");
	if ((rc = options_or_defaults(&options)) < 0)
		return rc;
	if (!(ah = calloc(1, sizeof(*ah))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	ah->o = *options;
	/* One thread by default: on the reader's thread, beside the mapper's,
	 * its worker and its solver, a helper for the search (the screening
	 * started beside the local fit, thrown away when that answers) took
	 * more than it gave (Freiburg 0.92 of the wall, 0.82 of the CPU).
	 * The answers are the same whatever the threads. */
	align = options->align;
	if (align.threads == 0)
		align.threads = 1;
	for (k = 0; k < AHEAD_ALIGNERS; k++) {
		if ((rc = chain_aligner_new(&ah->al[k], &align)) < 0) {
			lm_mapper_ahead_free(ah);
			return rc;
		}
		/* It aligns the steps with odometry only. */
		bound_search(ah->al[k], &ah->o, 1);
	}
	*out = ah;
	return 0;
}

void lm_mapper_ahead_free(lm_mapper_ahead *ah)
{
	int k;

	if (!ah)
		return;
	for (k = 0; k < AHEAD_ALIGNERS; k++)
		lm_aligner_free(ah->al[k]);
	ahead_scan_put(ah->prev);
	free(ah);
}

int lm_mapper_ahead_read(lm_mapper_view **out, lm_mapper_ahead *ah, const lm_scan *scan,
			 const lm_pose *odometry)
{
	lm_mapper_view *v;
	ahead_scan *cur;
	lm_scan *copy;
	int rc;

	if (!out || !ah || !scan)
		return lm_error_set(LM_EINVAL, "no output, ahead or scan given");
	if (odometry && (!isfinite(odometry->x) || !isfinite(odometry->y) ||
			 !isfinite(odometry->theta)))
		return lm_error_set(LM_EINVAL, "the odometry is not finite");
	if ((rc = lm_scan_copy(&copy, scan)) < 0)
		return rc;
	if (!(cur = malloc(sizeof(*cur)))) {
		lm_scan_free(copy);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	cur->s = copy;
	atomic_init(&cur->refs, 1);
	if ((rc = lm_mapper_view_new(&v, copy)) < 0) {
		ahead_scan_put(cur);
		return rc;
	}
	if (ah->prev && odometry && ah->has_odom_prev && ah->o.use_odometry &&
	    ah->o.mode == LM_MAPPER_CHAIN) {
		v->step.kprev = ah->kprev;
		v->step.kcur = v->mv.key;
		v->step.est = lm_pose_between(&ah->odom_prev, odometry);
		v->prev = ahead_scan_get(ah->prev);
		v->cur = ahead_scan_get(cur);
		v->pending = 1;
	}
	ahead_scan_put(ah->prev);
	ah->prev = cur;
	ah->kprev = v->mv.key;
	ah->has_odom_prev = odometry != NULL;
	if (odometry)
		ah->odom_prev = *odometry;
	*out = v;
	return 0;
}

int lm_mapper_view_pending(const lm_mapper_view *view)
{
	return view && view->pending;
}

int lm_mapper_ahead_step(lm_mapper_ahead *ah, lm_mapper_view *v, unsigned int aligner)
{
	lm__step_ahead *st;
	lm_aligner *al;

	if (!ah || !v || aligner >= AHEAD_ALIGNERS)
		return lm_error_set(LM_EINVAL, "no ahead or view given, or no aligner %u", aligner);
	if (!v->pending)
		return 0;
	st = &v->step;
	al = ah->al[aligner];
	/* Its view is the one made for it: the mapper's aligner will not
	 * need it for this step. The scan before's view is this aligner's
	 * when it aligned the step before, else made again. */
	lm__aligner_offer(al, &v->mv);
	v->given = 1;
	v->stepped = lm__aligner_run_keyed(al, &st->r, v->prev->s, &st->kprev, v->cur->s,
					   &st->kcur, &st->est) == 0;
	lm__aligner_offer(al, NULL);
	ahead_scan_put(v->prev);
	ahead_scan_put(v->cur);
	v->prev = v->cur = NULL;
	v->pending = 0;
	return 0;
}

int lm_mapper_ahead_view(lm_mapper_view **out, lm_mapper_ahead *ah, const lm_scan *scan,
			 const lm_pose *odometry)
{
	int rc = lm_mapper_ahead_read(out, ah, scan, odometry);

	if (rc == 0)
		(void)lm_mapper_ahead_step(ah, *out, 0);
	return rc;
}

void lm_mapper_view_free(lm_mapper_view *view)
{
	if (!view)
		return;
	ahead_scan_put(view->prev);
	ahead_scan_put(view->cur);
	lm__made_view_free(&view->mv);
	free(view);
}

int lm_mapper_add_with_view(lm_mapper *m, const lm_scan *scan, const lm_pose *odometry,
			    lm_mapper_view *view)
{
	int rc;

	/* The chain's aligner makes each new scan's view (of the map's copy,
	 * the same content): offered to it for this step only, unless an
	 * ahead's aligner took it; the step aligned ahead, likewise. */
	if (m && view && !view->given)
		lm__aligner_offer(m->al, &view->mv);
	if (m && view && view->stepped)
		m->ahead = &view->step;
	rc = lm_mapper_add(m, scan, odometry);
	if (m) {
		lm__aligner_offer(m->al, NULL);
		m->ahead = NULL;
	}
	lm_mapper_view_free(view);
	return rc;
}

int lm_mapper_help(lm_mapper *m)
{
	if (!m || !m->o.loop_closure)
		return 0;
	return lm__loop_queue_help(&m->queue, m->loop);
}

int lm_mapper_finish(lm_mapper *m)
{
	int rc;

	if (!m)
		return lm_error_set(LM_EINVAL, "no mapper given");
	if (!m->o.loop_closure || m->n < 2)
		return 0;
	if ((rc = lm__loops_finish(m)) < 0)
		return rc;
	if (rc > 0)
		report(m, LM_MAPPER_STAGE_LOOPS);
	return 0;
}

size_t lm_mapper_size(const lm_mapper *m)
{
	return m ? m->n : 0;
}

int lm_mapper_pose(lm_pose *out, const lm_mapper *m, size_t i)
{
	if (!out || !m || i >= m->n)
		return lm_error_set(LM_EINVAL, "no scan %zu in the mapper", i);
	*out = m->traj[i].pose;
	return 0;
}

int lm_mapper_trajectory(lm_stamped_pose *out, size_t max, const lm_mapper *m)
{
	if (!out || !m || max < m->n)
		return lm_error_set(LM_EINVAL, "room for %zu poses, the mapper has %zu",
				    max, m ? m->n : 0);
	memcpy(out, m->traj, m->n * sizeof(*out));
	return 0;
}

const lm_map *lm_mapper_map(const lm_mapper *m)
{
	return m ? m->map : NULL;
}

void lm_mapper_get_stats(lm_mapper_stats *out, const lm_mapper *m)
{
	if (!out)
		return;
	if (!m)
		memset(out, 0, sizeof(*out));
	else
		*out = m->st;
}
