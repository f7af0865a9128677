/* lasmap-pca localize and eval: scans from a set, a polar scan file or a
 * CARMEN log, localized with the plain or the verified method. */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include <lasmap.h>

#include "cli.h"
#include "pca-cli.h"

/* ---------------------------------------------------- shared options */

void pca_locate_args_init(pca_locate_args *a)
{
	lm_pca_locate_options d = LM_PCA_LOCATE_OPTIONS_INIT;

	memset(a, 0, sizeof(*a));
	a->o = d;
}

static size_t parse_count(const char *opt, const char *arg, long hi)
{
	long v;

	if (cli_parse_long(arg, 1, hi, &v) < 0)
		cli_usage_error(_("%s must be a whole number from 1 to %ld"), opt, hi);
	return (size_t)v;
}

int pca_locate_option(pca_locate_args *a, int c, const char *arg)
{
	double v;

	switch (c) {
	case PCA_OPT_METHOD:
		if (!strcmp(arg, "plain"))
			a->o.method = LM_PCA_PLAIN;
		else if (!strcmp(arg, "verified"))
			a->o.method = LM_PCA_VERIFIED;
		else if (!strcmp(arg, "exhaustive"))
			a->o.method = LM_PCA_EXHAUSTIVE;
		else
			cli_usage_error(_("--method must be 'plain', 'verified' or 'exhaustive'"));
		return 1;
	case PCA_OPT_WORLD: a->world = arg; return 1;
	case PCA_OPT_PROGRESS: cli_progress_force(1); return 1;
	case PCA_OPT_NO_WORLD_CHECK: a->o.check_world = 0; return 1;
	case PCA_OPT_CANDIDATES: a->o.candidates = parse_count("--candidates", arg, 65536); return 1;
	case PCA_OPT_REFINED: a->o.refined = parse_count("--refined", arg, 65536); return 1;
	case PCA_OPT_PROPOSALS: a->o.proposals = parse_count("--proposals", arg, 65536); return 1;
	case PCA_OPT_THREADS: a->o.threads = (unsigned)parse_count("--threads", arg, 256); return 1;
	case PCA_OPT_OCCLUSION:
		if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0) || !isfinite(v))
			cli_usage_error(_("--occlusion must be a distance >= 0 (m)"));
		a->o.occlusion_m = v;
		a->occlusion_given = 1;
		return 1;
	case PCA_OPT_TRIM:
		if (cli_parse_double(arg, &v) < 0 || !(v > 0.0 && v <= 1.0))
			cli_usage_error(_("--trim must be a share in (0, 1]"));
		a->o.trim = v;
		a->trim_given = 1;
		return 1;
	case PCA_OPT_RAY_PENALTY:
		if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0 && v <= 100.0))
			cli_usage_error(_("--ray-penalty must be a number from 0 to 100"));
		a->o.ray_penalty = v;
		return 1;
	case PCA_OPT_RAY_TOLERANCE:
		if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0 && v <= 10.0))
			cli_usage_error(_("--ray-tolerance must be a distance from 0 to 10 (m)"));
		a->o.ray_tolerance_m = v;
		return 1;
	case PCA_OPT_MARGIN:
		if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0 && v <= 1.0))
			cli_usage_error(_("--ambiguity-margin must be a score difference in [0, 1]"));
		a->o.ambiguity_margin = v;
		return 1;
	case PCA_OPT_EXH_KEEP:
		a->o.exhaustive_keep = parse_count("--exhaustive-keep", arg, 65536);
		return 1;
	case PCA_OPT_SWEEP:
		a->o.sweep = !strcmp(arg, "0") ? 0 : parse_count("--sweep", arg, 65536);
		return 1;
	case PCA_OPT_FIELD_WEIGHT:
		if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0 && v <= 1.0))
			cli_usage_error(_("--field-weight must be a share in [0, 1]"));
		a->o.field_weight = v;
		return 1;
	default:
		return 0;
	}
}

