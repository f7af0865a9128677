/* lasmap-map: build a map from a CARMEN log with liblasmap's incremental
 * mapper: the options, reading the log, feeding the mapper, the export. */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <lasmap.h>

#include "cli.h"
#include "read-ahead.h"

enum laser { LASER_AUTO, LASER_FRONT, LASER_REAR, LASER_ROBOT };

typedef struct settings {
	const char *log, *trajectory, *pgm, *eps, *yaml, *save_map, *poses;
	lm_trajectory_at_options at;
	lm_map_convention convention;
	double resolution_m;
	lm_mapper_options mo;
	enum laser laser;
	double max_range_m;
	int quiet;
} settings;

/* The scans of the log with their odometry and times. */
typedef struct logscans {
	lm_scan **scan;
	lm_pose *odom;
	size_t n, cap;
} logscans;


static void usage(void)
{
	static const lm_mapper_options d = LM_MAPPER_OPTIONS_INIT;

	printf(_("Usage: %s [OPTION]... LOG -o TRAJECTORY\n"
		 "  or:  %s [OPTION]... LOG --poses TRAJ --map|--eps|--save-map|-o OUT\n"),
	       cli_program(), cli_program());
	printf(_("Build a map from the laser scans of a CARMEN log (FLASER, RLASER or\n"
		 "ROBOTLASER1 lines; gzip accepted): align each scan to the previous one\n"
		 "or to the map built so far, compose the poses, and write one line\n"
		 "\"timestamp x y theta\" per scan to TRAJECTORY (seconds, metres,\n"
		 "radians), and the map if asked.\n\n"));
	printf(_("  -o, --output TRAJECTORY       where to write the poses (required unless\n"
		 "                                --poses is given)\n"));
	printf(_("      --poses TRAJ              do not align: draw the map with the poses\n"
		 "                                of TRAJ (\"timestamp x y theta\" per line,\n"
		 "                                as -o writes or a ground truth's gt.txt),\n"
		 "                                matched to the scans by timestamp\n"));
	printf(_("      --max-gap S               with --poses, a scan between two poses at\n"
		 "                                most S seconds apart gets their\n"
		 "                                interpolation; one in a wider gap or\n"
		 "                                outside TRAJ is left out (default %g)\n"),
	       ((lm_trajectory_at_options)LM_TRAJECTORY_AT_OPTIONS_INIT).max_gap_s);
	printf(_("      --estimate odometry|zero  start each alignment from the log's\n"
		 "                                odometry, or without it (as the GUI's\n"
		 "                                empty dialog) from the scans' last motion\n"
		 "                                and from no motion (default: odometry)\n"));
	printf(_("      --method histogram|refined\n"
		 "                                alignment method (default: refined)\n"));
	printf(_("      --mode chain|map          align to the previous scan, or to a\n"
		 "                                view of the last scans' map (default:\n"
		 "                                chain, the more accurate with loop closing)\n"));
	printf(_("      --window N                scans in the map mode's local map\n"
		 "                                (default %d)\n"), (int)d.window);
	printf(_("      --min-score S             reject alignments scoring below S (0..1,\n"
		 "                                default %g)\n"), d.min_score);
	printf(_("      --max-deviation M DEG     with odometry, reject alignments that move\n"
		 "                                more than M metres or DEG degrees away\n"
		 "                                from it (default %g %g)\n"),
	       d.max_deviation_m, d.max_deviation_deg);
	printf(_("      --odometry-sigma M DEG    the odometry's noise per step, which\n"
		 "                                decides along what the scans do not pin\n"
		 "                                down, e.g. a corridor's length (default\n"
		 "                                %g %g)\n"), d.odometry_sigma_m, d.odometry_sigma_deg);
	printf(_("      --loop-closure on|off     find places seen before and optimize the\n"
		 "                                whole trajectory to agree (default: on)\n"));
	printf(_("      --loop-radius M           how far apart the trajectory may put two\n"
		 "                                views of one place (default %g)\n"),
	       d.loop_radius_m);
	printf(_("      --align-threads N         threads each alignment of the chain may\n"
		 "                                use (1 to %d; the trajectory is the same\n"
		 "                                whatever N; default: 2 when there are two\n"
		 "                                processors or more, else 1, and 1 for the\n"
		 "                                steps from the odometry, aligned as the\n"
		 "                                log is read)\n"), LM_ALIGN_MAX_THREADS);
	printf(_("      --laser auto|front|rear|robotlaser\n"
		 "                                which laser lines to use (default: auto,\n"
		 "                                the first laser kind in the log)\n"));
	printf(_("      --max-range M             FLASER/RLASER readings at or beyond M\n"
		 "                                are out of range (default 80)\n"));
	printf(_("      --map OUT.pgm             export the map as a binary PGM (P5; a\n"
		 "                                name ending in .png is refused)\n"));
	printf(_("      --map-format stage|ros    the original's Stage 1.3 convention\n"
		 "                                (black free, white obstacles) or ROS\n"
		 "                                map_server's with a YAML file\n"
		 "                                (default: stage)\n"));
	printf(_("      --resolution M            metres per pixel (default: 0.01 for\n"
		 "                                stage, 0.05 for ros)\n"));
	printf(_("      --yaml OUT.yaml           the ROS YAML file (default: the PGM's\n"
		 "                                name with .yaml)\n"));
	printf(_("      --eps OUT.eps             write the EPS drawing of the map (with or\n"
		 "                                without --map)\n"));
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
	       O_LOOPS, O_LOOP_RADIUS, O_ALIGN_THREADS,
	       O_LASER, O_MAX_RANGE, O_MAP, O_FORMAT, O_RES, O_YAML, O_EPS, O_SAVE,
	       O_POSES, O_MAX_GAP };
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
		{ "align-threads", required_argument, NULL, O_ALIGN_THREADS },
		{ "laser", required_argument, NULL, O_LASER },
		{ "max-range", required_argument, NULL, O_MAX_RANGE },
		{ "map", required_argument, NULL, O_MAP },
		{ "map-format", required_argument, NULL, O_FORMAT },
		{ "resolution", required_argument, NULL, O_RES },
		{ "yaml", required_argument, NULL, O_YAML },
		{ "eps", required_argument, NULL, O_EPS },
		{ "save-map", required_argument, NULL, O_SAVE },
		{ "poses", required_argument, NULL, O_POSES },
		{ "max-gap", required_argument, NULL, O_MAX_GAP },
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
			if (!strcmp(optarg, "odometry")) st->mo.use_odometry = 1;
			else if (!strcmp(optarg, "zero")) st->mo.use_odometry = 0;
			else cli_usage_error(_("--estimate must be 'odometry' or 'zero'"));
			break;
		case O_METHOD:
			if (!strcmp(optarg, "histogram")) st->mo.align.method = LM_ALIGN_HISTOGRAM;
			else if (!strcmp(optarg, "refined")) st->mo.align.method = LM_ALIGN_REFINED;
			else cli_usage_error(_("--method must be 'histogram' or 'refined'"));
			break;
		case O_MODE:
			if (!strcmp(optarg, "chain")) st->mo.mode = LM_MAPPER_CHAIN;
			else if (!strcmp(optarg, "map")) st->mo.mode = LM_MAPPER_MAP;
			else cli_usage_error(_("--mode must be 'chain' or 'map'"));
			break;
		case O_WINDOW:
			if (cli_parse_long(optarg, 1, 10000, &v) < 0)
				cli_usage_error(_("--window must be a whole number from 1 to 10000"));
			st->mo.window = (unsigned int)v;
			break;
		case O_MIN_SCORE:
			st->mo.min_score = parse_num("--min-score", optarg);
			if (st->mo.min_score < 0.0 || st->mo.min_score > 1.0)
				cli_usage_error(_("--min-score must be between 0 and 1"));
			break;
		case O_MAX_DEV:
			if (optind >= argc)
				cli_usage_error(_("--max-deviation needs M and DEG"));
			st->mo.max_deviation_m = parse_num("--max-deviation M", optarg);
			st->mo.max_deviation_deg = parse_num("--max-deviation DEG", argv[optind++]);
			if (!(st->mo.max_deviation_m > 0.0) || !(st->mo.max_deviation_deg > 0.0))
				cli_usage_error(_("--max-deviation needs positive values"));
			break;
		case O_ODO_SIGMA:
			if (optind >= argc)
				cli_usage_error(_("--odometry-sigma needs M and DEG"));
			st->mo.odometry_sigma_m = parse_num("--odometry-sigma M", optarg);
			st->mo.odometry_sigma_deg = parse_num("--odometry-sigma DEG", argv[optind++]);
			if (!(st->mo.odometry_sigma_m > 0.0) || !(st->mo.odometry_sigma_deg > 0.0))
				cli_usage_error(_("--odometry-sigma needs positive values"));
			break;
		case O_LOOPS:
			if (!strcmp(optarg, "on")) st->mo.loop_closure = 1;
			else if (!strcmp(optarg, "off")) st->mo.loop_closure = 0;
			else cli_usage_error(_("--loop-closure must be 'on' or 'off'"));
			break;
		case O_LOOP_RADIUS:
			st->mo.loop_radius_m = parse_num("--loop-radius", optarg);
			if (!(st->mo.loop_radius_m > 0.0))
				cli_usage_error(_("--loop-radius must be positive"));
			break;
		case O_ALIGN_THREADS:
			if (cli_parse_long(optarg, 1, LM_ALIGN_MAX_THREADS, &v) < 0)
				cli_usage_error(_("--align-threads must be a whole number from 1 to %d"),
						LM_ALIGN_MAX_THREADS);
			st->mo.align.threads = (unsigned int)v;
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
		case O_MAP: cli_check_pgm_name("--map", optarg); st->pgm = optarg; break;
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
		case O_POSES: st->poses = optarg; break;
		case O_MAX_GAP:
			st->at.max_gap_s = parse_num("--max-gap", optarg);
			if (st->at.max_gap_s < 0.0)
				cli_usage_error(_("--max-gap must not be negative"));
			break;
		case 'q': st->quiet = 1; break;
		case 'h': usage(); exit(CLI_EXIT_OK);
		case 'V':
			printf("lasmap-map (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			exit(CLI_EXIT_OK);
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 1)
		cli_usage_error(_("expected one log file"));
	st->log = argv[optind];
	if (!st->trajectory && !st->poses)
		cli_usage_error(_("-o TRAJECTORY is required"));
	if (st->poses && !st->trajectory && !st->pgm && !st->eps && !st->save_map)
		cli_usage_error(_("--poses needs an output: -o, --map, --eps or --save-map"));
	if (st->yaml && st->convention != LM_MAP_CONVENTION_ROS)
		cli_usage_error(_("--yaml goes with --map-format ros"));
	/* As lasmap-export: the EPS drawing alone is fine, a YAML is not. */
	if (st->yaml && !st->pgm)
		cli_usage_error(_("--yaml describes a raster: give --map too"));
}

