/* lasmap-map: build a map from a CARMEN log by aligning its scans. */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"

enum mode { MODE_AUTO, MODE_CHAIN, MODE_MAP };
enum laser { LASER_AUTO, LASER_FRONT, LASER_REAR, LASER_ROBOT };

typedef struct settings {
	const char *log, *trajectory, *pgm, *eps, *yaml, *save_map;
	lm_map_convention convention;
	double resolution_m;
	int odometry;
	lm_align_options align;
	enum mode mode;
	unsigned int window;
	double min_score;
	double max_dev_m, max_dev_deg;
	double odo_sigma_m, odo_sigma_deg;
	enum laser laser;
	double max_range_m;
	int quiet;
	int loops;
	double loop_radius_m;
} settings;

#define DEFAULT_WINDOW 10
#define DEFAULT_MIN_SCORE 0.1
#define DEFAULT_MAX_DEV_M 0.5
#define DEFAULT_MAX_DEV_DEG 20.0
#define DEFAULT_ODO_SIGMA_M 0.1
#define DEFAULT_ODO_SIGMA_DEG 5.0
/* An alignment's least-squares information counts each point as an
 * independent measurement; neighbouring points of a scan are anything but
 * (same surface, same calibration), so it is discounted before it meets
 * the odometry's. */
#define INFO_DISCOUNT 100.0
/* With no estimate, an alignment scoring below this is tried again from
 * the previous step's motion and with a wider shift window. */
#define RETRY_SCORE 0.5
#define RETRY_WINDOW_M 2.0
/* Loop closing: a scan is compared with scans at least LOOP_GAP steps
 * older that the trajectory puts within the loop radius, against a local
 * map of LOOP_SPAN scans either side, with wide windows (drift); a match
 * scoring LOOP_SCORE or more becomes a robust edge of the pose graph. */
#define DEFAULT_LOOP_RADIUS_M 3.0
#define LOOP_GAP 30
#define LOOP_SPAN 2
#define LOOP_SCORE 0.7
#define LOOP_WINDOW_M 2.0
#define LOOP_WINDOW_DEG 45.0
#define LOOP_ROUNDS 2

static void usage(void)
{
	printf(_("Usage: %s [OPTION]... LOG -o TRAJECTORY\n"), cli_program());
	printf(_("Build a map from the laser scans of a CARMEN log (FLASER, RLASER or\n"
		 "ROBOTLASER1 lines; gzip accepted): align each scan to the previous one\n"
		 "or to the map built so far, compose the poses, and write one line\n"
		 "\"timestamp x y theta\" per scan to TRAJECTORY (seconds, metres,\n"
		 "radians), and the map if asked.\n\n"));
	printf(_("  -o, --output TRAJECTORY       where to write the poses (required)\n"));
	printf(_("      --estimate odometry|zero  start each alignment from the log's\n"
		 "                                odometry, or from no estimate at all, as\n"
		 "                                the GUI's empty dialog (default: odometry)\n"));
	printf(_("      --method histogram|refined\n"
		 "                                alignment method (default: refined)\n"));
	printf(_("      --mode chain|map          align to the previous scan, or to a\n"
		 "                                view of the last scans' map (default:\n"
		 "                                chain, the more accurate with loop closing)\n"));
	printf(_("      --window N                scans in the map mode's local map\n"
		 "                                (default %d)\n"), DEFAULT_WINDOW);
	printf(_("      --min-score S             reject alignments scoring below S (0..1,\n"
		 "                                default %g)\n"), DEFAULT_MIN_SCORE);
	printf(_("      --max-deviation M DEG     with odometry, reject alignments that move\n"
		 "                                more than M metres or DEG degrees away\n"
		 "                                from it (default %g %g)\n"),
	       DEFAULT_MAX_DEV_M, DEFAULT_MAX_DEV_DEG);
	printf(_("      --odometry-sigma M DEG    the odometry's noise per step, which\n"
		 "                                decides along what the scans do not pin\n"
		 "                                down, e.g. a corridor's length (default\n"
		 "                                %g %g)\n"), DEFAULT_ODO_SIGMA_M, DEFAULT_ODO_SIGMA_DEG);
	printf(_("      --loop-closure on|off     find places seen before and optimize the\n"
		 "                                whole trajectory to agree (default: on)\n"));
	printf(_("      --loop-radius M           how far apart the trajectory may put two\n"
		 "                                views of one place (default %g)\n"),
	       DEFAULT_LOOP_RADIUS_M);
	printf(_("      --laser auto|front|rear|robotlaser\n"
		 "                                which laser lines to use (default: auto,\n"
		 "                                the first laser kind in the log)\n"));
	printf(_("      --max-range M             FLASER/RLASER readings at or beyond M\n"
		 "                                are out of range (default 80)\n"));
	printf(_("      --map OUT.pgm             export the map as a binary PGM\n"));
	printf(_("      --map-format stage|ros    the original's Stage 1.3 convention\n"
		 "                                (black free, white obstacles) or ROS\n"
		 "                                map_server's with a YAML file\n"
		 "                                (default: stage)\n"));
	printf(_("      --resolution M            metres per pixel (default: 0.01 for\n"
		 "                                stage, 0.05 for ros)\n"));
	printf(_("      --yaml OUT.yaml           the ROS YAML file (default: the PGM's\n"
		 "                                name with .yaml)\n"));
	printf(_("      --eps OUT.eps             also keep the EPS drawing of the map\n"));
	printf(_("      --save-map OUT.lmap       save the map to carry on later\n"));
	printf(_("  -q, --quiet                   no progress bar, no summary\n"));
	printf(_("  -h, --help                    show this help and exit\n"));
	printf(_("  -V, --version                 show the version and exit\n\n"));
	printf(_("An alignment whose score is below --min-score, or that departs from\n"
		 "the odometry by more than --max-deviation, is rejected: that step takes\n"
		 "the odometry (or, with --estimate zero, the previous step's motion)\n"
		 "and is counted in the summary.\n"
		 "Exit status: 0 on success, 1 on unreadable input or failed output,\n"
		 "2 on bad usage.\n"));
}

