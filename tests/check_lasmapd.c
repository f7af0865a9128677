/* lasmapd end to end: a real `lasmapd --sim` on a free loopback port and
 * clients of the real client library over TCP. */
#include "config.h"

#include <arpa/inet.h>
#include <check.h>
#include <math.h>
#include <netinet/in.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <lasmap.h>
#include <lasmap/client.h>

#include "lasmapd-tu.h"
#include "test-util.h"

static ltu_server srv;

static void setup(void)
{
	ltu_start(&srv, NULL);
}

static void teardown(void)
{
	ltu_stop(&srv);
}

/* Scans at the emulated rate: 0.5 degree steps at 500000 baud give
 * 37.5 scans a second (the interlace: two mirror revolutions a scan),
 * each with 361 rays; every scan the emulated LMS sent reaches the
 * client, none lost. (A loaded machine slows the emulator's thread, hence
 * the lower bound's margin; the count is exact whatever the rate.) */
START_TEST(test_scan_rate)
{
	lm_client *c = ltu_connect(&srv, "rate", NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	unsigned long long first = 0, last = 0, e0 = 0, e1;
	double t0 = 0.0, t1 = 0.0, rate;
	int n = 0;

	ck_assert_int_eq(ltu_request(c, lm_client_subscribe(c, LM_DEVICE_LASER), 10000), 0);
	while (ltu_wait_event(c, &ev, LM_CLIENT_EV_SCAN, 10.0, NULL, NULL)) {
		ck_assert_uint_eq(lm_scan_size(ev.scan), 361);
		if (n == 0) {
			first = ev.scan_info.seq;
			t0 = ev.scan_info.timestamp_s;
			e0 = ltu_emulated_scans(&srv);
		} else {
			ck_assert_msg(ev.scan_info.seq == last + 1, "scan %llu after %llu",
				      ev.scan_info.seq, last);
		}
		last = ev.scan_info.seq;
		t1 = ev.scan_info.timestamp_s;
		if (++n == 151)
			break;
	}
	e1 = ltu_emulated_scans(&srv);
	ck_assert_int_eq(n, 151);
	ck_assert_uint_eq(last - first, 150);
	/* 150 intervals by the scanner's own timestamps. */
	rate = 150.0 / (t1 - t0);
	printf("test_scan_rate: %.2f scans/s (37.5 emulated at full speed); the emulator sent %llu "
	       "while the client got 150\n", rate, e1 - e0);
	ck_assert_msg(rate > 37.5 * 0.4 && rate < 37.5 * 1.03, "%.2f scans/s", rate);
	ck_assert_msg(e1 - e0 >= 146 && e1 - e0 <= 154, "the emulator sent %llu, the client got 150",
		      e1 - e0);
	lm_client_event_clear(&ev);
	lm_client_free(c);
}
END_TEST

/* The newest position state (processing events until one comes). */
static lm_client_position position(lm_client *c)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client_position p;

	ck_assert_msg(ltu_wait_event(c, &ev, LM_CLIENT_EV_POSITION, 10.0, NULL, NULL),
		      "no position state: %s", ltu_log_tail(&srv));
	p = ev.position;
	lm_client_event_clear(&ev);
	return p;
}

/* A scan taken after @p after_mono (client clock). */
static lm_scan *fresh_scan(lm_client *c, lm_pose *odom)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	double t = ltu_now();
	lm_scan *s;

	do
		ck_assert(ltu_wait_event(c, &ev, LM_CLIENT_EV_SCAN, 10.0, NULL, NULL));
	while (ev.scan_info.received_mono_s < t + 0.05);
	ck_assert(ev.scan_info.has_odometry);
	s = ev.scan;
	ev.scan = NULL;
	*odom = lm_scan_pose(s);
	lm_client_event_clear(&ev);
	return s;
}

/* Drive 0.3 m forward turning left, stop; the odometry and the scans
 * taken before and after tell the same motion (lm_align on the two
 * scans), and the true motion agrees within the odometry's slip. The
 * odometry's random noise is made small here (its default, 0.01 m per
 * square-root metre, is 1.1 degrees of heading for this drive, one
 * sigma), so that what is compared is the motion, not the noise. */
