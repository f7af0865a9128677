/* lasmapd's settings: defaults, the configuration file (`key = value`
 * lines, the keys being the long options' names) and the command line,
 * which overrides the file. */
#ifndef LMD_SETTINGS_H
#define LMD_SETTINGS_H

#include <stddef.h>
#include <stdint.h>

#include <lasmap.h>

typedef struct lmd_config {
	/* real robot */
	char *lms;               /* serial device of the LMS; NULL: none */
	long baud;               /* 9600, 19200, 38400 or 500000 */
	int res_cdeg;            /* 100, 50 or 25 (1/100 deg) */
	int units_mm;            /* 0: cm/80 m, 1: mm/8 m */
	char *i2c;               /* I2C adapter of the MD22; NULL: none */
	unsigned md22_address;   /* 7-bit, 0x58-0x5F */
	/* simulated robot */
	int sim;                 /* 1: simulated robot */
	char *sim_world;         /* its world (map_server YAML or PGM) */
	lm_pose start;           /* its start pose (m, m, rad) */
	int have_start;          /* 0: the world's first free place near the centre */
	uint64_t seed;           /* odometry noise and fault generators */
	double odo_slip;         /* systematic wheel slip (fraction) */
	double odo_noise;        /* odometry noise (m per sqrt(m) travelled) */
	double robot_radius_m;   /* for collisions */
	int sim_control;         /* 1: read fault commands on stdin (tests) */
	/* motors */
	double wheel_base_m;
	double max_wheel_speed_mps;
	double speed_limit;      /* (0, 1] */
	unsigned deadman_ms;
	/* network */
	char *listen;            /* HOST:PORT */
	char *token_file;
	char *port_file;         /* write the bound port there (port 0) */
	int max_clients;
	size_t max_frame;        /* bytes of one frame from a client */
	double max_rate;         /* messages per second from a client */
	int queue_scans;         /* scans waiting per client before the oldest go */
	double state_hz;         /* position state broadcast rate */
	double hello_timeout_s;
	double idle_timeout_s;   /* silent clients are dropped */
	int verbose;
} lmd_config;

/* The defaults; the strings are NULL or allocated. */
void lmd_config_init(lmd_config *c);
void lmd_config_free(lmd_config *c);

/* Set one setting from its text, as the option --KEY=VALUE would.
 * Returns 0, or -1 with a message in @p err. */
int lmd_config_set(lmd_config *c, const char *key, const char *value,
		   char *err, size_t errlen);

/* Read a configuration file: `key = value` lines, '#' comments, blank
 * lines; a key the daemon does not know, a line without '=' or a bad
 * value is an error naming the file and line. Returns 0, or -1 with
 * the message in @p err. */
int lmd_config_load(lmd_config *c, const char *path, char *err, size_t errlen);

/* Check the settings together (devices given, ranges, token for
 * non-loopback). Returns 0, or -1 with the message in @p err. */
int lmd_config_check(const lmd_config *c, char *err, size_t errlen);

/* Split "HOST:PORT" ("[::1]:7780" for IPv6). Returns 0 or -1. */
int lmd_split_hostport(const char *s, char *host, size_t hostlen, unsigned *port);

#endif
