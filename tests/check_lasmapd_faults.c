/* lasmapd under device faults: the emulated LMS corrupts bytes, stalls,
 * is unplugged and plugged back; the simulated I2C bus fails. Clients are
 * told, the motors stop, the server keeps serving and recovers when the
 * device does. The faults are injected through --sim-control. */
#include "config.h"

#include <check.h>
#include <math.h>
#include <stdio.h>
#include <string.h>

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

typedef struct tally {
	int scans, down, up, errors;
	unsigned long long last_seq;
	char text[256];
} tally;

static void count(const lm_client_event *ev, void *arg)
{
	tally *t = arg;

	switch (ev->type) {
	case LM_CLIENT_EV_SCAN:
		t->scans++;
		t->last_seq = ev->scan_info.seq;
		break;
	case LM_CLIENT_EV_DEVICE:
		if (ev->available)
			t->up++;
		else
			t->down++;
		snprintf(t->text, sizeof(t->text), "%s", ev->text);
		break;
	case LM_CLIENT_EV_ERROR:
		t->errors++;
		snprintf(t->text, sizeof(t->text), "%s", ev->text);
		break;
	default:
		break;
	}
}

/* Run @p c for @p seconds, counting. */
static void run_for(lm_client *c, double seconds, tally *t)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;

	if (ltu_wait_event(c, &ev, -1, seconds, count, t))
		count(&ev, t);
	lm_client_event_clear(&ev);
}

/* Process until the device event @p available comes. */
static int until_device(lm_client *c, int available, double timeout_s, tally *t)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	double t0 = ltu_now();

	while (ltu_now() - t0 < timeout_s &&
	       ltu_wait_event(c, &ev, LM_CLIENT_EV_DEVICE, timeout_s - (ltu_now() - t0), count, t)) {
		count(&ev, t);
		if (ev.available == available) {
			lm_client_event_clear(&ev);
			return 1;
		}
	}
	lm_client_event_clear(&ev);
	return 0;
}

static lm_client *laser_client(void)
{
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client *c = ltu_connect(&srv, "fault-watcher", NULL);

	(void)o;
	ck_assert_int_eq(ltu_request(c, lm_client_subscribe(c, LM_DEVICE_LASER | LM_DEVICE_POSITION),
				     10000), 0);
	return c;
}

/* 2 % of the bytes corrupted: the driver drops the damaged telegrams,
 * the clients get the good ones, and all is well once it ends. */
START_TEST(test_corrupt_bytes)
{
	lm_client *c = laser_client();
	tally t = { 0 };
	unsigned long long e0, e1;

	run_for(c, 1.0, &t);
	ck_assert_int_gt(t.scans, 20);
	ltu_control(&srv, "lms faults 0.002 0");
	memset(&t, 0, sizeof(t));
	run_for(c, 3.0, &t);
	/* Some scans lost (at 0.2 % of 732 bytes, three in four telegrams
	 * are hit), some through; the server is up. */
	ck_assert_msg(t.scans > 5 && t.scans < 100, "%d scans with corruption", t.scans);
	ltu_control(&srv, "lms faults 0 0");
	run_for(c, 0.5, &t);
	/* Clean again: every scan the emulator sends arrives. */
	memset(&t, 0, sizeof(t));
	e0 = ltu_emulated_scans(&srv);
	run_for(c, 2.0, &t);
	e1 = ltu_emulated_scans(&srv);
	ck_assert_msg(t.scans > 20 && (unsigned long long)t.scans + 3 >= e1 - e0,
		      "%d scans after the corruption, %llu sent", t.scans, e1 - e0);
	ck_assert(lm_client_get_state(c) == LM_CLIENT_READY);
	lm_client_free(c);
}
END_TEST

/* The LMS goes silent for 2 s: clients are told it stalled, then that it
 * is back, and the scans flow again. */
START_TEST(test_stall)
{
	lm_client *c = laser_client();
	tally t = { 0 };

	run_for(c, 0.5, &t);
	ck_assert_int_gt(t.scans, 5);
	ltu_control(&srv, "lms stall 2");
	ck_assert_msg(until_device(c, 0, 5.0, &t), "no stall reported");
	ck_assert_msg(strstr(t.text, "stalled") != NULL, "'%s'", t.text);
	ck_assert_msg(until_device(c, 1, 10.0, &t), "no recovery reported");
	memset(&t, 0, sizeof(t));
	run_for(c, 1.0, &t);
	ck_assert_int_gt(t.scans, 25);
	lm_client_free(c);
}
END_TEST

/* Unplugged: told; plugged back: the driver re-opens and initialises
 * the scanner again, and the scans come back. */
