/* The protocol session: what each message from a client does. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lasmap.pb-c.h"

#include "clock.h"
#include "log.h"
#include "server.h"

#define E(name) LM__LASMAP__ERROR_CODE__ERROR_##name

static uint32_t rid(const Lm__Lasmap__Envelope *env)
{
	return env->has_id ? env->id : 0;
}

/* Send @p env as the answer to @p req. */
static int send_reply(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req,
		      Lm__Lasmap__Envelope *env)
{
	if (req->has_id && req->id) {
		env->has_in_reply_to = 1;
		env->in_reply_to = req->id;
	}
	return lmd_conn_send_env(s, c, env, LMD_KIND_OTHER);
}

static int reply_ok(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Ok ok = LM__LASMAP__OK__INIT;

	if (!req->has_id || req->id == 0)
		return 0;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_OK;
	env.ok = &ok;
	return send_reply(s, c, req, &env);
}

static int hello(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req)
{
	const Lm__Lasmap__Hello *h = req->hello;
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Welcome w = LM__LASMAP__WELCOME__INIT;
	Lm__Lasmap__LaserInfo li = LM__LASMAP__LASER_INFO__INIT;
	Lm__Lasmap__MotorInfo mi = LM__LASMAP__MOTOR_INFO__INIT;
	char server_name[64], model[64];
	unsigned hi = h->has_protocol_version ? h->protocol_version : 0;
	unsigned lo = h->has_min_protocol_version && h->min_protocol_version ? h->min_protocol_version : hi;
	size_t i;

	if (c->welcomed)
		return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL, "already welcomed");
	/* The token first: a wrong one learns nothing else. */
	if (s->need_token &&
	    !(h->has_token && lmd_token_equal(s->token, h->token.data, h->token.len)))
		return lmd_conn_error(s, c, rid(req), E(BAD_TOKEN), 1, NULL,
				      h->has_token && h->token.len ? "wrong token" : "a token is required");
	if (hi < LM_PROTO_MIN_VERSION || lo > LM_PROTO_VERSION || lo > hi)
		return lmd_conn_error(s, c, rid(req), E(BAD_VERSION), 1, NULL,
				      "this server speaks protocol version %d to %d, not %u to %u",
				      LM_PROTO_MIN_VERSION, LM_PROTO_VERSION, lo, hi);
	if (h->client_name && h->client_name[0]) {
		/* Printable ASCII only, at most 64 bytes: it goes to logs and
		 * to other clients' messages. */
		for (i = 0; h->client_name[i] && i < sizeof(c->name) - 1; i++) {
			unsigned char ch = (unsigned char)h->client_name[i];

			c->name[i] = ch >= 0x20 && ch < 0x7F ? (char)ch : '?';
		}
		c->name[i] = '\0';
	}
	if (h->has_max_frame_bytes && h->max_frame_bytes >= 1024)
		c->peer_max_frame = h->max_frame_bytes;
	c->welcomed = 1;
	lmd_info("client %u (%s) from %s welcomed", (unsigned)c->id, c->name, c->peer);

	snprintf(server_name, sizeof(server_name), "lasmapd %s", PACKAGE_VERSION);
	w.has_protocol_version = 1;
	w.protocol_version = hi < LM_PROTO_VERSION ? hi : LM_PROTO_VERSION;
	w.server_name = server_name;
	w.has_client_id = 1;
	w.client_id = c->id;
	w.has_max_frame_bytes = 1;
	w.max_frame_bytes = (uint32_t)s->cfg->max_frame;
	w.has_max_clients = 1;
	w.max_clients = (uint32_t)s->cfg->max_clients;
	w.has_max_message_rate_hz = 1;
	w.max_message_rate_hz = (uint32_t)s->cfg->max_rate;
	w.has_idle_timeout_ms = 1;
	w.idle_timeout_ms = (uint32_t)(s->cfg->idle_timeout_s * 1000.0);
	w.has_deadman_ms = 1;
	w.deadman_ms = s->cfg->deadman_ms;
	w.has_position_rate_hz = 1;
	w.position_rate_hz = (uint32_t)s->cfg->state_hz;
	w.has_robot = 1;
	w.robot = s->sim ? LM__LASMAP__ROBOT_KIND__ROBOT_SIMULATED : LM__LASMAP__ROBOT_KIND__ROBOT_REAL;
	w.has_scan_queue = 1;
	w.scan_queue = (uint32_t)s->cfg->queue_scans;
	if (s->laser) {
		lmd_fill_laser_info(s, &li, model, sizeof(model));
		w.laser = &li;
	}
	if (s->motors) {
		lmd_fill_motor_info(s, &mi);
		w.motors = &mi;
	}
	env.body_case = LM__LASMAP__ENVELOPE__BODY_WELCOME;
	env.welcome = &w;
	return send_reply(s, c, req, &env);
}

