/* What the server sends without being asked: scans, position states,
 * device statuses. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap.pb-c.h"

#include "clock.h"
#include "log.h"
#include "server.h"

static lm_pose odometry(lmd_server *s, double *v, double *w)
{
	lm_pose p = { 0.0, 0.0, 0.0 };

	*v = *w = 0.0;
	if (s->sim) {
		lmd_sim_state st;

		lmd_sim_state_get(s->sim, &st);
		*v = st.v_mps;
		*w = st.w_radps;
		return st.odom;
	}
	if (s->motors) {
		lm_drive_status ds;

		lmd_motors_status(s->motors, &ds);
		*v = ds.moving ? ds.v_mps : 0.0;
		*w = ds.moving ? ds.w_radps : 0.0;
		return lmd_motors_dead_reckoning(s->motors);
	}
	return p;
}

void lmd_fill_laser_info(lmd_server *s, Lm__Lasmap__LaserInfo *li, char *model, size_t modellen)
{
	lmd_laser_status st;
	const lm_sick_format *f;

	lmd_laser_status_get(s->laser, &st);
	f = &st.info.format;
	snprintf(model, modellen, "%s", st.info.type);
	li->has_available = 1;
	li->available = st.state == LMD_LASER_OK;
	li->model = model;
	li->has_rays = 1;
	li->rays = s->rays ? s->rays : (uint32_t)lm_sick_variant_values(f->fov_deg, f->res_cdeg);
	li->has_start_angle_rad = 1;
	li->start_angle_rad = s->rays ? s->start_angle : LM_DEG2RAD(-0.5 * f->fov_deg);
	li->has_step_rad = 1;
	li->step_rad = s->rays ? s->step : LM_DEG2RAD(f->res_cdeg / 100.0);
	li->has_max_range_m = 1;
	li->max_range_m = s->rays ? s->max_range : lm_sick_max_range(f);
	li->has_fov_deg = 1;
	li->fov_deg = (uint32_t)f->fov_deg;
	li->has_resolution_cdeg = 1;
	li->resolution_cdeg = (uint32_t)f->res_cdeg;
	li->has_units = 1;
	li->units = f->unit == LM_SICK_UNIT_MM ? LM__LASMAP__RANGE_UNITS__UNITS_MM
					       : LM__LASMAP__RANGE_UNITS__UNITS_CM;
	li->has_scan_rate_hz = s->scan_rate_hz > 0.0;
	li->scan_rate_hz = s->scan_rate_hz;
	li->has_baud = 1;
	li->baud = (uint32_t)st.info.baud;
}

void lmd_fill_motor_info(lmd_server *s, Lm__Lasmap__MotorInfo *mi)
{
	const lm_drive_options *o = lmd_motors_options(s->motors);

	mi->has_wheel_base_m = 1;
	mi->wheel_base_m = o->wheel_base_m;
	mi->has_max_wheel_speed_mps = 1;
	mi->max_wheel_speed_mps = o->max_wheel_speed_mps;
	mi->has_speed_limit = 1;
	mi->speed_limit = o->speed_limit;
	mi->has_curve_percent = 1;
	mi->curve_percent = o->curve_percent;
}

/* One scan to every laser subscriber: encoded once and shared, except
 * for a client that lost scans, whose copy carries its count. */
