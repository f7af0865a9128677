/* lasmap-lms: initialise a SICK LMS 2xx and print its scans. */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <locale.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"
#include "lm-sick.h"

static volatile sig_atomic_t stop_flag;

static void on_signal(int sig)
{
	(void)sig;
	stop_flag = 1;
}

static void usage(void)
{
	printf(_("Usage: lasmap-lms [OPTION]... DEVICE\n"
		 "Initialise a SICK LMS 2xx on the serial port DEVICE (or an lms-emulator\n"
		 "pty) and print its scans in the polar scan format: a line\n"
		 "\"POLAR N START_DEG STEP_DEG MAX_M\", then the N ranges (m), with max, none\n"
		 "and dazzle for rays without a reading.\n"
		 "\n"
		 "  -b, --baud=RATE         rate to run at: 9600, 19200, 38400 or 500000\n"
		 "                          (default 38400; 500000 needs RS-422)\n"
		 "  -f, --fov=DEG           field of view: 180 or 100 (default 180)\n"
		 "  -r, --resolution=DEG    angular step: 1, 0.5 or 0.25 (0.25 with 100 only;\n"
		 "                          default 0.5)\n"
		 "  -u, --units=UNITS       cm (1 cm steps, 80 m) or mm (1 mm, 8 m)\n"
		 "                          (default cm, the original's range_res 10)\n"
		 "  -i, --interlaced        stream each mirror revolution and assemble the\n"
		 "                          interlaced scans here (default off); at 0.5\n"
		 "                          and 0.25 degrees only at 500000 baud\n"
		 "  -n, --count=N           scans to print, 0 for no limit (default 1)\n"
		 "  -t, --timeout=MS        longest wait for a scan (default 2000)\n"
		 "  -R, --reconnect=SECONDS when the device goes away, wait this long for it\n"
		 "                          to come back (default 0: stop with an error)\n"
		 "  -s, --stats             print the driver's counters on standard error\n"
		 "                          at the end (default off)\n"
		 "  -h, --help              show this help and exit\n"
		 "  -V, --version           show the version and exit\n"
		 "\n"
		 "Exit status: 0 on success, 1 if the scanner cannot be used, 2 for a usage\n"
		 "error.\n"));
}

/* 0, or -1 when standard output is gone (errno says why). */
static int print_scan(const lm_scan *s, locale_t c_loc)
{
	static const char *const words[] = { "", "max", "none", "dazzle", "filtered" };
	locale_t old = uselocale(c_loc);
	size_t i, n = lm_scan_size(s);

	printf("POLAR %zu %.9g %.9g %.9g\n", n, LM_RAD2DEG(lm_scan_start_angle(s)),
	       LM_RAD2DEG(lm_scan_step(s)), lm_scan_max_range(s));
	for (i = 0; i < n; i++) {
		lm_ray_status st = lm_scan_status(s, i);

		if (st == LM_RAY_VALID)
			printf("%s%.6g", i ? " " : "", lm_scan_range(s, i));
		else
			printf("%s%s", i ? " " : "", words[st]);
	}
	putchar('\n');
	uselocale(old);
	return fflush(stdout) == 0 && !ferror(stdout) ? 0 : -1;
}

