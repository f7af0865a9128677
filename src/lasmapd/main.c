/* lasmapd: the LasMap robot server. One daemon multiplexes the SICK LMS
 * and the MD22 motor controller to many TCP clients (lasmap.proto), on
 * the real robot or on a simulated one (--sim). */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <getopt.h>
#include <limits.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"
#include "laser.h"
#include "log.h"
#include "motors.h"
#include "server.h"
#include "settings.h"
#include "sim-robot.h"

static void usage(void)
{
	printf(_("NAME\n"
		 "    lasmapd - the LasMap robot server: the SICK LMS and the MD22 motors on TCP\n"
		 "\n"
		 "SYNOPSIS\n"
		 "    lasmapd --lms DEVICE --i2c DEVICE [OPTION]...\n"
		 "    lasmapd --sim [WORLD] [OPTION]...\n"
		 "\n"
		 "DESCRIPTION\n"
		 "    Serves the laser's scans and the position device (odometry, motor\n"
		 "    commands) to many clients at once over the LasMap protocol\n"
		 "    (docs/protocol.md): every laser subscriber gets every scan, a slow\n"
		 "    client loses its own oldest scans and is told, one client at a time\n"
		 "    holds the motors, which stop when it disconnects, falls silent past the\n"
		 "    deadman, on a bus error and when the server stops.\n"
		 "\n"
		 "    With --sim the robot is simulated: an emulated LMS on a pseudo-terminal\n"
		 "    and a simulated MD22 on a simulated I2C bus, driven through the same\n"
		 "    drivers as the real ones, move a differential-drive robot in WORLD (a\n"
		 "    map_server YAML or PGM; default: the office demo world).\n"
		 "\n"
		 "REAL ROBOT\n"
		 "        --lms=DEVICE        serial port of the LMS, e.g. /dev/ttyUSB0\n"
		 "        --baud=RATE         rate to run the LMS at: 9600, 19200, 38400 or\n"
		 "                            500000 (default 500000)\n"
		 "        --resolution=DEG    angular step: 1, 0.5 or 0.25 (default 0.5)\n"
		 "        --units=UNIT        cm (80 m range) or mm (8 m) (default cm)\n"
		 "        --i2c=DEVICE        I2C adapter of the MD22, e.g. /dev/i2c-1\n"
		 "        --md22-address=A    7-bit address of the MD22 (default 0x58)\n"
		 "\n"
		 "SIMULATED ROBOT\n"
		 "        --sim               simulate the robot in WORLD\n"
		 "        --start=X,Y,DEG     start pose: metres, metres, degrees\n"
		 "                            counter-clockwise (also --start X Y DEG; default:\n"
		 "                            a free place near the world's centre)\n"
		 "        --seed=N            seed of the odometry noise and faults (default 1)\n"
		 "        --odometry-slip=F   fraction of the wheels' turning lost on the floor\n"
		 "                            (default 0.02: the odometry runs 2 %% long)\n"
		 "        --odometry-noise=S  odometry noise, m per square-root metre\n"
		 "                            (default 0.01)\n"
		 "        --robot-radius=M    radius for collisions (default 0.25)\n"
		 "        --sim-control       read fault commands on standard input (tests;\n"
		 "                            see docs/protocol.md, \"Testing\")\n"
		 "\n"
		 "MOTORS\n"
		 "        --wheel-base=M      distance between the wheels (default 0.40)\n"
		 "        --max-wheel-speed=V wheel speed at full output, m/s (default 0.50)\n"
		 "        --speed-limit=P     highest wheel speed, %% of full (default 100)\n"
		 "        --deadman=MS        stop the motors after this silence (default 500)\n"
		 "\n"
		 "NETWORK\n"
		 "        --listen=HOST:PORT  where to listen (default 127.0.0.1:7780); an\n"
		 "                            address other than loopback needs --token-file;\n"
		 "                            port 0 picks a free port (see --port-file)\n"
		 "        --token-file=FILE   clients must send the token in FILE's first line\n"
		 "                            (16 to 256 bytes)\n"
		 "        --port-file=FILE    write the port listened on to FILE once ready\n"
		 "        --max-clients=N     clients at once (default 64)\n"
		 "        --max-frame=BYTES   largest frame from a client (default 65536)\n"
		 "        --max-rate=HZ       frames per second from a client (default 200)\n"
		 "        --queue=N           scans waiting for a slow client before its oldest\n"
		 "                            are dropped (default 16)\n"
		 "        --state-rate=HZ     position states per second (default 20)\n"
		 "        --idle-timeout=S    drop clients silent this long (default 60)\n"
		 "\n"
		 "GENERAL\n"
		 "        --config=FILE       read settings from FILE first (key = value lines,\n"
		 "                            the keys being these options' names)\n"
		 "        --check             check the settings and the devices, then exit\n"
		 "    -v, --verbose           log every connection\n"
		 "    -h, --help              show this help and exit\n"
		 "    -V, --version           show the version and exit\n"
		 "\n"
		 "EXAMPLES\n"
		 "    lasmapd --lms /dev/ttyUSB0 --i2c /dev/i2c-1\n"
		 "    lasmapd --sim --start 8,3.5,0\n"
		 "    lasmapd --sim /usr/share/lasmap/office.yaml --listen 127.0.0.1:0 \\\n"
		 "        --port-file p\n"
		 "\n"
		 "EXIT STATUS\n"
		 "    0 when stopped by SIGINT or SIGTERM (or --check passed), 1 if a device\n"
		 "    or the network cannot be set up, 2 for a usage error.\n"));
}

