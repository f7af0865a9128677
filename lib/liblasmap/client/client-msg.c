/* What the client sends (Hello, motion) and how it turns the server's
 * messages into events. Strings and numbers from the server are copied
 * with bounds and checked; a message that breaks the protocol ends the
 * connection (LM_EPROTO) rather than reaching the caller half-valid. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lasmap/errors.h"
#include "client-private.h"

int lm__client_send_hello(lm_client *c)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Hello h = LM__LASMAP__HELLO__INIT;

	h.has_protocol_version = 1;
	h.protocol_version = LM_PROTO_VERSION;
	h.has_min_protocol_version = 1;
	h.min_protocol_version = LM_PROTO_MIN_VERSION;
	if (*c->token) {
		h.has_token = 1;
		h.token.len = strlen(c->token);
		h.token.data = (uint8_t *)c->token;
	}
	h.client_name = c->name;
	h.has_max_frame_bytes = 1;
	h.max_frame_bytes = (uint32_t)c->opt.max_frame_bytes;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_HELLO;
	env.hello = &h;
	return lm__client_send(c, &env, 1);
}

int lm__client_send_motion(lm_client *c, lm__motion kind, double a, double b,
			   int pad, int with_id)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Velocity v = LM__LASMAP__VELOCITY__INIT;
	Lm__Lasmap__Wheels w = LM__LASMAP__WHEELS__INIT;
	Lm__Lasmap__Pad p = LM__LASMAP__PAD__INIT;

	switch (kind) {
	case LM__MOTION_VELOCITY:
		v.has_v_mps = v.has_w_radps = 1;
		v.v_mps = a;
		v.w_radps = b;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_VELOCITY;
		env.velocity = &v;
		break;
	case LM__MOTION_WHEELS:
		w.has_left_percent = w.has_right_percent = 1;
		w.left_percent = a;
		w.right_percent = b;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_WHEELS;
		env.wheels = &w;
		break;
	case LM__MOTION_PAD:
		p.has_command = p.has_speed_percent = 1;
		p.command = (Lm__Lasmap__PadCommand)pad;
		p.speed_percent = a;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_PAD;
		env.pad = &p;
		break;
	default:
		return 0;
	}
	return lm__client_send(c, &env, with_id);
}

int lm__client_resend_motion(lm_client *c)
{
	/* Without an id: a refresh wants no Ok, only errors come back. */
	return lm__client_send_motion(c, c->motion, c->motion_a, c->motion_b,
				      c->motion_pad, 0);
}

static void copy_str(char *dst, size_t cap, const char *src)
{
	snprintf(dst, cap, "%s", src ? src : "");
}

static double num(protobuf_c_boolean has, double v)
{
	return has && isfinite(v) ? v : 0.0;
}

static void laser_info(lm_client_laser *l, const Lm__Lasmap__LaserInfo *m)
{
	memset(l, 0, sizeof(*l));
	l->available = m->has_available && m->available;
	copy_str(l->model, sizeof(l->model), m->model);
	l->rays = m->has_rays ? m->rays : 0;
	l->start_angle_rad = num(m->has_start_angle_rad, m->start_angle_rad);
	l->step_rad = num(m->has_step_rad, m->step_rad);
	l->max_range_m = num(m->has_max_range_m, m->max_range_m);
	l->fov_deg = m->has_fov_deg ? m->fov_deg : 0;
	l->resolution_cdeg = m->has_resolution_cdeg ? m->resolution_cdeg : 0;
	l->units = m->has_units && ((int)m->units == LM_UNITS_CM || (int)m->units == LM_UNITS_MM)
			   ? (lm_proto_units)m->units
			   : LM_UNITS_UNCHANGED;
	l->scan_rate_hz = num(m->has_scan_rate_hz, m->scan_rate_hz);
	l->baud = m->has_baud ? m->baud : 0;
}