/* The laser kind --laser names; 0 for auto (the log's first). */
static lm_carmen_kind named_kind(const settings *st)
{
	switch (st->laser) {
	case LASER_FRONT: return LM_CARMEN_FLASER;
	case LASER_REAR: return LM_CARMEN_RLASER;
	case LASER_ROBOT: return LM_CARMEN_ROBOTLASER1;
	default: return 0;
	}
}

static int wanted(const settings *st, lm_carmen_kind k, lm_carmen_kind *chosen)
{
	lm_carmen_kind named = named_kind(st);

	if (k == LM_CARMEN_ODOM)
		return 0;
	if (named)
		return k == named;
	if (!*chosen)
		*chosen = k;
	return k == *chosen;
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return (x > y) - (x < y);
}

/* Some lasers write "no echo" as a reading (an LMS in centimetre mode:
 * 51.15 m, below --max-range): the value that is the largest reading of
 * most scans, a ceiling no surface makes. Those rays are out of range.
 * mx: each scan's largest valid reading (-1 for none), sorted here.
 * Returns the ceiling, or 0 when there is none. */
static double no_echo_ceiling(double *mx, size_t n)
{
	double ceil_m = 0.0;
	size_t i, run = 0, best = 0;

	qsort(mx, n, sizeof(*mx), cmp_double);
	for (i = 0; i < n; i++) {
		run = i > 0 && mx[i] == mx[i - 1] ? run + 1 : 1;
		if (run > best) {
			best = run;
			ceil_m = mx[i];
		}
	}
	if (n < 10 || 2 * best <= n || !(ceil_m > 0.0))
		return 0.0;
	return ceil_m;
}