static void broadcast_scan(lmd_server *s, lm_scan *scan)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Scan msg = LM__LASMAP__SCAN__INIT;
	Lm__Lasmap__Pose pose = LM__LASMAP__POSE__INIT;
	float ranges[LM_SCAN_MAX_RAYS];
	uint32_t status[LM_SCAN_MAX_RAYS];
	lmd_frame *shared = NULL;
	lm_pose odo;
	double v, w, ts = lm_scan_timestamp(scan);
	lmd_conn *c, *next;
	size_t n;

	if (lm_scan_size(scan) > LM_SCAN_MAX_RAYS ||
	    lm_proto_scan_from_lm(&msg, ranges, status, scan) < 0)
		return;
	if (!s->rays) {
		s->rays = (unsigned)lm_scan_size(scan);
		s->start_angle = lm_scan_start_angle(scan);
		s->step = lm_scan_step(scan);
		s->max_range = lm_scan_max_range(scan);
	}
	msg.has_seq = 1;
	msg.seq = ++s->scan_seq;
	msg.has_telegram_rx_mono_s = 1;
	/* The driver stamps the telegram's last byte in real time; the same
	 * instant on the monotonic clock, for latency on this host. */
	msg.telegram_rx_mono_s = lmd_mono() - (lmd_realtime() - ts);
	odo = odometry(s, &v, &w);
	pose.has_x_m = pose.has_y_m = pose.has_theta_rad = 1;
	pose.x_m = odo.x;
	pose.y_m = odo.y;
	pose.theta_rad = odo.theta;
	if (s->sim || s->motors)
		msg.odometry = &pose;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_SCAN;
	env.scan = &msg;
	n = lm_proto_frame_size(&env);
	for (c = s->conns; c; c = next) {
		next = c->next;
		if (!(c->subs & LM_DEVICE_LASER) || c->closing)
			continue;
		if (c->out.dropped) {
			/* Its own copy, with the count of what it lost. */
			msg.has_dropped = 1;
			msg.dropped = c->out.dropped;
			lmd_conn_send_env(s, c, &env, LMD_KIND_SCAN);
			msg.has_dropped = 0;
			continue;
		}
		if (!shared) {
			if (!(shared = lmd_frame_new(n)) ||
			    lm_proto_frame_pack(&shared->len, shared->data, n, &env) < 0) {
				lmd_frame_unref(shared);
				lmd_warn("cannot encode a scan");
				return;
			}
		}
		if (n <= c->peer_max_frame + LM_PROTO_HEADER_BYTES)
			lmd_conn_send(s, c, shared, LMD_KIND_SCAN);
	}
	lmd_frame_unref(shared);
}

void lmd_broadcast_scans(lmd_server *s)
{
	lm_scan *scan;

	if (!s->laser)
		return;
	while (lmd_laser_take(s->laser, &scan) == 0) {
		double ts = lm_scan_timestamp(scan);

		/* The rate the scanner delivers, smoothed. */
		if (s->scans_in > 0 && ts > s->last_scan_ts) {
			double hz = 1.0 / (ts - s->last_scan_ts);

			s->scan_rate_hz = s->scan_rate_hz > 0.0 ? 0.95 * s->scan_rate_hz + 0.05 * hz : hz;
		}
		s->last_scan_ts = ts;
		s->scans_in++;
		broadcast_scan(s, scan);
		lm_scan_free(scan);
	}
}

int lmd_send_state(lmd_server *s, lmd_conn *c)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__PositionState st = LM__LASMAP__POSITION_STATE__INIT;
	Lm__Lasmap__Pose pose = LM__LASMAP__POSE__INIT;
	lm_drive_status ds;
	lm_pose odo;
	double v, w;

	if (!s->motors)
		return 0;
	lmd_motors_status(s->motors, &ds);
	odo = odometry(s, &v, &w);
	st.has_timestamp_s = 1;
	st.timestamp_s = lmd_realtime();
	pose.has_x_m = pose.has_y_m = pose.has_theta_rad = 1;
	pose.x_m = odo.x;
	pose.y_m = odo.y;
	pose.theta_rad = odo.theta;
	st.odometry = &pose;
	st.has_v_mps = st.has_w_radps = 1;
	st.v_mps = v;
	st.w_radps = w;
	st.has_left_percent = st.has_right_percent = 1;
	st.left_percent = ds.left * 100.0;
	st.right_percent = ds.right * 100.0;
	st.holder = s->holder ? s->holder->name : "";
	st.has_holder_id = 1;
	st.holder_id = s->holder ? s->holder->id : 0;
	st.has_you_hold = 1;
	st.you_hold = s->holder == c;
	st.has_moving = 1;
	st.moving = ds.moving != 0;
	st.has_deadman_armed = 1;
	st.deadman_armed = ds.moving != 0; /* every motion command arms it, stop disarms */
	st.has_deadman_ms = 1;
	st.deadman_ms = s->cfg->deadman_ms;
	st.has_deadman_stops = 1;
	st.deadman_stops = ds.deadman_stops;
	st.has_bus_ok = 1;
	st.bus_ok = ds.fault == 0;
	st.bus_fault = ds.fault_detail;
	st.has_clamped = 1;
	st.clamped = ds.clamped != 0;
	st.has_seq = 1;
	st.seq = s->state_seq;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_POSITION_STATE;
	env.position_state = &st;
	return lmd_conn_send_env(s, c, &env, LMD_KIND_STATE);
}

void lmd_broadcast_state(lmd_server *s)
{
	lmd_conn *c, *next;

	s->state_seq++;
	for (c = s->conns; c; c = next) {
		next = c->next;
		if ((c->subs & LM_DEVICE_POSITION) && !c->closing)
			lmd_send_state(s, c);
	}
}