static void welcome(lm_client *c, const Lm__Lasmap__Welcome *w)
{
	lm_client_server_info *i = &c->info;
	lm_client_event *ev;
	unsigned v = w->has_protocol_version ? w->protocol_version : 0;

	if (c->state != LM_CLIENT_CONNECTING) {
		lm__client_lose(c, LM_EPROTO, "%s:%s sent a second Welcome", c->host,
				c->port);
		return;
	}
	if (v < LM_PROTO_MIN_VERSION || v > LM_PROTO_VERSION) {
		lm__client_lose(c, LM_EUNSUPPORTED,
				"%s:%s speaks protocol version %u, we speak %d..%d",
				c->host, c->port, v, LM_PROTO_MIN_VERSION, LM_PROTO_VERSION);
		return;
	}
	memset(i, 0, sizeof(*i));
	i->protocol_version = v;
	copy_str(i->server_name, sizeof(i->server_name), w->server_name);
	i->client_id = w->has_client_id ? w->client_id : 0;
	i->max_frame_bytes = w->has_max_frame_bytes && w->max_frame_bytes
				     ? w->max_frame_bytes
				     : LM_PROTO_DEFAULT_MAX_FRAME;
	i->max_clients = w->has_max_clients ? w->max_clients : 0;
	i->max_message_rate_hz = w->has_max_message_rate_hz ? w->max_message_rate_hz : 0;
	i->idle_timeout_ms = w->has_idle_timeout_ms ? w->idle_timeout_ms : 0;
	i->deadman_ms = w->has_deadman_ms ? w->deadman_ms : 0;
	i->position_rate_hz = w->has_position_rate_hz ? w->position_rate_hz : 0;
	i->scan_queue = w->has_scan_queue ? w->scan_queue : 0;
	i->robot = w->has_robot && (int)w->robot <= LM_ROBOT_SIMULATED ? (lm_robot_kind)w->robot
								  : LM_ROBOT_UNKNOWN;
	i->has_laser = w->laser != NULL;
	if (w->laser)
		laser_info(&i->laser, w->laser);
	i->has_motors = w->motors != NULL;
	if (w->motors) {
		i->motors.wheel_base_m = num(w->motors->has_wheel_base_m,
					     w->motors->wheel_base_m);
		i->motors.max_wheel_speed_mps = num(w->motors->has_max_wheel_speed_mps,
						    w->motors->max_wheel_speed_mps);
		i->motors.speed_limit = num(w->motors->has_speed_limit,
					    w->motors->speed_limit);
		i->motors.curve_percent = num(w->motors->has_curve_percent,
					      w->motors->curve_percent);
	}
	c->peer_max_frame = i->max_frame_bytes > LM_PROTO_MAX_FRAME_LIMIT
				    ? LM_PROTO_MAX_FRAME_LIMIT
				    : i->max_frame_bytes;
	lm_frame_reader_set_limit(c->reader, c->opt.max_frame_bytes);
	c->state = LM_CLIENT_READY;
	c->backoff_ms = c->opt.reconnect_min_ms;
	c->server_dropped = 0;
	if ((ev = lm__client_push(c, LM_CLIENT_EV_CONNECTED))) {
		ev->server = *i;
		ev->reconnected = c->reconnecting;
	}
	c->reconnecting = 0;
	if (c->subs) {
		unsigned subs = c->subs;

		/* Restore what the caller had subscribed to; its Ok is ours. */
		if (lm_client_subscribe(c, subs) == 0) {
			c->resubscribe_id = c->last_id;
			c->last_id = 0;
		}
	}
}

static void error_msg(lm_client *c, const Lm__Lasmap__Envelope *env,
		      const Lm__Lasmap__Error *e)
{
	int code = e->has_code && (int)e->code >= 0 && (int)e->code < LM_PROTO_ERR_COUNT
			   ? (int)e->code
			   : LM_PROTO_ERR_UNKNOWN;
	int fatal = e->has_fatal && e->fatal;
	uint32_t req = env->has_in_reply_to ? env->in_reply_to : 0;
	lm_client_event *ev;
	char text[160];

	c->last_error = code;
	copy_str(text, sizeof(text), e->message);
	if (c->state == LM_CLIENT_CONNECTING) {
		/* Refused at the Hello: the attempt fails with the reason. */
		lm__client_lose(c, lm_proto_error_status(code), "%s:%s refused: %s (%s)",
				c->host, c->port, text, lm_proto_error_name(code));
		return;
	}
	if (req && req == c->acquire_id)
		c->acquire_id = 0;
	/* A refused subscription is not restored on reconnection. */
	if (req && req == c->subscribe_id) {
		c->subs &= ~c->subscribe_bits;
		c->subscribe_id = 0;
	}
	if (code == LM_PROTO_ERR_MOTORS_NOT_HELD || code == LM_PROTO_ERR_MOTORS_HELD) {
		c->holds = 0;
		c->motion = LM__MOTION_NONE;
	}
	if ((ev = lm__client_push(c, LM_CLIENT_EV_ERROR))) {
		ev->request = req;
		ev->error = code;
		ev->status = lm_proto_error_status(code);
		ev->fatal = fatal;
		copy_str(ev->holder, sizeof(ev->holder), e->holder);
		if (code == LM_PROTO_ERR_MOTORS_HELD && e->holder && *e->holder)
			snprintf(ev->text, sizeof(ev->text), "motors held by %s: %s",
				 ev->holder, text);
		else
			snprintf(ev->text, sizeof(ev->text), "%s (%s)", text,
				 lm_proto_error_name(code));
	}
	if (fatal)
		lm__client_lose(c, lm_proto_error_status(code), "%s:%s closed: %s (%s)",
				c->host, c->port, text, lm_proto_error_name(code));
}