void pca_locate_usage(void)
{
	lm_pca_locate_options d = LM_PCA_LOCATE_OPTIONS_INIT;

	printf(_("      --method plain|verified|exhaustive\n"
		 "                       plain: the original's, the scan of the set nearest\n"
		 "                       in eigenspace; verified: many such candidates are\n"
		 "                       checked by aligning the scan to the world seen from\n"
		 "                       each, and the best refined pose is reported;\n"
		 "                       exhaustive: the reference, slow (seconds per scan\n"
		 "                       in a building): every free pose of a %g m x %g deg\n"
		 "                       grid is scored, the best are verified likewise\n"
		 "                       (default: verified)\n"),
	       d.exhaustive_step_m, d.exhaustive_step_deg);
	printf(_("      --world FILE     the world map for the verified method (default: the\n"
		 "                       one the PCA file records)\n"));
	printf(_("      --no-world-check accept a world whose checksum differs from the\n"
		 "                       recorded one\n"));
	printf(_("      --candidates V   distinct poses verified (default %zu)\n"), d.candidates);
	printf(_("      --refined S      best candidates refined twice (default %zu)\n"), d.refined);
	printf(_("      --proposals R    eigenspace neighbours considered (default %zu)\n"),
	       d.proposals);
	printf(_("      --occlusion M    rays shorter than the PCA expects by more than M\n"
		 "                       metres are taken as occluded (people), and rays\n"
		 "                       without echo as unknown, before projecting;\n"
		 "                       0 = off (default %g; plain: 0)\n"),
	       d.occlusion_m);
	printf(_("      --trim T         re-rank the proposals by the mean of the smallest\n"
		 "                       share T of the squared range differences; 1 = keep\n"
		 "                       the eigenspace order (default %g; plain: 1)\n"),
	       d.trim);
	printf(_("      --field-weight W verified: score each candidate by W times how\n"
		 "                       near the scan's points land to the map's obstacles\n"
		 "                       plus 1 - W times its alignment score; 0 = the\n"
		 "                       alignment alone (default %g)\n"),
	       d.field_weight);
	printf(_("      --ray-penalty P  verified, exhaustive: a ray that passes through an\n"
		 "                       obstacle of the map before its reading (free space\n"
		 "                       the scanner saw through) counts -P in the fit\n"
		 "                       instead of its likelihood; 0 = the likelihood\n"
		 "                       field alone (default %g)\n"),
	       d.ray_penalty);
	printf(_("      --ray-tolerance M  how far before its reading a ray may meet an\n"
		 "                       obstacle without counting against the pose\n"
		 "                       (default %g m)\n"),
	       d.ray_tolerance_m);
	printf(_("      --ambiguity-margin D  flag the answer as ambiguous when another\n"
		 "                       place (more than %g m or %g deg away) scores within\n"
		 "                       D of the best (default %g)\n"),
	       d.distinct_m, d.distinct_deg, d.ambiguity_margin);
	printf(_("      --exhaustive-keep N  exhaustive: the best grid poses aligned and\n"
		 "                       refined (default %zu)\n"),
	       d.exhaustive_keep);
	printf(_("      --sweep N        verified: the N best poses of a sweep of the\n"
		 "                       PCA's grid by the likelihood field join the\n"
		 "                       eigenspace's proposals; 0 = none (default %zu)\n"),
	       d.sweep);
	printf(_("      --threads N      candidates aligned in parallel (default: one per\n"
		 "                       processor)\n"));
	printf(_("      --progress       a progress bar even when standard error is not a\n"
		 "                       terminal\n"));
}

