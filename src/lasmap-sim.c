/* lasmap-sim: simulated SICK LMS scans in a world map: a dense grid of
 * them for PCA, one scan, a simulated drive's log, and scan-set
 * conversion. */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"
#include "sim.h"

static void usage(void)
{
	printf(_("Usage: %s grid WORLD -o SET [OPTION]...\n"
		 "       %s scan WORLD --pose X Y THETA_DEG [OPTION]...\n"
		 "       %s drive WORLD -o LOG [--relations FILE] [--truth FILE]\n"
		 "             [OPTION]...\n"
		 "       %s convert IN OUT [--format binary|text]\n"),
	       cli_program(), cli_program(), cli_program(), cli_program());
	printf(_("Simulate a SICK LMS in WORLD (a map_server YAML file or a PGM image).\n\n"
		 "  grid     place the scanner at every point of a square grid that lies on\n"
		 "           a free cell at least MARGIN from any obstacle, turn it through\n"
		 "           360 degrees, and write every scan with its pose to SET\n"
		 "  scan     print one scan, in the polar scan format\n"
		 "  drive    drive a simulated robot through the free space, visiting it\n"
		 "           all and coming back to places, and write its CARMEN log\n"
		 "           (ODOM and FLASER lines, odometry biased and noisy), the\n"
		 "           ground-truth relations and the true trajectory\n"
		 "  convert  copy a scan set into the other format (text <-> binary)\n\n"));
	printf(_("  -o, --output FILE          grid: the scan set; scan: the scan file\n"
		 "                             (default: standard output)\n"
		 "      --format binary|text   scan set format (default: text when the name\n"
		 "                             ends in .txt or .txt.gz, else binary; for\n"
		 "                             convert, the other one)\n"
		 "      --step M               grid spacing (default 0.5 m)\n"
		 "      --angle-step DEG       heading step, dividing 360 (default 1)\n"
		 "      --margin M             least distance to an obstacle (default 0.3 m)\n"
		 "      --fill-gaps on|off     grid: add positions where the grid leaves a\n"
		 "                             free place MARGIN clear farther than a step\n"
		 "                             from every position (doorways; default on)\n"
		 "      --progress             grid, convert: a progress bar even when standard\n"
		 "                             error is not a terminal\n"
		 "      --pose X Y THETA_DEG   scan: the scanner's pose (m, m, degrees; or\n"
		 "                             X,Y,THETA_DEG as one word)\n"
		 "      --steps N              drive: scans to take (default 500), 0.5 m or\n"
		 "                             30 degrees apart at most, 0.2 s apart\n"
		 "      --relations FILE       drive: the relations 1, 2, 5, 10 and 20 steps\n"
		 "                             apart (Kümmerle et al. 2009 format)\n"
		 "      --truth FILE           drive: the true trajectory\n"
		 "      --odometry-error SCALE DRIFT_DEG SIGMA_M SIGMA_DEG\n"
		 "                             drive: per step, the odometry's length\n"
		 "                             scale, heading drift and noise (default\n"
		 "                             1.02 0.5 0.03 1.5)\n"
		 "      --beams N              181 or 361 over 180 degrees; 101, 201 or 401\n"
		 "                             over 100 degrees (default 361)\n"
		 "      --fov DEG              180 or 100 (default 180)\n"
		 "      --units mm|cm          mm: 1 mm up to 8.191 m; cm: 1 cm up to 81.91 m\n"
		 "                             (default mm)\n"
		 "      --max-range M          readings at or beyond M are no echo (default:\n"
		 "                             8.191 m in mm units, 81.91 m in cm units)\n"
		 "      --noise M              sigma of the range noise (default 0.01 m)\n"
		 "      --seed N               noise seed (default 1)\n"
		 "      --threads N            (default: one per CPU)\n"
		 "      --resolution M         cell size of a bare PGM (default 0.05 m)\n"
		 "      --negate               a bare PGM has white obstacles on black\n"
		 "                             (the Stage 1.3 convention)\n"
		 "  -h, --help                 show this help and exit\n"
		 "  -V, --version              show the version and exit\n\n"));
	printf(_("Exit status: 0 on success, 1 if a file cannot be read or written,\n"
		 "2 on bad usage.\n"));
}