int lmd_send_device_status(lmd_server *s, lmd_conn *c, unsigned device)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__DeviceStatus ds = LM__LASMAP__DEVICE_STATUS__INIT;
	char detail[300];

	ds.has_device = 1;
	ds.has_available = 1;
	if (device == LM_DEVICE_LASER) {
		lmd_laser_status st;

		lmd_laser_status_get(s->laser, &st);
		ds.device = LM__LASMAP__DEVICE__DEVICE_LASER;
		ds.available = st.state == LMD_LASER_OK;
		snprintf(detail, sizeof(detail), "%s%s%s", lmd_laser_state_name(st.state),
			 st.detail[0] ? ": " : "", st.detail);
	} else {
		lm_drive_status d;

		lmd_motors_status(s->motors, &d);
		ds.device = LM__LASMAP__DEVICE__DEVICE_POSITION;
		ds.available = d.fault == 0;
		snprintf(detail, sizeof(detail), "%s", d.fault ? d.fault_detail : "ok");
	}
	ds.detail = detail;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_DEVICE_STATUS;
	env.device_status = &ds;
	return lmd_conn_send_env(s, c, &env, LMD_KIND_OTHER);
}

void lmd_broadcast_laser_status(lmd_server *s)
{
	lmd_laser_status st;
	lmd_conn *c, *next;

	if (!s->laser)
		return;
	lmd_laser_status_get(s->laser, &st);
	if (st.changes == s->laser_changes)
		return;
	s->laser_changes = st.changes;
	s->laser_state = st.state;
	for (c = s->conns; c; c = next) {
		next = c->next;
		if ((c->subs & LM_DEVICE_LASER) && !c->closing)
			lmd_send_device_status(s, c, LM_DEVICE_LASER);
	}
}

void lmd_broadcast_motor_status(lmd_server *s)
{
	lm_drive_status d;
	lmd_conn *c, *next;

	if (!s->motors)
		return;
	lmd_motors_status(s->motors, &d);
	if ((d.fault != 0) == (s->motors_fault != 0))
		return;
	s->motors_fault = d.fault;
	if (d.fault && s->holder)
		lmd_info("motors: fault while held by client %u", (unsigned)s->holder->id);
	for (c = s->conns; c; c = next) {
		next = c->next;
		if ((c->subs & LM_DEVICE_POSITION) && !c->closing)
			lmd_send_device_status(s, c, LM_DEVICE_POSITION);
	}
	lmd_broadcast_state(s);
}

void lmd_broadcast_laser_config(lmd_server *s)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__LaserInfo li = LM__LASMAP__LASER_INFO__INIT;
	lmd_laser_status st;
	lmd_conn *c, *next;
	char model[64];

	if (!s->laser || s->config_seen == s->config_ticket)
		return;
	lmd_laser_status_get(s->laser, &st);
	if (st.config_done != s->config_ticket)
		return;
	s->config_seen = s->config_ticket;
	/* The geometry comes from the next scan; till then, the variant's. */
	s->rays = 0;
	s->scan_rate_hz = 0.0;
	s->scans_in = 0;
	for (c = s->conns; c; c = c->next)
		if (c->id == s->config_conn && !c->closing) {
			if (st.config_rc < 0)
				lmd_conn_error(s, c, s->config_req,
					       LM__LASMAP__ERROR_CODE__ERROR_DEVICE_FAULT, 0, NULL,
					       "the laser refused the settings: %s", st.config_detail);
			else if (s->config_req) {
				Lm__Lasmap__Envelope ok_env = LM__LASMAP__ENVELOPE__INIT;
				Lm__Lasmap__Ok ok = LM__LASMAP__OK__INIT;

				ok_env.has_in_reply_to = 1;
				ok_env.in_reply_to = s->config_req;
				ok_env.body_case = LM__LASMAP__ENVELOPE__BODY_OK;
				ok_env.ok = &ok;
				lmd_conn_send_env(s, c, &ok_env, LMD_KIND_OTHER);
			}
			break;
		}
	lmd_fill_laser_info(s, &li, model, sizeof(model));
	env.body_case = LM__LASMAP__ENVELOPE__BODY_LASER_INFO;
	env.laser_info = &li;
	for (c = s->conns; c; c = next) {
		next = c->next;
		if ((c->subs & LM_DEVICE_LASER) && !c->closing)
			lmd_conn_send_env(s, c, &env, LMD_KIND_OTHER);
	}
}