/* The demo world: beside the sources when run from the build tree, else
 * the installed data. */
static char *default_world(void)
{
	static const char *const candidates[] = {
		LMD_SRCDATADIR "/office.yaml",
		LMD_PKGDATADIR "/office.yaml",
	};
	const char *env = getenv("LASMAP_DATADIR");
	char exe[PATH_MAX], buf[PATH_MAX + 32];
	ssize_t n = readlink("/proc/self/exe", exe, sizeof(exe) - 1);
	size_t i = 1;

	if (env && *env) {
		snprintf(buf, sizeof(buf), "%s/office.yaml", env);
		return strdup(buf);
	}
	if (n > 0) {
		exe[n] = '\0';
		/* Built, not installed: the executable lives under the build tree. */
		if (strncmp(exe, LMD_BUILDDIR "/", strlen(LMD_BUILDDIR) + 1) == 0)
			i = 0;
	}
	if (i == 0 && access(candidates[0], R_OK) == 0)
		return strdup(candidates[0]);
	return strdup(candidates[1]);
}

static void set_or_die(lmd_config *c, const char *key, const char *value)
{
	char err[512];

	if (lmd_config_set(c, key, value, err, sizeof(err)) < 0)
		cli_usage_error("--%s: %s", key, err);
}

static void write_port_file(const char *path, unsigned port)
{
	char tmp[PATH_MAX];
	FILE *f;

	/* Whole or not at all: a test polling for it never reads half. */
	snprintf(tmp, sizeof(tmp), "%s.tmp", path);
	if (!(f = fopen(tmp, "w")) || fprintf(f, "%u\n", port) < 0 || fclose(f) != 0 ||
	    rename(tmp, path) < 0)
		lmd_warn("cannot write the port file %s: %s", path, strerror(errno));
}

