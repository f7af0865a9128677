/* lasmap-map: aligning one step, and what to make of the result. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"
#include "map-tool.h"

/* Information over parameters p given over parameters q, where
 * δq = D δp, D = diag(R(angle), 1): Dᵀ Ω D. */
void map_reframe_info(double out[9], const double in[9], double angle)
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

/* A view from pose at of the map's scans idx[0..n-1]. */
int map_local_view(lm_scan **out, const lm_map *map, const size_t *idx,
		      size_t nidx, const lm_pose *at, double max_range)
{
	size_t cap = 0, n = 0, i, j;
	lm_point *pts = NULL;
	int rc;

	for (i = 0; i < nidx; i++)
		cap += lm_scan_size(lm_map_scan(map, idx[i]));
	pts = malloc((cap ? cap : 1) * sizeof(*pts));
	if (!pts)
		return LM_ENOMEM;
	for (i = 0; i < nidx; i++) {
		const lm_scan *s = lm_map_scan(map, idx[i]);
		lm_pose p = lm_map_pose(map, idx[i]);

		for (j = 0; j < lm_scan_size(s); j++)
			if (lm_scan_status(s, j) == LM_RAY_VALID)
				pts[n++] = lm_pose_apply(&p, lm_scan_point(s, j));
	}
	/* Half-degree rays all round: the map behind the robot counts too. */
	rc = lm_scan_new_view(out, pts, n, at, 720, -M_PI, M_PI / 360.0, max_range);
	free(pts);
	return rc;
}

void map_try_align(mapper *m, size_t i, enum mode mode, const lm_pose *est,
		      lm_aligner *al, attempt *out)
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	lm_align_result r;

	memset(out, 0, sizeof(*out));
	out->score = -1.0;
	if (mode == MODE_CHAIN) {
		out->rc = lm_aligner_run(al, &r, m->ls->scan[i - 1], m->ls->scan[i], est);
		if (out->rc < 0)
			return;
		out->motion = r.pose;
		out->correction = lm_pose_between(est, &r.pose);
		/* motion = est ⊕ correction: δmotion = D(est.θ) δcorrection. */
		out->score = r.score;
		map_reframe_info(out->info, r.information, est->theta);
		return;
	} else {
		size_t first = m->ngood > m->st->window ? m->ngood - m->st->window : 0;
		lm_pose predicted = lm_pose_compose(&m->traj[i - 1].pose, est);
		lm_scan *view = NULL;

		/* The map as the scanner would see it where the estimate puts it. */
		out->rc = map_local_view(&view, m->map, m->good + first, m->ngood - first,
				     &predicted, lm_scan_max_range(m->ls->scan[i]));
		if (out->rc == 0)
			out->rc = lm_aligner_run(al, &r, view, m->ls->scan[i], &zero);
		lm_scan_free(view);
		if (out->rc < 0)
			return;
		out->correction = r.pose;
		out->motion = lm_pose_compose(est, &r.pose);
	}
	out->score = r.score;
	memcpy(out->info, r.information, sizeof(out->info));
}

/* Scan i against scan i-2, for when scan i-1 is the trouble (a person in
 * front, a view that shares little): the motion from scan i-1 follows. */
void map_try_skip(mapper *m, size_t i, const lm_pose *est, attempt *out)
{
	lm_pose prev = lm_pose_between(&m->traj[i - 2].pose, &m->traj[i - 1].pose);
	lm_pose est2 = lm_pose_compose(&prev, est);
	lm_align_result r;

	memset(out, 0, sizeof(*out));
	out->score = -1.0;
	out->rc = lm_aligner_run(m->al, &r, m->ls->scan[i - 2], m->ls->scan[i], &est2);
	if (out->rc < 0)
		return;
	{
		lm_pose g = lm_pose_compose(&m->traj[i - 2].pose, &r.pose);

		out->motion = lm_pose_between(&m->traj[i - 1].pose, &g);
	}
	out->correction = lm_pose_between(est, &out->motion);
	out->score = r.score;
	{
		/* Its information is over the pose from scan i-2: motion =
		 * prev⁻¹ ⊕ r, so δmotion = D(-prev.θ) δr, and δr = D(prev.θ)
		 * D(est.θ) δcorrection. */
		double mid[9];

		map_reframe_info(mid, r.information, prev.theta);
		map_reframe_info(out->info, mid, est->theta);
	}
}

int map_acceptable(const mapper *m, const attempt *a, const lm_pose *est)
{
	lm_pose dev;

	if (a->rc < 0 || a->score < m->st->min_score)
		return 0;
	if (!m->st->odometry)
		return 1;
	dev = lm_pose_between(est, &a->motion);
	return hypot(dev.x, dev.y) <= m->st->max_dev_m &&
	       fabs(LM_RAD2DEG(dev.theta)) <= m->st->max_dev_deg;
}

/* Blend the alignment's correction with the odometry's "no correction"
 * by their information, so that the odometry decides only where the
 * scans leave the pose free. */
lm_pose map_fuse_odometry(const mapper *m, const attempt *a, const lm_pose *est,
			     double info_out[9])
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	double sm = m->st->odo_sigma_m, sr = LM_DEG2RAD(m->st->odo_sigma_deg);
	double odo[9] = { 1.0 / (sm * sm), 0, 0, 0, 1.0 / (sm * sm), 0, 0, 0, 1.0 / (sr * sr) };
	double info[9];
	lm_pose c;
	int k;

	for (k = 0; k < 9; k++)
		info[k] = a->info[k] / INFO_DISCOUNT;
	if (info[0] == 0.0 && info[4] == 0.0 && info[8] == 0.0) {
		/* The histogram method gives no information: take its answer at
		 * 5 cm and 1°, far surer than the odometry in every direction. */
		memset(info, 0, sizeof(info));
		info[0] = info[4] = 1.0 / (0.05 * 0.05);
		info[8] = 1.0 / (LM_DEG2RAD(1.0) * LM_DEG2RAD(1.0));
	}
	for (k = 0; k < 9; k++)
		info_out[k] = info[k] + (m->st->odometry ? odo[k] : 0.0);
	if (!m->st->odometry)
		return a->motion;
	if (lm_pose_fuse(&c, &a->correction, info, &zero, odo) < 0)
		return a->motion;
	return lm_pose_compose(est, &c);
}

/* The information of a step that fell back to the odometry (or, with no
 * odometry, to a guess): the odometry's, or next to nothing. */
void map_fallback_info(const mapper *m, double info[9])
{
	double sm = m->st->odometry ? m->st->odo_sigma_m : 1.0;
	double sr = LM_DEG2RAD(m->st->odometry ? m->st->odo_sigma_deg : 30.0);

	memset(info, 0, 9 * sizeof(*info));
	info[0] = info[4] = 1.0 / (sm * sm);
	info[8] = 1.0 / (sr * sr);
}

