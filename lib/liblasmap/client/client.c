/* The client object: options, the event queue, the requests. The
 * connection itself is client-conn.c, the server's messages client-msg.c. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lasmap/errors.h"
#include "client-private.h"

#define NAME_MAX_BYTES 64

double lm__client_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + (double)ts.tv_nsec * 1e-9;
}

int lm_client_options_check(const lm_client_options *o)
{
	if (!o)
		return lm_error_set(LM_EINVAL, "no client options");
	if (o->keepalive_ms < 50 || o->keepalive_ms > 60000)
		return lm_error_set(LM_EINVAL, "keepalive_ms %d not in 50..60000",
				    o->keepalive_ms);
	if (o->server_timeout_ms <= o->keepalive_ms || o->server_timeout_ms > 600000)
		return lm_error_set(LM_EINVAL,
				    "server_timeout_ms %d not in keepalive_ms..600000",
				    o->server_timeout_ms);
	if (o->max_frame_bytes < 1024 || o->max_frame_bytes > LM_PROTO_MAX_FRAME_LIMIT)
		return lm_error_set(LM_EINVAL, "max_frame_bytes %zu not in 1024..%u",
				    o->max_frame_bytes, LM_PROTO_MAX_FRAME_LIMIT);
	if (o->out_buffer_bytes < 4096)
		return lm_error_set(LM_EINVAL, "out_buffer_bytes %zu below 4096",
				    o->out_buffer_bytes);
	if (o->max_events < 4 || o->max_events > 65536)
		return lm_error_set(LM_EINVAL, "max_events %zu not in 4..65536",
				    o->max_events);
	if (o->motion_refresh_ms < 0 || o->motion_refresh_ms > 60000)
		return lm_error_set(LM_EINVAL, "motion_refresh_ms %d not in 0..60000",
				    o->motion_refresh_ms);
	if (o->reconnect_min_ms < 10 || o->reconnect_max_ms < o->reconnect_min_ms ||
	    o->reconnect_max_ms > 3600000)
		return lm_error_set(LM_EINVAL,
				    "reconnect delays %d..%d ms not within 10..3600000",
				    o->reconnect_min_ms, o->reconnect_max_ms);
	if (o->connect_timeout_ms < 1 || o->connect_timeout_ms > 600000)
		return lm_error_set(LM_EINVAL, "connect_timeout_ms %d not in 1..600000",
				    o->connect_timeout_ms);
	return 0;
}

/* "HOST:PORT", "HOST", "[V6]:PORT", "[V6]", or a bare IPv6 address. */
static int parse_server(lm_client *c, const char *server)
{
	const char *host = server, *port = NULL, *colon;
	size_t hlen;
	char portbuf[8];

	if (!server || !*server)
		return lm_error_set(LM_EINVAL, "no server address");
	if (server[0] == '[') {
		const char *end = strchr(server, ']');

		if (!end || end == server + 1)
			return lm_error_set(LM_EINVAL, "bad server address '%s'", server);
		host = server + 1;
		hlen = (size_t)(end - host);
		if (end[1] == ':')
			port = end + 2;
		else if (end[1])
			return lm_error_set(LM_EINVAL, "bad server address '%s'", server);
	} else {
		colon = strrchr(server, ':');
		if (colon && strchr(server, ':') == colon) {
			hlen = (size_t)(colon - server);
			port = colon + 1;
		} else {
			hlen = strlen(server); /* no colon, or a bare IPv6 address */
		}
		if (hlen == 0)
			return lm_error_set(LM_EINVAL, "bad server address '%s'", server);
	}
	if (port) {
		char *end;
		long p = strtol(port, &end, 10);

		if (!*port || *end || p < 1 || p > 65535 || *port < '0' || *port > '9')
			return lm_error_set(LM_EINVAL, "bad port in '%s' (1..65535)", server);
		snprintf(portbuf, sizeof(portbuf), "%ld", p);
	} else {
		snprintf(portbuf, sizeof(portbuf), "%d", LM_PROTO_DEFAULT_PORT);
	}
	c->host = malloc(hlen + 1);
	c->port = strdup(portbuf);
	if (!c->host || !c->port)
		return lm_error_set(LM_ENOMEM, "no memory for the address");
	memcpy(c->host, host, hlen);
	c->host[hlen] = '\0';
	return 0;
}

