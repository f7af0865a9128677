/* lasmap/client.h over real TCP on loopback, against the suites' small
 * protocol server (proto-server.c): connection and refusals, scans and
 * states as events, motors, keep-alive, reconnection, bounded queues and
 * buffers, and a server that breaks the protocol. */
#include "config.h"

#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <netinet/in.h>
#include <unistd.h>

#include <lasmap.h>

#include "proto-server.h"
#include "test-util.h"

/* Wait up to @p ms for an event of @p type, discarding others. */
static int wait_for(lm_client *c, lm_client_event *ev, lm_client_event_type type,
		    int ms)
{
	double end = ps_now_ms() + ms;

	while (ps_now_ms() < end) {
		while (lm_client_next_event(c, ev) == 1)
			if (ev->type == type)
				return 1;
		lm_client_wait(c, (int)(end - ps_now_ms()) + 1);
	}
	return lm_client_next_event(c, ev) == 1 && ev->type == type;
}

/* Run the client's loop for @p ms, keeping its events queued. */
static void pump(lm_client *c, int ms)
{
	double end = ps_now_ms() + ms;

	while (ps_now_ms() < end) {
		struct pollfd p = { lm_client_fd(c), lm_client_poll_events(c), 0 };
		int t = lm_client_timeout_ms(c), left = (int)(end - ps_now_ms()) + 1;

		if (t < 0 || t > left)
			t = left;
		if (p.fd >= 0)
			poll(&p, 1, t);
		else
			poll(NULL, 0, t);
		lm_client_process(c);
	}
}

static lm_client *connect_to(ps *s, const lm_client_options *o)
{
	lm_client *c;

	ck_assert_int_eq(lm_client_new(&c, ps_address(s), o), 0);
	ck_assert_msg(lm_client_connect(c, 3000) == 0, "connect: %s", lm_error_detail());
	return c;
}