static double largest_reading(const lm_scan *s)
{
	double mx = -1.0;
	size_t j;

	for (j = 0; j < lm_scan_size(s); j++)
		if (lm_scan_status(s, j) == LM_RAY_VALID && lm_scan_range(s, j) > mx)
			mx = lm_scan_range(s, j);
	return mx;
}

static int regular_file(const char *path)
{
	struct stat sb;

	return stat(path, &sb) == 0 && S_ISREG(sb.st_mode);
}

static void mark_no_echo(logscans *ls)
{
	double *mx = malloc(ls->n * sizeof(*mx)), ceil_m;
	size_t i;

	if (!mx)
		return;
	for (i = 0; i < ls->n; i++)
		mx[i] = largest_reading(ls->scan[i]);
	ceil_m = no_echo_ceiling(mx, ls->n);
	free(mx);
	if (ceil_m > 0.0)
		for (i = 0; i < ls->n; i++)
			cut_at_ceiling(ls->scan[i], ceil_m);
}

static void open_log(const settings *st, lm_carmen_reader **r)
{
	lm_carmen_options co = LM_CARMEN_OPTIONS_INIT;
	int rc;

	co.max_range_m = st->max_range_m;
	if ((rc = lm_carmen_open(r, st->log, &co)) < 0)
		cli_fail(rc, _("cannot read the log"));
}

