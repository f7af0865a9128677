/*
 * Writes the seed corpus of fuzz_lasmapd_conn: sessions a client could
 * send, as the target reads them (a flags byte: bit 0 = the server wants
 * the token; a chunking byte; then the frames).
 *   make-lasmapd-seeds DIR
 */
#include "config.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap/protocol.h>

#include "lasmap.pb-c.h"

static uint8_t buf[65536];
static size_t len;
static uint32_t next_id = 1;

static void put(Lm__Lasmap__Envelope *e)
{
	size_t n;

	e->has_id = 1;
	e->id = next_id++;
	if (lm_proto_frame_pack(&n, buf + len, sizeof(buf) - len, e) < 0)
		abort();
	len += n;
}

static void hello(const char *token)
{
	Lm__Lasmap__Envelope e = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Hello h = LM__LASMAP__HELLO__INIT;

	h.has_protocol_version = 1;
	h.protocol_version = LM_PROTO_VERSION;
	h.client_name = "seed";
	if (token) {
		h.has_token = 1;
		h.token.data = (uint8_t *)token;
		h.token.len = strlen(token);
	}
	e.body_case = LM__LASMAP__ENVELOPE__BODY_HELLO;
	e.hello = &h;
	put(&e);
}

static void subscribe(int on)
{
	Lm__Lasmap__Envelope e = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Subscribe s = LM__LASMAP__SUBSCRIBE__INIT;
	Lm__Lasmap__Device d[2] = { LM__LASMAP__DEVICE__DEVICE_LASER,
				    LM__LASMAP__DEVICE__DEVICE_POSITION };

	s.n_devices = 2;
	s.devices = d;
	if (on) {
		e.body_case = LM__LASMAP__ENVELOPE__BODY_SUBSCRIBE;
		e.subscribe = &s;
	} else {
		e.body_case = LM__LASMAP__ENVELOPE__BODY_UNSUBSCRIBE;
		e.unsubscribe = (Lm__Lasmap__Unsubscribe *)&s; /* same layout */
	}
	put(&e);
}

static void simple(Lm__Lasmap__Envelope__BodyCase which)
{
	Lm__Lasmap__Envelope e = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__AcquireMotors a = LM__LASMAP__ACQUIRE_MOTORS__INIT;
	Lm__Lasmap__ReleaseMotors r = LM__LASMAP__RELEASE_MOTORS__INIT;
	Lm__Lasmap__Stop st = LM__LASMAP__STOP__INIT;
	Lm__Lasmap__Ping p = LM__LASMAP__PING__INIT;
	Lm__Lasmap__Bye b = LM__LASMAP__BYE__INIT;

	e.body_case = which;
	switch (which) {
	case LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS: e.acquire_motors = &a; break;
	case LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS: e.release_motors = &r; break;
	case LM__LASMAP__ENVELOPE__BODY_STOP: e.stop = &st; break;
	case LM__LASMAP__ENVELOPE__BODY_PING: p.has_nonce = 1; p.nonce = 7; e.ping = &p; break;
	case LM__LASMAP__ENVELOPE__BODY_BYE: b.reason = "done"; e.bye = &b; break;
	default: break;
	}
	put(&e);
}

static void motion(void)
{
	Lm__Lasmap__Envelope e = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Velocity v = LM__LASMAP__VELOCITY__INIT;
	Lm__Lasmap__Wheels w = LM__LASMAP__WHEELS__INIT;
	Lm__Lasmap__Pad p = LM__LASMAP__PAD__INIT;
	Lm__Lasmap__SetLaserConfig lc = LM__LASMAP__SET_LASER_CONFIG__INIT;

	v.has_v_mps = v.has_w_radps = 1;
	v.v_mps = 0.2;
	v.w_radps = -0.3;
	e.body_case = LM__LASMAP__ENVELOPE__BODY_VELOCITY;
	e.velocity = &v;
	put(&e);
	w.has_left_percent = w.has_right_percent = 1;
	w.left_percent = 40;
	w.right_percent = -20;
	e.body_case = LM__LASMAP__ENVELOPE__BODY_WHEELS;
	e.wheels = &w;
	put(&e);
	p.has_command = p.has_speed_percent = 1;
	p.command = LM__LASMAP__PAD_COMMAND__PAD_FORWARD_LEFT;
	p.speed_percent = 60;
	e.body_case = LM__LASMAP__ENVELOPE__BODY_PAD;
	e.pad = &p;
	put(&e);
	lc.has_resolution_cdeg = 1;
	lc.resolution_cdeg = 100;
	e.body_case = LM__LASMAP__ENVELOPE__BODY_SET_LASER_CONFIG;
	e.set_laser_config = &lc;
	put(&e);
}

static void save(const char *dir, const char *name, uint8_t flags)
{
	char path[4096];
	FILE *f;

	snprintf(path, sizeof(path), "%s/%s", dir, name);
	if (!(f = fopen(path, "wb")) || fputc(flags, f) == EOF || fputc(37, f) == EOF ||
	    fwrite(buf, 1, len, f) != len || fclose(f) != 0) {
		perror(path);
		exit(1);
	}
	len = 0;
}

int main(int argc, char **argv)
{
	if (argc != 2) {
		fprintf(stderr, "usage: %s DIR\n", argv[0]);
		return 2;
	}
	hello(NULL);
	subscribe(1);
	simple(LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS);
	motion();
	simple(LM__LASMAP__ENVELOPE__BODY_STOP);
	simple(LM__LASMAP__ENVELOPE__BODY_PING);
	simple(LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS);
	subscribe(0);
	simple(LM__LASMAP__ENVELOPE__BODY_BYE);
	save(argv[1], "session", 0);
	hello("fuzz-token-0123456789");
	simple(LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS);
	motion();
	save(argv[1], "token-session", 1);
	hello("wrong-token-0123456789");
	simple(LM__LASMAP__ENVELOPE__BODY_PING);
	save(argv[1], "wrong-token", 1);
	simple(LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS);
	save(argv[1], "no-hello", 0);
	hello(NULL);
	motion();
	save(argv[1], "motion-unheld", 0);
	return 0;
}