int main(int argc, char **argv)
{
	enum { OPT_SIM = 256, OPT_START, OPT_CHECK, OPT_CONFIG, OPT_SIM_CONTROL, OPT_KEY };
	/* Options that are settings: their names are the configuration keys. */
	static const char *const keys[] = {
		"lms", "baud", "resolution", "units", "i2c", "md22-address", "listen",
		"token-file", "port-file", "seed", "odometry-slip", "odometry-noise",
		"robot-radius", "wheel-base", "max-wheel-speed", "speed-limit", "deadman",
		"max-clients", "max-frame", "max-rate", "queue", "state-rate", "idle-timeout",
	};
	enum { NKEYS = sizeof(keys) / sizeof(keys[0]) };
	struct option longopts[NKEYS + 10];
	lmd_config cfg;
	lmd_server srv;
	lm_sick_options so = LM_SICK_OPTIONS_INIT;
	lm_drive_options dopt = LM_DRIVE_OPTIONS_INIT;
	lm_i2c_bus *bus = NULL;
	const char *config_path = NULL;
	char err[512];
	int c, i, check = 0, sim = 0, verbose = 0, rc;
	int have_start = 0;
	lm_pose start = { 0, 0, 0 };
	char *world = NULL;

	cli_init("lasmapd");
	lmd_config_init(&cfg);
	for (i = 0; i < NKEYS; i++) {
		longopts[i].name = keys[i];
		longopts[i].has_arg = required_argument;
		longopts[i].flag = NULL;
		longopts[i].val = OPT_KEY + i;
	}
	longopts[i++] = (struct option){ "sim", no_argument, NULL, OPT_SIM };
	longopts[i++] = (struct option){ "start", required_argument, NULL, OPT_START };
	longopts[i++] = (struct option){ "check", no_argument, NULL, OPT_CHECK };
	longopts[i++] = (struct option){ "config", required_argument, NULL, OPT_CONFIG };
	longopts[i++] = (struct option){ "sim-control", no_argument, NULL, OPT_SIM_CONTROL };
	longopts[i++] = (struct option){ "verbose", no_argument, NULL, 'v' };
	longopts[i++] = (struct option){ "help", no_argument, NULL, 'h' };
	longopts[i++] = (struct option){ "version", no_argument, NULL, 'V' };
	longopts[i] = (struct option){ NULL, 0, NULL, 0 };

	/* The configuration file first, so that the command line overrides it. */
	for (i = 1; i < argc; i++) {
		if (strcmp(argv[i], "--") == 0)
			break;
		if (strncmp(argv[i], "--config=", 9) == 0)
			config_path = argv[i] + 9;
		else if (strcmp(argv[i], "--config") == 0 && i + 1 < argc)
			config_path = argv[i + 1];
	}
	if (config_path && lmd_config_load(&cfg, config_path, err, sizeof(err)) < 0)
		cli_usage_error("%s", err);

	while ((c = getopt_long(argc, argv, "vhV", longopts, NULL)) != -1) {
		if (c >= OPT_KEY && c < OPT_KEY + NKEYS) {
			set_or_die(&cfg, keys[c - OPT_KEY], optarg);
			continue;
		}
		switch (c) {
		case OPT_SIM:
			sim = 1;
			break;
		case OPT_START: {
			double v[3];
			char *parts[3] = { NULL, NULL, NULL }, buf[256], *save = NULL;

			snprintf(buf, sizeof(buf), "%s", optarg);
			if (strchr(buf, ',')) {
				parts[0] = strtok_r(buf, ",", &save);
				parts[1] = strtok_r(NULL, ",", &save);
				parts[2] = strtok_r(NULL, ",", &save);
				if (strtok_r(NULL, ",", &save))
					parts[2] = NULL;
			} else if (optind + 1 < argc) {
				parts[0] = buf;
				parts[1] = argv[optind];
				parts[2] = argv[optind + 1];
				optind += 2;
			}
			for (i = 0; i < 3; i++)
				if (!parts[i] || cli_parse_double(parts[i], &v[i]) < 0)
					cli_usage_error(_("--start needs X Y DEG (m, m, degrees)"));
			start.x = v[0];
			start.y = v[1];
			start.theta = LM_DEG2RAD(v[2]);
			have_start = 1;
			break;
		}
		case OPT_CHECK:
			check = 1;
			break;
		case OPT_CONFIG:
			break; /* read above */
		case OPT_SIM_CONTROL:
			cfg.sim_control = 1;
			break;
		case 'v':
			verbose = 1;
			break;
		case 'h':
			usage();
			return CLI_EXIT_OK;
		case 'V':
			printf("lasmapd (%s) %s\n", PACKAGE_NAME, PACKAGE_VERSION);
			return CLI_EXIT_OK;
		default:
			cli_usage_error(_("unknown option"));
		}
	}
	if (optind < argc) {
		if (!sim || optind + 1 < argc)
			cli_usage_error(_("unexpected argument '%s'"), argv[optind]);
		world = strdup(argv[optind]);
	}
	if (sim) {
		cfg.sim = 1;
		free(cfg.sim_world);
		cfg.sim_world = world ? world : default_world();
	} else {
		free(world);
	}
	if (have_start && !cfg.sim)
		cli_usage_error(_("--start needs --sim"));
	if (lmd_config_check(&cfg, err, sizeof(err)) < 0)
		cli_usage_error("%s", err);
	lmd_log_set_level(verbose ? LMD_LOG_DEBUG : LMD_LOG_INFO);

	/* Devices, through the same drivers whichever the robot. */
	dopt.wheel_base_m = cfg.wheel_base_m;
	dopt.max_wheel_speed_mps = cfg.max_wheel_speed_mps;
	dopt.speed_limit = cfg.speed_limit;
	dopt.deadman_ms = cfg.deadman_ms;
	so.baud = cfg.baud;
	so.res_cdeg = cfg.res_cdeg;
	so.units = cfg.units_mm ? LM_SICK_UNITS_MM_8M : LM_SICK_UNITS_CM_80M;
	so.restore = 0; /* leave it fast: the next start finds it at once */
	if (cfg.sim)
		so.timeout_ms = 2000; /* the emulator is a thread of a possibly loaded host */

	if (lmd_server_init(&srv, &cfg, err, sizeof(err)) < 0) {
		fprintf(stderr, "lasmapd: %s\n", err);
		lmd_server_fini(&srv);
		lmd_config_free(&cfg);
		return CLI_EXIT_FAILURE;
	}
	if (cfg.sim) {
		lmd_sim_options o;

		memset(&o, 0, sizeof(o));
		o.world = cfg.sim_world;
		o.start = start;
		o.have_start = have_start;
		o.seed = cfg.seed;
		o.slip = cfg.odo_slip;
		o.noise = cfg.odo_noise;
		o.radius_m = cfg.robot_radius_m;
		o.drive = dopt;
		o.md22_address = cfg.md22_address;
		if ((rc = lmd_sim_start(&srv.sim, &o)) < 0)
			cli_fail(rc, _("cannot start the simulated robot"));
		lmd_info("simulated robot in %s; the emulated LMS is %s", cfg.sim_world,
			 lmd_sim_lms_path(srv.sim));
	}
	if (cfg.lms || cfg.sim) {
		const char *dev = cfg.sim ? lmd_sim_lms_path(srv.sim) : cfg.lms;

		if ((rc = lmd_laser_start(&srv.laser, dev, &so, srv.event_fd)) < 0) {
			lmd_error("the LMS on %s: %s", dev, lm_error_detail());
			rc = CLI_EXIT_FAILURE;
			goto out;
		}
		{
			lmd_laser_status st;

			lmd_laser_status_get(srv.laser, &st);
			lmd_info("LMS on %s: %s at %ld baud", dev, st.info.type, st.info.baud);
		}
	}
	if (cfg.i2c || cfg.sim) {
		if (cfg.sim)
			bus = NULL;
		else if ((rc = lm_i2c_open_linux(&bus, cfg.i2c)) < 0) {
			lmd_error("the I2C bus %s: %s", cfg.i2c, lm_error_detail());
			rc = CLI_EXIT_FAILURE;
			goto out;
		}
		if ((rc = lmd_motors_open(&srv.motors, cfg.sim ? lmd_sim_bus(srv.sim) : bus,
					  cfg.md22_address, &dopt)) < 0) {
			lmd_error("the MD22 at 0x%02X: %s", cfg.md22_address, lm_error_detail());
			rc = CLI_EXIT_FAILURE;
			goto out;
		}
		lmd_info("MD22 at 0x%02X on %s", cfg.md22_address,
			 cfg.sim ? "the simulated bus" : cfg.i2c);
	}
	if (check) {
		printf(_("lasmapd: configuration and devices are fine; would listen on %s\n"),
		       cfg.listen);
		rc = CLI_EXIT_OK;
		goto out;
	}
	if (cfg.port_file)
		write_port_file(cfg.port_file, srv.bound_port);
	rc = lmd_server_run(&srv) == 0 ? CLI_EXIT_OK : CLI_EXIT_FAILURE;
out:
	/* Motors first: they stop, and the drive lets go of the bus. */
	lmd_motors_free(srv.motors);
	srv.motors = NULL;
	lmd_laser_free(srv.laser);
	srv.laser = NULL;
	lmd_server_fini(&srv);
	lm_i2c_free(bus);
	lmd_sim_free(srv.sim);
	if (cfg.port_file && !check)
		unlink(cfg.port_file);
	lmd_config_free(&cfg);
	if (rc == CLI_EXIT_OK)
		lmd_info("stopped");
	return rc;
}