static double parse_num(const char *what, const char *s)
{
	double v;

	if (cli_parse_double(s, &v) < 0 || !isfinite(v))
		cli_usage_error(_("%s: not a number: '%s'"), what, s);
	return v;
}

static double parse_positive(const char *what, const char *s)
{
	double v = parse_num(what, s);

	if (!(v > 0.0))
		cli_usage_error(_("%s must be positive"), what);
	return v;
}

static lm_scanset_format format_for(const char *path)
{
	size_t n = strlen(path);

	if ((n >= 4 && strcmp(path + n - 4, ".txt") == 0) ||
	    (n >= 7 && strcmp(path + n - 7, ".txt.gz") == 0))
		return LM_SCANSET_TEXT;
	return LM_SCANSET_BINARY;
}

static void parse_options(sim_opts *o, int argc, char **argv)
{
	enum {
		OPT_FORMAT = 256, OPT_STEP, OPT_ANGLE_STEP, OPT_MARGIN, OPT_POSE,
		OPT_BEAMS, OPT_FOV, OPT_UNITS, OPT_MAX_RANGE, OPT_NOISE, OPT_SEED,
		OPT_THREADS, OPT_RESOLUTION, OPT_NEGATE, OPT_STEPS, OPT_RELATIONS,
		OPT_TRUTH, OPT_ODO, OPT_PROGRESS, OPT_FILL_GAPS
	};
	static const struct option longopts[] = {
		{ "output", required_argument, NULL, 'o' },
		{ "format", required_argument, NULL, OPT_FORMAT },
		{ "step", required_argument, NULL, OPT_STEP },
		{ "angle-step", required_argument, NULL, OPT_ANGLE_STEP },
		{ "margin", required_argument, NULL, OPT_MARGIN },
		{ "fill-gaps", required_argument, NULL, OPT_FILL_GAPS },
		{ "pose", required_argument, NULL, OPT_POSE },
		{ "beams", required_argument, NULL, OPT_BEAMS },
		{ "fov", required_argument, NULL, OPT_FOV },
		{ "units", required_argument, NULL, OPT_UNITS },
		{ "max-range", required_argument, NULL, OPT_MAX_RANGE },
		{ "noise", required_argument, NULL, OPT_NOISE },
		{ "seed", required_argument, NULL, OPT_SEED },
		{ "threads", required_argument, NULL, OPT_THREADS },
		{ "resolution", required_argument, NULL, OPT_RESOLUTION },
		{ "negate", no_argument, NULL, OPT_NEGATE },
		{ "steps", required_argument, NULL, OPT_STEPS },
		{ "relations", required_argument, NULL, OPT_RELATIONS },
		{ "truth", required_argument, NULL, OPT_TRUTH },
		{ "odometry-error", required_argument, NULL, OPT_ODO },
		{ "progress", no_argument, NULL, OPT_PROGRESS },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	long n;
	int c;

	while ((c = getopt_long(argc, argv, "o:hV", longopts, NULL)) != -1) {
		switch (c) {
		case 'o':
			o->output = optarg;
			break;
		case OPT_FORMAT:
			if (!strcmp(optarg, "binary"))
				o->format = LM_SCANSET_BINARY;
			else if (!strcmp(optarg, "text"))
				o->format = LM_SCANSET_TEXT;
			else
				cli_usage_error(_("--format must be 'binary' or 'text'"));
			break;
		case OPT_PROGRESS:
			cli_progress_force(1);
			break;
		case OPT_STEP:
			o->step_m = parse_positive("--step", optarg);
			break;
		case OPT_ANGLE_STEP:
			o->angle_step_deg = parse_positive("--angle-step", optarg);
			break;
		case OPT_MARGIN:
			o->margin_m = parse_num("--margin", optarg);
			if (o->margin_m < 0.0)
				cli_usage_error(_("--margin must not be negative"));
			break;
		case OPT_FILL_GAPS:
			if (!strcmp(optarg, "on"))
				o->fill_gaps = 1;
			else if (!strcmp(optarg, "off"))
				o->fill_gaps = 0;
			else
				cli_usage_error(_("--fill-gaps must be 'on' or 'off'"));
			break;
		case OPT_POSE:
		{
			double v[3];

			cli_parse_pose("--pose", optarg, argc, argv, &optind, v);
			o->pose.x = v[0];
			o->pose.y = v[1];
			o->pose.theta = LM_DEG2RAD(v[2]);
			o->have_pose = 1;
			break;
		}
		case OPT_BEAMS:
			if (cli_parse_long(optarg, 1, LM_SCAN_MAX_RAYS, &n) < 0)
				cli_usage_error(_("--beams: not a beam count: '%s'"), optarg);
			o->model.beams = (size_t)n;
			break;
		case OPT_FOV:
			o->model.fov_deg = parse_num("--fov", optarg);
			break;
		case OPT_UNITS:
			if (!strcmp(optarg, "mm"))
				o->model.units = LM_LMS_MM;
			else if (!strcmp(optarg, "cm"))
				o->model.units = LM_LMS_CM;
			else
				cli_usage_error(_("--units must be 'mm' or 'cm'"));
			break;
		case OPT_MAX_RANGE:
			o->model.max_range_m = parse_positive("--max-range", optarg);
			break;
		case OPT_NOISE:
			o->model.noise_m = parse_num("--noise", optarg);
			break;
		case OPT_SEED:
			if (cli_parse_long(optarg, 0, 0x7fffffffL, &n) < 0)
				cli_usage_error(_("--seed must be a whole number >= 0"));
			o->model.seed = (uint64_t)n;
			break;
		case OPT_THREADS:
			if (cli_parse_long(optarg, 1, 256, &n) < 0)
				cli_usage_error(_("--threads must be a whole number from 1 to 256"));
			o->threads = (unsigned)n;
			break;
		case OPT_RESOLUTION:
			o->world.resolution = parse_positive("--resolution", optarg);
			break;
		case OPT_NEGATE:
			o->world.negate = 1;
			break;
		case OPT_STEPS:
			if (cli_parse_long(optarg, 2, 1000000, &n) < 0)
				cli_usage_error(_("--steps must be a whole number from 2 to 1000000"));
			o->steps = (size_t)n;
			break;
		case OPT_RELATIONS:
			o->relations = optarg;
			break;
		case OPT_TRUTH:
			o->truth = optarg;
			break;
		case OPT_ODO:
			if (optind + 3 > argc)
				cli_usage_error(_("--odometry-error needs SCALE DRIFT_DEG SIGMA_M SIGMA_DEG"));
			o->odo_scale = parse_positive("--odometry-error SCALE", optarg);
			o->odo_drift_deg = parse_num("--odometry-error DRIFT_DEG", argv[optind]);
			o->odo_sigma_m = parse_num("--odometry-error SIGMA_M", argv[optind + 1]);
			o->odo_sigma_deg = parse_num("--odometry-error SIGMA_DEG", argv[optind + 2]);
			if (o->odo_sigma_m < 0.0 || o->odo_sigma_deg < 0.0)
				cli_usage_error(_("--odometry-error: the sigmas must not be negative"));
			optind += 3;
			break;
		case 'h':
			usage();
			exit(CLI_EXIT_OK);
		case 'V':
			printf("lasmap-sim (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			exit(CLI_EXIT_OK);
		default:
			cli_bad_option(argv);
		}
	}
	/* The LMS model has the last word on beams, field and range. */
	if (lm_lms_model_check(&o->model) < 0)
		cli_usage_error("%s", lm_error_detail());
}

lm_raycaster *sim_load_world(const sim_opts *o, const char *path,
			     lm_world **world)
{
	lm_raycast_options ro = LM_RAYCAST_OPTIONS_INIT;
	lm_raycaster *rc;
	int err;

	if ((err = lm_world_load(world, path, &o->world)) < 0)
		cli_fail(err, _("cannot load the world"));
	ro.threads = o->threads;
	if ((err = lm_raycaster_new(&rc, *world, &ro)) < 0)
		cli_fail(err, _("cannot prepare the world"));
	return rc;
}

/* ------------------------------------------------------------ grid */

/* Scans written, at most: 20 million scans of 361 rays are 29 GB. */
#define GRID_MAX_SCANS 2e7

/* The grid's positions (lm_world_grid()); a step too small for the map
 * is a usage error that says how many points it would make. */
static lm_point *grid_points(const lm_world *w, const sim_opts *o, size_t *count)
{
	lm_world_grid_options go = LM_WORLD_GRID_OPTIONS_INIT;
	lm_bbox b = lm_world_bbox(w);
	double looked = (floor(b.xmax / o->step_m) - ceil(b.xmin / o->step_m) + 1.0) *
			(floor(b.ymax / o->step_m) - ceil(b.ymin / o->step_m) + 1.0);
	lm_point *pts;
	int err;

	if (!(looked <= LM_WORLD_GRID_MAX_LOOKED)) {
		char many[32];

		if (isfinite(looked))
			snprintf(many, sizeof(many), "%.3g", looked);
		else /* too many for a double: give the order of magnitude */
			snprintf(many, sizeof(many), "10^%.0f",
				 log10(b.xmax - b.xmin) + log10(b.ymax - b.ymin) -
					 2.0 * log10(o->step_m));
		cli_usage_error(_("--step %g m makes a grid of %s points over the map, more than %.0e: "
				  "take a step of at least a cell"),
				o->step_m, many, LM_WORLD_GRID_MAX_LOOKED);
	}
	go.step_m = o->step_m;
	go.margin_m = o->margin_m;
	go.fill_gaps = o->fill_gaps;
	if ((err = lm_world_grid(&pts, count, w, &go)) < 0)
		cli_fail(err, _("cannot lay out the grid"));
	return pts;
}

static int cmd_grid(const sim_opts *o, int argc, char **argv)
{
	lm_scanset_info info;
	lm_scanset_writer *wr;
	lm_world *world;
	lm_raycaster *rc;
	lm_point *pts;
	lm_pose *poses;
	float *ranges;
	size_t npts, nhead, i, k;
	uint64_t total;
	cli_progress bar;
	const char *what = NULL;
	double h;
	int err;

	if (argc != 1)
		cli_usage_error(_("grid needs one WORLD"));
	if (!o->output)
		cli_usage_error(_("grid needs the scan set to write: -o SET"));
	h = 360.0 / o->angle_step_deg;
	if (fabs(h - floor(h + 0.5)) > 1e-9 || h < 1.0)
		cli_usage_error(_("--angle-step must divide 360 degrees"));
	nhead = (size_t)floor(h + 0.5);
	rc = sim_load_world(o, argv[0], &world);
	pts = grid_points(world, o, &npts);
	if (npts == 0) {
		fprintf(stderr, _("%s: no grid point at --step %g m lies on a free cell %g m clear of obstacles: 0 scans\n"),
			cli_program(), o->step_m, o->margin_m);
		exit(CLI_EXIT_FAILURE);
	}
	if ((double)npts * (double)nhead > GRID_MAX_SCANS)
		cli_usage_error(_("%zu positions x %zu headings = %.0f scans, more than %.0e: "
				  "take a larger --step or --angle-step"),
				npts, nhead, (double)npts * (double)nhead, GRID_MAX_SCANS);
	lm_lms_model_geometry(&info, &o->model);
	poses = malloc(nhead * sizeof(*poses));
	ranges = malloc(nhead * info.rays * sizeof(float));
	if (!poses || !ranges)
		cli_fail(lm_error_set(LM_ENOMEM, "out of memory"), _("cannot simulate the grid"));
	if ((err = lm_scanset_writer_open(&wr, o->output, &info,
					  o->format ? (lm_scanset_format)o->format
						    : format_for(o->output))) < 0)
		cli_fail(err, _("cannot write the scan set"));
	/* The set carries its world, so that lasmap-pca build needs no --world. */
	if ((err = lm_scanset_writer_set_world(wr, world)) < 0) {
		lm_scanset_writer_abort(wr);
		cli_fail(err, _("cannot write the scan set"));
	}
	total = (uint64_t)npts * nhead;
	cli_progress_start(&bar, _("simulating"), npts);
	/* A failure (a full disk) frees everything before it exits, so that
	 * the sanitizers' leak check at exit finds nothing. */
	for (i = 0; i < npts && !what; i++) {
		/* One turn on the spot: its scans share their rays. */
		if ((err = lm_lms_simulate_turn(&o->model, rc, pts[i].x, pts[i].y, nhead,
						(uint64_t)i * nhead, poses, ranges)) < 0)
			what = _("simulation failed");
		for (k = 0; k < nhead && !what; k++)
			if ((err = lm_scanset_writer_add(wr, &poses[k],
							 ranges + k * info.rays)) < 0)
				what = _("cannot write the scan set");
		cli_progress_update(&bar, i + 1);
	}
	cli_progress_end(&bar);
	if (what)
		lm_scanset_writer_abort(wr);
	else if ((err = lm_scanset_writer_close(wr)) < 0)
		what = _("cannot write the scan set");
	free(poses);
	free(ranges);
	free(pts);
	lm_raycaster_free(rc);
	lm_world_free(world);
	if (what)
		cli_fail(err, "%s", what);
	printf(_("%zu positions x %zu headings = %llu scans of %zu rays written to %s\n"),
	       npts, nhead, (unsigned long long)total, info.rays, o->output);
	return CLI_EXIT_OK;
}

/* ------------------------------------------------------------ scan */

/* Copy a file to standard output. */
static void cat(const char *path)
{
	char buf[65536];
	FILE *f = fopen(path, "rb");
	size_t got;

	if (!f)
		cli_fail(LM_EIO, "%s: %s", path, strerror(errno));
	while ((got = fread(buf, 1, sizeof(buf), f)) > 0)
		if (fwrite(buf, 1, got, stdout) != got)
			break;
	fclose(f);
	if (fflush(stdout) != 0)
		cli_fail(LM_EIO, _("cannot write to standard output"));
}

static int cmd_scan(const sim_opts *o, int argc, char **argv)
{
	lm_world *world;
	lm_raycaster *rc;
	lm_scan *s;
	int err;

	if (argc != 1)
		cli_usage_error(_("scan needs one WORLD"));
	if (!o->have_pose)
		cli_usage_error(_("scan needs the scanner's pose: --pose X Y THETA_DEG"));
	rc = sim_load_world(o, argv[0], &world);
	if ((err = lm_lms_simulate_scan(&s, &o->model, rc, &o->pose, 0)) < 0)
		cli_fail(err, _("simulation failed"));
	if (o->output) {
		if ((err = lm_scan_save_polar(s, o->output)) < 0)
			cli_fail(err, _("cannot write the scan"));
	} else {
		/* The library writes files only (atomically): go through one. */
		const char *dir = getenv("TMPDIR");
		char tmp[4096];
		int fd;

		snprintf(tmp, sizeof(tmp), "%s/lasmap-sim-XXXXXX",
			 dir && *dir ? dir : "/tmp");
		if ((fd = mkstemp(tmp)) < 0)
			cli_fail(LM_EIO, "%s: %s", tmp, strerror(errno));
		close(fd);
		err = lm_scan_save_polar(s, tmp);
		if (err == 0)
			cat(tmp);
		unlink(tmp);
		if (err < 0)
			cli_fail(err, _("cannot write the scan"));
	}
	lm_scan_free(s);
	lm_raycaster_free(rc);
	lm_world_free(world);
	return CLI_EXIT_OK;
}

/* ------------------------------------------------------------ convert */

static int cmd_convert(const sim_opts *o, int argc, char **argv)
{
	lm_scanset_format to = (lm_scanset_format)o->format;
	float ranges[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *r;
	lm_scanset_writer *w;
	cli_progress bar;
	lm_pose pose;
	uint64_t done = 0;
	int err;

	if (argc != 2)
		cli_usage_error(_("convert needs IN and OUT"));
	if ((err = lm_scanset_reader_open(&r, argv[0])) < 0)
		cli_fail(err, _("cannot read the scan set"));
	if (!to)
		to = lm_scanset_reader_format(r) == LM_SCANSET_TEXT ? LM_SCANSET_BINARY
								     : LM_SCANSET_TEXT;
	/* lm_scanset_convert()'s loop, with a progress bar: a grid set
	 * takes half a minute. */
	if ((err = lm_scanset_writer_open(&w, argv[1], lm_scanset_reader_info(r), to)) < 0)
		cli_fail(err, _("cannot convert %s"), argv[0]);
	if ((err = lm_scanset_copy_world(w, r)) < 0) {
		lm_scanset_writer_abort(w);
		cli_fail(err, _("cannot convert %s"), argv[0]);
	}
	cli_progress_start(&bar, _("converting"), (size_t)lm_scanset_reader_info(r)->count);
	while ((err = lm_scanset_reader_next(r, &pose, ranges)) > 0) {
		if ((err = lm_scanset_writer_add(w, &pose, ranges)) < 0)
			break;
		cli_progress_update(&bar, (size_t)++done);
	}
	lm_scanset_reader_close(r);
	if (err < 0) {
		lm_scanset_writer_abort(w);
		cli_fail(err, _("cannot convert %s"), argv[0]);
	}
	if ((err = lm_scanset_writer_close(w)) < 0)
		cli_fail(err, _("cannot convert %s"), argv[0]);
	cli_progress_end(&bar);
	return CLI_EXIT_OK;
}

int main(int argc, char **argv)
{
	sim_opts o;
	const char *cmd;

	memset(&o, 0, sizeof(o));
	o.model = (lm_lms_model)LM_LMS_MODEL_INIT;
	o.world = (lm_world_options)LM_WORLD_OPTIONS_INIT;
	o.step_m = 0.5;
	o.angle_step_deg = 1.0;
	o.margin_m = 0.3;
	o.fill_gaps = 1;
	o.steps = 500;
	o.odo_scale = 1.02;
	o.odo_drift_deg = 0.5;
	o.odo_sigma_m = 0.03;
	o.odo_sigma_deg = 1.5;
	cli_init("lasmap-sim");
	parse_options(&o, argc, argv);
	if (optind >= argc)
		cli_usage_error(_("expected a command: grid, scan, drive or convert"));
	cmd = argv[optind++];
	if (!strcmp(cmd, "grid"))
		return cmd_grid(&o, argc - optind, argv + optind);
	if (!strcmp(cmd, "scan"))
		return cmd_scan(&o, argc - optind, argv + optind);
	if (!strcmp(cmd, "drive"))
		return sim_cmd_drive(&o, argc - optind, argv + optind);
	if (!strcmp(cmd, "convert"))
		return cmd_convert(&o, argc - optind, argv + optind);
	cli_usage_error(_("unknown command '%s' (grid, scan, drive or convert)"), cmd);
}