int lm_client_new(lm_client **out, const char *server, const lm_client_options *opt)
{
	lm_client_options def = LM_CLIENT_OPTIONS_INIT;
	lm_client *c;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "no output for the client");
	if (!opt)
		opt = &def;
	if ((rc = lm_client_options_check(opt)) < 0)
		return rc;
	c = calloc(1, sizeof(*c));
	if (!c)
		return lm_error_set(LM_ENOMEM, "no memory for a client");
	c->opt = *opt;
	c->fd = -1;
	c->next_id = 1;
	c->backoff_ms = opt->reconnect_min_ms;
	c->token = strdup(opt->token ? opt->token : "");
	c->name = strndup(opt->client_name ? opt->client_name : "liblasmap",
			  NAME_MAX_BYTES);
	c->out = malloc(opt->out_buffer_bytes);
	c->opt.token = NULL;
	c->opt.client_name = NULL;
	if (!c->token || !c->name || !c->out) {
		lm_client_free(c);
		return lm_error_set(LM_ENOMEM, "no memory for a client");
	}
	if ((rc = parse_server(c, server)) < 0 ||
	    (rc = lm_frame_reader_new(&c->reader, LM_PROTO_DEFAULT_MAX_FRAME)) < 0) {
		lm_client_free(c);
		return rc;
	}
	*out = c;
	return 0;
}

void lm_client_event_clear(lm_client_event *ev)
{
	if (!ev)
		return;
	lm_scan_free(ev->scan);
	memset(ev, 0, sizeof(*ev));
}

void lm_client_free(lm_client *c)
{
	size_t i;

	if (!c)
		return;
	lm__client_close(c, 1);
	for (i = 0; i < c->q_count; i++)
		lm_client_event_clear(&c->q[(c->q_head + i) % c->q_cap]);
	free(c->q);
	lm_frame_reader_free(c->reader);
	free(c->out);
	if (c->token) {
		/* The secret does not outlive the client in freed memory. */
		volatile char *t = c->token;

		while (*t)
			*t++ = 0;
	}
	free(c->token);
	free(c->name);
	free(c->host);
	free(c->port);
	free(c);
}

/* ------------------------------------------------------------ events */

static lm_client_event *q_at(lm_client *c, size_t i)
{
	return &c->q[(c->q_head + i) % c->q_cap];
}

static void q_remove(lm_client *c, size_t i)
{
	lm_client_event_clear(q_at(c, i));
	for (; i + 1 < c->q_count; i++)
		*q_at(c, i) = *q_at(c, i + 1);
	memset(q_at(c, c->q_count - 1), 0, sizeof(lm_client_event));
	c->q_count--;
}

/* The oldest event of @p type, or -1. */
static long q_find(lm_client *c, lm_client_event_type type)
{
	size_t i;

	for (i = 0; i < c->q_count; i++)
		if (q_at(c, i)->type == type)
			return (long)i;
	return -1;
}

static int q_grow(lm_client *c)
{
	size_t cap = c->q_cap ? c->q_cap * 2 : 16, i;
	lm_client_event *nq;

	if (cap > c->opt.max_events)
		cap = c->opt.max_events;
	nq = calloc(cap, sizeof(*nq));
	if (!nq)
		return LM_ENOMEM;
	for (i = 0; i < c->q_count; i++)
		nq[i] = *q_at(c, i);
	free(c->q);
	c->q = nq;
	c->q_cap = cap;
	c->q_head = 0;
	return 0;
}

lm_client_event *lm__client_push(lm_client *c, lm_client_event_type type)
{
	lm_client_event *ev;

	if (c->q_count == c->q_cap && c->q_cap < c->opt.max_events &&
	    q_grow(c) < 0)
		return NULL;
	if (c->q_count == c->q_cap) {
		/* Full: the oldest scan goes (counted), else the oldest
		 * position state (a newer one is coming), else the oldest. */
		long i = q_find(c, LM_CLIENT_EV_SCAN);

		if (i >= 0) {
			c->dropped_total++;
			c->dropped_unreported++;
		} else if ((i = q_find(c, LM_CLIENT_EV_POSITION)) < 0) {
			i = 0;
		}
		q_remove(c, (size_t)i);
	}
	ev = q_at(c, c->q_count++);
	memset(ev, 0, sizeof(*ev));
	ev->type = type;
	return ev;
}

int lm_client_next_event(lm_client *c, lm_client_event *ev)
{
	if (!c || !ev)
		return 0;
	lm_client_event_clear(ev);
	if (c->dropped_unreported && q_find(c, LM_CLIENT_EV_DROPPED) < 0) {
		/* Losses of the full queue are told before what follows them. */
		ev->type = LM_CLIENT_EV_DROPPED;
		ev->dropped = c->dropped_unreported;
		ev->dropped_total = c->dropped_total;
		c->dropped_unreported = 0;
		return 1;
	}
	if (!c->q_count)
		return 0;
	*ev = *q_at(c, 0);
	memset(q_at(c, 0), 0, sizeof(*ev));
	c->q_head = (c->q_head + 1) % c->q_cap;
	c->q_count--;
	return 1;
}