START_TEST(test_drive_and_align)
{
	const char *args[] = { "--odometry-noise", "0.002", NULL };
	lm_client *c;
	lm_align_options ao = LM_ALIGN_OPTIONS_INIT;
	lm_align_result r;
	lm_pose o0, o1, t0, t1, est;
	lm_scan *a, *b;
	lm_client_position p;
	double t, dx, dy, dth;

	ltu_stop(&srv);
	ltu_start(&srv, args);
	c = ltu_connect(&srv, "driver", NULL);
	ck_assert_int_eq(ltu_request(c, lm_client_subscribe(c, LM_DEVICE_LASER | LM_DEVICE_POSITION),
				     10000), 0);
	ck_assert_int_eq(ltu_request(c, lm_client_acquire_motors(c), 10000), 0);
	a = fresh_scan(c, &o0);
	ltu_truth(&srv, &t0, NULL, NULL);
	/* 0.2 m/s and 0.25 rad/s for 1.5 s: about 0.29 m and 21 degrees. */
	ck_assert_int_eq(lm_client_velocity(c, 0.2, 0.25), 0);
	t = ltu_now();
	while (ltu_now() - t < 1.5) {
		p = position(c);
		ck_assert(p.you_hold);
	}
	ck_assert_int_eq(ltu_request(c, lm_client_stop(c), 10000), 0);
	/* The MD22 ramps down in 0.16 s; wait until the robot stands. */
	t = ltu_now();
	do
		p = position(c);
	while ((p.moving || fabs(p.v_mps) > 1e-6) && ltu_now() - t < 5.0);
	ck_assert(!p.moving);
	b = fresh_scan(c, &o1);
	ltu_truth(&srv, &t1, NULL, NULL);

	/* The odometry's motion, in the first pose's frame. */
	dx = cos(o0.theta) * (o1.x - o0.x) + sin(o0.theta) * (o1.y - o0.y);
	dy = -sin(o0.theta) * (o1.x - o0.x) + cos(o0.theta) * (o1.y - o0.y);
	dth = atan2(sin(o1.theta - o0.theta), cos(o1.theta - o0.theta));
	ck_assert_msg(dx > 0.2 && dx < 0.45 && dth > LM_DEG2RAD(12) && dth < LM_DEG2RAD(30),
		      "odometry moved %.3f %.3f %.1f deg", dx, dy, LM_RAD2DEG(dth));
	/* The scans, aligned from the odometry's estimate. */
	est.x = dx;
	est.y = dy;
	est.theta = dth;
	ck_assert_int_eq(lm_align(&r, a, b, &est, &ao), 0);
	printf("test_drive_and_align: scans %.3f %.3f %.2f deg, odometry %.3f %.3f %.2f deg\n",
	       r.pose.x, r.pose.y, LM_RAD2DEG(r.pose.theta), dx, dy, LM_RAD2DEG(dth));
	ck_assert_msg(hypot(r.pose.x - dx, r.pose.y - dy) < 0.04 &&
			      fabs(r.pose.theta - dth) < LM_DEG2RAD(1.5),
		      "scans say %.3f %.3f %.2f deg, odometry %.3f %.3f %.2f deg (score %.2f)",
		      r.pose.x, r.pose.y, LM_RAD2DEG(r.pose.theta), dx, dy, LM_RAD2DEG(dth),
		      r.score);
	ck_assert(r.score > 0.5);
	/* The true motion: the scans are cast from it, so they agree closely;
	 * the odometry runs 2 % long (the slip). */
	{
		double tx = cos(t0.theta) * (t1.x - t0.x) + sin(t0.theta) * (t1.y - t0.y);
		double ty = -sin(t0.theta) * (t1.x - t0.x) + cos(t0.theta) * (t1.y - t0.y);

		ck_assert_msg(hypot(r.pose.x - tx, r.pose.y - ty) < 0.03,
			      "scans %.3f %.3f, truth %.3f %.3f", r.pose.x, r.pose.y, tx, ty);
		ck_assert(hypot(dx, dy) > hypot(tx, ty));
	}
	lm_scan_free(a);
	lm_scan_free(b);
	lm_client_free(c);
}
END_TEST

/* A child process that holds the motors and drives until it is killed
 * or stopped; it writes a byte on @p ready once it is moving. */
