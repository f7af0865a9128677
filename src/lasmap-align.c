/* lasmap-align: align two scan files and print the motion found. */
#include "config.h"

#include <getopt.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"

static void usage(void)
{
	lm_align_options d = LM_ALIGN_OPTIONS_INIT;

	printf(_("Usage: %s [OPTION]... REF CUR\n"), cli_program());
	printf(_("Align the scan CUR to the scan REF and print CUR's pose in REF's frame\n"
		 "as one line \"dx dy dtheta_deg score\" (metres, degrees; x forward,\n"
		 "y left, angles counter-clockwise). Scan files are in the point format\n"
		 "(one \"x y\" per line) or the polar format (a \"POLAR N START_DEG\n"
		 "STEP_DEG MAX_RANGE_M\" line, then N readings), detected.\n\n"));
	printf(_("  -e, --estimate X Y THETA_DEG  the motion as far as known (default: 0 0 0,\n"
		 "                                as the GUI's empty dialog; or X,Y,THETA_DEG)\n"));
	printf(_("  -k, --k K                     angle segments from point i to i+K (default %u)\n"),
	       d.k);
	printf(_("  -w, --window-deg D            rotation search half-width (default %g)\n"),
	       d.window_deg);
	printf(_("  -m, --window-m M              shift search half-width (default %g)\n"),
	       d.window_m);
	printf(_("      --method histogram|refined\n"
		 "                                the original's histogram method, or the\n"
		 "                                refined one that checks several hypotheses\n"
		 "                                (default: refined, the more accurate)\n"));
	printf(_("      --projection-filter       first remove from each scan what the other\n"
		 "                                cannot see from the estimate (default: off)\n"));
	printf(_("  -j, --json                    print a JSON object instead\n"));
	printf(_("  -h, --help                    show this help and exit\n"));
	printf(_("  -V, --version                 show the version and exit\n\n"));
	printf(_("Exit status: 0 on success, 1 if a file cannot be read or the scans\n"
		 "cannot be aligned, 2 on bad usage.\n"));
}

static double parse_num(const char *what, const char *s)
{
	double v;

	if (cli_parse_double(s, &v) < 0 || !isfinite(v))
		cli_usage_error(_("%s: not a number: '%s'"), what, s);
	return v;
}

int main(int argc, char **argv)
{
	enum { OPT_METHOD = 256, OPT_PROJECTION };
	static const struct option longopts[] = {
		{ "estimate", required_argument, NULL, 'e' },
		{ "k", required_argument, NULL, 'k' },
		{ "window-deg", required_argument, NULL, 'w' },
		{ "window-m", required_argument, NULL, 'm' },
		{ "method", required_argument, NULL, OPT_METHOD },
		{ "projection-filter", no_argument, NULL, OPT_PROJECTION },
		{ "json", no_argument, NULL, 'j' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	lm_align_options o = LM_ALIGN_OPTIONS_INIT;
	lm_pose est = { 0.0, 0.0, 0.0 };
	int have_est = 0; /* none given: the aligner searches around zero */
	lm_align_result r;
	lm_scan *ref = NULL, *cur = NULL;
	int json = 0, c, rc;
	long k;

	cli_init("lasmap-align");
	while ((c = getopt_long(argc, argv, "e:k:w:m:jhV", longopts, NULL)) != -1) {
		switch (c) {
		case 'e':
		{
			double v[3];

			cli_parse_pose("--estimate", optarg, argc, argv, &optind, v);
			est.x = v[0];
			est.y = v[1];
			est.theta = LM_DEG2RAD(v[2]);
			have_est = 1;
			break;
		}
		case 'k':
			if (cli_parse_long(optarg, 1, 100, &k) < 0)
				cli_usage_error(_("--k must be a whole number from 1 to 100"));
			o.k = (unsigned int)k;
			break;
		case 'w':
			o.window_deg = parse_num("--window-deg", optarg);
			break;
		case 'm':
			o.window_m = parse_num("--window-m", optarg);
			break;
		case OPT_METHOD:
			if (!strcmp(optarg, "histogram"))
				o.method = LM_ALIGN_HISTOGRAM;
			else if (!strcmp(optarg, "refined"))
				o.method = LM_ALIGN_REFINED;
			else
				cli_usage_error(_("--method must be 'histogram' or 'refined'"));
			break;
		case OPT_PROJECTION:
			o.projection_filter = 1;
			break;
		case 'j':
			json = 1;
			break;
		case 'h':
			usage();
			return CLI_EXIT_OK;
		case 'V':
			printf("lasmap-align (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default:
			cli_bad_option(argv);
		}
	}
	if (argc - optind != 2)
		cli_usage_error(_("expected two scan files, REF and CUR"));
	{
		lm_aligner *al;

		if ((rc = lm_aligner_new(&al, &o)) < 0)
			cli_usage_error("%s", lm_error_detail());
		lm_aligner_free(al);
	}
	if ((rc = lm_scan_load(&ref, argv[optind], LM_SCAN_FORMAT_AUTO)) < 0)
		cli_fail(rc, _("cannot read the reference scan"));
	if ((rc = lm_scan_load(&cur, argv[optind + 1], LM_SCAN_FORMAT_AUTO)) < 0)
		cli_fail(rc, _("cannot read the current scan"));
	if ((rc = lm_align(&r, ref, cur, have_est ? &est : NULL, &o)) < 0)
		cli_fail(rc, _("cannot align %s to %s"), argv[optind + 1], argv[optind]);
	/* A zero score is no alignment: nothing of CUR lands on REF (an
	 * estimate far off, say), and the pose printed would be a guess. */
	if (!(r.score > 0.0)) {
		fprintf(stderr, _("%s: cannot align %s to %s: they do not overlap at the pose found (score 0); try a nearer --estimate\n"),
			cli_program(), argv[optind + 1], argv[optind]);
		lm_scan_free(ref);
		lm_scan_free(cur);
		return CLI_EXIT_FAILURE;
	}
	if (json)
		cli_printf_c("{\"dx\": %.4f, \"dy\": %.4f, \"dtheta_deg\": %.3f, "
			     "\"score\": %.3f, \"matched\": %zu, \"points\": %zu, "
			     "\"main_direction_deg\": %.2f, \"rotation_peak_deg\": %.2f, "
			     "\"method\": \"%s\"}\n",
			     r.pose.x, r.pose.y, LM_RAD2DEG(r.pose.theta), r.score,
			     r.matched, r.points, LM_RAD2DEG(r.main_direction),
			     LM_RAD2DEG(r.rotation_peak),
			     o.method == LM_ALIGN_REFINED ? "refined" : "histogram");
	else
		cli_printf_c("%.4f %.4f %.3f %.3f\n", r.pose.x, r.pose.y,
			     LM_RAD2DEG(r.pose.theta), r.score);
	lm_scan_free(ref);
	lm_scan_free(cur);
	return CLI_EXIT_OK;
}