START_TEST(test_connect_welcome)
{
	ps *s = ps_start(NULL);
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client_server_info info;
	lm_client *c;
	ps_stats st;

	o.client_name = "check-client";
	c = connect_to(s, &o);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_READY);
	ck_assert_int_ge(lm_client_fd(c), 0);
	ck_assert_int_eq(lm_client_get_server_info(&info, c), 0);
	ck_assert_uint_eq(info.protocol_version, 1);
	ck_assert_str_eq(info.server_name, "proto-server test");
	ck_assert_uint_eq(info.client_id, 1);
	ck_assert_int_eq(info.robot, LM_ROBOT_SIMULATED);
	ck_assert(info.has_laser && info.has_motors);
	ck_assert_uint_eq(info.laser.rays, 181);
	ck_assert_uint_eq(info.laser.units, LM_UNITS_MM);
	ck_assert_double_eq_tol(info.laser.start_angle_rad, -M_PI / 2, 1e-12);
	ck_assert_double_eq_tol(info.motors.wheel_base_m, 0.4, 1e-12);
	ck_assert_int_eq(lm_client_next_event(c, &ev), 1);
	ck_assert_int_eq(ev.type, LM_CLIENT_EV_CONNECTED);
	ck_assert_int_eq(ev.reconnected, 0);
	ck_assert_str_eq(ev.server.server_name, "proto-server test");
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.hellos, 1);
	ck_assert_str_eq(st.last_name, "check-client");
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_token)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client *c;
	ps *s;

	po.token = "s3cret";
	s = ps_start(&po);
	ck_assert_int_eq(lm_client_new(&c, ps_address(s), NULL), 0);
	ck_assert_int_eq(lm_client_connect(c, 3000), LM_EINVAL);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_BAD_TOKEN);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "wrong token"));
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_IDLE);
	ck_assert_uint_eq(lm_client_pending_events(c), 0);
	lm_client_free(c);
	o.token = "wrong";
	ck_assert_int_eq(lm_client_new(&c, ps_address(s), &o), 0);
	ck_assert_int_eq(lm_client_connect(c, 3000), LM_EINVAL);
	lm_client_free(c);
	o.token = "s3cret";
	c = connect_to(s, &o);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_version_refused)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client *c;
	ps *s;

	po.refuse_version = 1;
	s = ps_start(&po);
	ck_assert_int_eq(lm_client_new(&c, ps_address(s), NULL), 0);
	ck_assert_int_eq(lm_client_connect(c, 3000), LM_EUNSUPPORTED);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_BAD_VERSION);
	lm_client_free(c);
	ps_stop(s);
	/* A Welcome at a version we do not speak. */
	po.refuse_version = 0;
	po.version = 7;
	s = ps_start(&po);
	ck_assert_int_eq(lm_client_new(&c, ps_address(s), NULL), 0);
	ck_assert_int_eq(lm_client_connect(c, 3000), LM_EUNSUPPORTED);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "version 7"));
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_connect_refused_and_timeout)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client *c;
	double t0;
	ps *s;
	int port;

	/* A port nobody listens on: the one of a server just stopped. */
	s = ps_start(NULL);
	port = ps_port(s);
	ps_stop(s);
	{
		char addr[32];

		snprintf(addr, sizeof(addr), "127.0.0.1:%d", port);
		ck_assert_int_eq(lm_client_new(&c, addr, NULL), 0);
	}
	t0 = ps_now_ms();
	ck_assert_int_eq(lm_client_connect(c, 3000), LM_EIO);
	ck_assert_double_lt(ps_now_ms() - t0, 1000);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "refused"));
	lm_client_free(c);
	/* A server that accepts and never answers. */
	po.silent = 1;
	s = ps_start(&po);
	ck_assert_int_eq(lm_client_new(&c, ps_address(s), NULL), 0);
	t0 = ps_now_ms();
	ck_assert_int_eq(lm_client_connect(c, 300), LM_ETIMEOUT);
	ck_assert_double_ge(ps_now_ms() - t0, 290);
	ck_assert_double_lt(ps_now_ms() - t0, 1500);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_nonblocking_connect)
{
	ps *s = ps_start(NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c;
	int got = 0;
	double end = ps_now_ms() + 3000;

	ck_assert_int_eq(lm_client_new(&c, ps_address(s), NULL), 0);
	ck_assert_int_eq(lm_client_fd(c), -1);
	ck_assert_int_eq(lm_client_timeout_ms(c), -1);
	ck_assert_int_eq(lm_client_connect_start(c), 0);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_CONNECTING);
	ck_assert_int_ge(lm_client_fd(c), 0);
	ck_assert(lm_client_poll_events(c) & POLLOUT);
	/* Requests are refused until the Welcome. */
	ck_assert_int_eq(lm_client_subscribe(c, LM_DEVICE_LASER), LM_ENODEV);
	while (!got && ps_now_ms() < end) {
		struct pollfd p = { lm_client_fd(c), lm_client_poll_events(c), 0 };

		poll(&p, 1, lm_client_timeout_ms(c));
		ck_assert_int_eq(lm_client_process(c), 0);
		while (lm_client_next_event(c, &ev) == 1)
			got |= ev.type == LM_CLIENT_EV_CONNECTED;
	}
	ck_assert(got);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_READY);
	ck_assert_int_eq(lm_client_poll_events(c), POLLIN);
	ck_assert_int_ge(lm_client_timeout_ms(c), 0);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_scans)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	unsigned long long last = 0;
	lm_client *c;
	uint32_t id;
	int n = 0;
	ps *s;

	po.scan_hz = 75;
	s = ps_start(&po);
	c = connect_to(s, NULL);
	ck_assert_int_eq(lm_client_subscribe(c, LM_DEVICE_LASER), 0);
	id = lm_client_last_request(c);
	ck_assert_uint_ne(id, 0);
	ck_assert_int_eq(lm_client_request_wait(c, id, 2000), 0);
	ck_assert_uint_eq(lm_client_subscriptions(c), LM_DEVICE_LASER);
	while (n < 10 && wait_for(c, &ev, LM_CLIENT_EV_SCAN, 2000)) {
		size_t i;

		ck_assert_ptr_nonnull(ev.scan);
		ck_assert_uint_eq(lm_scan_size(ev.scan), 181);
		ck_assert(lm_scan_is_polar(ev.scan));
		ck_assert_double_eq_tol(lm_scan_step(ev.scan), M_PI / 180, 1e-12);
		for (i = 0; i < 181; i++) {
			if (i % 10 == 9) {
				ck_assert_int_eq(lm_scan_status(ev.scan, i), LM_RAY_OUT_OF_RANGE);
			} else {
				ck_assert_int_eq(lm_scan_status(ev.scan, i), LM_RAY_VALID);
				ck_assert_double_eq_tol(lm_scan_range(ev.scan, i),
							1.0 + 0.01 * i, 1e-6);
			}
		}
		ck_assert_uint_gt(ev.scan_info.seq, last);
		last = ev.scan_info.seq;
		ck_assert_double_eq_tol(lm_scan_timestamp(ev.scan), ev.scan_info.timestamp_s,
					1e-9);
		ck_assert_double_eq_tol(ev.scan_info.timestamp_s, 1.7e9 + last * 0.1, 1e-3);
		ck_assert(ev.scan_info.has_odometry);
		ck_assert_double_eq_tol(lm_scan_pose(ev.scan).x, last * 0.01, 1e-9);
		/* Same host: the telegram came before the client decoded it. */
		ck_assert_double_gt(ev.scan_info.received_mono_s,
				    ev.scan_info.telegram_rx_mono_s);
		ck_assert_double_lt(ev.scan_info.received_mono_s -
					    ev.scan_info.telegram_rx_mono_s, 1.0);
		n++;
	}
	ck_assert_int_eq(n, 10);
	/* Unsubscribed: no more scans once the server has the request. */
	ck_assert_int_eq(lm_client_unsubscribe(c, LM_DEVICE_LASER), 0);
	ck_assert_int_eq(lm_client_request_wait(c, lm_client_last_request(c), 2000), 0);
	while (lm_client_next_event(c, &ev) == 1)
		;
	pump(c, 200);
	ck_assert_int_eq(lm_client_next_event(c, &ev), 0);
	/* Unsubscribing again is the server's NOT_SUBSCRIBED. */
	lm_client_unsubscribe(c, LM_DEVICE_LASER);
	ck_assert_int_eq(lm_client_request_wait(c, lm_client_last_request(c), 2000),
			 LM_EINVAL);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_NOT_SUBSCRIBED);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_scan_taken)
{
	ps *s = ps_start(NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c = connect_to(s, NULL);
	lm_scan *kept;

	lm_client_subscribe(c, LM_DEVICE_LASER);
	ck_assert_int_eq(lm_client_request_wait(c, lm_client_last_request(c), 2000), 0);
	ps_burst(s, 1, 0);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_SCAN, 2000));
	kept = ev.scan;
	ev.scan = NULL; /* taken: clearing the event must not free it */
	lm_client_event_clear(&ev);
	ck_assert_uint_eq(lm_scan_size(kept), 181);
	lm_scan_free(kept);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_dropped)
{
	ps *s = ps_start(NULL);
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	unsigned long long lost = 0, last = 0;
	lm_client *c;
	int scans = 0;

	o.max_events = 8;
	c = connect_to(s, &o);
	while (lm_client_next_event(c, &ev) == 1)
		;
	lm_client_subscribe(c, LM_DEVICE_LASER);
	ck_assert_int_eq(lm_client_request_wait(c, lm_client_last_request(c), 2000), 0);
	/* The server reports 3 scans it dropped for us. */
	ps_burst(s, 1, 3);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DROPPED, 2000));
	ck_assert_uint_eq(ev.dropped, 3);
	ck_assert_uint_eq(ev.dropped_total, 3);
	while (lm_client_next_event(c, &ev) == 1)
		;
	/* 50 scans while we read nothing: the queue keeps 8, the newest. */
	ps_burst(s, 50, 3);
	pump(c, 300);
	ck_assert_uint_le(lm_client_pending_events(c), 9);
	while (lm_client_next_event(c, &ev) == 1) {
		if (ev.type == LM_CLIENT_EV_DROPPED)
			lost += ev.dropped;
		if (ev.type == LM_CLIENT_EV_SCAN) {
			scans++;
			last = ev.scan_info.seq;
		}
	}
	ck_assert_int_eq(scans, 8);
	ck_assert_uint_eq(lost, 42);
	ck_assert_uint_eq(last, 51);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_motors)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client_options oa = LM_CLIENT_OPTIONS_INIT, ob = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *a, *b;
	ps_stats st;
	int pads;
	ps *s;

	s = ps_start(&po);
	oa.client_name = "gui on pc";
	oa.motion_refresh_ms = 50;
	ob.client_name = "second";
	a = connect_to(s, &oa);
	b = connect_to(s, &ob);
	/* Motion before acquiring is refused by the server. */
	ck_assert_int_eq(lm_client_velocity(a, 0.1, 0.0), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000),
			 LM_EINVAL);
	ck_assert_int_eq(lm_client_last_error(a), LM_PROTO_ERR_MOTORS_NOT_HELD);
	ck_assert_int_eq(lm_client_acquire_motors(a), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	ck_assert(lm_client_holds_motors(a));
	/* The second client is told who holds them. */
	ck_assert_int_eq(lm_client_acquire_motors(b), 0);
	ck_assert_int_eq(lm_client_request_wait(b, lm_client_last_request(b), 2000),
			 LM_EBUSY);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "gui on pc"));
	ck_assert(!lm_client_holds_motors(b));
	lm_client_acquire_motors(b);
	ck_assert(wait_for(b, &ev, LM_CLIENT_EV_ERROR, 2000));
	ck_assert_int_eq(ev.error, LM_PROTO_ERR_MOTORS_HELD);
	ck_assert_int_eq(ev.status, LM_EBUSY);
	ck_assert_str_eq(ev.holder, "gui on pc");
	ck_assert_uint_eq(ev.request, lm_client_last_request(b));
	ck_assert(!ev.fatal);
	/* A pad command, refreshed while it is in force. */
	ck_assert_int_eq(lm_client_pad(a, LM_PAD_FORWARD_LEFT, 40), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	pump(a, 400);
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.last_pad, LM_PAD_FORWARD_LEFT);
	ck_assert_double_eq_tol(st.last_pad_speed, 40, 1e-12);
	ck_assert_int_ge(st.pads, 5);
	ck_assert_int_le(st.pads, 12);
	/* Stop ends the refresh. */
	ck_assert_int_eq(lm_client_stop(a), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	ps_stats_get(s, &st);
	pads = st.pads;
	pump(a, 300);
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.pads, pads);
	ck_assert_int_eq(st.stops, 1);
	/* Velocities and wheels reach the server as sent. */
	ck_assert_int_eq(lm_client_velocity(a, 0.25, -0.5), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	ck_assert_int_eq(lm_client_wheels(a, -30, 60), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	ps_stats_get(s, &st);
	ck_assert_double_eq_tol(st.last_v, 0.25, 1e-12);
	ck_assert_double_eq_tol(st.last_w, -0.5, 1e-12);
	ck_assert_double_eq_tol(st.last_left, -30, 1e-12);
	ck_assert_double_eq_tol(st.last_right, 60, 1e-12);
	/* Bad values never leave the client. */
	ck_assert_int_eq(lm_client_velocity(a, NAN, 0), LM_EINVAL);
	ck_assert_int_eq(lm_client_wheels(a, 101, 0), LM_EINVAL);
	ck_assert_int_eq(lm_client_pad(a, LM_PAD_BACK, -1), LM_EINVAL);
	ck_assert_int_eq(lm_client_pad(a, (lm_pad_cmd)42, 10), LM_EINVAL);
	/* Release: free for the other. */
	ck_assert_int_eq(lm_client_release_motors(a), 0);
	ck_assert_int_eq(lm_client_request_wait(a, lm_client_last_request(a), 2000), 0);
	ck_assert(!lm_client_holds_motors(a));
	lm_client_acquire_motors(b);
	ck_assert_int_eq(lm_client_request_wait(b, lm_client_last_request(b), 2000), 0);
	ck_assert(lm_client_holds_motors(b));
	/* Freeing the holder: a Stop and a Bye go out first. */
	lm_client_pad(b, LM_PAD_FORWARD, 10);
	lm_client_request_wait(b, lm_client_last_request(b), 2000);
	ps_stats_get(s, &st);
	pads = st.stops;
	lm_client_free(b);
	pump(a, 200);
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.stops, pads + 1);
	ck_assert_int_ge(st.byes, 1);
	ck_assert_int_eq(st.holder_conn, 0);
	lm_client_event_clear(&ev);
	lm_client_free(a);
	ps_stop(s);
}
END_TEST