static void ok_msg(lm_client *c, const Lm__Lasmap__Envelope *env)
{
	uint32_t req = env->has_in_reply_to ? env->in_reply_to : 0;
	lm_client_event *ev;

	if (req && req == c->acquire_id) {
		c->holds = 1;
		c->acquire_id = 0;
	}
	if (req && req == c->release_id) {
		c->holds = 0;
		c->release_id = 0;
	}
	if (req && req == c->resubscribe_id) {
		c->resubscribe_id = 0;
		return;
	}
	if (req && (ev = lm__client_push(c, LM_CLIENT_EV_OK)))
		ev->request = req;
}

static void scan_msg(lm_client *c, const Lm__Lasmap__Scan *m)
{
	lm_client_event *ev;
	lm_scan *s;

	if (!(c->subs & LM_DEVICE_LASER))
		return; /* in flight when we unsubscribed */
	if (lm_proto_scan_to_lm(&s, m) < 0) {
		lm__client_lose(c, LM_EPROTO, "bad scan from %s:%s: %s", c->host, c->port,
				lm_error_detail());
		return;
	}
	if (m->has_dropped && m->dropped > c->server_dropped) {
		unsigned long long d = m->dropped - c->server_dropped;

		c->server_dropped = m->dropped;
		c->dropped_total += d;
		if ((ev = lm__client_push(c, LM_CLIENT_EV_DROPPED))) {
			ev->dropped = d;
			ev->dropped_total = c->dropped_total;
		}
	}
	ev = lm__client_push(c, LM_CLIENT_EV_SCAN);
	if (!ev) {
		lm_scan_free(s);
		return;
	}
	ev->scan = s;
	ev->scan_info.seq = m->has_seq ? m->seq : 0;
	ev->scan_info.timestamp_s = num(m->has_timestamp_s, m->timestamp_s);
	ev->scan_info.telegram_rx_mono_s = num(m->has_telegram_rx_mono_s,
					       m->telegram_rx_mono_s);
	ev->scan_info.received_mono_s = lm__client_now();
	ev->scan_info.has_odometry = m->odometry != NULL;
	ev->scan_info.server_dropped = m->has_dropped ? m->dropped : 0;
	ev->scan_info.telegram_index = m->has_telegram_index ? m->telegram_index : 0;
}

static void position_msg(lm_client *c, const Lm__Lasmap__PositionState *m)
{
	lm_client_event *ev;
	lm_client_position *p;

	c->holds = m->has_you_hold && m->you_hold;
	if (!c->holds)
		c->motion = LM__MOTION_NONE;
	if (!(ev = lm__client_push(c, LM_CLIENT_EV_POSITION)))
		return;
	p = &ev->position;
	p->timestamp_s = num(m->has_timestamp_s, m->timestamp_s);
	if (m->odometry) {
		p->odometry.x = num(m->odometry->has_x_m, m->odometry->x_m);
		p->odometry.y = num(m->odometry->has_y_m, m->odometry->y_m);
		p->odometry.theta = num(m->odometry->has_theta_rad, m->odometry->theta_rad);
	}
	p->v_mps = num(m->has_v_mps, m->v_mps);
	p->w_radps = num(m->has_w_radps, m->w_radps);
	p->left_percent = num(m->has_left_percent, m->left_percent);
	p->right_percent = num(m->has_right_percent, m->right_percent);
	copy_str(p->holder, sizeof(p->holder), m->holder);
	p->holder_id = m->has_holder_id ? m->holder_id : 0;
	p->you_hold = c->holds;
	p->moving = m->has_moving && m->moving;
	p->deadman_armed = m->has_deadman_armed && m->deadman_armed;
	p->deadman_ms = m->has_deadman_ms ? m->deadman_ms : 0;
	p->deadman_stops = m->has_deadman_stops ? m->deadman_stops : 0;
	p->bus_ok = !m->has_bus_ok || m->bus_ok;
	copy_str(p->bus_fault, sizeof(p->bus_fault), m->bus_fault);
	p->clamped = m->has_clamped && m->clamped;
	p->seq = m->has_seq ? m->seq : 0;
}