/* A log in a regular file is read twice rather than held: first the
 * count and the no-echo ceiling, then each scan straight into the
 * mapper. Holding a copy of every scan costs more than the second
 * parse (a fresh page of memory every 4 KiB, and a page fault is dear
 * on a virtual machine). Returns the ceiling (0 for none); n: the scans. */
static double survey_log(const settings *st, size_t *n)
{
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_carmen_kind chosen = 0;
	double *mx = NULL, ceil_m, largest;
	size_t cap = 0;
	int rc;

	*n = 0;
	open_log(st, &r);
	while ((rc = lm_carmen_survey(r, &rec, &largest)) > 0) {
		if (!wanted(st, rec.kind, &chosen))
			continue;
		if (*n == cap) {
			cap = cap ? 2 * cap : 1024;
			if (!(mx = realloc(mx, cap * sizeof(*mx))))
				cli_fail(LM_ENOMEM, _("cannot read the log"));
		}
		mx[(*n)++] = largest;
	}
	if (rc < 0)
		cli_fail(rc, _("cannot read the log"));
	lm_carmen_close(r);
	if (*n == 0)
		cli_fail(LM_EEMPTY, _("%s: no laser scans of the chosen kind"), st->log);
	ceil_m = no_echo_ceiling(mx, *n);
	free(mx);
	return ceil_m;
}

/* One part of a surveyed log: each laser kind's scans' largest
 * readings (by kind), and the first laser kind it holds. */
typedef struct survey_part {
	const settings *st;
	unsigned part;
	lm_carmen_kind first;
	double *mx[LM_CARMEN_ROBOTLASER1 + 1];
	size_t n[LM_CARMEN_ROBOTLASER1 + 1], cap[LM_CARMEN_ROBOTLASER1 + 1];
	int rc;
} survey_part;

#define SURVEY_PARTS 2

static void *survey_part_run(void *arg)
{
	survey_part *sp = arg;
	lm_carmen_options co = LM_CARMEN_OPTIONS_INIT;
	lm_carmen_reader *r;
	lm_carmen_record rec;
	double largest;
	int rc;

	co.max_range_m = sp->st->max_range_m;
	if ((rc = lm_carmen_open_part(&r, sp->st->log, &co, sp->part, SURVEY_PARTS)) < 0) {
		sp->rc = rc;
		return NULL;
	}
	while ((rc = lm_carmen_survey(r, &rec, &largest)) > 0) {
		int k = (int)rec.kind;

		if (rec.kind == LM_CARMEN_ODOM)
			continue;
		if (!sp->first)
			sp->first = rec.kind;
		if (sp->n[k] == sp->cap[k]) {
			double *mx;

			sp->cap[k] = sp->cap[k] ? 2 * sp->cap[k] : 1024;
			if (!(mx = realloc(sp->mx[k], sp->cap[k] * sizeof(*mx)))) {
				rc = LM_ENOMEM;
				break;
			}
			sp->mx[k] = mx;
		}
		sp->mx[k][sp->n[k]++] = largest;
	}
	lm_carmen_close(r);
	sp->rc = rc;
	return NULL;
}