size_t lm_client_pending_events(const lm_client *c)
{
	return c->q_count + (c->dropped_unreported ? 1 : 0);
}

/* Take the reply to @p id out of the queue: 1 found (status in *rc). */
int lm__client_take_reply(lm_client *c, uint32_t id, int *rc)
{
	size_t i;

	for (i = 0; i < c->q_count; i++) {
		lm_client_event *ev = q_at(c, i);

		if ((ev->type == LM_CLIENT_EV_OK || ev->type == LM_CLIENT_EV_ERROR) &&
		    ev->request == id) {
			*rc = ev->type == LM_CLIENT_EV_OK
				      ? 0
				      : lm_error_set(ev->status, "%s", ev->text);
			q_remove(c, i);
			return 1;
		}
	}
	return 0;
}

/* ------------------------------------------------------------- state */

lm_client_state lm_client_get_state(const lm_client *c)
{
	return c->state;
}

int lm_client_fd(const lm_client *c)
{
	return c->fd;
}

int lm_client_get_server_info(lm_client_server_info *out, const lm_client *c)
{
	if (!out || !c || c->state != LM_CLIENT_READY)
		return lm_error_set(LM_ENODEV, "not connected");
	*out = c->info;
	return 0;
}

int lm_client_last_error(const lm_client *c)
{
	return c->last_error;
}

uint32_t lm_client_last_request(const lm_client *c)
{
	return c->last_id;
}

unsigned lm_client_subscriptions(const lm_client *c)
{
	return c->subs;
}

int lm_client_holds_motors(const lm_client *c)
{
	return c->holds;
}

/* ---------------------------------------------------------- requests */

static int ready(lm_client *c)
{
	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	if (c->state != LM_CLIENT_READY)
		return lm_error_set(LM_ENODEV, "not connected to %s:%s", c->host,
				    c->port);
	return 0;
}

static int devices_msg(lm_client *c, unsigned devices, int subscribe)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Subscribe sub = LM__LASMAP__SUBSCRIBE__INIT;
	Lm__Lasmap__Unsubscribe unsub = LM__LASMAP__UNSUBSCRIBE__INIT;
	Lm__Lasmap__Device list[2];
	size_t n = 0;
	int rc;

	if ((rc = ready(c)) < 0)
		return rc;
	if (!devices || (devices & ~(unsigned)(LM_DEVICE_LASER | LM_DEVICE_POSITION)))
		return lm_error_set(LM_EINVAL, "bad device set 0x%x", devices);
	if (devices & LM_DEVICE_LASER)
		list[n++] = LM__LASMAP__DEVICE__DEVICE_LASER;
	if (devices & LM_DEVICE_POSITION)
		list[n++] = LM__LASMAP__DEVICE__DEVICE_POSITION;
	if (subscribe) {
		sub.n_devices = n;
		sub.devices = list;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_SUBSCRIBE;
		env.subscribe = &sub;
	} else {
		unsub.n_devices = n;
		unsub.devices = list;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_UNSUBSCRIBE;
		env.unsubscribe = &unsub;
	}
	if ((rc = lm__client_send(c, &env, 1)) < 0)
		return rc;
	if (subscribe) {
		c->subs |= devices;
		c->subscribe_id = c->last_id;
		c->subscribe_bits = devices;
	} else {
		c->subs &= ~devices;
	}
	return 0;
}

int lm_client_subscribe(lm_client *c, unsigned devices)
{
	return devices_msg(c, devices, 1);
}

int lm_client_unsubscribe(lm_client *c, unsigned devices)
{
	return devices_msg(c, devices, 0);
}

static int empty_msg(lm_client *c, Lm__Lasmap__Envelope__BodyCase body)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__AcquireMotors acquire = LM__LASMAP__ACQUIRE_MOTORS__INIT;
	Lm__Lasmap__ReleaseMotors release = LM__LASMAP__RELEASE_MOTORS__INIT;
	Lm__Lasmap__Stop stop = LM__LASMAP__STOP__INIT;
	int rc;

	if ((rc = ready(c)) < 0)
		return rc;
	env.body_case = body;
	if (body == LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS)
		env.acquire_motors = &acquire;
	else if (body == LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS)
		env.release_motors = &release;
	else
		env.stop = &stop;
	return lm__client_send(c, &env, 1);
}