lm_pca_locator *pca_locator_or_fail(const lm_pca *pca, pca_locate_args *a,
				    lm_world **world_out)
{
	lm_pca_locator *loc = NULL;
	lm_world *w = NULL;
	const char *path = a->world;
	int rc;

	/* --method plain alone is the original's method. */
	if (a->o.method == LM_PCA_PLAIN) {
		if (!a->occlusion_given)
			a->o.occlusion_m = 0.0;
		if (!a->trim_given)
			a->o.trim = 1.0;
	}
	cli_progress_note(_("preparing the localizer"));
	if (a->o.method != LM_PCA_PLAIN) {
		if (!path && lm_pca_world(pca, &path, NULL) < 0)
			cli_fail(LM_EINVAL, _("the verified method needs the world map"));
		if ((rc = lm_world_load(&w, path, NULL)) < 0)
			cli_fail(rc, _("cannot read the world map"));
	}
	if ((rc = lm_pca_locator_new(&loc, pca, w, &a->o)) < 0)
		cli_fail(rc, _("cannot localize with this PCA"));
	/* The localizer runs threads of its own around small BLAS calls:
	 * BLAS threads would only compete with them (docs/BENCHMARKS.md). */
	lm_pca_blas_threads(1);
	*world_out = w;
	return loc;
}

/* ------------------------------------------------------------ input */

typedef enum kind { KIND_SET, KIND_POLAR, KIND_POINTS, KIND_LOG } kind;

/* Tell the kind of a file from its first bytes and its first line. */
static kind sniff(const char *path)
{
	char line[256];
	gzFile f = gzopen(path, "rb");
	kind k = KIND_LOG;

	if (!f)
		return KIND_LOG; /* the CARMEN reader reports the error */
	while (gzgets(f, line, sizeof(line))) {
		const char *s = line;
		double a, b;
		char rest;

		if (!strncmp(line, "LMSCNSET", 8) || !strncmp(line, "LASMAP-SCANSET", 14)) {
			k = KIND_SET;
			break;
		}
		while (*s == ' ' || *s == '\t')
			s++;
		if (*s == '#' || *s == '\n' || *s == '\r' || *s == '\0')
			continue;
		if (!strncmp(s, "POLAR", 5))
			k = KIND_POLAR;
		else if (sscanf(s, "%lf %lf %c", &a, &b, &rest) == 2)
			k = KIND_POINTS;
		break;
	}
	gzclose(f);
	return k;
}

void pca_source_open(pca_source *s, const char *path, const lm_pca *pca)
{
	const lm_scanset_info *in;
	int rc;

	memset(s, 0, sizeof(*s));
	s->path = path;
	if ((rc = lm_input_open(&s->in, path)) < 0)
		cli_fail(rc, _("cannot read the scans"));
	path = lm_input_path(s->in);
	switch (sniff(path)) {
	case KIND_SET:
		if ((rc = lm_scanset_reader_open(&s->set, path)) < 0)
			cli_fail(rc, _("cannot read the scans"));
		in = lm_scanset_reader_info(s->set);
		if ((rc = lm_pca_check_geometry(pca, in->rays, in->start_angle, in->step)) < 0)
			cli_fail(rc, _("%s: wrong geometry"), path);
		s->count = (size_t)in->count;
		break;
	case KIND_POLAR:
	case KIND_POINTS:
		if ((rc = lm_scan_load(&s->one, path, LM_SCAN_FORMAT_AUTO)) < 0)
			cli_fail(rc, _("cannot read the scan"));
		s->count = 1;
		break;
	default:
		if ((rc = lm_carmen_open(&s->log, path, NULL)) < 0)
			cli_fail(rc, _("cannot read the scans"));
	}
}

/* The next scan's ranges in the PCA's geometry and the pose it carries
 * (a set's pose, a log's): 1, or 0 at the end. Exits on errors. */