/* survey_log() on two threads, each over half the file: 1 with the
 * ceiling in *ceil_m and *n, or 0 when the halves cannot say (a gzip
 * log, any failure: the serial survey then says why, with its line). */
static int survey_halves(const settings *st, size_t *n, double *ceil_m)
{
	survey_part sp[SURVEY_PARTS];
	pthread_t th;
	lm_carmen_kind kind;
	double *mx;
	size_t i, at = 0;
	int k, started, ok = 1;

	memset(sp, 0, sizeof(sp));
	for (i = 0; i < SURVEY_PARTS; i++) {
		sp[i].st = st;
		sp[i].part = (unsigned)i;
	}
	started = start_quiet_thread(&th, survey_part_run, &sp[1]) == 0;
	survey_part_run(&sp[0]);
	if (started)
		pthread_join(th, NULL);
	else
		survey_part_run(&sp[1]);
	kind = named_kind(st);
	for (i = 0; i < SURVEY_PARTS && !kind; i++)
		kind = sp[i].first;
	*n = 0;
	for (i = 0; i < SURVEY_PARTS; i++) {
		ok = ok && sp[i].rc == 0;
		*n += kind ? sp[i].n[kind] : 0;
	}
	if (ok && *n > 0 && (mx = malloc(*n * sizeof(*mx)))) {
		/* The ceiling is a property of the sorted readings: the
		 * halves' order does not matter. A half without scans of
		 * the kind has no array (NULL). */
		for (i = 0; i < SURVEY_PARTS; i++) {
			if (sp[i].n[kind] == 0)
				continue;
			memcpy(mx + at, sp[i].mx[kind], sp[i].n[kind] * sizeof(*mx));
			at += sp[i].n[kind];
		}
		*ceil_m = no_echo_ceiling(mx, *n);
		free(mx);
	} else {
		ok = 0;
	}
	for (i = 0; i < SURVEY_PARTS; i++)
		for (k = 0; k <= LM_CARMEN_ROBOTLASER1; k++)
			free(sp[i].mx[k]);
	lm_error_clear();
	return ok;
}

/* wanted() for the reader thread, with the kind it chose. */
typedef struct want_state {
	const settings *st;
	lm_carmen_kind chosen;
} want_state;

static int want_ahead(lm_carmen_kind kind, void *payload)
{
	want_state *w = payload;

	return wanted(w->st, kind, &w->chosen);
}

static int help_mapper(void *m)
{
	return lm_mapper_help(m);
}

/* The second reading: each wanted scan into the mapper; n as surveyed.
 * The parse, the ceiling's cut and each scan's view for its alignment
 * run on a thread of its own ahead of the mapper, whose thread is the
 * critical path. */
static void map_log(const settings *st, lm_mapper *m, size_t n, double ceil_m)
{
	lm_carmen_reader *r;
	lm_mapper_ahead *ahead;
	read_ahead *ra;
	want_state ws = { st, 0 };
	lm_scan *scan;
	lm_pose odom;
	lm_mapper_view *view;
	size_t got = 0;
	int rc;

	open_log(st, &r);
	/* One more than surveyed, to see a log that grew. */
	/* The chain's steps are aligned there too (the mapper's options):
	 * the mapper's thread takes their answers. */
	if ((rc = lm_mapper_ahead_new(&ahead, &st->mo)) < 0 ||
	    (rc = read_ahead_start(&ra, r, want_ahead, &ws, ceil_m, n + 1, 1, ahead)) < 0)
		cli_fail(rc, _("cannot read the log"));
	/* While the reader is behind, the loop searches queued. */
	read_ahead_idle(ra, help_mapper, m);
	while ((rc = read_ahead_next(ra, &scan, &odom, &view)) > 0) {
		if (++got > n) {
			lm_scan_free(scan);
			lm_mapper_view_free(view);
			break;
		}
		/* Its view was made on the reader thread too. */
		rc = lm_mapper_add_with_view(m, scan, &odom, view);
		lm_scan_free(scan);
		if (rc < 0)
			cli_fail(rc, _("cannot build the map"));
	}
	if (rc < 0)
		cli_fail(rc, _("cannot read the log"));
	read_ahead_free(ra);
	if (got != n)
		cli_fail(LM_EINVAL, _("%s: the log changed while it was read"), st->log);
}