static unsigned device_bits(const Lm__Lasmap__Device *d, size_t n, int *bad)
{
	unsigned bits = 0;
	size_t i;

	*bad = 0;
	for (i = 0; i < n; i++) {
		if (d[i] == LM__LASMAP__DEVICE__DEVICE_LASER)
			bits |= LM_DEVICE_LASER;
		else if (d[i] == LM__LASMAP__DEVICE__DEVICE_POSITION)
			bits |= LM_DEVICE_POSITION;
		else
			*bad = 1;
	}
	return bits;
}

static int subscribe(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req, int on)
{
	const Lm__Lasmap__Device *d = on ? req->subscribe->devices : req->unsubscribe->devices;
	size_t n = on ? req->subscribe->n_devices : req->unsubscribe->n_devices;
	int bad;
	unsigned bits = device_bits(d, n, &bad);

	if (bad || bits == 0)
		return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
				      "subscribe to DEVICE_LASER and/or DEVICE_POSITION");
	if (!on) {
		if ((c->subs & bits) != bits)
			return lmd_conn_error(s, c, rid(req), E(NOT_SUBSCRIBED), 0, NULL,
					      "not subscribed to that device");
		c->subs &= ~bits;
		return reply_ok(s, c, req);
	}
	if ((bits & LM_DEVICE_LASER) && !s->laser)
		return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
				      "this server has no laser");
	if ((bits & LM_DEVICE_POSITION) && !s->motors)
		return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
				      "this server has no motors");
	c->subs |= bits;
	if (reply_ok(s, c, req) < 0)
		return -1;
	/* Tell a new subscriber at once what is wrong, and where the robot is. */
	if ((bits & LM_DEVICE_LASER) && s->laser_state != LMD_LASER_OK &&
	    lmd_send_device_status(s, c, LM_DEVICE_LASER) < 0)
		return -1;
	if (bits & LM_DEVICE_POSITION) {
		if (s->motors_fault && lmd_send_device_status(s, c, LM_DEVICE_POSITION) < 0)
			return -1;
		return lmd_send_state(s, c);
	}
	return 0;
}

void lmd_session_release(lmd_server *s, lmd_conn *c, const char *why)
{
	if (s->holder != c)
		return;
	s->holder = NULL;
	if (s->motors && lmd_motors_stop(s->motors) < 0)
		lmd_warn("motors: stop failed: %s", lm_error_detail());
	lmd_info("motors released by client %u (%s): %s", (unsigned)c->id, c->name, why);
	lmd_broadcast_state(s);
}

static int motors_busy(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req)
{
	if (!s->motors)
		return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
				      "this server has no motors");
	if (s->holder && s->holder != c)
		return lmd_conn_error(s, c, rid(req), E(MOTORS_HELD), 0, s->holder->name,
				      "the motors are held by %s", s->holder->name) < 0 ? -1 : 1;
	return 0;
}

/* The answer to a drive call. */
static int drive_result(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req, int rc)
{
	if (rc == 0)
		return reply_ok(s, c, req);
	if (rc == LM_EINVAL || rc == LM_ERANGE)
		return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL, "%s",
				      lm_error_detail());
	lmd_broadcast_motor_status(s);
	return lmd_conn_error(s, c, rid(req), E(DEVICE_FAULT), 0, NULL, "motors: %s",
			      lm_error_detail());
}

static int finite2(double a, double b)
{
	return isfinite(a) && isfinite(b);
}

static int motion(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req)
{
	int rc = motors_busy(s, c, req);

	if (rc)
		return rc < 0 ? -1 : 0;
	if (s->holder != c)
		return lmd_conn_error(s, c, rid(req), E(MOTORS_NOT_HELD), 0, NULL,
				      "acquire the motors first");
	switch (req->body_case) {
	case LM__LASMAP__ENVELOPE__BODY_VELOCITY: {
		double v = req->velocity->v_mps, w = req->velocity->w_radps;

		if (!finite2(v, w))
			return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
					      "speeds must be finite");
		rc = lmd_motors_velocity(s->motors, v, w);
		break;
	}
	case LM__LASMAP__ENVELOPE__BODY_WHEELS: {
		double l = req->wheels->left_percent, r = req->wheels->right_percent;

		if (!finite2(l, r) || fabs(l) > 100.0 || fabs(r) > 100.0)
			return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
					      "wheel percentages must be within -100..100");
		rc = lmd_motors_wheels(s->motors, l / 100.0, r / 100.0);
		break;
	}
	default: { /* pad */
		double p = req->pad->has_speed_percent ? req->pad->speed_percent : 50.0;

		if ((unsigned)req->pad->command >= LM_DRIVE_PAD_COUNT || !isfinite(p) || p < 0.0 ||
		    p > 100.0)
			return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
					      "a pad command and a speed of 0..100 %%");
		rc = lmd_motors_pad(s->motors, (lm_drive_pad_cmd)req->pad->command, p);
		break;
	}
	}
	return drive_result(s, c, req, rc);
}

/* SetLaserConfig: checked here, carried out by the laser's thread; the
 * answer comes when it is done (lmd_broadcast_laser_config()). */
