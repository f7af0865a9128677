/* lasmapd's settings: defaults, configuration file, validation. */
#include "config.h"

#include <ctype.h>
#include <stddef.h>
#include <errno.h>
#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cli.h"
#include "settings.h"

#define DEFAULT_LISTEN "127.0.0.1:7780"

void lmd_config_init(lmd_config *c)
{
	memset(c, 0, sizeof(*c));
	c->baud = 500000;
	c->res_cdeg = 50;
	c->units_mm = 0;
	c->md22_address = 0x58;
	c->seed = 1;
	c->odo_slip = 0.02;
	c->odo_noise = 0.01;
	c->robot_radius_m = 0.25;
	c->wheel_base_m = 0.40;
	c->max_wheel_speed_mps = 0.50;
	c->speed_limit = 1.0;
	c->deadman_ms = 500;
	c->listen = strdup(DEFAULT_LISTEN);
	c->max_clients = 64;
	c->max_frame = 65536;
	c->max_rate = 200.0;
	c->queue_scans = 16;
	c->state_hz = 20.0;
	c->hello_timeout_s = 5.0;
	c->idle_timeout_s = 60.0;
}

void lmd_config_free(lmd_config *c)
{
	free(c->lms);
	free(c->i2c);
	free(c->sim_world);
	free(c->listen);
	free(c->token_file);
	free(c->port_file);
	memset(c, 0, sizeof(*c));
}

/* Numbers in the file and on the command line: '.' always works, and so
 * does the user's decimal separator (cli_parse_double). */
static int num(const char *s, double lo, double hi, double *out)
{
	double v;

	if (cli_parse_double(s, &v) < 0 || !(v >= lo && v <= hi))
		return -1;
	*out = v;
	return 0;
}

static int set_str(char **dst, const char *value)
{
	char *p = strdup(value);

	if (!p)
		return -1;
	free(*dst);
	*dst = p;
	return 0;
}

static int bad(char *err, size_t errlen, const char *key, const char *value, const char *want)
{
	snprintf(err, errlen, _("bad value for %s: '%s' (%s)"), key, value, want);
	return -1;
}

/* The numeric settings: name, range, unit of the text, where it goes. */
enum { NUM_DOUBLE, NUM_INT, NUM_UNSIGNED, NUM_SIZE };
static const struct number {
	const char *key;
	double lo, hi, scale;
	int type;
	size_t offset;
	const char *want;
} numbers[] = {
	{ "odometry-slip", 0.0, 0.5, 1.0, NUM_DOUBLE, offsetof(lmd_config, odo_slip),
	  N_("a fraction from 0 to 0.5") },
	{ "odometry-noise", 0.0, 1.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, odo_noise),
	  N_("metres per square-root metre, 0 to 1") },
	{ "robot-radius", 0.01, 5.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, robot_radius_m),
	  N_("metres, 0.01 to 5") },
	{ "wheel-base", 0.05, 5.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, wheel_base_m),
	  N_("metres, 0.05 to 5") },
	{ "max-wheel-speed", 0.01, 10.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, max_wheel_speed_mps),
	  N_("m/s, 0.01 to 10") },
	{ "speed-limit", 1.0, 100.0, 0.01, NUM_DOUBLE, offsetof(lmd_config, speed_limit),
	  N_("percent, 1 to 100") },
	{ "deadman", 20, 60000, 1.0, NUM_UNSIGNED, offsetof(lmd_config, deadman_ms),
	  N_("milliseconds, 20 to 60000") },
	{ "max-clients", 1, 1000, 1.0, NUM_INT, offsetof(lmd_config, max_clients),
	  N_("1 to 1000") },
	{ "max-frame", 256, 16 << 20, 1.0, NUM_SIZE, offsetof(lmd_config, max_frame),
	  N_("bytes, 256 to 16777216") },
	{ "max-rate", 1.0, 100000.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, max_rate),
	  N_("messages per second, 1 to 100000") },
	{ "queue", 1, 10000, 1.0, NUM_INT, offsetof(lmd_config, queue_scans),
	  N_("scans, 1 to 10000") },
	{ "idle-timeout", 1.0, 86400.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, idle_timeout_s),
	  N_("seconds, 1 to 86400") },
	{ "state-rate", 1.0, 200.0, 1.0, NUM_DOUBLE, offsetof(lmd_config, state_hz),
	  N_("hertz, 1 to 200") },
};