static void read_log(const settings *st, logscans *ls)
{
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_carmen_kind chosen = 0;
	int rc;

	open_log(st, &r);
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
	mark_no_echo(ls);
}

/* The export the options ask for; *yaml is the YAML name to free. */
static void export_options(const settings *st, lm_export_options *eo, char **yaml)
{
	*yaml = NULL;
	eo->convention = st->convention;
	eo->resolution_m = st->resolution_m;
	eo->pgm_path = st->pgm;
	eo->eps_path = st->eps;
	if (st->convention == LM_MAP_CONVENTION_ROS && st->pgm) {
		if (st->yaml) {
			eo->yaml_path = st->yaml;
		} else {
			size_t len = strlen(st->pgm);
			const char *dot = strrchr(st->pgm, '.');
			size_t base = dot && !strchr(dot, '/') ? (size_t)(dot - st->pgm) : len;

			*yaml = malloc(base + 6);
			if (!*yaml)
				cli_fail(LM_ENOMEM, _("cannot export the map"));
			memcpy(*yaml, st->pgm, base);
			memcpy(*yaml + base, ".yaml", 6);
			eo->yaml_path = *yaml;
		}
	}
}

/* Every output can be made (and Ghostscript loads) before the work. */
static void check_outputs(const settings *st)
{
	int rc;

	if (st->trajectory && (rc = lm_output_check(st->trajectory)) < 0)
		cli_fail(rc, _("cannot write the trajectory"));
	if (st->save_map && (rc = lm_output_check(st->save_map)) < 0)
		cli_fail(rc, _("cannot save the map"));
	if (st->pgm || st->eps) {
		lm_export_options eo = LM_EXPORT_OPTIONS_INIT;
		char *yaml;

		export_options(st, &eo, &yaml);
		rc = lm_export_check(&eo);
		free(yaml);
		if (rc < 0)
			cli_fail(rc, _("cannot export the map"));
	}
}

static void export_map(const settings *st, const lm_map *map)
{
	lm_export_options eo = LM_EXPORT_OPTIONS_INIT;
	lm_export_info info;
	char *yaml;
	int rc;

	if (st->save_map && (rc = lm_map_save(map, st->save_map)) < 0)
		cli_fail(rc, _("cannot save the map"));
	if (!st->pgm && !st->eps)
		return;
	export_options(st, &eo, &yaml);
	if ((rc = lm_map_export(&info, map, &eo)) < 0)
		cli_fail(rc, _("cannot export the map"));
	if (!st->quiet)
		fprintf(stderr, _("%s: map %s: %d x %d pixels at %g m%s%s\n"), cli_program(),
			st->pgm ? st->pgm : st->eps, info.width_px, info.height_px, info.resolution_m,
			eo.yaml_path ? _(", YAML ") : "", eo.yaml_path ? eo.yaml_path : "");
	free(yaml);
}

/* --poses: the scans with no pose in TRAJ, named (the first few) so
 * that a wrong file or a clock offset shows at once. */
static void warn_missing(const settings *st, const logscans *ls, const char *missing,
			 size_t nmissing)
{
	char list[256];
	size_t i, shown = 0, len = 0;

	list[0] = '\0';
	for (i = 0; i < ls->n && shown < 5; i++)
		if (missing[i]) {
			int w = cli_snprintf_c(list + len, sizeof(list) - len, "%s%zu (%.6f s)",
					       shown ? ", " : "", i + 1,
					       lm_scan_timestamp(ls->scan[i]));

			if (w < 0 || (size_t)w >= sizeof(list) - len)
				break;
			len += (size_t)w;
			shown++;
		}
	cli_warn(_("%zu of %zu scans have no pose in %s within --max-gap %g s and are "
		   "left out: %s%s"), nmissing, ls->n, st->poses, st->at.max_gap_s, list,
		 nmissing > shown ? ", ..." : "");
}