static int laser_config(lmd_server *s, lmd_conn *c, const Lm__Lasmap__Envelope *req)
{
	const Lm__Lasmap__SetLaserConfig *lc = req->set_laser_config;
	lm_sick_options o;

	if (!s->laser)
		return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
				      "this server has no laser");
	o = lmd_laser_options(s->laser);
	if (lc->has_fov_deg && lc->fov_deg) {
		if (lc->fov_deg != 180 && lc->fov_deg != 100)
			return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
					      "the field of view is 180 or 100 degrees");
		o.fov_deg = (int)lc->fov_deg;
	}
	if (lc->has_resolution_cdeg && lc->resolution_cdeg) {
		if (lc->resolution_cdeg != 100 && lc->resolution_cdeg != 50 &&
		    lc->resolution_cdeg != 25)
			return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
					      "the resolution is 100, 50 or 25 hundredths of a degree");
		o.res_cdeg = (int)lc->resolution_cdeg;
	}
	if (o.res_cdeg == 25 && o.fov_deg != 100)
		return lmd_conn_error(s, c, rid(req), E(UNSUPPORTED), 0, NULL,
				      "0.25 degree steps need the 100 degree field");
	if (lc->has_units && lc->units == LM__LASMAP__RANGE_UNITS__UNITS_CM)
		o.units = LM_SICK_UNITS_CM_80M;
	else if (lc->has_units && lc->units == LM__LASMAP__RANGE_UNITS__UNITS_MM)
		o.units = LM_SICK_UNITS_MM_8M;
	else if (lc->has_units && lc->units != LM__LASMAP__RANGE_UNITS__UNITS_UNKNOWN)
		return lmd_conn_error(s, c, rid(req), E(BAD_ARGUMENT), 0, NULL,
				      "the units are cm or mm");
	if (s->config_ticket != s->config_seen ||
	    lmd_laser_reconfigure(s->laser, &o, s->config_ticket + 1) < 0)
		return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
				      "the laser is being set up for another request");
	s->config_ticket++;
	s->config_conn = c->id;
	s->config_req = rid(req);
	lmd_info("client %u (%s) sets the laser up again", (unsigned)c->id, c->name);
	return 0;
}

int lmd_session_handle(lmd_server *s, lmd_conn *c, Lm__Lasmap__Envelope *req)
{
	int rc;

	if (!c->welcomed && req->body_case != LM__LASMAP__ENVELOPE__BODY_HELLO)
		return lmd_conn_error(s, c, rid(req), E(NOT_WELCOMED), 1, NULL,
				      "the first frame must be a Hello");
	switch (req->body_case) {
	case LM__LASMAP__ENVELOPE__BODY_HELLO:
		return hello(s, c, req);
	case LM__LASMAP__ENVELOPE__BODY_PING: {
		Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
		Lm__Lasmap__Pong pong = LM__LASMAP__PONG__INIT;

		pong.has_nonce = req->ping->has_nonce;
		pong.nonce = req->ping->nonce;
		pong.has_sent_s = req->ping->has_sent_s;
		pong.sent_s = req->ping->sent_s;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_PONG;
		env.pong = &pong;
		return send_reply(s, c, req, &env);
	}
	case LM__LASMAP__ENVELOPE__BODY_PONG:
	case LM__LASMAP__ENVELOPE__BODY__NOT_SET: /* keep-alive */
		return 0;
	case LM__LASMAP__ENVELOPE__BODY_BYE:
		c->closing = 1;
		c->close_by = lmd_mono() + 1.0;
		return -1;
	case LM__LASMAP__ENVELOPE__BODY_SUBSCRIBE:
		return subscribe(s, c, req, 1);
	case LM__LASMAP__ENVELOPE__BODY_UNSUBSCRIBE:
		return subscribe(s, c, req, 0);
	case LM__LASMAP__ENVELOPE__BODY_SET_LASER_CONFIG:
		return laser_config(s, c, req);
	case LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS:
		if ((rc = motors_busy(s, c, req)))
			return rc < 0 ? -1 : 0;
		if (s->holder != c) {
			s->holder = c;
			lmd_info("motors acquired by client %u (%s)", (unsigned)c->id, c->name);
		}
		if (reply_ok(s, c, req) < 0)
			return -1;
		lmd_broadcast_state(s);
		return 0;
	case LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS:
		if (s->holder != c)
			return lmd_conn_error(s, c, rid(req), E(MOTORS_NOT_HELD), 0, NULL,
					      "this client does not hold the motors");
		lmd_session_release(s, c, "released");
		return reply_ok(s, c, req);
	case LM__LASMAP__ENVELOPE__BODY_VELOCITY:
	case LM__LASMAP__ENVELOPE__BODY_WHEELS:
	case LM__LASMAP__ENVELOPE__BODY_PAD:
		return motion(s, c, req);
	case LM__LASMAP__ENVELOPE__BODY_STOP:
		/* Anyone may stop the robot: a safety command. */
		if (!s->motors)
			return lmd_conn_error(s, c, rid(req), E(DEVICE_UNAVAILABLE), 0, NULL,
					      "this server has no motors");
		return drive_result(s, c, req, lmd_motors_stop(s->motors));
	default:
		return lmd_conn_error(s, c, rid(req), E(UNSUPPORTED), 0, NULL,
				      "this server does not take that message from clients");
	}
}