static int source_next(pca_source *s, const lm_pca *pca, float *r, lm_pose *pose)
{
	lm_carmen_record rec;
	int rc;

	if (s->set) {
		if ((rc = lm_scanset_reader_next(s->set, pose, r)) < 0)
			cli_fail(rc, _("cannot read the scans"));
		return rc;
	}
	if (s->one) {
		if (s->served)
			return 0;
		if ((rc = lm_pca_scan_ranges(r, pca, s->one)) < 0)
			cli_fail(rc, _("%s: wrong geometry"), s->path);
		*pose = lm_scan_pose(s->one);
		s->served = 1;
		return 1;
	}
	while ((rc = lm_carmen_next(s->log, &rec)) > 0) {
		if (!rec.scan)
			continue;
		if ((rc = lm_pca_scan_ranges(r, pca, rec.scan)) < 0)
			cli_fail(rc, _("%s:%zu: wrong geometry"), s->path, rec.line);
		*pose = rec.pose;
		return 1;
	}
	if (rc < 0)
		cli_fail(rc, _("cannot read the scans"));
	return 0;
}

void pca_source_close(pca_source *s)
{
	lm_scanset_reader_close(s->set);
	lm_carmen_close(s->log);
	lm_scan_free(s->one);
	lm_input_free(s->in);
}

/* --------------------------------------------------------- localize */

static void localize_usage(void)
{
	printf(_("Usage: %s localize [OPTION]... ENV.pca SCANS\n"), cli_program());
	printf(_("For every scan of SCANS (a scan set, a polar scan file or a CARMEN log)\n"
		 "print the most likely pose as one line \"x y theta_deg distance\" (m, m,\n"
		 "degrees in the world frame, x forward, angles counter-clockwise; the\n"
		 "distance in eigenspace of the set's scan that proposed it). With --top\n"
		 "K > 1, K lines per scan, best first, after a line \"# scan I\". When\n"
		 "another place (more than 0.5 m or 10 degrees away) scores within the\n"
		 "ambiguity margin of the best, the answer is ambiguous: comment lines\n"
		 "\"# scan I is ambiguous: ...\" follow with those places and scores.\n\n"));
	printf(_("  -k, --top K          candidates per scan (default 1)\n"));
	printf(_("  -j, --json           one JSON object per scan instead, with the\n"
		 "                       alignment score and the set's scan index, the\n"
		 "                       distinct places with their scores, \"ambiguous\"\n"
		 "                       and the margin between the best two places\n"));
	pca_locate_usage();
	printf(_("  -h, --help           show this help and exit\n\n"));
	printf(_("Exit status: 0 on success, 1 if a file cannot be read or does not fit\n"
		 "the PCA (wrong geometry), 2 on bad usage.\n"));
}

static void print_candidate_json(const lm_pca_candidate *c)
{
	cli_printf_c("{\"x\": %.4f, \"y\": %.4f, \"theta_deg\": %.3f, "
		     "\"distance\": %.4f, \"score\": %.4f, \"index\": %zu}",
		     c->pose.x, c->pose.y, LM_RAD2DEG(c->pose.theta), c->distance,
		     c->score, c->index);
}

static void print_json(size_t scan, const lm_pca_candidate *c, int n,
		       const lm_pca_locate_result *res)
{
	size_t i;

	cli_printf_c("{\"scan\": %zu, \"candidates\": [", scan);
	for (i = 0; i < (size_t)n; i++) {
		cli_printf_c("%s", i ? ", " : "");
		print_candidate_json(&c[i]);
	}
	cli_printf_c("], \"places\": [");
	for (i = 0; i < res->count; i++) {
		cli_printf_c("%s", i ? ", " : "");
		print_candidate_json(&res->places[i]);
	}
	cli_printf_c("], \"ambiguous\": %s, \"margin\": %.4f}\n",
		     res->ambiguous ? "true" : "false", res->margin);
}

/* The text lines of one scan: the candidates, then, when the answer is
 * ambiguous, the places that score as well, plainly. */
