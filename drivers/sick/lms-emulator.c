/* lms-emulator: a SICK LMS 2xx on a pseudo-terminal. */
#include "config.h"

#include <errno.h>
#include <getopt.h>
#include <math.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"
#include "lm-sick-emu.h"

static volatile sig_atomic_t stop_flag;

static void on_signal(int sig)
{
	(void)sig;
	stop_flag = 1;
}

static void usage(void)
{
	printf(_("NAME\n"
		 "    lms-emulator - emulate a SICK LMS 2xx laser scanner on a pseudo-terminal\n"
		 "\n"
		 "SYNOPSIS\n"
		 "    lms-emulator [OPTION]...\n"
		 "\n"
		 "DESCRIPTION\n"
		 "    Opens a pseudo-terminal pair and behaves like an LMS 200/291 on its\n"
		 "    slave side: power-on telegram at the power-on rate, baud switches\n"
		 "    (read from the rate the host sets on the pty), setup password,\n"
		 "    variant and configuration telegrams with their real reply lengths,\n"
		 "    status requests, continuous output at the rate the 75 Hz mirror and\n"
		 "    the line allow, and NAK or \"incorrect command\" for what it does not\n"
		 "    know. The first line on standard output is the device to open\n"
		 "    (the --link path if given, else the pty's own path).\n"
		 "\n"
		 "    The scans are ray cast in a world map (--map), replayed from a scan\n"
		 "    set (--replay), or else measured in an analytic rectangular room,\n"
		 "    from a pose that can be changed while it runs (see COMMANDS).\n"
		 "\n"
		 "OPTIONS\n"
		 "    -l, --link=PATH         also make PATH a symbolic link to the pty, kept\n"
		 "                            across unplug/plug (default: none)\n"
		 "    -b, --baud=RATE         power-on rate: 9600, 19200, 38400 or 500000\n"
		 "                            (default 9600, the factory setting)\n"
		 "    -u, --units=UNIT        unit stored in the configuration: cm or mm\n"
		 "                            (default cm)\n"
		 "        --streaming         start streaming scans, like a scanner that a\n"
		 "                            previous program left running (default off)\n"
		 "    -p, --pose=X,Y,DEG      scanner pose in the room: metres, metres,\n"
		 "                            degrees counter-clockwise (default 0,0,0);\n"
		 "                            also --pose X Y DEG, three words\n"
		 "    -m, --map=FILE          ray cast in this world: a map_server YAML file or\n"
		 "                            a PGM (default: the room)\n"
		 "    -r, --replay=FILE       replay this scan set, scan after scan, round\n"
		 "                            again at the end; the pose is ignored\n"
		 "                            (default: the room)\n"
		 "        --room=X0,Y0,X1,Y1  walls of the room (m; default -4,-3,4,3)\n"
		 "        --corrupt=FRACTION  replace this fraction of the bytes sent\n"
		 "                            (default 0)\n"
		 "        --drop=FRACTION     leave out this fraction of the bytes sent\n"
		 "                            (default 0)\n"
		 "        --nak=CODE          answer request CODE (hex, e.g. 3B) with a NAK\n"
		 "                            (default: none)\n"
		 "        --seed=N            seed of the fault generator (default 1)\n"
		 "        --duration=SECONDS  stop after this long (default 0: until\n"
		 "                            interrupted or told to quit)\n"
		 "    -h, --help              show this help and exit\n"
		 "    -V, --version           show the version and exit\n"
		 "\n"
		 "COMMANDS\n"
		 "    One per line on standard input:\n"
		 "    pose X Y DEG            move the scanner (m, m, degrees)\n"
		 "    faults CORRUPT DROP     set the fractions of bytes corrupted and dropped\n"
		 "    stall SECONDS           send nothing for that long\n"
		 "    unplug                  close the pty: the host sees the device vanish\n"
		 "    plug                    a new pty (the link follows it), powered on\n"
		 "    stats                   print the counters on standard output\n"
		 "    quit                    stop\n"
		 "\n"
		 "EXAMPLES\n"
		 "    lms-emulator --link /tmp/lms0 --pose 1,0.5,30 &\n"
		 "    lms-emulator --link /tmp/lms0 --map office.yaml --pose 4,7,0 &\n"
		 "    lasmap-lms --baud 500000 --count 1 /tmp/lms0\n"
		 "\n"
		 "EXIT STATUS\n"
		 "    0 when stopped, 1 if the pty cannot be opened, 2 for a usage error.\n"));
}