START_TEST(test_unplug)
{
	lm_client *c = laser_client();
	lm_client *late;
	tally t = { 0 };

	run_for(c, 0.5, &t);
	ltu_control(&srv, "lms unplug");
	ck_assert_msg(until_device(c, 0, 5.0, &t), "no unplug reported");
	ck_assert_msg(strstr(t.text, "unplugged") != NULL, "'%s'", t.text);
	/* The server still serves: a new client connects and is told. */
	late = ltu_connect(&srv, "late", NULL);
	ck_assert_int_eq(ltu_request(late, lm_client_subscribe(late, LM_DEVICE_LASER), 10000), 0);
	{
		tally lt = { 0 };

		ck_assert(until_device(late, 0, 5.0, &lt));
	}
	run_for(c, 1.5, &t);
	ltu_control(&srv, "lms plug");
	ck_assert_msg(until_device(c, 1, 30.0, &t), "no recovery after plugging back: %s",
		      ltu_log_tail(&srv));
	memset(&t, 0, sizeof(t));
	run_for(c, 1.0, &t);
	ck_assert_int_gt(t.scans, 25);
	lm_client_free(late);
	lm_client_free(c);
}
END_TEST

/* The I2C bus fails while the robot drives: the drive stops it, the
 * holder's commands are refused, everyone is told; when the bus works
 * again the server re-initialises the MD22 and driving works again. */
START_TEST(test_bus_error)
{
	lm_client *c = laser_client();
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	tally t = { 0 };
	double v, t0;
	int rc;

	ck_assert_int_eq(ltu_request(c, lm_client_acquire_motors(c), 10000), 0);
	ck_assert_int_eq(lm_client_velocity(c, 0.3, 0.0), 0);
	run_for(c, 1.0, &t);
	ltu_truth(&srv, NULL, NULL, &v);
	ck_assert(v > 0.2);
	ltu_control(&srv, "i2c fault bus");
	ck_assert_msg(until_device(c, 0, 5.0, &t), "no bus fault reported");
	/* Commands are refused while the bus is down. (The MD22 keeps its
	 * last output while nothing reaches it, as a real one does: the
	 * drive retries the stop every 100 ms until one gets through.) */
	rc = ltu_request(c, lm_client_velocity(c, 0.3, 0.0), 10000);
	ck_assert_msg(rc < 0, "a command went through a failed bus");
	/* The client gives up driving (its stop fails too, the bus is down). */
	ck_assert_int_lt(ltu_request(c, lm_client_stop(c), 10000), 0);
	ltu_control(&srv, "i2c ok");
	ck_assert_msg(until_device(c, 1, 10.0, &t), "no recovery reported: %s", ltu_log_tail(&srv));
	/* The drive's retried stop went through. */
	t0 = ltu_now();
	do {
		run_for(c, 0.1, &t);
		ltu_truth(&srv, NULL, NULL, &v);
	} while (fabs(v) > 1e-9 && ltu_now() - t0 < 5.0);
	ck_assert(fabs(v) < 1e-9);
	ck_assert_int_eq(ltu_request(c, lm_client_velocity(c, 0.2, 0.0), 10000), 0);
	run_for(c, 0.8, &t);
	ltu_truth(&srv, NULL, NULL, &v);
	ck_assert_msg(v > 0.1, "not driving after the recovery (v %.3f)", v);
	lm_client_event_clear(&ev);
	lm_client_free(c);
}
END_TEST

/* A transient bus error (three failed transfers): the drive stops the
 * motors with its first transfer that goes through, the server tells the
 * clients, re-initialises the MD22 by itself, and the holder's refreshed
 * command drives the robot again. */
START_TEST(test_bus_glitch)
{
	lm_client *c = laser_client();
	tally t = { 0 };
	double v = 1.0, t0;

	ck_assert_int_eq(ltu_request(c, lm_client_acquire_motors(c), 10000), 0);
	ck_assert_int_eq(lm_client_velocity(c, 0.3, 0.0), 0);
	run_for(c, 0.7, &t);
	ltu_control(&srv, "i2c fault nak 3");
	t.up = 0;
	ck_assert_msg(until_device(c, 0, 5.0, &t), "no fault reported");
	for (t0 = ltu_now(); ltu_now() - t0 < 0.9 && v > 1e-3;) {
		ltu_truth(&srv, NULL, NULL, &v);
		run_for(c, 0.02, &t);
	}
	ck_assert_msg(v <= 1e-3, "still moving after the fault (v %.3f)", v);
	ck_assert_msg(t.up > 0 || until_device(c, 1, 10.0, &t), "no recovery");
	run_for(c, 0.8, &t);
	ltu_truth(&srv, NULL, NULL, &v);
	ck_assert_msg(v > 0.1, "not driving after the recovery (v %.3f)", v);
	lm_client_free(c);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("lasmapd-faults");
	TCase *tc = tcase_create("faults");

	tcase_add_checked_fixture(tc, setup, teardown);
	tcase_set_timeout(tc, 120);
	tcase_add_test(tc, test_corrupt_bytes);
	tcase_add_test(tc, test_stall);
	tcase_add_test(tc, test_unplug);
	tcase_add_test(tc, test_bus_error);
	tcase_add_test(tc, test_bus_glitch);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
