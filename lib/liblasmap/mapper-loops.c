/* Incremental mapper: loop closing over a pose graph. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/graph.h"
#include "lasmap/pose.h"
#include "mapper-private.h"

/* Look for a place scan i saw before; add the match as a robust edge. */
static int find_loop(lm_mapper *m, lm_graph *g, size_t i)
{
	const lm_pose *ti = &m->traj[i].pose;
	size_t j, best[2] = { (size_t)-1, (size_t)-1 }, found = 0, k;
	double bd[2] = { INFINITY, INFINITY };

	if (i < LM__LOOP_GAP)
		return 0;
	/* The two nearest older places, far apart in time from each other. */
	for (j = 0; j + LM__LOOP_GAP <= i; j++) {
		const lm_pose *tj = &m->traj[j].pose;
		double d = hypot(ti->x - tj->x, ti->y - tj->y);

		if (d > m->o.loop_radius_m ||
		    fabs(lm_angle_wrap(ti->theta - tj->theta)) > LM_DEG2RAD(120.0))
			continue;
		if (d < bd[0]) {
			if (best[0] == (size_t)-1 || j - best[0] >= LM__LOOP_GAP) {
				best[1] = best[0];
				bd[1] = bd[0];
			}
			best[0] = j;
			bd[0] = d;
		} else if (d < bd[1] && j - best[0] >= LM__LOOP_GAP) {
			best[1] = j;
			bd[1] = d;
		}
	}
	for (k = 0; k < 2; k++) {
		size_t idx[2 * LM__LOOP_SPAN + 1], n = 0, c;
		lm_align_result r;
		lm_scan *view = NULL;
		lm_pose g_i, z;
		double info[9], dl[9];
		int l;

		if (best[k] == (size_t)-1)
			continue;
		j = best[k];
		for (c = j >= LM__LOOP_SPAN ? j - LM__LOOP_SPAN : 0;
		     c <= j + LM__LOOP_SPAN && c + LM__LOOP_GAP <= i; c++)
			idx[n++] = c;
		if (lm__local_view(&view, m->map, idx, n, ti,
				   lm_scan_max_range(lm_map_scan(m->map, i))) < 0)
			continue;
		if (lm_aligner_run(m->loop, &r, view, lm_map_scan(m->map, i), NULL) == 0 &&
		    r.score >= LM__LOOP_SCORE) {
			g_i = lm_pose_compose(ti, &r.pose);
			z = lm_pose_between(&m->traj[j].pose, &g_i);
			/* The information is over i's pose in its own predicted
			 * frame; the edge's parameters are in j's frame. */
			for (l = 0; l < 9; l++)
				dl[l] = r.information[l] / LM__INFO_DISCOUNT;
			lm__reframe_info(info, dl,
					 -lm_angle_wrap(ti->theta - m->traj[j].pose.theta));
			if (lm_graph_add_edge(g, j, i, &z, info, 1) == 0)
				found++;
		}
		lm_scan_free(view);
	}
	return (int)found;
}

int lm__mapper_close_loops(lm_mapper *m)
{
	lm_graph_report rep = { 0 };
	size_t n = m->n, i, round;

	for (round = 0; round < LM__LOOP_ROUNDS; round++) {
		lm_graph *g;
		size_t found = 0;
		int rc;

		if ((rc = lm_graph_new(&g, n)) < 0)
			return rc;
		for (i = 0; i < n; i++)
			lm_graph_set_pose(g, i, &m->traj[i].pose);
		for (i = 1; i < n; i++)
			if ((rc = lm_graph_add_edge(g, i - 1, i, &m->step[i], m->step_info[i], 0)) < 0) {
				lm_graph_free(g);
				return rc;
			}
		for (i = LM__LOOP_GAP; i < n; i++)
			found += (size_t)find_loop(m, g, i);
		if (found == 0 || lm_graph_optimize(g, &rep, NULL) < 0) {
			lm_graph_free(g);
			break;
		}
		for (i = 0; i < n; i++) {
			lm_pose p = lm_graph_pose(g, i);

			m->traj[i].pose = p;
			lm_map_set_pose(m->map, i, &p);
		}
		m->st.loops = found - rep.outliers;
		m->st.loop_outliers = rep.outliers;
		lm_graph_free(g);
	}
	return 0;
}