START_TEST(test_position_state)
{
	ps *s = ps_start(NULL);
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c;

	o.client_name = "pos";
	c = connect_to(s, &o);
	lm_client_subscribe(c, LM_DEVICE_POSITION);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_POSITION, 2000));
	ck_assert_double_eq_tol(ev.position.odometry.x, 1.5, 1e-12);
	ck_assert_double_eq_tol(ev.position.odometry.y, -0.25, 1e-12);
	ck_assert_double_eq_tol(ev.position.odometry.theta, 0.5, 1e-12);
	ck_assert_str_eq(ev.position.holder, "");
	ck_assert(!ev.position.you_hold);
	ck_assert(ev.position.bus_ok);
	ck_assert_uint_eq(ev.position.deadman_ms, 500);
	lm_client_acquire_motors(c);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_POSITION, 2000));
	ck_assert_str_eq(ev.position.holder, "pos");
	ck_assert(ev.position.you_hold);
	ck_assert(lm_client_holds_motors(c));
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_laser_config)
{
	ps *s = ps_start(NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client_laser_config cfg = { 100, LM_UNITS_CM, 0 };
	lm_client *c = connect_to(s, NULL);
	ps_stats st;

	lm_client_subscribe(c, LM_DEVICE_LASER);
	ck_assert_int_eq(lm_client_set_laser(c, &cfg), 0);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_LASER, 2000));
	ck_assert_uint_eq(ev.laser.resolution_cdeg, 100);
	ps_stats_get(s, &st);
	ck_assert_uint_eq(st.laser_res_cdeg, 100);
	cfg.resolution_cdeg = 33;
	ck_assert_int_eq(lm_client_set_laser(c, &cfg), LM_EINVAL);
	cfg.resolution_cdeg = 0;
	cfg.fov_deg = 90;
	ck_assert_int_eq(lm_client_set_laser(c, &cfg), LM_EINVAL);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_keepalive_and_lost_server)
{
	ps *s = ps_start(NULL);
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c;
	ps_stats st;
	double t0;

	o.keepalive_ms = 100;
	o.server_timeout_ms = 400;
	c = connect_to(s, &o);
	/* Pings keep an idle connection alive past the server timeout. */
	pump(c, 1000);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_READY);
	ps_stats_get(s, &st);
	ck_assert_int_ge(st.pings, 6);
	ck_assert_int_le(st.pings, 12);
	/* The server stops answering: lost within the timeout. */
	while (lm_client_next_event(c, &ev) == 1)
		;
	ps_set_silent(s, 1);
	t0 = ps_now_ms();
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DISCONNECTED, 3000));
	ck_assert_int_eq(ev.status, LM_ETIMEOUT);
	ck_assert_int_eq(ev.reconnect_ms, -1);
	/* The timeout runs from the last message heard, which may precede
	 * the silence by a keepalive period or more. */
	ps_stats_get(s, &st);
	ck_assert_double_ge(ps_now_ms() - st.last_sent_ms, 400);
	ck_assert_double_lt(ps_now_ms() - t0, 1000);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_IDLE);
	ck_assert_int_eq(lm_client_fd(c), -1);
	ck_assert_int_eq(lm_client_wait(c, 100), LM_ENODEV);
	ck_assert_int_eq(lm_client_velocity(c, 0, 0), LM_ENODEV);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_reconnect_auto)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c;
	ps_stats st;
	ps *s;

	po.scan_hz = 50;
	s = ps_start(&po);
	o.reconnect = 1;
	o.reconnect_min_ms = 50;
	o.reconnect_max_ms = 200;
	c = connect_to(s, &o);
	lm_client_subscribe(c, LM_DEVICE_LASER);
	lm_client_acquire_motors(c);
	ck_assert_int_eq(lm_client_request_wait(c, lm_client_last_request(c), 2000), 0);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_SCAN, 2000));
	ps_kick(s);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DISCONNECTED, 2000));
	ck_assert_int_eq(ev.status, LM_EIO);
	ck_assert_int_eq(ev.reconnect_ms, 50);
	ck_assert(!lm_client_holds_motors(c));
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_WAITING);
	ck_assert_int_le(lm_client_timeout_ms(c), 51);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_CONNECTED, 2000));
	ck_assert_int_eq(ev.reconnected, 1);
	/* Scans again without subscribing again (the library's own request
	 * gives no OK event); the motors stay released. */
	{
		double end = ps_now_ms() + 2000;
		int scan = 0;

		while (!scan && ps_now_ms() < end) {
			lm_client_wait(c, 100);
			while (!scan && lm_client_next_event(c, &ev) == 1) {
				ck_assert_int_ne(ev.type, LM_CLIENT_EV_OK);
				scan = ev.type == LM_CLIENT_EV_SCAN;
			}
		}
		ck_assert(scan);
	}
	ck_assert(!lm_client_holds_motors(c));
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.hellos, 2);
	ck_assert_int_eq(st.holder_conn, 0);
	ck_assert_int_eq(st.released_on_close, 1);
	/* The server gone for good: retries back off to the maximum. */
	ps_stop(s);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DISCONNECTED, 2000));
	{
		int delays[4], i;

		for (i = 0; i < 4; i++) {
			ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DISCONNECTED, 2000));
			delays[i] = ev.reconnect_ms;
		}
		ck_assert_int_eq(delays[3], 200);
		ck_assert_int_ge(delays[1], delays[0]);
	}
	/* Disconnect stops the retries. */
	lm_client_disconnect(c);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_IDLE);
	ck_assert_int_eq(lm_client_timeout_ms(c), -1);
	lm_client_event_clear(&ev);
	lm_client_free(c);
}
END_TEST

