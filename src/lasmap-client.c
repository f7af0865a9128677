/* lasmap-client: talk to the robot server (lasmapd) from a shell: print
 * scans, take a photoscan, show the position, drive. */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "cli.h"

typedef struct opts {
	const char *server;
	const char *token_file;
	double timeout_s;
	double duration_s;
	double speed_pct;
	int have_duration, have_speed;
} opts;

/* SIGINT/SIGTERM while driving: stop the robot, then exit. */
static volatile sig_atomic_t interrupted;

static void on_signal(int sig)
{
	(void)sig;
	interrupted = 1;
}

static void usage(void)
{
	printf(_("Usage: %s [OPTION]... COMMAND [ARG]...\n"), cli_program());
	puts(_("Talk to the LasMap robot server (lasmapd): scans, position, motors."));
	puts("");
	puts(_("Commands:"));
	puts(_("  scans N            print N scans in the polar scan format, a blank line\n"
	       "                     between them"));
	puts(_("  photoscan FILE     save one scan to FILE (polar scan format)"));
	puts(_("  state              print the position: x y theta_deg v w holder"));
	puts(_("  drive V W          drive at V m/s and W rad/s (counter-clockwise) for\n"
	       "                     --duration, then stop"));
	puts(_("  pad NAME           a navigation-pad command at --speed for --duration:\n"
	       "                     forward-left, forward, forward-right, left, stop,\n"
	       "                     right, back-left, back, back-right"));
	puts("");
	puts(_("Options:"));
	puts(_("  -s, --server=HOST:PORT   the server (default 127.0.0.1:7780)"));
	puts(_("  -k, --token-file=FILE    read the server's token from FILE"));
	puts(_("  -T, --timeout=SECONDS    give up connecting or waiting after this long\n"
	       "                           (default 5)"));
	puts(_("  -t, --duration=SECONDS   how long drive and pad last (default 1)"));
	/* xgettext:no-c-format */
	puts(_("  -p, --speed=PERCENT      pad speed, % of the maximum (default 50)"));
	puts(_("  -h, --help               show this help and exit"));
	puts(_("  -V, --version            show the version and exit"));
	puts("");
	puts(_("drive and pad hold the motors while they run and refresh the command;\n"
	       "the server stops the motors if the program dies or the network fails."));
}

static double number(const char *s, const char *what, double lo, double hi)
{
	double v;

	if (cli_parse_double(s, &v) < 0)
		cli_usage_error(_("%s: '%s' is not a number"), what, s);
	if (!(v >= lo && v <= hi))
		cli_usage_error(_("%s must be between %g and %g"), what, lo, hi);
	return v;
}

/* Options may come after the command ("drive V W --duration S"), and
 * negative numbers are arguments, not options: the options are set apart
 * first, then read by getopt; the rest is the command. */
static int takes_value(const char *arg)
{
	static const char *const with[] = { "--server", "--token-file", "--timeout",
					     "--duration", "--speed" };
	size_t i;

	if (arg[1] != '-')
		return arg[2] == '\0' && strchr("skTtp", arg[1]) != NULL;
	for (i = 0; i < sizeof(with) / sizeof(with[0]); i++)
		if (strcmp(arg, with[i]) == 0)
			return 1;
	return 0;
}