static void print_text(size_t scan, size_t top, const lm_pca_candidate *c, int n,
		       const lm_pca_locate_result *res, double margin)
{
	size_t i;

	if (top > 1)
		cli_printf_c("# scan %zu\n", scan);
	for (i = 0; i < (size_t)n; i++)
		cli_printf_c("%.3f %.3f %.2f %.3f\n", c[i].pose.x, c[i].pose.y,
			     LM_RAD2DEG(c[i].pose.theta), c[i].distance);
	if (!res->ambiguous)
		return;
	cli_printf_c(_("# scan %zu is ambiguous: these places score within %g of the best (%.3f):\n"),
		     scan, margin, res->places[0].score);
	for (i = 1; i < res->count; i++)
		if (res->places[0].score - res->places[i].score <= margin)
			cli_printf_c(_("#   %.3f %.3f %.2f score %.3f\n"), res->places[i].pose.x,
				     res->places[i].pose.y,
				     LM_RAD2DEG(res->places[i].pose.theta),
				     res->places[i].score);
}

int pca_cmd_localize(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "top", required_argument, NULL, 'k' },
		{ "json", no_argument, NULL, 'j' },
		{ "help", no_argument, NULL, 'h' },
		PCA_LOCATE_LONGOPTS,
		{ NULL, 0, NULL, 0 }
	};
	float r[LM_SCAN_MAX_RAYS];
	pca_locate_args a;
	lm_pca_candidate *cand;
	lm_pca_locate_result res;
	lm_pca_locator *loc;
	lm_world *world;
	cli_progress bar;
	lm_pose pose;
	lm_pca *pca;
	pca_source src;
	size_t top = 1, scan = 0;
	int c, json = 0, n, rc;

	pca_locate_args_init(&a);
	while ((c = getopt_long(argc, argv, "k:jh", longopts, NULL)) != -1) {
		if (pca_locate_option(&a, c, optarg))
			continue;
		switch (c) {
		case 'k': top = parse_count("--top", optarg, 1000); break;
		case 'j': json = 1; break;
		case 'h': localize_usage(); return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 2)
		cli_usage_error(_("localize: expected a PCA file and the scans"));
	pca = pca_load_or_fail(argv[optind]);
	loc = pca_locator_or_fail(pca, &a, &world);
	pca_source_open(&src, argv[optind + 1], pca);
	cand = malloc(top * sizeof(*cand));
	if (!cand)
		cli_fail(lm_error_set(LM_ENOMEM, "out of memory"), _("cannot localize"));
	cli_progress_start(&bar, _("localizing"), src.count);
	while (source_next(&src, pca, r, &pose) > 0) {
		if ((rc = lm_pca_locate_places(loc, &res, r)) < 0)
			cli_fail(rc, _("cannot localize scan %zu"), scan);
		/* One place is the one candidate; more need the list. */
		if (top == 1) {
			cand[0] = res.places[0];
			n = 1;
		} else if ((n = lm_pca_locate(loc, cand, top, r)) < 0) {
			cli_fail(n, _("cannot localize scan %zu"), scan);
		}
		if (json)
			print_json(scan, cand, n, &res);
		else
			print_text(scan, top, cand, n, &res, a.o.ambiguity_margin);
		scan++;
		cli_progress_update(&bar, scan);
	}
	cli_progress_end(&bar);
	pca_source_close(&src);
	free(cand);
	lm_pca_locator_free(loc);
	lm_world_free(world);
	lm_pca_free(pca);
	if (scan == 0) /* after freeing: the sanitizers' leak check runs at exit */
		cli_fail(LM_EEMPTY, _("%s holds no scan"), argv[optind + 1]);
	return CLI_EXIT_OK;
}

/* ------------------------------------------------------------- eval */