START_TEST(test_reconnect_manual)
{
	ps *s = ps_start(NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *c = connect_to(s, NULL);
	ps_stats st;

	lm_client_subscribe(c, LM_DEVICE_POSITION);
	while (lm_client_next_event(c, &ev) == 1)
		;
	ck_assert_int_eq(lm_client_reconnect(c), 0);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_CONNECTING);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_CONNECTED, 2000));
	ck_assert_int_eq(ev.reconnected, 1);
	ck_assert(wait_for(c, &ev, LM_CLIENT_EV_POSITION, 2000));
	ps_stats_get(s, &st);
	ck_assert_int_eq(st.connections, 2);
	lm_client_event_clear(&ev);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_bad_server_frames)
{
	/* A frame over the client's limit, then bytes that do not decode. */
	static const uint8_t big[] = { 0xff, 0xff, 0xff, 0x7f };
	static const uint8_t junk[] = { 3, 0, 0, 0, 0xff, 0xff, 0xff };
	const uint8_t *bad[] = { big, junk };
	size_t len[] = { sizeof(big), sizeof(junk) };
	int i;

	for (i = 0; i < 2; i++) {
		ps *s = ps_start(NULL);
		lm_client_event ev = LM_CLIENT_EVENT_INIT;
		lm_client *c = connect_to(s, NULL);

		ps_inject(s, bad[i], len[i]);
		ck_assert(wait_for(c, &ev, LM_CLIENT_EV_DISCONNECTED, 2000));
		ck_assert_int_eq(ev.status, LM_EPROTO);
		ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_IDLE);
		lm_client_event_clear(&ev);
		lm_client_free(c);
		ps_stop(s);
	}
}
END_TEST