/* --poses: every scan drawn at its pose in TRAJ, none aligned. */
static void draw_with_poses(const settings *st, const logscans *ls)
{
	lm_stamped_pose *gt, *used;
	size_t ngt, i, nused = 0, ninterp = 0;
	char *missing;
	lm_output_batch *outputs;
	lm_map *map;
	int rc;

	if ((rc = lm_trajectory_load(&gt, &ngt, st->poses)) < 0)
		cli_fail(rc, _("cannot read the poses"));
	if ((rc = lm_trajectory_check(gt, ngt)) < 0)
		cli_fail(rc, _("%s: cannot use these poses"), st->poses);
	used = malloc(ls->n * sizeof(*used));
	missing = calloc(ls->n, 1);
	if (!used || !missing || (rc = lm_map_new(&map)) < 0)
		cli_fail(LM_ENOMEM, _("cannot start"));
	for (i = 0; i < ls->n; i++) {
		double t = lm_scan_timestamp(ls->scan[i]);
		lm_trajectory_at_kind kind;
		lm_pose p;

		rc = lm_trajectory_pose_at(&p, &kind, gt, ngt, t, &st->at);
		if (rc == LM_ENOTFOUND) {
			missing[i] = 1;
			continue;
		}
		if (rc < 0 || (rc = lm_map_add(map, ls->scan[i], &p)) < 0)
			cli_fail(rc, _("cannot build the map"));
		ninterp += kind == LM_TRAJECTORY_AT_INTERPOLATED;
		used[nused].t = t;
		used[nused].pose = p;
		nused++;
	}
	if (nused == 0) {
		lm_error_clear();
		cli_fail(LM_ENOTFOUND,
			 _("no scan of %s has a pose in %s: the scans run from %.6f to %.6f s, "
			   "the poses from %.6f to %.6f s"), st->log, st->poses,
			 lm_scan_timestamp(ls->scan[0]), lm_scan_timestamp(ls->scan[ls->n - 1]),
			 gt[0].t, gt[ngt - 1].t);
	}
	if (nused < ls->n)
		warn_missing(st, ls, missing, ls->n - nused);
	if ((rc = lm_output_batch_new(&outputs)) < 0)
		cli_fail(rc, _("cannot write the outputs"));
	if (st->trajectory && (rc = lm_trajectory_save(used, nused, st->trajectory)) < 0)
		cli_fail(rc, _("cannot write the trajectory"));
	export_map(st, map);
	if ((rc = lm_output_batch_commit(outputs)) < 0)
		cli_fail(rc, _("cannot write the outputs"));
	lm_output_batch_free(outputs);
	if (!st->quiet)
		fprintf(stderr, _("%s: %zu scans, %zu at their pose in %s (%zu interpolated), "
				  "%zu left out (no pose)\n"), cli_program(), ls->n, nused,
			st->poses, ninterp, ls->n - nused);
	lm_map_free(map);
	free(missing);
	free(used);
	free(gt);
}

static void on_progress(lm_mapper_stage stage, const lm_mapper_stats *stats,
			void *payload)
{
	if (stage == LM_MAPPER_STAGE_STEP && stats->scans > 1)
		cli_progress_update(payload, stats->scans - 1);
}

