/* lasmap-pca track: global localization over a sequence of scans with
 * their odometry (a CARMEN log, or a scan set whose poses are taken as
 * the odometry), one line per scan. */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include <lasmap.h>
#include <lasmap/tracker.h>

#include "cli.h"
#include "pca-cli.h"

/* The tracker's options as a table: one parser and one help text for
 * all of them. */
typedef struct track_opt {
	const char *name;
	size_t offset;
	int is_count; /* size_t, else double */
	double lo, hi;
	const char *help;
} track_opt;

#define OPT_SIZE(field, lo, hi, help) \
	{ #field, offsetof(lm_tracker_options, field), 1, lo, hi, help }
#define OPT_DOUBLE(field, lo, hi, help) \
	{ #field, offsetof(lm_tracker_options, field), 0, lo, hi, help }

static const track_opt track_opts[] = {
	OPT_SIZE(hypotheses, 1, 4096, N_("hypotheses kept at most")),
	OPT_SIZE(seeds, 1, 64, N_("PCA candidates added per scan while not localized")),
	OPT_SIZE(keep_seeds, 0, 64, N_("PCA candidates added when localized, to notice a kidnapping")),
	OPT_SIZE(seed_every, 1, 1000000, N_("...every this many scans")),
	OPT_SIZE(proposals, 64, 65536, N_("eigenspace neighbours the PCA proposes per query")),
	OPT_SIZE(beams, 1, LM_SCAN_MAX_RAYS, N_("beams of each scan used, spread evenly")),
	OPT_DOUBLE(max_range_m, 0.1, 1e6, N_("beams farther than this are not used (m)")),
	OPT_DOUBLE(sigma_m, 0.001, 100, N_("likelihood field's deviation (m)")),
	OPT_DOUBLE(floor, 1e-9, 1, N_("likelihood added to every beam's")),
	OPT_DOUBLE(through_m, 0, 100, N_("a beam whose ray meets an obstacle this much before its end is contradicted; 0 = off (m)")),
	OPT_DOUBLE(through_likelihood, 1e-12, 1, N_("likelihood of a contradicted beam")),
	OPT_DOUBLE(evidence, 1e-6, 1e6, N_("independent beams a scan is worth")),
	OPT_DOUBLE(odom_m, 1e-6, 100, N_("odometry noise per step (m)")),
	OPT_DOUBLE(odom_trans, 0, 100, N_("odometry noise per metre travelled (m/m)")),
	OPT_DOUBLE(odom_deg, 1e-6, 180, N_("heading noise per step (deg)")),
	OPT_DOUBLE(odom_rot, 0, 100, N_("heading noise per degree turned (deg/deg)")),
	OPT_DOUBLE(odom_deg_per_m, 0, 1000, N_("heading noise per metre travelled (deg/m)")),
	OPT_DOUBLE(entry, 0, 1e6, N_("log-weight below the leader a PCA newcomer starts at")),
	OPT_DOUBLE(entry_lost, 0, 1e6, N_("...after a drop of the fit")),
	OPT_DOUBLE(prune, 1e-6, 1e6, N_("hypotheses this far below the leader are dropped")),
	OPT_DOUBLE(max_drop, 1e-6, 1e6, N_("one scan lowers a hypothesis by at most this against the scan's best")),
	OPT_DOUBLE(localized_share, 1e-6, 1, N_("localized when the leader's place holds this share of the weight")),
	OPT_SIZE(min_age, 0, 1000000, N_("...and has been followed over this many odometry steps")),
	OPT_DOUBLE(lost_fit, 0, 1, N_("lost when the leader explains less than this share of its beams")),
	OPT_DOUBLE(drop_fit, 0, 1, N_("a fit below this for drop-scans scans re-seeds from the PCA")),
	OPT_SIZE(drop_scans, 1, 1000000, N_("scans of low fit before re-seeding")),
	OPT_DOUBLE(merge_m, 0, 100, N_("hypotheses closer than this are merged (m)")),
	OPT_DOUBLE(merge_deg, 0, 180, N_("...and than this (deg)")),
};

#define N_TRACK_OPTS (sizeof(track_opts) / sizeof(track_opts[0]))
enum { TRACK_OPT_BASE = 500, O_WORLD = 450, O_NO_CHECK, O_PROGRESS };

/* "max_range_m" -> "max-range-m" */
static void dashed(char *out, size_t size, const char *name)
{
	size_t i;

	for (i = 0; name[i] && i + 1 < size; i++)
		out[i] = name[i] == '_' ? '-' : name[i];
	out[i] = '\0';
}

/* Help text in the description column (23), lines of at most 79. */
static void wrap(const char *text)
{
	const char *s = text;

	while (*s) {
		const char *end = s, *cut = NULL;

		while (*end && end - s < 79 - 23) {
			if (*end == ' ')
				cut = end;
			end++;
		}
		if (!*end)
			cut = end;
		else if (!cut)
			cut = end;
		printf("%23s%.*s\n", "", (int)(cut - s), s);
		s = *cut ? cut + 1 : cut;
	}
}

static void track_usage(void)
{
	lm_tracker_options d = LM_TRACKER_OPTIONS_INIT;
	size_t i;

	printf(_("Usage: %s track [OPTION]... ENV.pca LOG\n"), cli_program());
	printf(_("Global localization over a sequence: follow the robot through LOG (a\n"
		 "CARMEN log with odometry, or a scan set whose poses are taken as the\n"
		 "odometry) from an unknown start, with hypotheses proposed by the PCA,\n"
		 "moved by the odometry and checked against the world map. Prints one line\n"
		 "per scan, \"timestamp x y theta_deg state\" (the state is lost, ambiguous\n"
		 "or localized; a scan set's timestamp is the scan's index), and a summary\n"
		 "on standard error.\n\n"));
	printf(_("      --world FILE     the world map (default: the one the PCA records)\n"));
	printf(_("      --no-world-check accept a world whose checksum differs from the\n"
		 "                       recorded one\n"));
	for (i = 0; i < N_TRACK_OPTS; i++) {
		const track_opt *t = &track_opts[i];
		const char *p = (const char *)&d + t->offset;
		char name[64], def[32], text[512];

		dashed(name, sizeof(name), t->name);
		if (t->is_count)
			snprintf(def, sizeof(def), "%zu", *(const size_t *)p);
		else
			cli_snprintf_c(def, sizeof(def), "%g", *(const double *)p);
		printf("      --%s=V\n", name);
		snprintf(text, sizeof(text), _("%s (default %s)"), _(t->help), def);
		wrap(text);
	}
	printf(_("      --progress       a progress bar even when standard error is not a\n"
		 "                       terminal\n"));
	printf(_("  -v, --verbose        four more columns per line: the leader place's share\n"
		 "                       of the weight, the leader's fit (share of its beams\n"
		 "                       explained), the hypotheses alive and the leader's age\n"
		 "                       in scans\n"));
	printf(_("  -q, --quiet          no summary\n"));
	printf(_("  -h, --help           show this help and exit\n\n"));
	printf(_("Exit status: 0 on success, 1 if a file cannot be read or does not fit\n"
		 "the PCA, 2 on bad usage.\n"));
}

static void set_option(lm_tracker_options *o, const track_opt *t, const char *arg)
{
	char *p = (char *)o + t->offset, name[64];
	double v;
	long n;

	dashed(name, sizeof(name), t->name);
	if (t->is_count) {
		if (cli_parse_long(arg, (long)t->lo, (long)t->hi, &n) < 0)
			cli_usage_error(_("--%s must be a whole number from %.0f to %.0f"), name,
					t->lo, t->hi);
		*(size_t *)p = (size_t)n;
	} else {
		if (cli_parse_double(arg, &v) < 0 || !(v >= t->lo && v <= t->hi))
			cli_usage_error(_("--%s must be a number from %g to %g"), name, t->lo, t->hi);
		*(double *)p = v;
	}
}

/* The scans: a scan set or a CARMEN log (pca_source_open's other kind,
 * one scan, has no sequence to track). */
static void track_open(pca_source *s, const char *path, const lm_pca *pca)
{
	pca_source_open(s, path, pca);
	if (s->one)
		cli_fail(lm_error_set(LM_EFORMAT, "%s holds one scan", s->path),
			 _("track needs a CARMEN log or a scan set"));
}

/* The next scan into the tracker: 1 with *est and *stamp set, 0 at the
 * end. The odometry step is the motion between consecutive odometry
 * poses. Exits on errors. */
static int track_next(pca_source *s, lm_tracker *t, lm_tracker_estimate *est,
		      double *stamp, lm_pose *last_odom)
{
	float r[LM_SCAN_MAX_RAYS];
	lm_carmen_record rec;
	lm_pose odom, step;
	int rc, first = s->served == 0;

	if (s->set) {
		if ((rc = lm_scanset_reader_next(s->set, &odom, r)) < 0)
			cli_fail(rc, _("cannot read the scans"));
		if (rc == 0)
			return 0;
		step = lm_pose_between(last_odom, &odom);
		if ((rc = lm_tracker_add_ranges(t, est, r, first ? NULL : &step)) < 0)
			cli_fail(rc, _("cannot track scan %zu"), s->served);
		*stamp = (double)s->served;
	} else {
		while ((rc = lm_carmen_next(s->log, &rec)) > 0 && !rec.scan)
			;
		if (rc < 0)
			cli_fail(rc, _("cannot read the scans"));
		if (rc == 0)
			return 0;
		odom = rec.odom;
		step = lm_pose_between(last_odom, &odom);
		if ((rc = lm_tracker_add(t, est, rec.scan, first ? NULL : &step)) < 0)
			cli_fail(rc, _("%s:%zu: cannot track this scan"), s->path, rec.line);
		*stamp = isfinite(rec.timestamp) ? rec.timestamp
			 : isfinite(rec.logger_timestamp) ? rec.logger_timestamp
			 : (double)s->served;
	}
	*last_odom = odom;
	s->served++;
	return 1;
}

int pca_cmd_track(int argc, char **argv)
{
	struct option longopts[N_TRACK_OPTS + 7];
	char names[N_TRACK_OPTS][64];
	lm_tracker_options o = LM_TRACKER_OPTIONS_INIT;
	const char *wpath = NULL;
	size_t i, counts[3] = { 0, 0, 0 }, first_localized = 0;
	lm_tracker_estimate est;
	lm_pose last = { 0.0, 0.0, 0.0 };
	lm_tracker *t = NULL;
	lm_world *world = NULL;
	cli_progress bar;
	pca_source src;
	lm_pca *pca;
	double stamp, t0, spent = 0.0;
	int c, rc, quiet = 0, verbose = 0, seen_localized = 0;

	for (i = 0; i < N_TRACK_OPTS; i++) {
		dashed(names[i], sizeof(names[i]), track_opts[i].name);
		longopts[i] = (struct option){ names[i], required_argument, NULL,
					       TRACK_OPT_BASE + (int)i };
	}
	longopts[i++] = (struct option){ "world", required_argument, NULL, O_WORLD };
	longopts[i++] = (struct option){ "no-world-check", no_argument, NULL, O_NO_CHECK };
	longopts[i++] = (struct option){ "progress", no_argument, NULL, O_PROGRESS };
	longopts[i++] = (struct option){ "quiet", no_argument, NULL, 'q' };
	longopts[i++] = (struct option){ "verbose", no_argument, NULL, 'v' };
	longopts[i++] = (struct option){ "help", no_argument, NULL, 'h' };
	longopts[i] = (struct option){ NULL, 0, NULL, 0 };
	while ((c = getopt_long(argc, argv, "qvh", longopts, NULL)) != -1) {
		if (c >= TRACK_OPT_BASE && c < TRACK_OPT_BASE + (int)N_TRACK_OPTS) {
			set_option(&o, &track_opts[c - TRACK_OPT_BASE], optarg);
			continue;
		}
		switch (c) {
		case O_WORLD: wpath = optarg; break;
		case O_NO_CHECK: o.check_world = 0; break;
		case O_PROGRESS: cli_progress_force(1); break;
		case 'q': quiet = 1; break;
		case 'v': verbose = 1; break;
		case 'h': track_usage(); return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 2)
		cli_usage_error(_("track: expected a PCA file and a log"));
	if (o.keep_seeds > o.seeds)
		cli_usage_error(_("--keep-seeds must not exceed --seeds"));
	pca = pca_load_or_fail(argv[optind]);
	if (!wpath && lm_pca_world(pca, &wpath, NULL) < 0)
		cli_fail(LM_EINVAL, _("the PCA records no world map: give one with --world"));
	if ((rc = lm_world_load(&world, wpath, NULL)) < 0)
		cli_fail(rc, _("cannot read the world map"));
	cli_progress_note(_("preparing the tracker"));
	if ((rc = lm_tracker_new(&t, pca, world, &o)) < 0)
		cli_fail(rc, _("cannot track with this PCA and world"));
	lm_pca_blas_threads(1); /* small BLAS calls: threads only cost */
	track_open(&src, argv[optind + 1], pca);
	cli_progress_start(&bar, _("tracking"),
			   src.set ? (size_t)lm_scanset_reader_info(src.set)->count : 0);
	for (;;) {
		t0 = cli_now();
		if (track_next(&src, t, &est, &stamp, &last) == 0)
			break;
		spent += cli_now() - t0;
		cli_printf_c("%.6f %.4f %.4f %.3f %s", stamp, est.pose.x, est.pose.y,
			     LM_RAD2DEG(est.pose.theta), lm_tracker_state_name(est.state));
		if (verbose)
			cli_printf_c(" %.3f %.3f %zu %zu", est.share, est.fit, est.hypotheses, est.age);
		cli_printf_c("\n");
		counts[est.state]++;
		if (est.state == LM_TRACKER_LOCALIZED && !seen_localized) {
			seen_localized = 1;
			first_localized = src.served;
		}
		cli_progress_update(&bar, src.served);
	}
	cli_progress_end(&bar);
	if (src.served && !quiet) {
		double n = (double)src.served;

		fprintf(stderr, _("%s: %zu scans: localized %.1f %%, ambiguous %.1f %%, lost %.1f %%\n"),
			cli_program(), src.served, 100.0 * (double)counts[LM_TRACKER_LOCALIZED] / n,
			100.0 * (double)counts[LM_TRACKER_AMBIGUOUS] / n,
			100.0 * (double)counts[LM_TRACKER_LOST] / n);
		if (seen_localized)
			fprintf(stderr, _("%s: first localized at scan %zu; %.2f ms per scan\n"),
				cli_program(), first_localized, 1e3 * spent / n);
		else
			fprintf(stderr, _("%s: never localized; %.2f ms per scan\n"), cli_program(),
				1e3 * spent / n);
	}
	rc = src.served == 0;
	pca_source_close(&src);
	lm_tracker_free(t);
	lm_world_free(world);
	lm_pca_free(pca);
	if (rc) /* after freeing: the sanitizers' leak check runs at exit */
		cli_fail(LM_EEMPTY, _("%s holds no scan"), argv[optind + 1]);
	return CLI_EXIT_OK;
}