static double parse_num(const char *opt, const char *s)
{
	double v;

	if (cli_parse_double(s, &v) < 0 || !isfinite(v))
		cli_usage_error(_("%s: not a number: '%s'"), opt, s);
	return v;
}

static void parse_args(settings *st, int argc, char **argv)
{
	enum { O_ESTIMATE = 256, O_METHOD, O_MODE, O_WINDOW, O_MIN_SCORE, O_MAX_DEV, O_ODO_SIGMA,
	       O_LOOPS, O_LOOP_RADIUS,
	       O_LASER, O_MAX_RANGE, O_MAP, O_FORMAT, O_RES, O_YAML, O_EPS, O_SAVE };
	static const struct option longopts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "estimate", required_argument, NULL, O_ESTIMATE },
		{ "method", required_argument, NULL, O_METHOD },
		{ "mode", required_argument, NULL, O_MODE },
		{ "window", required_argument, NULL, O_WINDOW },
		{ "min-score", required_argument, NULL, O_MIN_SCORE },
		{ "max-deviation", required_argument, NULL, O_MAX_DEV },
		{ "odometry-sigma", required_argument, NULL, O_ODO_SIGMA },
		{ "loop-closure", required_argument, NULL, O_LOOPS },
		{ "loop-radius", required_argument, NULL, O_LOOP_RADIUS },
		{ "laser", required_argument, NULL, O_LASER },
		{ "max-range", required_argument, NULL, O_MAX_RANGE },
		{ "map", required_argument, NULL, O_MAP },
		{ "map-format", required_argument, NULL, O_FORMAT },
		{ "resolution", required_argument, NULL, O_RES },
		{ "yaml", required_argument, NULL, O_YAML },
		{ "eps", required_argument, NULL, O_EPS },
		{ "save-map", required_argument, NULL, O_SAVE },
		{ "quiet", no_argument, NULL, 'q' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	int c;
	long v;

	while ((c = getopt_long(argc, argv, "o:qhV", longopts, NULL)) != -1) {
		switch (c) {
		case 'o': st->trajectory = optarg; break;
		case O_ESTIMATE:
			if (!strcmp(optarg, "odometry")) st->odometry = 1;
			else if (!strcmp(optarg, "zero")) st->odometry = 0;
			else cli_usage_error(_("--estimate must be 'odometry' or 'zero'"));
			break;
		case O_METHOD:
			if (!strcmp(optarg, "histogram")) st->align.method = LM_ALIGN_HISTOGRAM;
			else if (!strcmp(optarg, "refined")) st->align.method = LM_ALIGN_REFINED;
			else cli_usage_error(_("--method must be 'histogram' or 'refined'"));
			break;
		case O_MODE:
			if (!strcmp(optarg, "chain")) st->mode = MODE_CHAIN;
			else if (!strcmp(optarg, "map")) st->mode = MODE_MAP;
			else cli_usage_error(_("--mode must be 'chain' or 'map'"));
			break;
		case O_WINDOW:
			if (cli_parse_long(optarg, 1, 10000, &v) < 0)
				cli_usage_error(_("--window must be a whole number from 1 to 10000"));
			st->window = (unsigned int)v;
			break;
		case O_MIN_SCORE:
			st->min_score = parse_num("--min-score", optarg);
			if (st->min_score < 0.0 || st->min_score > 1.0)
				cli_usage_error(_("--min-score must be between 0 and 1"));
			break;
		case O_MAX_DEV:
			if (optind >= argc)
				cli_usage_error(_("--max-deviation needs M and DEG"));
			st->max_dev_m = parse_num("--max-deviation M", optarg);
			st->max_dev_deg = parse_num("--max-deviation DEG", argv[optind++]);
			if (!(st->max_dev_m > 0.0) || !(st->max_dev_deg > 0.0))
				cli_usage_error(_("--max-deviation needs positive values"));
			break;
		case O_ODO_SIGMA:
			if (optind >= argc)
				cli_usage_error(_("--odometry-sigma needs M and DEG"));
			st->odo_sigma_m = parse_num("--odometry-sigma M", optarg);
			st->odo_sigma_deg = parse_num("--odometry-sigma DEG", argv[optind++]);
			if (!(st->odo_sigma_m > 0.0) || !(st->odo_sigma_deg > 0.0))
				cli_usage_error(_("--odometry-sigma needs positive values"));
			break;
		case O_LOOPS:
			if (!strcmp(optarg, "on")) st->loops = 1;
			else if (!strcmp(optarg, "off")) st->loops = 0;
			else cli_usage_error(_("--loop-closure must be 'on' or 'off'"));
			break;
		case O_LOOP_RADIUS:
			st->loop_radius_m = parse_num("--loop-radius", optarg);
			if (!(st->loop_radius_m > 0.0))
				cli_usage_error(_("--loop-radius must be positive"));
			break;
		case O_LASER:
			if (!strcmp(optarg, "auto")) st->laser = LASER_AUTO;
			else if (!strcmp(optarg, "front")) st->laser = LASER_FRONT;
			else if (!strcmp(optarg, "rear")) st->laser = LASER_REAR;
			else if (!strcmp(optarg, "robotlaser")) st->laser = LASER_ROBOT;
			else cli_usage_error(_("--laser must be auto, front, rear or robotlaser"));
			break;
		case O_MAX_RANGE:
			st->max_range_m = parse_num("--max-range", optarg);
			if (!(st->max_range_m > 0.0))
				cli_usage_error(_("--max-range must be positive"));
			break;
		case O_MAP: st->pgm = optarg; break;
		case O_FORMAT:
			if (!strcmp(optarg, "stage")) st->convention = LM_MAP_CONVENTION_STAGE;
			else if (!strcmp(optarg, "ros")) st->convention = LM_MAP_CONVENTION_ROS;
			else cli_usage_error(_("--map-format must be 'stage' or 'ros'"));
			break;
		case O_RES:
			st->resolution_m = parse_num("--resolution", optarg);
			if (!(st->resolution_m > 0.0) || st->resolution_m > 10.0)
				cli_usage_error(_("--resolution must be between 0 and 10 m"));
			break;
		case O_YAML: st->yaml = optarg; break;
		case O_EPS: st->eps = optarg; break;
		case O_SAVE: st->save_map = optarg; break;
		case 'q': st->quiet = 1; break;
		case 'h': usage(); exit(CLI_EXIT_OK);
		case 'V':
			printf("lasmap-map (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			exit(CLI_EXIT_OK);
		default: cli_usage_error(_("unknown option"));
		}
	}
	if (argc - optind != 1)
		cli_usage_error(_("expected one log file"));
	st->log = argv[optind];
	if (!st->trajectory)
		cli_usage_error(_("-o TRAJECTORY is required"));
	if (st->yaml && st->convention != LM_MAP_CONVENTION_ROS)
		cli_usage_error(_("--yaml goes with --map-format ros"));
	if ((st->eps || st->yaml) && !st->pgm)
		cli_usage_error(_("--eps and --yaml go with --map"));
}

static int wanted(const settings *st, lm_carmen_kind k, lm_carmen_kind *chosen)
{
	if (k == LM_CARMEN_ODOM)
		return 0;
	switch (st->laser) {
	case LASER_FRONT: return k == LM_CARMEN_FLASER;
	case LASER_REAR: return k == LM_CARMEN_RLASER;
	case LASER_ROBOT: return k == LM_CARMEN_ROBOTLASER1;
	default:
		if (!*chosen)
			*chosen = k;
		return k == *chosen;
	}
}

/* The scans of the log with their odometry and times. */
typedef struct logscans {
	lm_scan **scan;
	lm_pose *odom;
	size_t n, cap;
} logscans;

static void read_log(const settings *st, logscans *ls)
{
	lm_carmen_options co = LM_CARMEN_OPTIONS_INIT;
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_carmen_kind chosen = 0;
	int rc;

	co.max_range_m = st->max_range_m;
	if ((rc = lm_carmen_open(&r, st->log, &co)) < 0)
		cli_fail(rc, _("cannot read the log"));
	while ((rc = lm_carmen_next(r, &rec)) > 0) {
		if (!wanted(st, rec.kind, &chosen))
			continue;
		if (ls->n == ls->cap) {
			ls->cap = ls->cap ? 2 * ls->cap : 1024;
			ls->scan = realloc(ls->scan, ls->cap * sizeof(*ls->scan));
			ls->odom = realloc(ls->odom, ls->cap * sizeof(*ls->odom));
			if (!ls->scan || !ls->odom)
				cli_fail(LM_ENOMEM, _("cannot read the log"));
		}
		if ((rc = lm_scan_copy(&ls->scan[ls->n], rec.scan)) < 0)
			cli_fail(rc, _("cannot read the log"));
		ls->odom[ls->n] = rec.odom;
		ls->n++;
	}
	if (rc < 0)
		cli_fail(rc, _("cannot read the log"));
	lm_carmen_close(r);
	if (ls->n == 0)
		cli_fail(LM_EEMPTY, _("%s: no laser scans of the chosen kind"), st->log);
}

/* A view from pose at of the map's scans idx[0..n-1]. */
static int local_view(lm_scan **out, const lm_map *map, const size_t *idx,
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

static void export_map(const settings *st, const lm_map *map)
{
	lm_export_options eo = LM_EXPORT_OPTIONS_INIT;
	lm_export_info info;
	char *yaml = NULL;
	int rc;

	if (st->save_map && (rc = lm_map_save(map, st->save_map)) < 0)
		cli_fail(rc, _("cannot save the map"));
	if (!st->pgm)
		return;
	eo.convention = st->convention;
	eo.resolution_m = st->resolution_m;
	eo.pgm_path = st->pgm;
	eo.eps_path = st->eps;
	if (st->convention == LM_MAP_CONVENTION_ROS) {
		if (st->yaml) {
			eo.yaml_path = st->yaml;
		} else {
			size_t len = strlen(st->pgm);
			const char *dot = strrchr(st->pgm, '.');
			size_t base = dot && !strchr(dot, '/') ? (size_t)(dot - st->pgm) : len;

			yaml = malloc(base + 6);
			if (!yaml)
				cli_fail(LM_ENOMEM, _("cannot export the map"));
			memcpy(yaml, st->pgm, base);
			memcpy(yaml + base, ".yaml", 6);
			eo.yaml_path = yaml;
		}
	}
	if ((rc = lm_map_export(&info, map, &eo)) < 0)
		cli_fail(rc, _("cannot export the map"));
	if (!st->quiet)
		fprintf(stderr, _("%s: map %s: %d x %d pixels at %g m%s%s\n"), cli_program(),
			st->pgm, info.width_px, info.height_px, info.resolution_m,
			eo.yaml_path ? _(", YAML ") : "", eo.yaml_path ? eo.yaml_path : "");
	free(yaml);
}

/* One way of aligning scan i: its motion from scan i-1, with the score
 * and the information of the alignment (in the frame the motion is
 * corrected in: scan i-1's for chain, the predicted pose's for map). */
typedef struct attempt {
	int rc;
	double score;
	lm_pose motion;     /* from scan i-1 */
	lm_pose correction; /* est⁻¹ ⊕ motion: what the alignment changed */
	double info[9];     /* over the correction's parameters */
} attempt;

/* Information over parameters p given over parameters q, where
 * δq = D δp, D = diag(R(angle), 1): Dᵀ Ω D. */
static void reframe_info(double out[9], const double in[9], double angle)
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

typedef struct mapper {
	const settings *st;
	logscans *ls;
	lm_aligner *al, *wide;
	lm_map *map;
	lm_stamped_pose *traj;
	size_t *good, ngood;   /* accepted scans: the map mode's local map */
	lm_pose *step;         /* step[i]: the motion from scan i-1 to i */
	double (*step_info)[9];/* its information, over its parameters */
} mapper;

static void try_align(mapper *m, size_t i, enum mode mode, const lm_pose *est,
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
		reframe_info(out->info, r.information, est->theta);
		return;
	} else {
		size_t first = m->ngood > m->st->window ? m->ngood - m->st->window : 0;
		lm_pose predicted = lm_pose_compose(&m->traj[i - 1].pose, est);
		lm_scan *view = NULL;

		/* The map as the scanner would see it where the estimate puts it. */
		out->rc = local_view(&view, m->map, m->good + first, m->ngood - first,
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
static void try_skip(mapper *m, size_t i, const lm_pose *est, attempt *out)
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

		reframe_info(mid, r.information, prev.theta);
		reframe_info(out->info, mid, est->theta);
	}
}

static int acceptable(const mapper *m, const attempt *a, const lm_pose *est)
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
static lm_pose fuse_odometry(const mapper *m, const attempt *a, const lm_pose *est,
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
static void fallback_info(const mapper *m, double info[9])
{
	double sm = m->st->odometry ? m->st->odo_sigma_m : 1.0;
	double sr = LM_DEG2RAD(m->st->odometry ? m->st->odo_sigma_deg : 30.0);

	memset(info, 0, 9 * sizeof(*info));
	info[0] = info[4] = 1.0 / (sm * sm);
	info[8] = 1.0 / (sr * sr);
}

/* Look for a place scan i saw before; add the match as a robust edge. */
static int find_loop(mapper *m, lm_graph *g, lm_aligner *al, size_t i)
{
	static const lm_pose zero = { 0.0, 0.0, 0.0 };
	const lm_pose *ti = &m->traj[i].pose;
	size_t j, best[2] = { (size_t)-1, (size_t)-1 }, found = 0, k;
	double bd[2] = { INFINITY, INFINITY };

	if (i < LOOP_GAP)
		return 0;
	/* The two nearest older places, far apart in time from each other. */
	for (j = 0; j + LOOP_GAP <= i; j++) {
		const lm_pose *tj = &m->traj[j].pose;
		double d = hypot(ti->x - tj->x, ti->y - tj->y);

		if (d > m->st->loop_radius_m ||
		    fabs(lm_angle_wrap(ti->theta - tj->theta)) > LM_DEG2RAD(120.0))
			continue;
		if (d < bd[0]) {
			if (best[0] == (size_t)-1 || j - best[0] >= LOOP_GAP) {
				best[1] = best[0];
				bd[1] = bd[0];
			}
			best[0] = j;
			bd[0] = d;
		} else if (d < bd[1] && j - best[0] >= LOOP_GAP) {
			best[1] = j;
			bd[1] = d;
		}
	}
	for (k = 0; k < 2; k++) {
		size_t idx[2 * LOOP_SPAN + 1], n = 0, c;
		lm_align_result r;
		lm_scan *view = NULL;
		lm_pose g_i, z;
		double info[9], dl[9];
		int l;

		if (best[k] == (size_t)-1)
			continue;
		j = best[k];
		for (c = j >= LOOP_SPAN ? j - LOOP_SPAN : 0; c <= j + LOOP_SPAN && c + LOOP_GAP <= i; c++)
			idx[n++] = c;
		if (local_view(&view, m->map, idx, n, ti, lm_scan_max_range(m->ls->scan[i])) < 0)
			continue;
		if (lm_aligner_run(al, &r, view, m->ls->scan[i], &zero) == 0 &&
		    r.score >= LOOP_SCORE) {
			g_i = lm_pose_compose(ti, &r.pose);
			z = lm_pose_between(&m->traj[j].pose, &g_i);
			/* The information is over i's pose in its own predicted
			 * frame; the edge's parameters are in j's frame. */
			for (l = 0; l < 9; l++)
				dl[l] = r.information[l] / INFO_DISCOUNT;
			reframe_info(info, dl, -lm_angle_wrap(ti->theta - m->traj[j].pose.theta));
			if (lm_graph_add_edge(g, j, i, &z, info, 1) == 0)
				found++;
		}
		lm_scan_free(view);
	}
	return (int)found;
}

/* Loop closing: the steps and the loops found make a pose graph; its
 * optimum becomes the trajectory. Returns the loop edges kept. */
static size_t close_loops(mapper *m, lm_aligner *al, size_t *outliers)
{
	lm_graph_report rep = { 0 };
	size_t n = m->ls->n, i, loops = 0, round;

	*outliers = 0;
	for (round = 0; round < LOOP_ROUNDS; round++) {
		lm_graph *g;
		size_t found = 0;

		if (lm_graph_new(&g, n) < 0)
			cli_fail(LM_ENOMEM, _("cannot close loops"));
		for (i = 0; i < n; i++)
			lm_graph_set_pose(g, i, &m->traj[i].pose);
		for (i = 1; i < n; i++)
			if (lm_graph_add_edge(g, i - 1, i, &m->step[i], m->step_info[i], 0) < 0)
				cli_fail(LM_EINVAL, _("cannot close loops"));
		for (i = LOOP_GAP; i < n; i++)
			found += (size_t)find_loop(m, g, al, i);
		if (found == 0 || lm_graph_optimize(g, &rep, NULL) < 0) {
			lm_graph_free(g);
			break;
		}
		for (i = 0; i < n; i++) {
			lm_pose p = lm_graph_pose(g, i);

			m->traj[i].pose = p;
			lm_map_set_pose(m->map, i, &p);
		}
		loops = found - rep.outliers;
		*outliers = rep.outliers;
		lm_graph_free(g);
	}
	return loops;
}

int main(int argc, char **argv)
{
	settings st = { 0 };
	lm_align_options defaults = LM_ALIGN_OPTIONS_INIT, wide;
	logscans ls = { 0 };
	mapper m = { 0 };
	cli_progress prog;
	size_t i, rejected = 0, failed = 0, retried = 0, loops = 0, loop_outliers = 0;
	lm_pose last_motion = { 0.0, 0.0, 0.0 };
	double t0, el;
	int rc;

	cli_init("lasmap-map");
	st.odometry = 1;
	st.align = defaults;
	st.mode = MODE_AUTO;
	st.window = DEFAULT_WINDOW;
	st.min_score = DEFAULT_MIN_SCORE;
	st.max_dev_m = DEFAULT_MAX_DEV_M;
	st.max_dev_deg = DEFAULT_MAX_DEV_DEG;
	st.odo_sigma_m = DEFAULT_ODO_SIGMA_M;
	st.odo_sigma_deg = DEFAULT_ODO_SIGMA_DEG;
	st.max_range_m = 80.0;
	st.convention = LM_MAP_CONVENTION_STAGE;
	st.loops = 1;
	st.loop_radius_m = DEFAULT_LOOP_RADIUS_M;
	parse_args(&st, argc, argv);
	if (st.mode == MODE_AUTO)
		st.mode = MODE_CHAIN;
	read_log(&st, &ls);

	m.st = &st;
	m.ls = &ls;
	wide = st.align;
	wide.window_m = RETRY_WINDOW_M > st.align.window_m ? RETRY_WINDOW_M : st.align.window_m;
	m.traj = malloc(ls.n * sizeof(*m.traj));
	m.good = malloc(ls.n * sizeof(*m.good));
	m.step = calloc(ls.n, sizeof(*m.step));
	m.step_info = calloc(ls.n, sizeof(*m.step_info));
	if (!m.traj || !m.good || !m.step || !m.step_info || lm_map_new(&m.map) < 0)
		cli_fail(LM_ENOMEM, _("cannot start"));
	if ((rc = lm_aligner_new(&m.al, &st.align)) < 0 ||
	    (rc = lm_aligner_new(&m.wide, &wide)) < 0)
		cli_fail(rc, _("cannot start"));
	m.traj[0].t = lm_scan_timestamp(ls.scan[0]);
	m.traj[0].pose = (lm_pose){ 0.0, 0.0, 0.0 };
	if ((rc = lm_map_add(m.map, ls.scan[0], &m.traj[0].pose)) < 0)
		cli_fail(rc, _("cannot build the map"));
	m.good[m.ngood++] = 0;
	if (!st.quiet)
		cli_progress_start(&prog, _("aligning"), ls.n - 1);
	t0 = cli_now();
	for (i = 1; i < ls.n; i++) {
		static const lm_pose zero = { 0.0, 0.0, 0.0 };
		lm_pose est = st.odometry ? lm_pose_between(&ls.odom[i - 1], &ls.odom[i]) : zero;
		lm_pose motion;
		attempt a, b;
		int ok;

		try_align(&m, i, st.mode, &est, m.al, &a);
		if (!st.odometry && a.score < RETRY_SCORE) {
			/* No estimate: try the last motion, then a wider search. */
			try_align(&m, i, st.mode, &last_motion, m.al, &b);
			if (b.score > a.score)
				a = b;
			try_align(&m, i, st.mode, &est, m.wide, &b);
			if (b.score > a.score)
				a = b;
			retried++;
		}
		ok = acceptable(&m, &a, &est);
		if (!ok && st.mode == MODE_MAP) {
			/* The local map may be what is wrong: the previous scan alone. */
			try_align(&m, i, MODE_CHAIN, &est, m.al, &b);
			if (acceptable(&m, &b, &est)) {
				a = b;
				ok = 1;
			}
		}
		if (!ok && i >= 2) {
			try_skip(&m, i, &est, &b);
			if (acceptable(&m, &b, &est)) {
				a = b;
				ok = 1;
			}
		}
		if (a.rc < 0)
			failed++;
		else if (!ok)
			rejected++;
		if (!ok) {
			double info_c[9];

			motion = st.odometry ? est : last_motion;
			fallback_info(&m, info_c);
			reframe_info(m.step_info[i], info_c, -motion.theta);
		} else {
			double info_c[9];

			motion = fuse_odometry(&m, &a, &est, info_c);
			/* Over the motion's parameters: δcorrection = D(-est.θ) δmotion. */
			reframe_info(m.step_info[i], info_c, -est.theta);
		}
		{
			/* A floor, so that no direction is left without any. */
			m.step_info[i][0] += 1e-2;
			m.step_info[i][4] += 1e-2;
			m.step_info[i][8] += 1e-2;
		}
		m.step[i] = motion;
		if (ok)
			last_motion = motion;
		m.traj[i].t = lm_scan_timestamp(ls.scan[i]);
		m.traj[i].pose = lm_pose_compose(&m.traj[i - 1].pose, &motion);
		if ((rc = lm_map_add(m.map, ls.scan[i], &m.traj[i].pose)) < 0)
			cli_fail(rc, _("cannot build the map"));
		if (ok)
			m.good[m.ngood++] = i;
		if (!st.quiet)
			cli_progress_update(&prog, i);
	}
	if (!st.quiet)
		cli_progress_end(&prog);
	if (st.loops) {
		lm_align_options lo = st.align;
		lm_aligner *loop_al;

		lo.window_m = LOOP_WINDOW_M;
		lo.window_deg = LOOP_WINDOW_DEG;
		if ((rc = lm_aligner_new(&loop_al, &lo)) < 0)
			cli_fail(rc, _("cannot close loops"));
		loops = close_loops(&m, loop_al, &loop_outliers);
		lm_aligner_free(loop_al);
	}
	el = cli_now() - t0;
	if ((rc = lm_trajectory_save(m.traj, ls.n, st.trajectory)) < 0)
		cli_fail(rc, _("cannot write the trajectory"));
	export_map(&st, m.map);
	if (!st.quiet)
		fprintf(stderr,
			_("%s: %zu scans, %zu aligned, %zu rejected (%s used), %zu failed, "
			  "%zu searched again, %zu loop closures (%zu discarded); %.2f ms per scan\n"),
			cli_program(), ls.n, ls.n - 1 - rejected - failed, rejected,
			st.odometry ? _("odometry") : _("previous motion"), failed, retried,
			loops, loop_outliers, ls.n > 1 ? 1000.0 * el / (double)(ls.n - 1) : 0.0);
	for (i = 0; i < ls.n; i++)
		lm_scan_free(ls.scan[i]);
	free(ls.scan);
	free(ls.odom);
	free(m.traj);
	free(m.good);
	free(m.step);
	free(m.step_info);
	lm_map_free(m.map);
	lm_aligner_free(m.al);
	lm_aligner_free(m.wide);
	return CLI_EXIT_OK;
}