int lm_client_acquire_motors(lm_client *c)
{
	int rc = empty_msg(c, LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS);

	if (rc == 0)
		c->acquire_id = c->last_id;
	return rc;
}

int lm_client_release_motors(lm_client *c)
{
	int rc = empty_msg(c, LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS);

	if (rc == 0) {
		c->release_id = c->last_id;
		c->motion = LM__MOTION_NONE;
	}
	return rc;
}

int lm_client_stop(lm_client *c)
{
	int rc = empty_msg(c, LM__LASMAP__ENVELOPE__BODY_STOP);

	if (rc == 0)
		c->motion = LM__MOTION_NONE;
	return rc;
}

static int motion(lm_client *c, lm__motion kind, double a, double b, int pad)
{
	int rc;

	if ((rc = ready(c)) < 0)
		return rc;
	if ((rc = lm__client_send_motion(c, kind, a, b, pad, 1)) < 0)
		return rc;
	/* A pad stop is a stop: nothing to refresh. */
	c->motion = kind == LM__MOTION_PAD && pad == LM_PAD_STOP ? LM__MOTION_NONE
								 : kind;
	c->motion_a = a;
	c->motion_b = b;
	c->motion_pad = pad;
	c->next_refresh = lm__client_now() + c->opt.motion_refresh_ms * 1e-3;
	return 0;
}

int lm_client_velocity(lm_client *c, double v_mps, double w_radps)
{
	if (!isfinite(v_mps) || !isfinite(w_radps))
		return lm_error_set(LM_EINVAL, "velocity not finite");
	return motion(c, LM__MOTION_VELOCITY, v_mps, w_radps, 0);
}

int lm_client_wheels(lm_client *c, double left, double right)
{
	if (!isfinite(left) || !isfinite(right) || fabs(left) > 100.0 ||
	    fabs(right) > 100.0)
		return lm_error_set(LM_EINVAL, "wheel percentages %g, %g not in -100..100",
				    left, right);
	return motion(c, LM__MOTION_WHEELS, left, right, 0);
}

int lm_client_pad(lm_client *c, lm_pad_cmd cmd, double speed_percent)
{
	if ((int)cmd < 0 || cmd >= LM_PAD_COUNT)
		return lm_error_set(LM_EINVAL, "unknown pad command %d", (int)cmd);
	if (cmd == LM_PAD_STOP)
		speed_percent = 0.0;
	if (!isfinite(speed_percent) || speed_percent < 0.0 || speed_percent > 100.0)
		return lm_error_set(LM_EINVAL, "speed %g %% not in 0..100", speed_percent);
	return motion(c, LM__MOTION_PAD, speed_percent, 0.0, (int)cmd);
}

int lm_client_set_laser(lm_client *c, const lm_client_laser_config *cfg)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__SetLaserConfig m = LM__LASMAP__SET_LASER_CONFIG__INIT;
	int rc;

	if ((rc = ready(c)) < 0)
		return rc;
	if (!cfg)
		return lm_error_set(LM_EINVAL, "no laser configuration");
	if (cfg->resolution_cdeg && cfg->resolution_cdeg != 100 &&
	    cfg->resolution_cdeg != 50 && cfg->resolution_cdeg != 25)
		return lm_error_set(LM_EINVAL, "resolution %u/100 deg not 100, 50 or 25",
				    cfg->resolution_cdeg);
	if (cfg->fov_deg && cfg->fov_deg != 180 && cfg->fov_deg != 100)
		return lm_error_set(LM_EINVAL, "field of view %u deg not 180 or 100",
				    cfg->fov_deg);
	if (cfg->units != LM_UNITS_UNCHANGED && cfg->units != LM_UNITS_CM &&
	    cfg->units != LM_UNITS_MM)
		return lm_error_set(LM_EINVAL, "unknown range units %d", (int)cfg->units);
	m.has_resolution_cdeg = cfg->resolution_cdeg != 0;
	m.resolution_cdeg = cfg->resolution_cdeg;
	m.has_units = cfg->units != LM_UNITS_UNCHANGED;
	m.units = (Lm__Lasmap__RangeUnits)cfg->units;
	m.has_fov_deg = cfg->fov_deg != 0;
	m.fov_deg = cfg->fov_deg;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_SET_LASER_CONFIG;
	env.set_laser_config = &m;
	return lm__client_send(c, &env, 1);
}

int lm_client_ping(lm_client *c)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Ping m = LM__LASMAP__PING__INIT;
	int rc;

	if ((rc = ready(c)) < 0)
		return rc;
	m.has_nonce = 1;
	m.nonce = ++c->ping_nonce;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_PING;
	env.ping = &m;
	return lm__client_send(c, &env, 0);
}