START_TEST(test_output_bounded)
{
	ps_options po = PS_OPTIONS_INIT;
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client *c;
	double t0;
	long n = 0;
	int rc = 0;
	ps *s;

	s = ps_start(&po);
	o.out_buffer_bytes = 4096;
	c = connect_to(s, &o);
	/* The server stops reading: the socket fills, then our buffer, and
	 * the call says so instead of blocking. */
	ps_set_deaf(s, 1);
	{
		/* A small socket buffer, so that it fills in a few pings. */
		int small = 4096;

		setsockopt(lm_client_fd(c), SOL_SOCKET, SO_SNDBUF, &small, sizeof(small));
	}
	/* Each burst ends in LM_EBUSY as soon as our 4 KiB are unsent; the
	 * socket is full when even a flush cannot empty them. */
	t0 = ps_now_ms();
	for (;;) {
		while ((rc = lm_client_ping(c)) == 0)
			n++;
		ck_assert_int_eq(rc, LM_EBUSY);
		if (lm_client_flush(c, 100) == LM_ETIMEOUT)
			break;
		ck_assert_double_lt(ps_now_ms() - t0, 20000);
	}
	ck_assert_int_gt(n, 100);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_READY);
	ck_assert(lm_client_poll_events(c) & POLLOUT);
	ck_assert_double_lt(ps_now_ms() - t0, 20000);
	lm_client_free(c);
	ps_stop(s);
}
END_TEST

