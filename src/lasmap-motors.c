/* lasmap-motors: probe and drive an MD22 motor controller by hand, on a
 * Linux I2C adapter or on the simulated bus. */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include <lasmap.h>

#include "cli.h"
#include "lm-drive.h"
#include "lm-i2c.h"
#include "lm-md22-sim.h"
#include "lm-md22.h"

/* While driving, the command is refreshed this often (well inside the
 * deadman's time, so the motors keep going until the end). */
enum { REFRESH_MS = 100 };

typedef struct opts {
	const char *device;
	int sim;
	unsigned address;
	double speed_pct;
	double duration_s;
	lm_drive_options drive;
	char **args; /* the command and its arguments */
	int nargs;
} opts;

static void usage(void)
{
	printf(_("Usage: %s [OPTION]... COMMAND [ARG]...\n"), cli_program());
	puts(_("Probe and drive a Devantech MD22 motor controller over I2C."));
	puts("");
	puts(_("Commands:"));
	puts(_("  probe              read the MD22's software revision"));
	puts(_("  regs               show its eight registers"));
	puts(_("  pad NAME           a navigation-pad command: forward, back, forward-left,\n"
	       "                     forward-right, back-left, back-right, spin-left,\n"
	       "                     spin-right or stop (the original's names work too)"));
	puts(_("  velocity V W       drive at V m/s forward and W rad/s counter-clockwise"));
	puts(_("  stop               command stop"));
	puts("");
	puts(_("Options:"));
	puts(_("  -d, --device=PATH        I2C adapter (default /dev/i2c-1)"));
	puts(_("      --sim                use a simulated MD22 instead of a device"));
	puts(_("  -a, --address=ADDR       7-bit MD22 address, 0x58-0x5F (default 0x58)"));
	/* xgettext:no-c-format */
	puts(_("  -s, --speed=PERCENT      pad speed, % of the maximum (default 50)"));
	puts(_("  -t, --duration=SECONDS   drive this long, then stop (default 1)"));
	puts(_("  -b, --wheel-base=METRES  distance between the wheels (default 0.40)"));
	puts(_("  -m, --max-speed=M/S      wheel speed at full output (default 0.50)"));
	puts(_("  -A, --accel=N            MD22 acceleration register, 0-255 (default 20)"));
	puts(_("  -h, --help               show this help and exit"));
	puts(_("  -V, --version            show the version and exit"));
	puts("");
	puts(_("The motors stop when the command ends, on any bus error, and if the\n"
	       "program stops refreshing the command for 500 ms."));
}

static double number(const char *s, const char *what)
{
	double v;

	if (cli_parse_double(s, &v) < 0)
		cli_usage_error(_("%s: '%s' is not a number"), what, s);
	return v;
}