static void parse_list(const char *arg, const char *what, double *v, int n)
{
	char buf[256], *tok, *save = NULL, *p;
	int i = 0;

	snprintf(buf, sizeof(buf), "%s", arg);
	for (p = buf; (tok = strtok_r(p, ",", &save)) != NULL; p = NULL) {
		if (i == n || cli_parse_double(tok, &v[i]) < 0 || !isfinite(v[i]))
			cli_usage_error(_("%s needs %d comma-separated numbers: '%s'"), what, n, arg);
		i++;
	}
	if (i != n)
		cli_usage_error(_("%s needs %d comma-separated numbers: '%s'"), what, n, arg);
}

static double parse_fraction(const char *arg, const char *what)
{
	double v;

	if (cli_parse_double(arg, &v) < 0 || !(v >= 0.0 && v <= 1.0))
		cli_usage_error(_("%s must be a fraction from 0 to 1: '%s'"), what, arg);
	return v;
}

static void print_stats(lm_sick_emu *e)
{
	lm_sick_emu_stats st = lm_sick_emu_stats_get(e);

	printf("requests %llu naks %llu scans %llu damaged %llu bytes %llu lost %llu "
	       "baud %ld host_baud %ld mode 0x%02X variant %d/%d unit %s present %d\n",
	       (unsigned long long)st.requests, (unsigned long long)st.naks,
	       (unsigned long long)st.scans, (unsigned long long)st.damaged_scans,
	       (unsigned long long)st.bytes_out, (unsigned long long)st.bytes_lost,
	       st.baud, st.host_baud, st.mode, st.fov_deg, st.res_cdeg,
	       st.unit ? "mm" : "cm", st.present);
	fflush(stdout);
}

/* One command line; returns 1 to quit. */
static int command(lm_sick_emu *e, char *line, lm_sick_emu_faults *faults)
{
	char *argv[5], *save = NULL, *p;
	int argc = 0;
	double v[3];

	for (p = line; argc < 5 && (argv[argc] = strtok_r(p, " \t\r\n", &save)); p = NULL)
		argc++;
	if (argc == 0)
		return 0;
	if (strcmp(argv[0], "quit") == 0)
		return 1;
	if (strcmp(argv[0], "pose") == 0) {
		lm_pose pose;

		if (argc != 4 || cli_parse_double(argv[1], &v[0]) < 0 ||
		    cli_parse_double(argv[2], &v[1]) < 0 || cli_parse_double(argv[3], &v[2]) < 0 ||
		    !isfinite(v[0]) || !isfinite(v[1]) || !isfinite(v[2])) {
			cli_warn(_("pose needs three finite numbers X Y DEG; the pose is unchanged"));
			return 0;
		}
		pose.x = v[0];
		pose.y = v[1];
		pose.theta = LM_DEG2RAD(v[2]);
		lm_sick_emu_set_pose(e, &pose);
	} else if (strcmp(argv[0], "faults") == 0 && argc == 3 &&
		   cli_parse_double(argv[1], &v[0]) == 0 && cli_parse_double(argv[2], &v[1]) == 0 &&
		   v[0] >= 0 && v[0] <= 1 && v[1] >= 0 && v[1] <= 1) {
		faults->corrupt = v[0];
		faults->drop = v[1];
		lm_sick_emu_set_faults(e, faults);
	} else if (strcmp(argv[0], "stall") == 0 && argc == 2 &&
		   cli_parse_double(argv[1], &v[0]) == 0 && v[0] >= 0) {
		lm_sick_emu_stall(e, v[0]);
	} else if (strcmp(argv[0], "unplug") == 0 && argc == 1) {
		lm_sick_emu_disappear(e);
	} else if (strcmp(argv[0], "plug") == 0 && argc == 1) {
		if (lm_sick_emu_reappear(e) < 0)
			cli_warn(_("cannot open a new pty: %s"), lm_error_detail());
		else {
			printf("%s\n", lm_sick_emu_path(e));
			fflush(stdout);
		}
	} else if (strcmp(argv[0], "stats") == 0 && argc == 1) {
		print_stats(e);
	} else {
		cli_warn(_("unknown command: %s"), argv[0]);
	}
	return 0;
}

