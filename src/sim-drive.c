/* lasmap-sim drive: a simulated robot's run through a world, as a CARMEN
 * log with biased, noisy odometry, plus its ground truth. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"
#include "sim.h"

/* The route: a random tour of a roadmap of free places, each leg driven
 * as turns in place of at most MAX_TURN and straight steps of at most
 * MAX_STEP, the pace of the Intel run's key scans. */
#define ROADMAP_NODES 300
#define MAX_TURN_DEG 30.0
#define MAX_STEP_M 0.5
#define LEG_MIN_M 1.0
#define LEG_MAX_M 4.0
#define STEP_TIME_S 0.2

/* A seeded generator of its own, so that a drive is the same on every
 * machine (xorshift64*). */
typedef struct rng {
	unsigned long long s;
} rng;

static double uniform(rng *r, double lo, double hi)
{
	r->s ^= r->s >> 12;
	r->s ^= r->s << 25;
	r->s ^= r->s >> 27;
	return lo + (hi - lo) * (double)((r->s * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

static double gauss(rng *r, double sigma)
{
	double u = uniform(r, 1e-300, 1.0), v = uniform(r, 0.0, 1.0);

	return sigma * sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

/* True if the robot's centre stays `clear` away from obstacles along a–b. */
static int clear_leg(const lm_world *w, lm_point a, lm_point b, double clear)
{
	double len = hypot(b.x - a.x, b.y - a.y);
	int k, n = (int)(len / 0.05) + 1;

	for (k = 0; k <= n; k++) {
		double t = (double)k / n;

		if (lm_world_clearance(w, a.x + t * (b.x - a.x), a.y + t * (b.y - a.y),
				       clear + 0.1) < clear)
			return 0;
	}
	return 1;
}

/* Plan `steps` true poses. Returns the number planned (fewer if the free
 * space is too cramped to move). */
static size_t plan(const lm_world *w, double clear, size_t steps, rng *r, lm_pose *out)
{
	lm_point node[ROADMAP_NODES];
	unsigned visits[ROADMAP_NODES] = { 0 };
	lm_bbox b = lm_world_bbox(w);
	size_t nn = 0, n = 0, tries = 0;
	lm_pose p;
	int cur;

	while (nn < ROADMAP_NODES && tries++ < 200000) {
		lm_point q = { uniform(r, b.xmin, b.xmax), uniform(r, b.ymin, b.ymax) };
		lm_cell c;
		long ix, iy;

		if (lm_world_locate(w, q.x, q.y, &ix, &iy) < 0)
			continue;
		c = lm_world_cell(w, ix, iy);
		if (c != LM_CELL_FREE || lm_world_clearance(w, q.x, q.y, clear + 0.2) < clear + 0.1)
			continue;
		node[nn++] = q;
	}
	if (nn < 2)
		return 0;
	cur = 0;
	p.x = node[0].x;
	p.y = node[0].y;
	p.theta = uniform(r, -M_PI, M_PI);
	out[n++] = p;
	visits[0] = 1;
	tries = 0;
	while (n < steps && tries++ < 100000) {
		double best = INFINITY, hx, hy, len, dth;
		int next = -1, k, turns, t;
		size_t j;

		/* The least visited place in reach, at random among equals. */
		for (j = 0; j < nn; j++) {
			double d = hypot(node[j].x - node[cur].x, node[j].y - node[cur].y), s;

			if ((int)j == cur || d < LEG_MIN_M || d > LEG_MAX_M)
				continue;
			s = 10.0 * visits[j] + uniform(r, 0.0, 5.0);
			if (s < best && clear_leg(w, node[cur], node[j], clear)) {
				best = s;
				next = (int)j;
			}
		}
		if (next < 0) {
			/* A dead end: jump the plan back to a place already passed. */
			cur = 0;
			continue;
		}
		hx = node[next].x - node[cur].x;
		hy = node[next].y - node[cur].y;
		len = hypot(hx, hy);
		dth = lm_angle_wrap(atan2(hy, hx) - p.theta);
		turns = (int)ceil(fabs(dth) / LM_DEG2RAD(MAX_TURN_DEG));
		for (t = 1; t <= turns && n < steps; t++) {
			p.theta = lm_angle_wrap(p.theta + dth / turns);
			out[n++] = p;
		}
		k = (int)ceil(len / MAX_STEP_M);
		for (t = 1; t <= k && n < steps; t++) {
			p.x = node[cur].x + hx * t / k;
			p.y = node[cur].y + hy * t / k;
			out[n++] = p;
		}
		cur = next;
		visits[next]++;
	}
	return n;
}

int sim_cmd_drive(const sim_opts *o, int argc, char **argv)
{
	static const unsigned gaps[] = { 1, 2, 5, 10, 20 };
	lm_world *world;
	lm_raycaster *rc;
	lm_carmen_writer *log;
	lm_output_batch *outputs;
	lm_pose *truth, odo = { 0.0, 0.0, 0.0 };
	lm_stamped_pose *tt = NULL;
	lm_relation *rel = NULL;
	cli_progress prog;
	rng r = { o->model.seed * 0x9E3779B97F4A7C15ULL + 12345 };
	size_t n, k, nrel = 0;
	char comment[512];
	const char *what = NULL;
	int err;

	if (argc != 1)
		cli_usage_error(_("drive needs one WORLD"));
	if (!o->output)
		cli_usage_error(_("drive needs the log to write: -o LOG"));
	if (o->model.fov_deg != 180.0)
		cli_usage_error(_("drive writes FLASER lines, which are 180-degree scans: use --fov 180"));
	/* Every output can be made before the drive, and all are renamed
	 * into place together at the end. */
	if ((err = lm_output_check(o->output)) < 0)
		cli_fail(err, _("cannot write the log"));
	if (o->truth && (err = lm_output_check(o->truth)) < 0)
		cli_fail(err, _("cannot write the true trajectory"));
	if (o->relations && (err = lm_output_check(o->relations)) < 0)
		cli_fail(err, _("cannot write the relations"));
	truth = malloc(o->steps * sizeof(*truth));
	if (!truth)
		cli_fail(LM_ENOMEM, _("cannot plan the drive"));
	rc = sim_load_world(o, argv[0], &world);
	n = plan(world, o->margin_m > 0.0 ? o->margin_m : 0.3, o->steps, &r, truth);
	if (n < 2)
		cli_fail(LM_EEMPTY, _("%s: no room to drive with --margin %g m"), argv[0], o->margin_m);
	if (n < o->steps)
		cli_warn(_("the free space allowed %zu steps of the %zu asked"), n, o->steps);
	/* Data, so '.' decimals whatever the user's locale. */
	cli_snprintf_c(comment, sizeof(comment),
		 "lasmap-sim drive %s: %zu scans, %zu beams; odometry x%g, %g deg/step drift, "
		 "noise %g m %g deg", argv[0], n, o->model.beams, o->odo_scale, o->odo_drift_deg,
		 o->odo_sigma_m, o->odo_sigma_deg);
	if ((err = lm_output_batch_new(&outputs)) < 0 ||
	    (err = lm_carmen_writer_open(&log, o->output, comment)) < 0)
		cli_fail(err, _("cannot write the log"));
	cli_progress_start(&prog, _("driving"), n);
	for (k = 0; k < n; k++) {
		double t = STEP_TIME_S * (double)k;
		lm_scan *s;

		if (k > 0) {
			lm_pose d = lm_pose_between(&truth[k - 1], &truth[k]);

			d.x = d.x * o->odo_scale + gauss(&r, o->odo_sigma_m);
			d.y += gauss(&r, o->odo_sigma_m);
			d.theta += LM_DEG2RAD(o->odo_drift_deg) + gauss(&r, LM_DEG2RAD(o->odo_sigma_deg));
			odo = lm_pose_compose(&odo, &d);
		}
		if ((err = lm_lms_simulate_scan(&s, &o->model, rc, &truth[k], (uint64_t)k)) < 0 ||
		    (err = lm_carmen_write_odom(log, t, &odo)) < 0 ||
		    (err = lm_carmen_write_flaser(log, t, s, &odo, &odo)) < 0) {
			lm_carmen_writer_abort(log);
			cli_fail(err, _("cannot write the log"));
		}
		lm_scan_free(s);
		cli_progress_update(&prog, k + 1);
	}
	cli_progress_end(&prog);
	/* Past the log, a failure frees everything before it exits, so that
	 * the sanitizers' leak check at exit finds nothing. */
	if ((err = lm_carmen_writer_close(log)) < 0)
		what = _("cannot write the log");
	if (!what && o->truth) {
		tt = malloc(n * sizeof(*tt));
		if (!tt)
			err = LM_ENOMEM;
		for (k = 0; tt && k < n; k++) {
			tt[k].t = STEP_TIME_S * (double)k;
			tt[k].pose = truth[k];
		}
		if (!tt || (err = lm_trajectory_save(tt, n, o->truth)) < 0)
			what = _("cannot write the true trajectory");
	}
	if (!what && o->relations) {
		size_t g;

		rel = malloc(n * (sizeof(gaps) / sizeof(gaps[0])) * sizeof(*rel));
		if (!rel)
			err = LM_ENOMEM;
		for (g = 0; rel && g < sizeof(gaps) / sizeof(gaps[0]); g++)
			for (k = 0; k + gaps[g] < n; k++) {
				rel[nrel].t1 = STEP_TIME_S * (double)k;
				rel[nrel].t2 = STEP_TIME_S * (double)(k + gaps[g]);
				rel[nrel].delta = lm_pose_between(&truth[k], &truth[k + gaps[g]]);
				nrel++;
			}
		if (!rel || (err = lm_relations_save(rel, nrel, o->relations)) < 0)
			what = _("cannot write the relations");
	}
	if ((err = lm_output_batch_commit(outputs)) < 0)
		cli_fail(err, _("cannot write the outputs"));
	lm_output_batch_free(outputs);
	free(tt);
	free(rel);
	free(truth);
	lm_raycaster_free(rc);
	lm_world_free(world);
	if (what)
		cli_fail(err, "%s", what);
	return CLI_EXIT_OK;
}