static pid_t spawn_driver(int *ready_fd)
{
	int p[2];
	pid_t pid;

	ck_assert_int_eq(pipe(p), 0);
	pid = fork();
	ck_assert_int_ge(pid, 0);
	if (pid == 0) {
		lm_client_options o = LM_CLIENT_OPTIONS_INIT;
		lm_client *c;
		lm_client_event ev = LM_CLIENT_EVENT_INIT;

		close(p[0]);
		o.client_name = "holder-A";
		if (lm_client_new(&c, srv.addr, &o) < 0 || lm_client_connect(c, 20000) < 0 ||
		    ltu_request(c, lm_client_acquire_motors(c), 10000) < 0 ||
		    lm_client_velocity(c, 0.3, 0.0) < 0)
			_exit(1);
		if (write(p[1], "x", 1) != 1)
			_exit(1);
		for (;;) { /* the library refreshes the command every 200 ms */
			lm_client_wait(c, 100);
			while (lm_client_next_event(c, &ev) == 1)
				lm_client_event_clear(&ev);
		}
	}
	close(p[1]);
	*ready_fd = p[0];
	return pid;
}

static void wait_moving(lm_client *watch, int ready)
{
	char ch;
	double t;
	lm_client_position p;

	ck_assert_int_eq(read(ready, &ch, 1), 1);
	close(ready);
	t = ltu_now();
	do
		p = position(watch);
	while (!(p.moving && p.v_mps > 0.1) && ltu_now() - t < 10.0);
	ck_assert_msg(p.moving && p.v_mps > 0.1, "the robot does not move");
	ck_assert_str_eq(p.holder, "holder-A");
	ck_assert(!p.you_hold);
}

/* How long until the robot stands (true speed 0 and the drive stopped),
 * measured from @p since. */
static double time_to_stop(lm_client *watch, double since)
{
	lm_client_position p;
	double v = 1.0;

	for (;;) {
		p = position(watch);
		if (!p.moving) {
			ltu_truth(&srv, NULL, NULL, &v);
			if (fabs(v) < 1e-9)
				return ltu_now() - since;
		}
		if (ltu_now() - since > 5.0)
			return 99.0;
	}
}

/* The holder's process dies: the motors stop within 0.5 s. */
START_TEST(test_stop_on_disconnect)
{
	lm_client *watch = ltu_connect(&srv, "watcher", NULL);
	int ready, status;
	pid_t pid;
	double t, dt;

	ck_assert_int_eq(ltu_request(watch, lm_client_subscribe(watch, LM_DEVICE_POSITION), 10000), 0);
	pid = spawn_driver(&ready);
	wait_moving(watch, ready);
	kill(pid, SIGKILL);
	t = ltu_now();
	waitpid(pid, &status, 0);
	dt = time_to_stop(watch, t);
	ck_assert_msg(dt < 0.5, "stopped %.3f s after the holder died", dt);
	printf("test_stop_on_disconnect: the robot stood %.3f s after the holder died\n", dt);
	/* The motors are free again. */
	ck_assert_int_eq(ltu_request(watch, lm_client_acquire_motors(watch), 10000), 0);
	lm_client_free(watch);
}
END_TEST

/* The holder hangs (SIGSTOP: connected but silent): the deadman stops
 * the motors 500 ms after its last command. */
START_TEST(test_deadman)
{
	lm_client *watch = ltu_connect(&srv, "watcher", NULL);
	lm_client_position p;
	int ready, status;
	pid_t pid;
	double t, dt;
	unsigned long long stops;

	ck_assert_int_eq(ltu_request(watch, lm_client_subscribe(watch, LM_DEVICE_POSITION), 10000), 0);
	pid = spawn_driver(&ready);
	wait_moving(watch, ready);
	stops = position(watch).deadman_stops;
	kill(pid, SIGSTOP);
	t = ltu_now();
	dt = time_to_stop(watch, t);
	/* 0.3-0.5 s of deadman after the last refresh, the 0.16 s ramp, a
	 * state period; a loaded machine adds its delays. */
	ck_assert_msg(dt < 1.5, "stopped %.3f s after the holder hung", dt);
	printf("test_deadman: the robot stood %.3f s after the holder hung\n", dt);
	p = position(watch);
	ck_assert_uint_eq(p.deadman_stops, stops + 1);
	ck_assert_str_eq(p.holder, "holder-A"); /* hung, not gone */
	kill(pid, SIGKILL);
	waitpid(pid, &status, 0);
	lm_client_free(watch);
}
END_TEST

