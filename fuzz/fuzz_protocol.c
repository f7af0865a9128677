/*
 * libFuzzer target for the robot protocol: arbitrary bytes through the
 * frame reader, in chunks whose sizes and under a limit that come from
 * the input itself; every frame decoded, encoded again and decoded again
 * (which must work), its scan turned into an lm_scan and back; and every
 * message handed to the client's handler in each connection state, as if
 * a server had sent it. Build with `make fuzz` (clang); `make check`
 * replays fuzz/corpus/protocol through the same function
 * (tests/check_protocol_fuzz.c).
 */
#include "config.h"

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

#include "lasmap/client.h"
#include "lasmap/errors.h"
#include "lasmap/protocol.h"
#include "client-private.h"
#include "lasmap.pb-c.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

static void check_reencode(const Lm__Lasmap__Envelope *env)
{
	Lm__Lasmap__Envelope *again;
	uint8_t *f;
	size_t n;

	if (lm_proto_frame_encode(&f, &n, env, 0) < 0)
		return; /* over the hard limit: refused, not written */
	if (n != lm_proto_frame_size(env) || lm_proto_decode(&again, f + 4, n - 4) < 0)
		abort(); /* what we encode we must read */
	if (again->body_case != env->body_case)
		abort();
	lm_proto_envelope_free(again);
	free(f);
}

static void check_scan(const Lm__Lasmap__Scan *m)
{
	Lm__Lasmap__Scan back = LM__LASMAP__SCAN__INIT;
	static float r[LM_SCAN_MAX_RAYS];
	static uint32_t st[LM_SCAN_MAX_RAYS];
	lm_scan *s;

	if (lm_proto_scan_to_lm(&s, m) < 0)
		return;
	if (lm_proto_scan_from_lm(&back, r, st, s) < 0 || back.n_ranges_m != m->n_ranges_m)
		abort();
	lm_scan_free(s);
}

/* The client as a server's peer: its handler on the message, in a state
 * the first byte picks, then its events drained. */
static void feed_client(lm_client *c, Lm__Lasmap__Envelope *env, uint8_t mode)
{
	lm_client_event ev = LM_CLIENT_EVENT_INIT;

	c->state = mode & 1 ? LM_CLIENT_READY : LM_CLIENT_CONNECTING;
	c->subs = mode & 2 ? (LM_DEVICE_LASER | LM_DEVICE_POSITION) : 0;
	c->acquire_id = mode & 4 ? 1 : 0;
	lm__client_handle(c, env);
	while (lm_client_next_event(c, &ev) == 1)
		lm_client_event_clear(&ev);
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_frame_reader *r;
	lm_client *c;
	const uint8_t *p;
	size_t left, limit, chunk;
	uint8_t mode;

	if (size < 2)
		return 0;
	/* Byte 0: the client's state; byte 1: the limit and the chunking. */
	mode = data[0];
	limit = (size_t)64 << (data[1] & 0x0f); /* 64 B .. 2 MiB */
	chunk = (size_t)(data[1] >> 4) + 1;     /* 1 .. 16, or all at once */
	data += 2;
	size -= 2;
	o.max_events = 16;
	o.out_buffer_bytes = 4096; /* the least: a fresh 256 KiB per input is slow */
	if (lm_frame_reader_new(&r, limit) < 0)
		return 0;
	if (lm_client_new(&c, "127.0.0.1:1", &o) < 0) {
		lm_frame_reader_free(r);
		return 0;
	}
	p = data;
	left = 0;
	while (p + left < data + size || left) {
		Lm__Lasmap__Envelope *env;
		int rc;

		if (!left) {
			size_t rest = (size_t)(data + size - p);

			left = chunk == 16 || chunk > rest ? rest : chunk;
		}
		rc = lm_frame_reader_next(r, &env, &p, &left);
		if (rc < 0) {
			/* Sticky: the stream is over. */
			if (lm_frame_reader_next(r, &env, &p, &left) != rc)
				abort();
			break;
		}
		if (rc == 0)
			continue;
		check_reencode(env);
		if (env->body_case == LM__LASMAP__ENVELOPE__BODY_SCAN)
			check_scan(env->scan);
		feed_client(c, env, mode);
		lm_proto_envelope_free(env);
	}
	/* The whole input as one payload, too. */
	{
		Lm__Lasmap__Envelope *env;

		if (lm_proto_decode(&env, data, size) == 0) {
			check_reencode(env);
			feed_client(c, env, (uint8_t)(mode >> 3));
			lm_proto_envelope_free(env);
		}
	}
	lm_client_free(c);
	lm_frame_reader_free(r);
	return 0;
}
