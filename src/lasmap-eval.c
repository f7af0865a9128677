/* lasmap-eval: the relation metric of a trajectory against ground truth. */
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
	printf(_("Usage: %s [OPTION]... TRAJECTORY RELATIONS\n"), cli_program());
	printf(_("Compare the relative motions of TRAJECTORY (\"timestamp x y theta\" per\n"
		 "line) with the ground-truth RELATIONS (\"t1 t2 dx dy dz droll dpitch\n"
		 "dyaw\" per line, Kümmerle et al. 2009): for every relation, take the\n"
		 "poses nearest in time to t1 and t2 (within --max-dt), compute the\n"
		 "estimated motion between them, and print the mean and standard\n"
		 "deviation of the translational (m) and rotational (deg) errors.\n\n"));
	printf(_("      --max-dt S      timestamp matching tolerance (default 0.001 s)\n"));
	printf(_("  -j, --json          print a JSON object instead\n"));
	printf(_("  -h, --help          show this help and exit\n"));
	printf(_("  -V, --version       show the version and exit\n\n"));
	printf(_("Exit status: 0 on success, 1 on unreadable input or when no relation\n"
		 "matches, 2 on bad usage.\n"));
}

int main(int argc, char **argv)
{
	enum { O_MAXDT = 256 };
	static const struct option longopts[] = {
		{ "max-dt", required_argument, NULL, O_MAXDT },
		{ "json", no_argument, NULL, 'j' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	lm_stamped_pose *traj;
	lm_relation *rel;
	lm_relation_stats s;
	size_t nt, nr;
	double max_dt = 0.001;
	int json = 0, c, rc;

	cli_init("lasmap-eval");
	while ((c = getopt_long(argc, argv, "jhV", longopts, NULL)) != -1) {
		switch (c) {
		case O_MAXDT:
			if (cli_parse_double(optarg, &max_dt) < 0 || !(max_dt >= 0.0) ||
			    !isfinite(max_dt))
				cli_usage_error(_("--max-dt must be a number of seconds >= 0"));
			break;
		case 'j': json = 1; break;
		case 'h': usage(); return CLI_EXIT_OK;
		case 'V':
			printf("lasmap-eval (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default: cli_bad_option(argv);
		}
	}
	if (argc - optind != 2)
		cli_usage_error(_("expected TRAJECTORY and RELATIONS"));
	if ((rc = lm_trajectory_load(&traj, &nt, argv[optind])) < 0)
		cli_fail(rc, _("cannot read the trajectory"));
	if ((rc = lm_relations_load(&rel, &nr, argv[optind + 1])) < 0)
		cli_fail(rc, _("cannot read the relations"));
	if ((rc = lm_relations_evaluate(&s, traj, nt, rel, nr, max_dt)) < 0)
		cli_fail(rc, _("cannot evaluate %s"), argv[optind]);
	if (json)
		cli_printf_c("{\"relations\": %zu, \"matched\": %zu, "
			     "\"trans_mean_m\": %.4f, \"trans_std_m\": %.4f, "
			     "\"rot_mean_deg\": %.3f, \"rot_std_deg\": %.3f, "
			     "\"trans_max_m\": %.4f, \"rot_max_deg\": %.3f}\n",
			     s.total, s.matched, s.trans_mean, s.trans_std,
			     LM_RAD2DEG(s.rot_mean), LM_RAD2DEG(s.rot_std), s.trans_max,
			     LM_RAD2DEG(s.rot_max));
	else {
		cli_printf_c(_("relations matched: %zu of %zu\n"), s.matched, s.total);
		cli_printf_c(_("translational error: %.4f +- %.4f m (max %.4f)\n"),
			     s.trans_mean, s.trans_std, s.trans_max);
		cli_printf_c(_("rotational error:    %.3f +- %.3f deg (max %.3f)\n"),
			     LM_RAD2DEG(s.rot_mean), LM_RAD2DEG(s.rot_std),
			     LM_RAD2DEG(s.rot_max));
	}
	free(traj);
	free(rel);
	return CLI_EXIT_OK;
}