int main(int argc, char **argv)
{
	static const struct option longopts[] = {
		{ "baud", required_argument, NULL, 'b' },
		{ "fov", required_argument, NULL, 'f' },
		{ "resolution", required_argument, NULL, 'r' },
		{ "units", required_argument, NULL, 'u' },
		{ "interlaced", no_argument, NULL, 'i' },
		{ "count", required_argument, NULL, 'n' },
		{ "timeout", required_argument, NULL, 't' },
		{ "reconnect", required_argument, NULL, 'R' },
		{ "stats", no_argument, NULL, 's' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	lm_sick_options o = LM_SICK_OPTIONS_INIT;
	long count = 1, timeout = 2000, l, done = 0;
	double reconnect_s = 0.0, d;
	int c, rc, stats = 0;
	locale_t c_loc;
	lm_sick *s;

	cli_init("lasmap-lms");
	while ((c = getopt_long(argc, argv, "b:f:r:u:in:t:R:shV", longopts, NULL)) != -1) {
		switch (c) {
		case 'b':
			if (cli_parse_long(optarg, 1, 1000000, &l) < 0)
				cli_usage_error(_("bad rate '%s'"), optarg);
			o.baud = l;
			break;
		case 'f':
			if (cli_parse_long(optarg, 100, 180, &l) < 0 || (l != 100 && l != 180))
				cli_usage_error(_("the field of view is 180 or 100: '%s'"), optarg);
			o.fov_deg = (int)l;
			break;
		case 'r':
			if (cli_parse_double(optarg, &d) < 0 ||
			    (d != 1.0 && d != 0.5 && d != 0.25))
				cli_usage_error(_("the resolution is 1, 0.5 or 0.25: '%s'"), optarg);
			o.res_cdeg = (int)(d * 100.0 + 0.5);
			break;
		case 'u':
			if (strcmp(optarg, "cm") == 0)
				o.units = LM_SICK_UNITS_CM_80M;
			else if (strcmp(optarg, "mm") == 0)
				o.units = LM_SICK_UNITS_MM_8M;
			else
				cli_usage_error(_("the units are cm or mm: '%s'"), optarg);
			break;
		case 'i':
			o.interlaced = 1;
			break;
		case 'n':
			if (cli_parse_long(optarg, 0, 1000000000L, &count) < 0)
				cli_usage_error(_("bad count '%s'"), optarg);
			break;
		case 't':
			if (cli_parse_long(optarg, 1, 3600000L, &timeout) < 0)
				cli_usage_error(_("bad timeout '%s'"), optarg);
			break;
		case 'R':
			if (cli_parse_double(optarg, &reconnect_s) < 0 || !(reconnect_s >= 0.0))
				cli_usage_error(_("bad reconnect time '%s'"), optarg);
			break;
		case 's':
			stats = 1;
			break;
		case 'h':
			usage();
			return CLI_EXIT_OK;
		case 'V':
			printf("lasmap-lms (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default:
			cli_bad_option(argv);
		}
	}
	if (optind + 1 != argc)
		cli_usage_error(_("one DEVICE is needed"));
	c_loc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
	if ((rc = lm_sick_open(&s, argv[optind], &o)) < 0)
		cli_fail(rc, _("cannot use the scanner"));
	signal(SIGINT, on_signal);
	signal(SIGTERM, on_signal);
	/* A reader that goes away (| head) must not kill us before the
	 * scanner is put back to its power-on rate and stopped. */
	signal(SIGPIPE, SIG_IGN);
	while (!stop_flag && (count == 0 || done < count)) {
		lm_scan *scan = NULL;

		rc = lm_sick_read_scan(&scan, s, (int)timeout);
		if (rc == LM_ENODEV && reconnect_s > 0.0) {
			cli_warn("%s", lm_error_detail());
			rc = lm_sick_reconnect(s, (int)(reconnect_s * 1000.0));
			if (rc == 0)
				continue;
		}
		if (rc < 0) {
			lm_sick_close(s);
			cli_fail(rc, _("reading scans"));
		}
		if (print_scan(scan, c_loc) < 0) {
			int e = errno;

			lm_scan_free(scan);
			lm_sick_close(s);
			if (e == EPIPE) {
				/* Die as a pipeline expects, the scanner restored. */
				signal(SIGPIPE, SIG_DFL);
				raise(SIGPIPE);
			}
			cli_fail(LM_EIO, _("cannot write the scans: %s"), strerror(e));
		}
		lm_scan_free(scan);
		done++;
	}
	if (stats) {
		lm_sick_stats st = lm_sick_stats_get(s);

		fprintf(stderr, _("scans %llu, telegrams %llu, lost %llu, bad frames %llu, "
				  "dropped bytes %llu, rejected %llu\n"),
			(unsigned long long)st.scans, (unsigned long long)st.telegrams,
			(unsigned long long)st.dropped_telegrams,
			(unsigned long long)st.bad_frames,
			(unsigned long long)st.dropped_bytes, (unsigned long long)st.rejected);
	}
	lm_sick_close(s);
	freelocale(c_loc);
	return CLI_EXIT_OK;
}