START_TEST(test_addresses_and_options)
{
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	static const char *good[] = { "localhost", "127.0.0.1:80", "[::1]:7780", "[::1]",
				      "::1", "robot.local:65535" };
	static const char *bad[] = { "", ":80", "host:", "host:0", "host:65536",
				     "host:7x", "[::1", "[]:80", "[::1]x", "host:-1" };
	lm_client *c;
	size_t i;

	for (i = 0; i < sizeof(good) / sizeof(good[0]); i++) {
		ck_assert_msg(lm_client_new(&c, good[i], NULL) == 0, "%s", good[i]);
		lm_client_free(c);
	}
	for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++)
		ck_assert_msg(lm_client_new(&c, bad[i], NULL) == LM_EINVAL, "%s", bad[i]);
	ck_assert_int_eq(lm_client_new(&c, NULL, NULL), LM_EINVAL);
	ck_assert_int_eq(lm_client_options_check(&o), 0);
	o.server_timeout_ms = o.keepalive_ms;
	ck_assert_int_eq(lm_client_options_check(&o), LM_EINVAL);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "server_timeout_ms"));
	o = (lm_client_options)LM_CLIENT_OPTIONS_INIT;
	o.max_events = 2;
	ck_assert_int_eq(lm_client_new(&c, "localhost", &o), LM_EINVAL);
	o = (lm_client_options)LM_CLIENT_OPTIONS_INIT;
	o.reconnect_max_ms = 5;
	ck_assert_int_eq(lm_client_options_check(&o), LM_EINVAL);
	o = (lm_client_options)LM_CLIENT_OPTIONS_INIT;
	o.out_buffer_bytes = 100;
	ck_assert_int_eq(lm_client_options_check(&o), LM_EINVAL);
	/* Not connected: requests refused, nothing blocks. */
	ck_assert_int_eq(lm_client_new(&c, "127.0.0.1:1", NULL), 0);
	ck_assert_int_eq(lm_client_get_state(c), LM_CLIENT_IDLE);
	ck_assert_int_eq(lm_client_stop(c), LM_ENODEV);
	ck_assert_int_eq(lm_client_wait(c, 10), LM_ENODEV);
	ck_assert_int_eq(lm_client_flush(c, 10), LM_ENODEV);
	ck_assert_int_eq(lm_client_get_server_info(&(lm_client_server_info){ 0 }, c),
			 LM_ENODEV);
	lm_client_free(c);
	lm_client_free(NULL);
}
END_TEST