static void parse(int argc, char **argv, opts *o, char ***cmd, int *ncmd)
{
	static const struct option longopts[] = {
		{ "server", required_argument, NULL, 's' },
		{ "token-file", required_argument, NULL, 'k' },
		{ "timeout", required_argument, NULL, 'T' },
		{ "duration", required_argument, NULL, 't' },
		{ "speed", required_argument, NULL, 'p' },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	char **optv = calloc((size_t)argc + 1, sizeof(char *));
	char **args = calloc((size_t)argc + 1, sizeof(char *));
	int nopt = 1, nargs = 0, i, c;

	if (!optv || !args)
		cli_fail(LM_ENOMEM, _("out of memory"));
	optv[0] = argv[0];
	for (i = 1; i < argc; i++) {
		const char *a = argv[i];

		if (strcmp(a, "--") == 0) {
			while (++i < argc)
				args[nargs++] = argv[i];
		} else if (a[0] == '-' && (a[1] == '-' || (a[1] >= 'a' && a[1] <= 'z') ||
					   (a[1] >= 'A' && a[1] <= 'Z'))) {
			optv[nopt++] = argv[i];
			if (takes_value(a) && i + 1 < argc)
				optv[nopt++] = argv[++i];
		} else {
			args[nargs++] = argv[i];
		}
	}
	while ((c = getopt_long(nopt, optv, "s:k:T:t:p:hV", longopts, NULL)) != -1) {
		switch (c) {
		case 's': o->server = optarg; break;
		case 'k': o->token_file = optarg; break;
		case 'T': o->timeout_s = number(optarg, "--timeout", 0.01, 3600); break;
		case 't':
			o->duration_s = number(optarg, "--duration", 0, 3600);
			o->have_duration = 1;
			break;
		case 'p':
			o->speed_pct = number(optarg, "--speed", 0, 100);
			o->have_speed = 1;
			break;
		case 'h': usage(); exit(CLI_EXIT_OK);
		case 'V':
			printf("lasmap-client (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			exit(CLI_EXIT_OK);
		default: cli_usage_error(_("unknown option"));
		}
	}
	if (optind < nopt)
		cli_usage_error(_("unexpected argument '%s'"), optv[optind]);
	free(optv);
	if (nargs == 0)
		cli_usage_error(_("no command given"));
	*cmd = args;
	*ncmd = nargs;
}

/* The token: the file's first line, without its line end. */
static char *read_token(const char *path)
{
	char buf[1024];
	FILE *f = fopen(path, "r");
	size_t n;

	if (!f) {
		fprintf(stderr, _("%s: cannot read the token file %s: %s\n"), cli_program(),
			path, strerror(errno));
		exit(CLI_EXIT_FAILURE);
	}
	n = fread(buf, 1, sizeof(buf) - 1, f);
	fclose(f);
	buf[n] = '\0';
	buf[strcspn(buf, "\r\n")] = '\0';
	if (!*buf) {
		fprintf(stderr, _("%s: the token file %s is empty\n"), cli_program(), path);
		exit(CLI_EXIT_FAILURE);
	}
	return strdup(buf);
}

static int timeout_ms(const opts *o)
{
	return (int)(o->timeout_s * 1000.0);
}

static lm_client *connect_server(const opts *o, char *token)
{
	lm_client_options co = LM_CLIENT_OPTIONS_INIT;
	lm_client *c;
	int rc;

	co.token = token;
	co.client_name = "lasmap-client";
	co.connect_timeout_ms = timeout_ms(o);
	if ((rc = lm_client_new(&c, o->server, &co)) < 0)
		cli_usage_error("%s", lm_error_detail());
	if ((rc = lm_client_connect(c, timeout_ms(o))) < 0)
		cli_fail(rc, _("cannot connect to %s"), o->server);
	return c;
}

/* The next event of @p type; errors and a lost server end the program. */
static void next_of(lm_client *c, const opts *o, lm_client_event *ev,
		    lm_client_event_type type)
{
	double end = cli_now() + o->timeout_s;
	int rc;

	for (;;) {
		while (lm_client_next_event(c, ev) == 1) {
			if (ev->type == type)
				return;
			if (ev->type == LM_CLIENT_EV_ERROR) {
				fprintf(stderr, _("%s: the server refused: %s\n"), cli_program(),
					ev->text);
				exit(CLI_EXIT_FAILURE);
			}
			if (ev->type == LM_CLIENT_EV_DISCONNECTED) {
				fprintf(stderr, _("%s: connection lost: %s\n"), cli_program(),
					ev->text);
				exit(CLI_EXIT_FAILURE);
			}
		}
		rc = lm_client_wait(c, (int)((end - cli_now()) * 1000.0) + 1);
		if (rc == LM_ETIMEOUT || cli_now() >= end) {
			fprintf(stderr, _("%s: nothing came from %s for %g s\n"), cli_program(),
				o->server, o->timeout_s);
			exit(CLI_EXIT_FAILURE);
		}
		if (rc < 0)
			cli_fail(rc, _("connection lost"));
	}
}

static void request(lm_client *c, const opts *o, int rc, const char *what)
{
	if (rc == 0)
		rc = lm_client_request_wait(c, lm_client_last_request(c), timeout_ms(o));
	if (rc < 0)
		cli_fail(rc, "%s", what);
}

static void print_polar(const lm_scan *s)
{
	static const char *words[] = { "", "max", "none", "dazzle", "filtered" };
	size_t i, n = lm_scan_size(s);

	cli_printf_c("POLAR %zu %.9g %.9g %.9g\n", n, LM_RAD2DEG(lm_scan_start_angle(s)),
		     LM_RAD2DEG(lm_scan_step(s)), lm_scan_max_range(s));
	for (i = 0; i < n; i++) {
		lm_ray_status st = lm_scan_status(s, i);

		if (st == LM_RAY_VALID)
			cli_printf_c("%s%.6g", i ? " " : "", lm_scan_range(s, i));
		else
			cli_printf_c("%s%s", i ? " " : "", words[st]);
	}
	cli_printf_c("\n");
}

static void cmd_scans(lm_client *c, const opts *o, long n, const char *file)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	long i;
	int rc;

	request(c, o, lm_client_subscribe(c, LM_DEVICE_LASER), _("cannot subscribe to the laser"));
	for (i = 0; i < n; i++) {
		next_of(c, o, &ev, LM_CLIENT_EV_SCAN);
		if (file) {
			if ((rc = lm_scan_save_polar(ev.scan, file)) < 0)
				cli_fail(rc, _("cannot save the scan"));
			break;
		}
		if (i)
			cli_printf_c("\n");
		print_polar(ev.scan);
	}
	lm_client_event_clear(&ev);
	if (fflush(stdout) != 0 || ferror(stdout))
		cli_fail(LM_EIO, _("cannot write the scans"));
}

static void cmd_state(lm_client *c, const opts *o)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	const lm_client_position *p = &ev.position;

	request(c, o, lm_client_subscribe(c, LM_DEVICE_POSITION),
		_("cannot subscribe to the position"));
	next_of(c, o, &ev, LM_CLIENT_EV_POSITION);
	cli_printf_c("%.4f %.4f %.3f %.4f %.4f %s\n", p->odometry.x, p->odometry.y,
		     LM_RAD2DEG(p->odometry.theta), p->v_mps, p->w_radps,
		     *p->holder ? p->holder : "-");
}