int main(int argc, char **argv)
{
	settings st = { 0 };
	lm_mapper_options mo = LM_MAPPER_OPTIONS_INIT;
	lm_trajectory_at_options at = LM_TRAJECTORY_AT_OPTIONS_INIT;
	logscans ls = { 0 };
	lm_mapper *m;
	lm_mapper_stats ms;
	lm_stamped_pose *traj;
	cli_progress prog;
	size_t i, n;
	double ceil_m = 0.0;
	int held;
	lm_output_batch *outputs;
	double t0, el;
	int rc;

	cli_init("lasmap-map");
	/* The mapper's BLAS work is small and on threads of its own; the
	 * pool OpenBLAS starts with the library would spin on a core the
	 * loop closing needs (0.1 s of CPU a run). */
	lm_pca_blas_threads(1);
#if defined(__GLIBC__) && defined(M_MMAP_THRESHOLD)
	/* The loop searches' views and the graph solves allocate and free
	 * blocks of a few megabytes all run long; glibc's default maps each
	 * afresh and hands the heap's top back, every page faulted in again
	 * (half the sim run's page faults, a quarter of its system time).
	 * Kept in the heap instead: the peak memory grows by some 5 %. */
	mallopt(M_MMAP_THRESHOLD, 16 << 20);
	mallopt(M_TRIM_THRESHOLD, 64 << 20);
#endif
	st.mo = mo;
	st.at = at;
	st.max_range_m = 80.0;
	st.convention = LM_MAP_CONVENTION_STAGE;
	parse_args(&st, argc, argv);
	check_outputs(&st);
	/* A pipe or a device cannot be read twice. */
	held = st.poses || !regular_file(st.log);
	if (held) {
		read_log(&st, &ls);
		n = ls.n;
	} else if (!survey_halves(&st, &n, &ceil_m)) {
		ceil_m = survey_log(&st, &n);
	}
	if (st.poses) {
		draw_with_poses(&st, &ls);
		for (i = 0; i < ls.n; i++)
			lm_scan_free(ls.scan[i]);
		free(ls.scan);
		free(ls.odom);
		return CLI_EXIT_OK;
	}
	mo = st.mo;
	if (!st.quiet) {
		mo.progress = on_progress;
		mo.payload = &prog;
	}
	traj = malloc(n * sizeof(*traj));
	if (!traj)
		cli_fail(LM_ENOMEM, _("cannot start"));
	if ((rc = lm_mapper_new(&m, &mo)) < 0)
		cli_fail(rc, _("cannot start"));
	if (!st.quiet)
		cli_progress_start(&prog, _("aligning"), n - 1);
	t0 = cli_now();
	if (held) {
		for (i = 0; i < n; i++)
			if ((rc = lm_mapper_add(m, ls.scan[i], &ls.odom[i])) < 0)
				cli_fail(rc, _("cannot build the map"));
	} else {
		map_log(&st, m, n, ceil_m);
	}
	if (!st.quiet)
		cli_progress_end(&prog);
	if ((rc = lm_mapper_finish(m)) < 0)
		cli_fail(rc, _("cannot close loops"));
	el = cli_now() - t0;
	lm_mapper_get_stats(&ms, m);
	/* All the outputs or none: held until every one is written. */
	if ((rc = lm_output_batch_new(&outputs)) < 0)
		cli_fail(rc, _("cannot write the trajectory"));
	if ((rc = lm_mapper_trajectory(traj, n, m)) < 0 ||
	    (rc = lm_trajectory_save(traj, n, st.trajectory)) < 0)
		cli_fail(rc, _("cannot write the trajectory"));
	export_map(&st, lm_mapper_map(m));
	if ((rc = lm_output_batch_commit(outputs)) < 0)
		cli_fail(rc, _("cannot write the outputs"));
	lm_output_batch_free(outputs);
	if (!st.quiet)
		fprintf(stderr,
			_("%s: %zu scans, %zu aligned, %zu rejected (%s used), %zu failed, "
			  "%zu searched again, %zu loop closures (%zu discarded); %.2f ms per scan\n"),
			cli_program(), n, ms.aligned, ms.rejected,
			mo.use_odometry ? _("odometry")
			: mo.align.method == LM_ALIGN_REFINED ? _("a least-squares guess")
							      : _("previous motion"),
			ms.failed, ms.retried,
			ms.loops, ms.loop_outliers,
			n > 1 ? 1000.0 * el / (double)(n - 1) : 0.0);
	for (i = 0; i < ls.n; i++)
		lm_scan_free(ls.scan[i]);
	free(ls.scan);
	free(ls.odom);
	free(traj);
	lm_mapper_free(m);
	return CLI_EXIT_OK;
}