static void eval_usage(void)
{
	printf(_("Usage: %s eval [OPTION]... ENV.pca SET\n"), cli_program());
	printf(_("Localize every scan of the scan set SET, whose poses are the truth, and\n"
		 "report the share found within the tolerances and the median position and\n"
		 "heading errors of the best candidate. The verified method also counts the\n"
		 "misses the world cannot tell: those where the place found explains the\n"
		 "scan as well as the true one (repeated rooms).\n\n"));
	printf(_("      --max-error-m M     position tolerance (default 0.5 m)\n"));
	printf(_("      --max-error-deg D   heading tolerance (default 10 deg)\n"));
	printf(_("  -j, --json              print a JSON object instead\n"));
	pca_locate_usage();
	printf(_("  -h, --help              show this help and exit\n"));
}

static const char *method_name(lm_pca_method m)
{
	return m == LM_PCA_PLAIN ? "plain" : m == LM_PCA_VERIFIED ? "verified" : "exhaustive";
}

/* Scores closer than this are the same fit. */
#define ALIKE_SCORE 0.02

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static double quantile(const double *sorted, size_t n, double q)
{
	size_t i = (size_t)floor(q * (double)(n - 1) + 0.5);

	return sorted[i < n ? i : n - 1];
}

int pca_cmd_eval(int argc, char **argv)
{
	enum { O_MAX_M = 400, O_MAX_DEG };
	static const struct option longopts[] = {
		{ "max-error-m", required_argument, NULL, O_MAX_M },
		{ "max-error-deg", required_argument, NULL, O_MAX_DEG },
		{ "json", no_argument, NULL, 'j' },
		{ "help", no_argument, NULL, 'h' },
		PCA_LOCATE_LONGOPTS,
		{ NULL, 0, NULL, 0 }
	};
	float r[LM_SCAN_MAX_RAYS];
	pca_locate_args a;
	lm_pca_candidate cand;
	lm_pca_locate_result res;
	lm_pca_locator *loc;
	lm_world *world;
	cli_progress bar;
	lm_pose truth;
	lm_pca *pca;
	pca_source src;
	double max_m = 0.5, max_deg = 10.0, *ep, *eh, t0, el;
	size_t n = 0, good = 0, cap, alike = 0, unflagged = 0, unflagged_good = 0;
	int c, json = 0, got;

	pca_locate_args_init(&a);
	while ((c = getopt_long(argc, argv, "jh", longopts, NULL)) != -1) {
		if (pca_locate_option(&a, c, optarg))
			continue;
		switch (c) {
		case O_MAX_M:
			if (cli_parse_double(optarg, &max_m) < 0 || !(max_m >= 0.0))
				cli_usage_error(_("--max-error-m must be a distance >= 0"));
			break;
		case O_MAX_DEG:
			if (cli_parse_double(optarg, &max_deg) < 0 || !(max_deg >= 0.0))
				cli_usage_error(_("--max-error-deg must be an angle >= 0"));
			break;
		case 'j': json = 1; break;
		case 'h': eval_usage(); return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 2)
		cli_usage_error(_("eval: expected a PCA file and a scan set"));
	pca = pca_load_or_fail(argv[optind]);
	pca_source_open(&src, argv[optind + 1], pca);
	if (!src.set)
		cli_usage_error(_("eval: %s is not a scan set (the truth comes from its poses)"),
				argv[optind + 1]);
	loc = pca_locator_or_fail(pca, &a, &world);
	cap = src.count ? src.count : 1;
	ep = malloc(cap * sizeof(*ep));
	eh = malloc(cap * sizeof(*eh));
	if (!ep || !eh)
		cli_fail(lm_error_set(LM_ENOMEM, "out of memory"), _("cannot evaluate"));
	cli_progress_start(&bar, _("evaluating"), src.count);
	el = 0.0;
	while (n < cap && source_next(&src, pca, r, &truth) > 0) {
		t0 = cli_now();
		if ((got = lm_pca_locate_places(loc, &res, r)) < 0)
			cli_fail(got, _("cannot localize scan %zu"), n);
		el += cli_now() - t0;
		cand = res.places[0];
		ep[n] = hypot(cand.pose.x - truth.x, cand.pose.y - truth.y);
		eh[n] = fabs(LM_RAD2DEG(lm_angle_wrap(cand.pose.theta - truth.theta)));
		if (!res.ambiguous)
			unflagged++;
		if (ep[n] <= max_m && eh[n] <= max_deg) {
			good++;
			if (!res.ambiguous)
				unflagged_good++;
		} else if (a.o.method != LM_PCA_PLAIN) {
			lm_pca_candidate at;

			/* A miss the world cannot tell: the place found explains
			 * the scan as well as the true one. */
			if (lm_pca_locate_at(loc, &at, r, &truth) < 0 ||
			    cand.score >= at.score - ALIKE_SCORE)
				alike++;
		}
		n++;
		cli_progress_update(&bar, n);
	}
	cli_progress_end(&bar);
	if (n == 0)
		cli_fail(LM_EEMPTY, _("%s holds no scan"), argv[optind + 1]);
	qsort(ep, n, sizeof(*ep), cmp_double);
	qsort(eh, n, sizeof(*eh), cmp_double);
	if (json)
		cli_printf_c("{\"scans\": %zu, \"method\": \"%s\", \"within\": %zu, "
			     "\"share\": %.4f, \"max_error_m\": %g, \"max_error_deg\": %g, "
			     "\"median_m\": %.4f, \"median_deg\": %.3f, \"p90_m\": %.4f, "
			     "\"p90_deg\": %.3f, \"ms_per_scan\": %.2f, \"alike\": %zu, "
			     "\"unflagged\": %zu, \"unflagged_within\": %zu}\n",
			     n, method_name(a.o.method), good,
			     (double)good / (double)n, max_m, max_deg, quantile(ep, n, 0.5),
			     quantile(eh, n, 0.5), quantile(ep, n, 0.9), quantile(eh, n, 0.9),
			     1e3 * el / (double)n, alike, unflagged, unflagged_good);
	else {
		cli_printf_c(_("scans:         %zu\n"), n);
		if (a.o.method == LM_PCA_PLAIN)
			cli_printf_c(_("method:        plain (occlusion %g m, trim %g)\n"),
				     a.o.occlusion_m, a.o.trim);
		else if (a.o.method == LM_PCA_VERIFIED)
			cli_printf_c(_("method:        verified (%zu candidates, %zu refined; occlusion %g m, trim %g)\n"),
				     a.o.candidates, a.o.refined, a.o.occlusion_m, a.o.trim);
		else
			cli_printf_c(_("method:        exhaustive (%zu poses kept, %zu refined)\n"),
				     a.o.exhaustive_keep, a.o.refined);
		cli_printf_c(_("within %g m and %g deg: %zu (%.1f %%)\n"), max_m, max_deg,
			     good, 100.0 * (double)good / (double)n);
		cli_printf_c(_("median error:  %.3f m, %.2f deg (90th percentile %.3f m, %.2f deg)\n"),
			     quantile(ep, n, 0.5), quantile(eh, n, 0.5), quantile(ep, n, 0.9),
			     quantile(eh, n, 0.9));
		if (a.o.method != LM_PCA_PLAIN) {
			cli_printf_c(_("missed where the world looks alike: %zu (the pose found aligns as well as the true one, to %.2f)\n"),
				     alike, ALIKE_SCORE);
			cli_printf_c(_("not flagged ambiguous: %zu, of which within the tolerances: %zu (%.1f %%)\n"),
				     unflagged, unflagged_good,
				     unflagged ? 100.0 * (double)unflagged_good / (double)unflagged : 0.0);
		}
		cli_printf_c(_("time per scan: %.1f ms\n"), 1e3 * el / (double)n);
	}
	free(ep);
	free(eh);
	pca_source_close(&src);
	lm_pca_locator_free(loc);
	lm_world_free(world);
	lm_pca_free(pca);
	return CLI_EXIT_OK;
}