/* Hold the motors, keep the command going for the duration (the library
 * re-sends it), stop and release. */
static void cmd_move(lm_client *c, const opts *o, int pad, lm_pad_cmd cmd, double v,
		     double w)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	struct sigaction sa;
	double end;
	int rc, failed = 0;

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	request(c, o, lm_client_acquire_motors(c), _("cannot take the motors"));
	request(c, o, pad ? lm_client_pad(c, cmd, o->speed_pct) : lm_client_velocity(c, v, w),
		_("the command was refused"));
	end = cli_now() + o->duration_s;
	while (!interrupted && !failed && cli_now() < end) {
		rc = lm_client_wait(c, (int)((end - cli_now()) * 1000.0) + 1);
		if (rc < 0 && rc != LM_ETIMEOUT)
			cli_fail(rc, _("connection lost"));
		while (lm_client_next_event(c, &ev) == 1) {
			if (ev.type == LM_CLIENT_EV_ERROR) {
				fprintf(stderr, _("%s: the server refused: %s\n"), cli_program(),
					ev.text);
				failed = 1;
			} else if (ev.type == LM_CLIENT_EV_DISCONNECTED) {
				fprintf(stderr, _("%s: connection lost: %s\n"), cli_program(),
					ev.text);
				exit(CLI_EXIT_FAILURE);
			}
		}
	}
	request(c, o, lm_client_stop(c), _("cannot stop the motors"));
	request(c, o, lm_client_release_motors(c), _("cannot release the motors"));
	lm_client_event_clear(&ev);
	if (interrupted)
		fprintf(stderr, _("%s: interrupted, motors stopped\n"), cli_program());
	if (failed || interrupted)
		exit(CLI_EXIT_FAILURE);
}

int main(int argc, char **argv)
{
	opts o = { "127.0.0.1:7780", NULL, 5.0, 1.0, 50.0, 0, 0 };
	const char *cmd;
	lm_pad_cmd pad = LM_PAD_STOP;
	char *token = NULL;
	double v = 0, w = 0;
	long n = 1;
	lm_client *c;
	char **args;
	int nargs;

	cli_init("lasmap-client");
	parse(argc, argv, &o, &args, &nargs);
	cmd = args[0];
	nargs--;
	/* Check the command line completely before touching the network. */
	if (strcmp(cmd, "scans") == 0) {
		if (nargs != 1 || cli_parse_long(args[1], 1, 1000000, &n) < 0)
			cli_usage_error(_("scans takes a number of scans, 1 to 1000000"));
	} else if (strcmp(cmd, "photoscan") == 0) {
		if (nargs != 1 || !*args[1])
			cli_usage_error(_("photoscan takes a file name"));
	} else if (strcmp(cmd, "state") == 0) {
		if (nargs != 0)
			cli_usage_error(_("%s takes no arguments"), cmd);
	} else if (strcmp(cmd, "drive") == 0) {
		if (nargs != 2)
			cli_usage_error(_("drive takes V (m/s) and W (rad/s)"));
		v = number(args[1], "V", -10, 10);
		w = number(args[2], "W", -20, 20);
	} else if (strcmp(cmd, "pad") == 0) {
		if (nargs != 1)
			cli_usage_error(_("pad takes one command name"));
		if (lm_pad_parse(&pad, args[1]) < 0)
			cli_usage_error(_("unknown pad command '%s'"), args[1]);
	} else {
		cli_usage_error(_("unknown command '%s'"), cmd);
	}
	if ((o.have_duration && strcmp(cmd, "drive") != 0 && strcmp(cmd, "pad") != 0) ||
	    (o.have_speed && strcmp(cmd, "pad") != 0))
		cli_usage_error(_("--duration and --speed are for drive and pad"));
	if (o.token_file)
		token = read_token(o.token_file);
	c = connect_server(&o, token);
	if (token) {
		memset(token, 0, strlen(token));
		free(token);
	}
	if (cmd[0] == 's' && cmd[1] == 'c')
		cmd_scans(c, &o, n, NULL);
	else if (cmd[0] == 'p' && cmd[1] == 'h')
		cmd_scans(c, &o, 1, args[1]);
	else if (cmd[0] == 's')
		cmd_state(c, &o);
	else
		cmd_move(c, &o, cmd[0] == 'p', pad, v, w);
	lm_client_disconnect(c);
	lm_client_free(c);
	free(args);
	return CLI_EXIT_OK;
}