int main(int argc, char **argv)
{
	enum { OPT_STREAMING = 256, OPT_ROOM, OPT_CORRUPT, OPT_DROP, OPT_NAK, OPT_SEED, OPT_DURATION };
	static const struct option longopts[] = {
		{ "link", required_argument, NULL, 'l' },
		{ "baud", required_argument, NULL, 'b' },
		{ "units", required_argument, NULL, 'u' },
		{ "unit", required_argument, NULL, 'u' }, /* hidden: the old name */
		{ "streaming", no_argument, NULL, OPT_STREAMING },
		{ "pose", required_argument, NULL, 'p' },
		{ "map", required_argument, NULL, 'm' },
		{ "replay", required_argument, NULL, 'r' },
		{ "room", required_argument, NULL, OPT_ROOM },
		{ "corrupt", required_argument, NULL, OPT_CORRUPT },
		{ "drop", required_argument, NULL, OPT_DROP },
		{ "nak", required_argument, NULL, OPT_NAK },
		{ "seed", required_argument, NULL, OPT_SEED },
		{ "duration", required_argument, NULL, OPT_DURATION },
		{ "help", no_argument, NULL, 'h' },
		{ "version", no_argument, NULL, 'V' },
		{ NULL, 0, NULL, 0 }
	};
	lm_sick_emu_options o = LM_SICK_EMU_OPTIONS_INIT;
	lm_sick_emu_faults faults = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_emu_room room = LM_SICK_EMU_ROOM_INIT;
	struct sigaction sa;
	double duration = 0.0, v[4], t_end;
	const char *map = NULL, *replay = NULL;
	lm_sick_emu_replay *player = NULL;
	lm_raycaster *caster = NULL;
	lm_world *world = NULL;
	lm_sick_emu *e;
	int c, rc, stdin_open = 1;
	long l;
	char line[512];

	cli_init("lms-emulator");
	/* Unbuffered: poll() must see every command line still unread. */
	setvbuf(stdin, NULL, _IONBF, 0);
	while ((c = getopt_long(argc, argv, "l:b:u:p:m:r:hV", longopts, NULL)) != -1) {
		switch (c) {
		case 'l':
			o.link_path = optarg;
			break;
		case 'b':
			if (cli_parse_long(optarg, 1, 1000000, &l) < 0 ||
			    (l != 9600 && l != 19200 && l != 38400 && l != 500000))
				cli_usage_error(_("the rate must be 9600, 19200, 38400 or 500000: '%s'"),
						optarg);
			o.power_on_baud = l;
			break;
		case 'u':
			if (strcmp(optarg, "cm") == 0)
				o.unit = LM_SICK_UNIT_CM;
			else if (strcmp(optarg, "mm") == 0)
				o.unit = LM_SICK_UNIT_MM;
			else
				cli_usage_error(_("the unit must be cm or mm: '%s'"), optarg);
			break;
		case OPT_STREAMING:
			o.streaming = 1;
			break;
		case 'p':
			cli_parse_pose("--pose", optarg, argc, argv, &optind, v);
			o.pose.x = v[0];
			o.pose.y = v[1];
			o.pose.theta = LM_DEG2RAD(v[2]);
			break;
		case 'm':
			map = optarg;
			break;
		case 'r':
			replay = optarg;
			break;
		case OPT_ROOM:
			parse_list(optarg, "--room", v, 4);
			if (!(v[0] < v[2] && v[1] < v[3]))
				cli_usage_error(_("the room needs X0 < X1 and Y0 < Y1: '%s'"), optarg);
			room.xmin = v[0];
			room.ymin = v[1];
			room.xmax = v[2];
			room.ymax = v[3];
			break;
		case OPT_CORRUPT:
			faults.corrupt = parse_fraction(optarg, "--corrupt");
			break;
		case OPT_DROP:
			faults.drop = parse_fraction(optarg, "--drop");
			break;
		case OPT_NAK: {
			char *end;

			l = strtol(optarg, &end, 16);
			if (*optarg == '\0' || *end != '\0' || l < 0 || l > 255)
				cli_usage_error(_("--nak needs a request code in hex: '%s'"), optarg);
			faults.nak_cmd = (int)l;
			break;
		}
		case OPT_SEED:
			if (cli_parse_long(optarg, 0, 0x7FFFFFFFL, &l) < 0)
				cli_usage_error(_("--seed needs a whole number: '%s'"), optarg);
			faults.seed = (uint64_t)l;
			break;
		case OPT_DURATION:
			if (cli_parse_double(optarg, &duration) < 0 || !(duration >= 0.0))
				cli_usage_error(_("--duration needs seconds: '%s'"), optarg);
			break;
		case 'h':
			usage();
			return CLI_EXIT_OK;
		case 'V':
			printf("lms-emulator (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default:
			cli_bad_option(argv);
		}
	}
	if (optind < argc)
		cli_usage_error(_("unexpected argument '%s'"), argv[optind]);
	if (map && replay)
		cli_usage_error(_("--map and --replay exclude each other"));
	if (map) {
		if ((rc = lm_world_load(&world, map, NULL)) < 0)
			cli_fail(rc, _("cannot load the map %s"), map);
		if ((rc = lm_raycaster_new(&caster, world, NULL)) < 0)
			cli_fail(rc, _("cannot prepare the map %s"), map);
		o.source = lm_sick_emu_raycast_source;
		o.source_payload = caster;
	} else if (replay) {
		if ((rc = lm_sick_emu_replay_open(&player, replay)) < 0)
			cli_fail(rc, _("cannot open the scan set %s"), replay);
		o.source = lm_sick_emu_replay_source;
		o.source_payload = player;
	} else {
		o.source = lm_sick_emu_room_source;
		o.source_payload = &room;
	}
	if ((rc = lm_sick_emu_start(&e, &o)) < 0)
		cli_fail(rc, _("cannot start the emulator"));
	lm_sick_emu_set_faults(e, &faults);
	printf("%s\n", lm_sick_emu_path(e));
	fflush(stdout);

	memset(&sa, 0, sizeof(sa));
	sa.sa_handler = on_signal;
	sigaction(SIGINT, &sa, NULL);
	sigaction(SIGTERM, &sa, NULL);
	sigaction(SIGHUP, &sa, NULL);
	signal(SIGPIPE, SIG_IGN);
	t_end = duration > 0.0 ? cli_now() + duration : INFINITY;
	while (!stop_flag && cli_now() < t_end) {
		struct pollfd pf = { STDIN_FILENO, POLLIN, 0 };
		double left = t_end - cli_now();
		int ms = left < 0.2 ? (int)(left * 1000.0) + 1 : 200;

		if (!stdin_open) {
			poll(NULL, 0, ms);
			continue;
		}
		if (poll(&pf, 1, ms) <= 0)
			continue;
		if (!fgets(line, sizeof(line), stdin)) {
			stdin_open = 0; /* no more commands; run on */
			continue;
		}
		if (command(e, line, &faults))
			break;
	}
	lm_sick_emu_free(e);
	lm_sick_emu_replay_free(player);
	lm_raycaster_free(caster);
	lm_world_free(world);
	return CLI_EXIT_OK;
}