int lmd_config_set(lmd_config *c, const char *key, const char *value, char *err, size_t errlen)
{
	double v;
	long l;
	char *end;
	size_t i;

	if (strcmp(key, "lms") == 0)
		return set_str(&c->lms, value);
	if (strcmp(key, "i2c") == 0)
		return set_str(&c->i2c, value);
	if (strcmp(key, "token-file") == 0)
		return set_str(&c->token_file, value);
	if (strcmp(key, "port-file") == 0)
		return set_str(&c->port_file, value);
	if (strcmp(key, "listen") == 0) {
		char host[256];
		unsigned port;

		if (lmd_split_hostport(value, host, sizeof(host), &port) < 0)
			return bad(err, errlen, key, value, _("HOST:PORT"));
		return set_str(&c->listen, value);
	}
	if (strcmp(key, "sim") == 0) {
		c->sim = 1;
		return set_str(&c->sim_world, value);
	}
	if (strcmp(key, "baud") == 0) {
		if (cli_parse_long(value, 1, 1000000, &l) < 0 ||
		    (l != 9600 && l != 19200 && l != 38400 && l != 500000))
			return bad(err, errlen, key, value, _("9600, 19200, 38400 or 500000"));
		c->baud = l;
		return 0;
	}
	if (strcmp(key, "resolution") == 0) {
		if (num(value, 0.0, 2.0, &v) < 0 || (v != 1.0 && v != 0.5 && v != 0.25))
			return bad(err, errlen, key, value, _("1, 0.5 or 0.25 degrees"));
		c->res_cdeg = (int)lround(v * 100.0);
		return 0;
	}
	if (strcmp(key, "units") == 0) {
		if (strcmp(value, "cm") == 0)
			c->units_mm = 0;
		else if (strcmp(value, "mm") == 0)
			c->units_mm = 1;
		else
			return bad(err, errlen, key, value, _("cm or mm"));
		return 0;
	}
	if (strcmp(key, "md22-address") == 0) {
		errno = 0;
		l = strtol(value, &end, 0);
		if (*value == '\0' || *end != '\0' || errno || l < 0x58 || l > 0x5F)
			return bad(err, errlen, key, value, _("a 7-bit MD22 address, 0x58 to 0x5F"));
		c->md22_address = (unsigned)l;
		return 0;
	}
	if (strcmp(key, "seed") == 0) {
		if (cli_parse_long(value, 0, 0x7FFFFFFFL, &l) < 0)
			return bad(err, errlen, key, value, _("a whole number"));
		c->seed = (uint64_t)l;
		return 0;
	}
	for (i = 0; i < sizeof(numbers) / sizeof(numbers[0]); i++) {
		const struct number *d = &numbers[i];
		char *field = (char *)c + d->offset;

		if (strcmp(key, d->key) != 0)
			continue;
		if (num(value, d->lo, d->hi, &v) < 0 || (d->type != NUM_DOUBLE && v != floor(v)))
			return bad(err, errlen, key, value, _(d->want));
		v *= d->scale;
		if (d->type == NUM_DOUBLE)
			*(double *)field = v;
		else if (d->type == NUM_INT)
			*(int *)field = (int)v;
		else if (d->type == NUM_UNSIGNED)
			*(unsigned *)field = (unsigned)v;
		else
			*(size_t *)field = (size_t)v;
		return 0;
	}
	snprintf(err, errlen, _("unknown setting '%s'"), key);
	return -1;
}

static char *trim(char *s)
{
	char *e;

	while (isspace((unsigned char)*s))
		s++;
	e = s + strlen(s);
	while (e > s && isspace((unsigned char)e[-1]))
		*--e = '\0';
	return s;
}

int lmd_config_load(lmd_config *c, const char *path, char *err, size_t errlen)
{
	char line[1024], msg[512];
	unsigned lineno = 0;
	FILE *f = fopen(path, "r");

	if (!f) {
		snprintf(err, errlen, _("cannot open %s: %s"), path, strerror(errno));
		return -1;
	}
	while (fgets(line, sizeof(line), f)) {
		char *key, *value, *eq;

		lineno++;
		if (!strchr(line, '\n') && !feof(f)) {
			snprintf(err, errlen, _("%s:%u: line too long"), path, lineno);
			fclose(f);
			return -1;
		}
		key = trim(line);
		if (*key == '\0' || *key == '#')
			continue;
		if (!(eq = strchr(key, '='))) {
			snprintf(err, errlen, _("%s:%u: expected 'key = value'"), path, lineno);
			fclose(f);
			return -1;
		}
		*eq = '\0';
		key = trim(key);
		value = trim(eq + 1);
		/* Only what the file may set: not --sim-control or --check. */
		if (*value == '\0' || lmd_config_set(c, key, value, msg, sizeof(msg)) < 0) {
			if (*value == '\0')
				snprintf(msg, sizeof(msg), _("no value for %s"), key);
			snprintf(err, errlen, "%s:%u: %s", path, lineno, msg);
			fclose(f);
			return -1;
		}
	}
	if (ferror(f)) {
		snprintf(err, errlen, _("cannot read %s: %s"), path, strerror(errno));
		fclose(f);
		return -1;
	}
	fclose(f);
	return 0;
}

int lmd_split_hostport(const char *s, char *host, size_t hostlen, unsigned *port)
{
	const char *colon;
	size_t n;
	long p;

	if (s[0] == '[') {
		const char *close = strchr(s, ']');

		if (!close || close[1] != ':')
			return -1;
		n = (size_t)(close - s - 1);
		colon = close + 1;
		s++;
	} else {
		if (!(colon = strrchr(s, ':')))
			return -1;
		n = (size_t)(colon - s);
	}
	if (n == 0 || n >= hostlen || cli_parse_long(colon + 1, 0, 65535, &p) < 0)
		return -1;
	memcpy(host, s, n);
	host[n] = '\0';
	*port = (unsigned)p;
	return 0;
}

int lmd_config_check(const lmd_config *c, char *err, size_t errlen)
{
	if (c->sim && (c->lms || c->i2c)) {
		snprintf(err, errlen, _("--sim excludes --lms and --i2c"));
		return -1;
	}
	if (!c->sim && !c->lms && !c->i2c) {
		snprintf(err, errlen, _("no device: give --lms and --i2c, or --sim"));
		return -1;
	}
	if (c->sim_control && !c->sim) {
		snprintf(err, errlen, _("--sim-control needs --sim"));
		return -1;
	}
	return 0;
}