static void reply_pong(lm_client *c, const Lm__Lasmap__Ping *ping)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Pong pong = LM__LASMAP__PONG__INIT;

	pong.has_nonce = ping->has_nonce;
	pong.nonce = ping->nonce;
	pong.has_sent_s = ping->has_sent_s;
	pong.sent_s = ping->sent_s;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_PONG;
	env.pong = &pong;
	lm__client_send(c, &env, 0);
}

void lm__client_handle(lm_client *c, Lm__Lasmap__Envelope *env)
{
	lm_client_event *ev;

	if (c->state == LM_CLIENT_CONNECTING &&
	    env->body_case != LM__LASMAP__ENVELOPE__BODY_WELCOME &&
	    env->body_case != LM__LASMAP__ENVELOPE__BODY_ERROR &&
	    env->body_case != LM__LASMAP__ENVELOPE__BODY_PING &&
	    env->body_case != LM__LASMAP__ENVELOPE__BODY__NOT_SET) {
		lm__client_lose(c, LM_EPROTO, "%s:%s sent message %d before its Welcome",
				c->host, c->port, (int)env->body_case);
		return;
	}
	switch (env->body_case) {
	case LM__LASMAP__ENVELOPE__BODY_WELCOME:
		welcome(c, env->welcome);
		break;
	case LM__LASMAP__ENVELOPE__BODY_ERROR:
		error_msg(c, env, env->error);
		break;
	case LM__LASMAP__ENVELOPE__BODY_OK:
		ok_msg(c, env);
		break;
	case LM__LASMAP__ENVELOPE__BODY_SCAN:
		scan_msg(c, env->scan);
		break;
	case LM__LASMAP__ENVELOPE__BODY_POSITION_STATE:
		position_msg(c, env->position_state);
		break;
	case LM__LASMAP__ENVELOPE__BODY_LASER_INFO:
		laser_info(&c->info.laser, env->laser_info);
		c->info.has_laser = 1;
		if ((ev = lm__client_push(c, LM_CLIENT_EV_LASER)))
			ev->laser = c->info.laser;
		break;
	case LM__LASMAP__ENVELOPE__BODY_DEVICE_STATUS: {
		const Lm__Lasmap__DeviceStatus *d = env->device_status;
		int dev = d->has_device && d->device == LM__LASMAP__DEVICE__DEVICE_LASER
				  ? LM_DEVICE_LASER
			  : d->has_device && d->device == LM__LASMAP__DEVICE__DEVICE_POSITION
				  ? LM_DEVICE_POSITION
				  : 0;

		if (dev && (ev = lm__client_push(c, LM_CLIENT_EV_DEVICE))) {
			ev->device = dev;
			ev->available = d->has_available && d->available;
			copy_str(ev->text, sizeof(ev->text), d->detail);
		}
		break;
	}
	case LM__LASMAP__ENVELOPE__BODY_PING:
		reply_pong(c, env->ping);
		break;
	case LM__LASMAP__ENVELOPE__BODY_PONG:
	case LM__LASMAP__ENVELOPE__BODY__NOT_SET:
		break; /* any frame refreshed the timeout; unknown bodies ignored */
	case LM__LASMAP__ENVELOPE__BODY_BYE:
		lm__client_lose(c, LM_EIO, "%s:%s said bye: %s", c->host, c->port,
				env->bye->reason ? env->bye->reason : "");
		break;
	default:
		lm__client_lose(c, LM_EPROTO, "%s:%s sent a client's message (%d)",
				c->host, c->port, (int)env->body_case);
		break;
	}
}