/* A second client is told who holds the motors. */
START_TEST(test_motors_held)
{
	lm_client *a = ltu_connect(&srv, "holder-A", NULL);
	lm_client *b = ltu_connect(&srv, "second-B", NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	int rc;

	ck_assert_int_eq(ltu_request(a, lm_client_acquire_motors(a), 10000), 0);
	ck_assert_int_eq(lm_client_acquire_motors(b), 0);
	ck_assert(ltu_wait_event(b, &ev, LM_CLIENT_EV_ERROR, 10.0, NULL, NULL));
	ck_assert_int_eq(ev.error, LM_PROTO_ERR_MOTORS_HELD);
	ck_assert_str_eq(ev.holder, "holder-A");
	ck_assert(strstr(ev.text, "holder-A") != NULL);
	ck_assert(!ev.fatal);
	lm_client_event_clear(&ev);
	/* Driving without the motors is refused too. */
	rc = ltu_request(b, lm_client_velocity(b, 0.1, 0.0), 10000);
	ck_assert_int_eq(rc, LM_EBUSY);
	/* Released, they are B's. */
	ck_assert_int_eq(ltu_request(a, lm_client_release_motors(a), 10000), 0);
	ck_assert_int_eq(ltu_request(b, lm_client_acquire_motors(b), 10000), 0);
	lm_client_free(a);
	lm_client_free(b);
}
END_TEST

/* Raw bytes to the server, then wait until it closes the connection. */
static int send_raw(const char *addr, const void *bytes, size_t n)
{
	struct sockaddr_in sa;
	unsigned port = 0;
	char buf[256];
	int fd = socket(AF_INET, SOCK_STREAM, 0), closed = 0;
	double t0;

	ck_assert(sscanf(addr, "127.0.0.1:%u", &port) == 1);
	memset(&sa, 0, sizeof(sa));
	sa.sin_family = AF_INET;
	sa.sin_port = htons((uint16_t)port);
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	ck_assert_int_eq(connect(fd, (struct sockaddr *)&sa, sizeof(sa)), 0);
	ck_assert_int_eq(send(fd, bytes, n, MSG_NOSIGNAL), (ssize_t)n);
	for (t0 = ltu_now(); ltu_now() - t0 < 10.0;) {
		ssize_t r = recv(fd, buf, sizeof(buf), 0);

		if (r <= 0) {
			closed = 1;
			break;
		}
	}
	close(fd);
	return closed;
}

static void count_scans(const lm_client_event *ev, void *arg)
{
	if (ev->type == LM_CLIENT_EV_SCAN)
		++*(int *)arg;
}

/* Garbage, an oversized frame, a valid frame that is not a Hello: each
 * connection is closed, and a subscriber keeps getting every scan. */
START_TEST(test_garbage)
{
	lm_client *c = ltu_connect(&srv, "bystander", NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	static const uint8_t huge[] = { 0xFF, 0xFF, 0xFF, 0x7F, 1, 2, 3 };
	static const uint8_t bad_pb[] = { 6, 0, 0, 0, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF };
	static const uint8_t ping_first[] = { 2, 0, 0, 0, 0x62, 0x00 }; /* Ping, no Hello */
	uint8_t noise[4096];
	unsigned long long seq0;
	size_t i;
	int scans = 0;

	tu_seed(11);
	for (i = 0; i < sizeof(noise); i++)
		noise[i] = (uint8_t)tu_uniform(0, 256);
	ck_assert_int_eq(ltu_request(c, lm_client_subscribe(c, LM_DEVICE_LASER), 10000), 0);
	ck_assert(ltu_wait_event(c, &ev, LM_CLIENT_EV_SCAN, 10.0, NULL, NULL));
	seq0 = ev.scan_info.seq;
	ck_assert(send_raw(srv.addr, noise, sizeof(noise)));
	ck_assert(send_raw(srv.addr, huge, sizeof(huge)));
	ck_assert(send_raw(srv.addr, bad_pb, sizeof(bad_pb)));
	ck_assert(send_raw(srv.addr, ping_first, sizeof(ping_first)));
	/* The bystander lost nothing meanwhile: every scan since seq0. */
	ltu_wait_event(c, &ev, -1, 0.5, count_scans, &scans);
	ck_assert(lm_client_get_state(c) == LM_CLIENT_READY);
	ck_assert(ltu_wait_event(c, &ev, LM_CLIENT_EV_SCAN, 10.0, NULL, NULL));
	ck_assert_uint_eq(ev.scan_info.seq - seq0, (unsigned long long)scans + 1);
	ck_assert_uint_eq(ev.scan_info.server_dropped, 0);
	lm_client_event_clear(&ev);
	lm_client_free(c);
}
END_TEST

/* With a token: the right one is welcomed, a wrong one or none refused. */
START_TEST(test_token)
{
	const char *args[] = { "--token-file", NULL, NULL };
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client *c;
	const char *path = tu_tmp("token");
	int rc;

	tu_write(path, "correct-horse-battery-staple\n");
	args[1] = path;
	ltu_start(&srv, args);
	c = ltu_connect(&srv, "right", "correct-horse-battery-staple");
	lm_client_free(c);

	o.token = "correct-horse-battery-stapler";
	ck_assert_int_eq(lm_client_new(&c, srv.addr, &o), 0);
	rc = lm_client_connect(c, 20000);
	ck_assert_int_eq(rc, LM_EINVAL);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_BAD_TOKEN);
	lm_client_free(c);

	o.token = NULL;
	ck_assert_int_eq(lm_client_new(&c, srv.addr, &o), 0);
	ck_assert_int_eq(lm_client_connect(c, 20000), LM_EINVAL);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_BAD_TOKEN);
	lm_client_free(c);
	/* Never logged. */
	ck_assert(strstr(ltu_log_tail(&srv), "correct-horse") == NULL);
	ltu_stop(&srv);
}
END_TEST