static Suite *client_suite(void)
{
	Suite *s = suite_create("client");
	TCase *conn = tcase_create("connect"), *data = tcase_create("data"),
	      *mot = tcase_create("motors"), *life = tcase_create("lifetime");

	tcase_add_test(conn, test_connect_welcome);
	tcase_add_test(conn, test_token);
	tcase_add_test(conn, test_version_refused);
	tcase_add_test(conn, test_connect_refused_and_timeout);
	tcase_add_test(conn, test_nonblocking_connect);
	tcase_add_test(conn, test_addresses_and_options);
	suite_add_tcase(s, conn);
	tcase_add_test(data, test_scans);
	tcase_add_test(data, test_scan_taken);
	tcase_add_test(data, test_dropped);
	tcase_add_test(data, test_position_state);
	tcase_add_test(data, test_laser_config);
	suite_add_tcase(s, data);
	tcase_add_test(mot, test_motors);
	suite_add_tcase(s, mot);
	tcase_add_test(life, test_keepalive_and_lost_server);
	tcase_add_test(life, test_reconnect_auto);
	tcase_add_test(life, test_reconnect_manual);
	tcase_add_test(life, test_bad_server_frames);
	tcase_add_test(life, test_output_bounded);
	suite_add_tcase(s, life);
	return s;
}

int main(void)
{
	return tu_run(client_suite());
}