static void parse(int argc, char **argv, opts *o)
{
	static const struct option longopts[] = {
		{ "device", required_argument, NULL, 'd' },
		{ "sim", no_argument, NULL, 'S' },
		{ "address", required_argument, NULL, 'a' },
		{ "speed", required_argument, NULL, 's' },
		{ "duration", required_argument, NULL, 't' },
		{ "wheel-base", required_argument, NULL, 'b' },
		{ "max-speed", required_argument, NULL, 'm' },
		{ "accel", required_argument, NULL, 'A' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	unsigned long a;
	char *end;
	long n;
	int c;

	/* Operands are kept in order, in place (argv[0] is ours to reuse):
	 * "velocity -0.2 0" takes a negative number as an argument. */
	o->args = argv + 1;
	o->nargs = 0;
	while ((c = cli_getopt(argc, argv, "-d:a:s:t:b:m:A:hV", longopts)) != -1) {
		switch (c) {
		case 1: o->args[o->nargs++] = optarg; break;
		case 'd': o->device = optarg; break;
		case 'S': o->sim = 1; break;
		case 'a':
			errno = 0;
			a = strtoul(optarg, &end, 0);
			if (*optarg == '\0' || *end != '\0' || *optarg == '-')
				cli_usage_error(_("--address: '%s' is not a number"), optarg);
			/* Not cut to an unsigned: 0x100000058 is not 0x58. */
			if (errno == ERANGE || a > 0xFF)
				cli_usage_error(_("--address: %s is not an I2C address (the MD22's are 0x58-0x5F)"),
						optarg);
			o->address = (unsigned)a;
			break;
		case 's': o->speed_pct = number(optarg, "--speed"); break;
		case 't':
			o->duration_s = number(optarg, "--duration");
			if (!(o->duration_s >= 0.0 && o->duration_s <= 3600.0))
				cli_usage_error(_("--duration must be 0 to 3600 s"));
			break;
		case 'b': o->drive.wheel_base_m = number(optarg, "--wheel-base"); break;
		case 'm': o->drive.max_wheel_speed_mps = number(optarg, "--max-speed"); break;
		case 'A':
			if (cli_parse_long(optarg, 0, 255, &n) < 0)
				cli_usage_error(_("--accel must be a whole number 0-255"));
			o->drive.accel = (unsigned)n;
			break;
		case 'h': usage(); exit(CLI_EXIT_OK);
		case 'V': printf("lasmap-motors (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION); exit(CLI_EXIT_OK);
		default: cli_bad_option(argv);
		}
	}
	while (optind < argc)
		o->args[o->nargs++] = argv[optind++];
	if (o->nargs == 0)
		cli_usage_error(_("no command given"));
	if (!(o->speed_pct >= 0.0 && o->speed_pct <= 100.0))
		cli_usage_error(_("--speed must be 0 to 100 %%"));
	if (lm_drive_options_check(&o->drive) < 0 || lm_md22_check_address(o->address) < 0)
		cli_usage_error("%s", lm_error_detail());
}

static void print_regs(lm_md22 *m)
{
	static const char *names[LM_MD22_NREGS] = {
		"mode", "speed1", "speed2", "accel", "unused", "unused", "unused", "revision"
	};
	uint8_t regs[LM_MD22_NREGS];
	int rc, i;

	if ((rc = lm_md22_read_regs(m, regs)) < 0)
		cli_fail(rc, _("cannot read the registers"));
	for (i = 0; i < LM_MD22_NREGS; i++)
		printf("  %d %-8s %3u (0x%02X)\n", i, names[i], regs[i], regs[i]);
}

static void sleep_s(double s)
{
	struct timespec ts;

	ts.tv_sec = (time_t)s;
	ts.tv_nsec = (long)((s - (double)ts.tv_sec) * 1e9);
	nanosleep(&ts, NULL);
}

/* Keep the command in force for the duration, then stop. */
static void drive_for(lm_drive *d, lm_md22 *m, double duration_s, double max_mps)
{
	lm_drive_status st;
	double t0 = cli_now(), left;
	int rc;

	lm_drive_get_status(d, &st);
	/* MD22 levels (-128..127), each wheel's ground speed, the robot's. */
	printf(_("left %d (%.3f m/s), right %d (%.3f m/s): %.3f m/s forward, %.3f rad/s turning%s\n"),
	       st.level_left, st.level_left * max_mps / LM_DRIVE_MAX_LEVEL,
	       st.level_right, st.level_right * max_mps / LM_DRIVE_MAX_LEVEL,
	       st.v_mps, st.w_radps, st.clamped ? _(", cut by the speed limit") : "");
	print_regs(m);
	while ((left = duration_s - (cli_now() - t0)) > 0) {
		sleep_s(left < REFRESH_MS / 1000.0 ? left : REFRESH_MS / 1000.0);
		if ((rc = lm_drive_refresh(d)) < 0)
			cli_fail(rc, _("motors stopped"));
	}
	if ((rc = lm_drive_stop(d)) < 0)
		cli_fail(rc, _("cannot stop the motors"));
	puts(_("stopped"));
}

static void run(const opts *o, lm_md22 *m, int argc, char **argv)
{
	const char *cmd = argv[0];
	lm_drive_pad_cmd pad = LM_DRIVE_PAD_STOP;
	lm_drive *d;
	unsigned rev;
	double v = 0.0, w = 0.0;
	int rc;

	if (strcmp(cmd, "probe") == 0 || strcmp(cmd, "regs") == 0) {
		if (argc != 1)
			cli_usage_error(_("%s takes no arguments"), cmd);
		if ((rc = lm_md22_probe(m, &rev)) < 0)
			cli_fail(rc, _("probe failed"));
		printf(_("MD22 at 0x%02X: software revision %u\n"), lm_md22_address(m), rev);
		if (cmd[0] == 'r')
			print_regs(m);
		return;
	}
	if (strcmp(cmd, "pad") == 0) {
		if (argc != 2)
			cli_usage_error(_("pad takes one command name"));
		if (lm_drive_pad_parse(argv[1], &pad) < 0)
			cli_usage_error("%s", lm_error_detail());
	} else if (strcmp(cmd, "velocity") == 0) {
		if (argc != 3)
			cli_usage_error(_("velocity takes V (m/s) and W (rad/s)"));
		v = number(argv[1], "V");
		w = number(argv[2], "W");
	} else if (strcmp(cmd, "stop") != 0) {
		cli_usage_error(_("unknown command '%s'"), cmd);
	} else if (argc != 1) {
		cli_usage_error(_("%s takes no arguments"), cmd);
	}
	if ((rc = lm_drive_new(&d, m, &o->drive)) < 0)
		cli_fail(rc, _("cannot start the motors"));
	if (cmd[0] == 'p')
		rc = lm_drive_pad(d, pad, o->speed_pct);
	else if (cmd[0] == 'v')
		rc = lm_drive_velocity(d, v, w);
	else
		rc = lm_drive_stop(d);
	if (rc < 0)
		cli_fail(rc, _("command failed"));
	if (cmd[0] == 's') {
		puts(_("stopped"));
		print_regs(m);
	} else {
		drive_for(d, m, o->duration_s, o->drive.max_wheel_speed_mps);
	}
	lm_drive_free(d);
}

int main(int argc, char **argv)
{
	opts o = { "/dev/i2c-1", 0, LM_MD22_ADDR_MIN, 50.0, 1.0, LM_DRIVE_OPTIONS_INIT, NULL, 0 };
	lm_md22_sim *sim = NULL;
	lm_i2c_bus *bus;
	lm_md22 *m;
	int rc;

	cli_init("lasmap-motors");
	parse(argc, argv, &o);
	if (o.sim) {
		if ((rc = lm_md22_sim_new(&sim, NULL)) < 0 || (rc = lm_i2c_open_sim(&bus, "sim")) < 0)
			cli_fail(rc, _("cannot make the simulated bus"));
		/* The simulated MD22 sits where the user's address points. */
		if ((rc = lm_i2c_sim_attach(bus, o.address, sim)) < 0)
			cli_fail(rc, _("cannot make the simulated bus"));
	} else if ((rc = lm_i2c_open_linux(&bus, o.device)) < 0) {
		cli_fail(rc, _("cannot open the I2C adapter"));
	}
	if ((rc = lm_md22_new(&m, bus, o.address)) < 0)
		cli_fail(rc, _("cannot use the MD22"));
	run(&o, m, o.nargs, o.args);
	lm_md22_free(m);
	lm_i2c_free(bus);
	lm_md22_sim_free(sim);
	return CLI_EXIT_OK;
}