/* The limits: clients at once and frames per second. */
START_TEST(test_limits)
{
	const char *args[] = { "--max-clients", "2", "--max-rate", "20", NULL };
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_client *a, *b, *c;
	int i, limited = 0;

	ltu_start(&srv, args);
	a = ltu_connect(&srv, "first", NULL);
	b = ltu_connect(&srv, "second", NULL);
	ck_assert_int_eq(lm_client_new(&c, srv.addr, &o), 0);
	ck_assert_int_lt(lm_client_connect(c, 20000), 0);
	ck_assert_int_eq(lm_client_last_error(c), LM_PROTO_ERR_TOO_MANY_CLIENTS);
	lm_client_free(c);
	/* 100 pings at once: past the second's burst of 20, dropped with an
	 * error, and the connection stays. */
	for (i = 0; i < 100; i++)
		ck_assert_int_eq(lm_client_ping(a), 0);
	while (ltu_wait_event(a, &ev, LM_CLIENT_EV_ERROR, 5.0, NULL, NULL)) {
		if (ev.error == LM_PROTO_ERR_RATE_LIMIT) {
			limited = 1;
			ck_assert(!ev.fatal);
			break;
		}
	}
	ck_assert(limited);
	usleep(1500000); /* the bucket refills */
	ck_assert_int_eq(ltu_request(a, lm_client_subscribe(a, LM_DEVICE_LASER), 10000), 0);
	ck_assert(ltu_wait_event(a, &ev, LM_CLIENT_EV_SCAN, 10.0, NULL, NULL));
	lm_client_event_clear(&ev);
	/* One gone, the next is welcome (once the server saw it go). */
	lm_client_free(b);
	for (i = 0; i < 50; i++) {
		ck_assert_int_eq(lm_client_new(&c, srv.addr, &o), 0);
		if (lm_client_connect(c, 20000) == 0)
			break;
		lm_client_free(c);
		c = NULL;
		usleep(100000);
	}
	ck_assert_ptr_nonnull(c);
	lm_client_free(c);
	lm_client_free(a);
	ltu_stop(&srv);
}
END_TEST

/* SIGTERM: the clients are told, the motors stop, exit status 0. */
START_TEST(test_shutdown)
{
	lm_client *c = ltu_connect(&srv, "until-the-end", NULL);
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	int found = 0;

	ck_assert_int_eq(ltu_request(c, lm_client_acquire_motors(c), 10000), 0);
	ck_assert_int_eq(lm_client_velocity(c, 0.2, 0.0), 0);
	ck_assert_int_eq(lm_client_flush(c, 5000), 0);
	kill(srv.pid, SIGTERM);
	while (ltu_wait_event(c, &ev, LM_CLIENT_EV_ERROR, 10.0, NULL, NULL))
		if (ev.error == LM_PROTO_ERR_SHUTTING_DOWN) {
			found = 1;
			break;
		}
	ck_assert(found);
	ck_assert_int_eq(ltu_stop(&srv), 0);
	lm_client_event_clear(&ev);
	lm_client_free(c);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("lasmapd");
	TCase *tc = tcase_create("server");

	tcase_add_checked_fixture(tc, setup, teardown);
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, test_scan_rate);
	tcase_add_test(tc, test_drive_and_align);
	tcase_add_test(tc, test_stop_on_disconnect);
	tcase_add_test(tc, test_deadman);
	tcase_add_test(tc, test_motors_held);
	tcase_add_test(tc, test_garbage);
	tcase_add_test(tc, test_shutdown);
	suite_add_tcase(s, tc);
	tc = tcase_create("options");
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, test_token);
	tcase_add_test(tc, test_limits);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
