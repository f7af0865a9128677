/* lasmap/protocol.h: the frame format byte for byte, messages through
 * encode and decode, the incremental reader in every chunking, its limit
 * and its sticky errors, scans to and from messages, the names; and the
 * frames over real TCP on loopback against the suites' small server. */
#include "config.h"

#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include <lasmap.h>

#include "lasmap.pb-c.h"
#include "proto-server.h"
#include "test-util.h"

static size_t pack_ping(uint8_t *buf, size_t cap, uint64_t nonce, uint32_t id)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Ping p = LM__LASMAP__PING__INIT;
	size_t n;

	p.has_nonce = 1;
	p.nonce = nonce;
	env.has_id = id != 0;
	env.id = id;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_PING;
	env.ping = &p;
	ck_assert_int_eq(lm_proto_frame_pack(&n, buf, cap, &env), 0);
	ck_assert_uint_eq(n, lm_proto_frame_size(&env));
	return n;
}

START_TEST(test_frame_bytes)
{
	/* The example of docs/protocol.md. */
	static const uint8_t want[] = { 4, 0, 0, 0, 0x62, 0x02, 0x08, 0x01 };
	uint8_t buf[16];
	size_t n = pack_ping(buf, sizeof(buf), 1, 0);

	ck_assert_uint_eq(n, sizeof(want));
	ck_assert_mem_eq(buf, want, n);
	/* A length needing more than one byte is little-endian. */
	{
		Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
		Lm__Lasmap__Bye bye = LM__LASMAP__BYE__INIT;
		char reason[301];
		uint8_t *f;

		memset(reason, 'x', 300);
		reason[300] = 0;
		bye.reason = reason;
		env.body_case = LM__LASMAP__ENVELOPE__BODY_BYE;
		env.bye = &bye;
		ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 0), 0);
		ck_assert_uint_eq(n - 4, (size_t)f[0] | (size_t)f[1] << 8);
		ck_assert_uint_eq(f[2] | f[3], 0);
		free(f);
	}
}
END_TEST

START_TEST(test_roundtrip)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT, *back;
	Lm__Lasmap__Hello h = LM__LASMAP__HELLO__INIT;
	uint8_t *f;
	size_t n;
	const uint8_t *p;

	h.has_protocol_version = 1;
	h.protocol_version = 1;
	h.has_token = 1;
	h.token.data = (uint8_t *)"t\0k";
	h.token.len = 3;
	h.client_name = "ñandú";
	env.has_id = 1;
	env.id = 4000000000u;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_HELLO;
	env.hello = &h;
	ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 0), 0);
	p = f + 4;
	ck_assert_int_eq(lm_proto_decode(&back, p, n - 4), 0);
	ck_assert_int_eq(back->body_case, LM__LASMAP__ENVELOPE__BODY_HELLO);
	ck_assert_uint_eq(back->id, 4000000000u);
	ck_assert_uint_eq(back->hello->token.len, 3);
	ck_assert_mem_eq(back->hello->token.data, "t\0k", 3);
	ck_assert_str_eq(back->hello->client_name, "ñandú");
	lm_proto_envelope_free(back);
	free(f);
	/* An empty frame is an empty envelope. */
	ck_assert_int_eq(lm_proto_decode(&back, NULL, 0), 0);
	ck_assert_int_eq(back->body_case, LM__LASMAP__ENVELOPE__BODY__NOT_SET);
	lm_proto_envelope_free(back);
	lm_proto_envelope_free(NULL);
	/* An unknown field (number 99, varint) is skipped, the rest kept. */
	{
		static const uint8_t unknown[] = { 0x98, 0x06, 0x05, 0x08, 0x07 };

		ck_assert_int_eq(lm_proto_decode(&back, unknown, sizeof(unknown)), 0);
		ck_assert(back->has_id);
		ck_assert_uint_eq(back->id, 7);
		lm_proto_envelope_free(back);
	}
}
END_TEST

START_TEST(test_scan_messages)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT, *back;
	Lm__Lasmap__Scan m = LM__LASMAP__SCAN__INIT;
	Lm__Lasmap__Pose pose = LM__LASMAP__POSE__INIT;
	float r[361];
	uint32_t st[361];
	lm_scan *s, *t;
	uint8_t *f;
	size_t n, i;

	ck_assert_int_eq(lm_scan_new(&s, 361, -M_PI / 2, M_PI / 360, 8.0), 0);
	for (i = 0; i < 361; i++)
		lm_scan_set_range(s, i, i % 7 == 3 ? 0.0 : 0.5 + i * 0.003);
	lm_scan_invalidate(s, 10, LM_RAY_DAZZLE);
	lm_scan_set_range(s, 20, 9.0);
	lm_scan_set_timestamp(s, 1234.5);
	ck_assert_int_eq(lm_proto_scan_from_lm(&m, r, st, s), 0);
	pose.has_x_m = pose.has_y_m = pose.has_theta_rad = 1;
	pose.x_m = 1;
	pose.y_m = 2;
	pose.theta_rad = 0.25;
	m.odometry = &pose;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_SCAN;
	env.scan = &m;
	ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 0), 0);
	ck_assert_int_eq(lm_proto_decode(&back, f + 4, n - 4), 0);
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), 0);
	ck_assert_uint_eq(lm_scan_size(t), 361);
	ck_assert_double_eq_tol(lm_scan_start_angle(t), -M_PI / 2, 1e-15);
	ck_assert_double_eq_tol(lm_scan_step(t), M_PI / 360, 1e-15);
	ck_assert_double_eq(lm_scan_max_range(t), 8.0);
	ck_assert_double_eq(lm_scan_timestamp(t), 1234.5);
	ck_assert_double_eq(lm_scan_pose(t).theta, 0.25);
	for (i = 0; i < 361; i++) {
		ck_assert_int_eq(lm_scan_status(t, i), lm_scan_status(s, i));
		if (lm_scan_status(s, i) == LM_RAY_VALID)
			ck_assert_double_eq_tol(lm_scan_range(t, i), lm_scan_range(s, i),
						1e-6);
	}
	ck_assert_int_eq(lm_scan_status(t, 10), LM_RAY_DAZZLE);
	ck_assert_int_eq(lm_scan_status(t, 20), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(t, 3), LM_RAY_NO_ECHO);
	lm_scan_free(t);
	/* A status from a newer peer reads as filtered. */
	back->scan->status[5] = 77;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), 0);
	ck_assert_int_eq(lm_scan_status(t, 5), LM_RAY_FILTERED);
	lm_scan_free(t);
	/* Checks: counts and geometry. */
	back->scan->n_status = 360;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	back->scan->n_status = 361;
	back->scan->step_rad = 0;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	back->scan->step_rad = NAN;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	back->scan->step_rad = 0.01;
	back->scan->has_max_range_m = 0;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	back->scan->has_max_range_m = 1;
	back->scan->start_angle_rad = INFINITY;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	back->scan->start_angle_rad = 0;
	back->scan->n_ranges_m = back->scan->n_status = 0;
	ck_assert_int_eq(lm_proto_scan_to_lm(&t, back->scan), LM_EFORMAT);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "0 rays"));
	lm_proto_envelope_free(back);
	free(f);
	/* More rays than any scanner gives. */
	{
		Lm__Lasmap__Scan big = LM__LASMAP__SCAN__INIT;
		float *br = calloc(1082, sizeof(float));
		uint32_t *bs = calloc(1082, sizeof(uint32_t));

		big.n_ranges_m = big.n_status = 1082;
		big.ranges_m = br;
		big.status = bs;
		big.has_start_angle_rad = big.has_step_rad = big.has_max_range_m = 1;
		big.step_rad = 0.004;
		big.max_range_m = 8;
		ck_assert_int_eq(lm_proto_scan_to_lm(&t, &big), LM_EFORMAT);
		big.n_ranges_m = big.n_status = 1081;
		ck_assert_int_eq(lm_proto_scan_to_lm(&t, &big), 0);
		ck_assert_uint_eq(lm_scan_size(t), 1081);
		lm_scan_free(t);
		free(br);
		free(bs);
	}
	/* A point scan has no polar geometry to send. */
	{
		lm_point pt = { 1, 1 };
		lm_scan *pscan;

		ck_assert_int_eq(lm_scan_new_points(&pscan, &pt, 1), 0);
		ck_assert_int_eq(lm_proto_scan_from_lm(&m, r, st, pscan), LM_EINVAL);
		lm_scan_free(pscan);
	}
	lm_scan_free(s);
}
END_TEST

/* Feed @p len bytes in chunks of 1, 2, ... @p max bytes, cycling. */
static int read_all(lm_frame_reader *r, const uint8_t *buf, size_t len, size_t max,
		    uint64_t *nonces, int cap)
{
	size_t off = 0, k = 1;
	int got = 0;

	while (off < len) {
		size_t take = k < len - off ? k : len - off;
		const uint8_t *p = buf + off;
		size_t left = take;
		Lm__Lasmap__Envelope *env;
		int rc;

		while ((rc = lm_frame_reader_next(r, &env, &p, &left)) == 1) {
			ck_assert_int_lt(got, cap);
			nonces[got++] = env->body_case == LM__LASMAP__ENVELOPE__BODY_PING
						? env->ping->nonce
						: 0;
			lm_proto_envelope_free(env);
		}
		ck_assert_int_eq(rc, 0);
		ck_assert_uint_eq(left, 0);
		off += take;
		k = k % max + 1;
	}
	return got;
}

START_TEST(test_reader_chunks)
{
	uint8_t buf[4096];
	uint64_t nonces[128];
	size_t len = 0, max;
	lm_frame_reader *r;
	int i, n;

	/* Pings with growing nonces, an empty frame every fifth. */
	for (i = 0; i < 100; i++) {
		if (i % 5 == 4) {
			memset(buf + len, 0, 4);
			len += 4;
		} else {
			len += pack_ping(buf + len, sizeof(buf) - len,
					 (uint64_t)i * 1000003u, (uint32_t)i);
		}
	}
	for (max = 1; max <= 64; max = max * 2 + 1) {
		ck_assert_int_eq(lm_frame_reader_new(&r, 64), 0);
		n = read_all(r, buf, len, max, nonces, 128);
		ck_assert_int_eq(n, 100);
		for (i = 0; i < 100; i++)
			ck_assert_uint_eq(nonces[i], i % 5 == 4 ? 0 : (uint64_t)i * 1000003u);
		ck_assert_uint_eq(lm_frame_reader_pending(r), 0);
		lm_frame_reader_free(r);
	}
	/* Everything at once, zero-copy or not. */
	ck_assert_int_eq(lm_frame_reader_new(&r, 64), 0);
	ck_assert_int_eq(read_all(r, buf, len, len, nonces, 128), 100);
	/* A partial frame is held and counted. */
	{
		const uint8_t *p = buf;
		size_t left = 6;
		Lm__Lasmap__Envelope *env;

		ck_assert_int_eq(lm_frame_reader_next(r, &env, &p, &left), 0);
		ck_assert_uint_eq(lm_frame_reader_pending(r), 6);
	}
	lm_frame_reader_free(r);
	lm_frame_reader_free(NULL);
}
END_TEST

START_TEST(test_reader_limit)
{
	uint8_t hdr[4 + 100] = { 100, 0, 0, 0 };
	const uint8_t *p, *payload;
	size_t left, plen;
	lm_frame_reader *r;
	Lm__Lasmap__Envelope *env;

	ck_assert_int_eq(lm_frame_reader_new(&r, 0), LM_EINVAL);
	ck_assert_int_eq(lm_frame_reader_new(&r, LM_PROTO_MAX_FRAME_LIMIT + 1), LM_EINVAL);
	/* Exactly the limit passes (raw: the payload is not decoded). */
	ck_assert_int_eq(lm_frame_reader_new(&r, 100), 0);
	ck_assert_uint_eq(lm_frame_reader_limit(r), 100);
	p = hdr;
	left = sizeof(hdr);
	ck_assert_int_eq(lm_frame_reader_next_raw(r, &payload, &plen, &p, &left), 1);
	ck_assert_uint_eq(plen, 100);
	/* One byte over fails at the header, and stays failed. */
	hdr[0] = 101;
	p = hdr;
	left = 4;
	ck_assert_int_eq(lm_frame_reader_next_raw(r, &payload, &plen, &p, &left),
			 LM_ERANGE);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), "101 bytes"));
	ck_assert_int_eq(lm_frame_reader_error(r), LM_ERANGE);
	hdr[0] = 1;
	p = hdr;
	left = 5;
	ck_assert_int_eq(lm_frame_reader_next_raw(r, &payload, &plen, &p, &left),
			 LM_ERANGE);
	lm_frame_reader_free(r);
	/* A length of 4 GiB - 1 does not make the reader allocate it. */
	{
		static const uint8_t huge[] = { 0xff, 0xff, 0xff, 0xff, 1, 2, 3 };

		ck_assert_int_eq(lm_frame_reader_new(&r, LM_PROTO_MAX_FRAME_LIMIT), 0);
		p = huge;
		left = sizeof(huge);
		ck_assert_int_eq(lm_frame_reader_next(r, &env, &p, &left), LM_ERANGE);
		lm_frame_reader_free(r);
	}
	/* Lowering the limit under a frame in progress fails it. */
	ck_assert_int_eq(lm_frame_reader_new(&r, 1000), 0);
	hdr[0] = 50;
	p = hdr;
	left = 10;
	ck_assert_int_eq(lm_frame_reader_next_raw(r, &payload, &plen, &p, &left), 0);
	ck_assert_int_eq(lm_frame_reader_set_limit(r, 0), LM_EINVAL);
	ck_assert_int_eq(lm_frame_reader_set_limit(r, 20), 0);
	p = hdr + 10;
	left = 44;
	ck_assert_int_eq(lm_frame_reader_next_raw(r, &payload, &plen, &p, &left),
			 LM_ERANGE);
	lm_frame_reader_free(r);
}
END_TEST

START_TEST(test_reader_malformed)
{
	/* A length-delimited field whose length runs past the frame. */
	static const uint8_t bad[] = { 3, 0, 0, 0, 0x62, 0x09, 0x08 };
	uint8_t good[16];
	const uint8_t *p;
	size_t left, n;
	lm_frame_reader *r;
	Lm__Lasmap__Envelope *env;

	ck_assert_int_eq(lm_frame_reader_new(&r, 1024), 0);
	p = bad;
	left = sizeof(bad);
	ck_assert_int_eq(lm_frame_reader_next(r, &env, &p, &left), LM_EFORMAT);
	ck_assert_int_eq(lm_frame_reader_error(r), LM_EFORMAT);
	n = pack_ping(good, sizeof(good), 5, 0);
	p = good;
	left = n;
	ck_assert_int_eq(lm_frame_reader_next(r, &env, &p, &left), LM_EFORMAT);
	lm_frame_reader_free(r);
	ck_assert_int_eq(lm_proto_decode(&env, bad + 4, 3), LM_EFORMAT);
	ck_assert_int_eq(lm_proto_decode(NULL, bad, 3), LM_EINVAL);
}
END_TEST

START_TEST(test_encode_limits)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Bye bye = LM__LASMAP__BYE__INIT;
	char reason[200];
	uint8_t buf[64], *f = NULL;
	size_t n = 12345;

	memset(reason, 'a', sizeof(reason) - 1);
	reason[sizeof(reason) - 1] = 0;
	bye.reason = reason;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_BYE;
	env.bye = &bye;
	memset(buf, 0xaa, sizeof(buf));
	ck_assert_int_eq(lm_proto_frame_pack(&n, buf, sizeof(buf), &env), LM_ERANGE);
	ck_assert_uint_eq(n, 12345);
	ck_assert_uint_eq(buf[0], 0xaa);
	ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 100), LM_ERANGE);
	ck_assert_ptr_null(f);
	ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 300), 0);
	ck_assert_uint_eq(n, lm_proto_frame_size(&env));
	free(f);
}
END_TEST

START_TEST(test_names)
{
	lm_pad_cmd c;
	int i;

	ck_assert_str_eq(lm_proto_error_name(LM_PROTO_ERR_MOTORS_HELD), "motors-held");
	ck_assert_str_eq(lm_proto_error_name(-1), "unknown");
	ck_assert_str_eq(lm_proto_error_name(LM_PROTO_ERR_COUNT), "unknown");
	ck_assert_int_eq(lm_proto_error_status(LM_PROTO_ERR_MOTORS_HELD), LM_EBUSY);
	ck_assert_int_eq(lm_proto_error_status(LM_PROTO_ERR_DEVICE_UNAVAILABLE), LM_ENODEV);
	ck_assert_int_eq(lm_proto_error_status(LM_PROTO_ERR_IDLE_TIMEOUT), LM_ETIMEOUT);
	ck_assert_int_eq(lm_proto_error_status(999), LM_EPROTO);
	for (i = 0; i < LM_PROTO_ERR_COUNT; i++) {
		ck_assert_str_ne(lm_proto_error_name(i), "");
		ck_assert_int_lt(lm_proto_error_status(i), 0);
	}
	for (i = 0; i < LM_PAD_COUNT; i++) {
		ck_assert_int_eq(lm_pad_parse(&c, lm_pad_name((lm_pad_cmd)i)), 0);
		ck_assert_int_eq(c, i);
	}
	ck_assert_int_eq(lm_pad_parse(&c, "palante"), 0);
	ck_assert_int_eq(c, LM_PAD_FORWARD);
	ck_assert_int_eq(lm_pad_parse(&c, "turn_down_right"), 0);
	ck_assert_int_eq(c, LM_PAD_BACK_RIGHT);
	ck_assert_int_eq(lm_pad_parse(&c, "spin-left"), 0);
	ck_assert_int_eq(c, LM_PAD_LEFT);
	c = LM_PAD_BACK;
	ck_assert_int_eq(lm_pad_parse(&c, "Forward"), LM_EINVAL);
	ck_assert_int_eq(c, LM_PAD_BACK);
	ck_assert_str_eq(lm_pad_name(LM_PAD_COUNT), "unknown");
	/* The C enums are the schema's numbers. */
	ck_assert_int_eq(LM__LASMAP__PAD_COMMAND__PAD_RIGHT, LM_PAD_RIGHT);
	ck_assert_int_eq(LM__LASMAP__PAD_COMMAND__PAD_BACK_LEFT, LM_PAD_BACK_LEFT);
	ck_assert_int_eq(LM__LASMAP__ERROR_CODE__ERROR_INTERNAL, LM_PROTO_ERR_INTERNAL);
	ck_assert_int_eq(LM__LASMAP__ERROR_CODE__ERROR_MOTORS_HELD, LM_PROTO_ERR_MOTORS_HELD);
	ck_assert_int_eq(LM__LASMAP__RANGE_UNITS__UNITS_MM, LM_UNITS_MM);
	ck_assert_int_eq(LM__LASMAP__ROBOT_KIND__ROBOT_SIMULATED, LM_ROBOT_SIMULATED);
	ck_assert_int_eq(LM__LASMAP__VERSION__VERSION_CURRENT, LM_PROTO_VERSION);
}
END_TEST

/* ------------------------------------------------------------ over TCP */

static int tcp_connect(ps *s)
{
	struct sockaddr_in a;
	int fd = socket(AF_INET, SOCK_STREAM, 0), one = 1;

	memset(&a, 0, sizeof(a));
	a.sin_family = AF_INET;
	a.sin_port = htons((uint16_t)ps_port(s));
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	ck_assert_int_eq(connect(fd, (struct sockaddr *)&a, sizeof(a)), 0);
	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	return fd;
}

/* Read one message (or the end of the stream: NULL) from @p fd. */
static Lm__Lasmap__Envelope *tcp_read(int fd, lm_frame_reader *r)
{
	Lm__Lasmap__Envelope *env;
	uint8_t b[7];

	for (;;) {
		ssize_t n = recv(fd, b, sizeof(b), 0); /* odd chunks on purpose */
		const uint8_t *p = b;
		size_t left;
		int rc;

		if (n <= 0)
			return NULL;
		left = (size_t)n;
		rc = lm_frame_reader_next(r, &env, &p, &left);
		ck_assert_int_ge(rc, 0);
		ck_assert_msg(rc == 0 || left == 0, "one message at a time");
		if (rc == 1)
			return env;
	}
}

static void send_hello(int fd, int bytewise)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Hello h = LM__LASMAP__HELLO__INIT;
	uint8_t *f;
	size_t n, i;

	h.has_protocol_version = 1;
	h.protocol_version = LM_PROTO_VERSION;
	h.client_name = "raw";
	env.has_id = 1;
	env.id = 9;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_HELLO;
	env.hello = &h;
	ck_assert_int_eq(lm_proto_frame_encode(&f, &n, &env, 0), 0);
	for (i = 0; i < n; i += bytewise ? 1 : n)
		ck_assert_int_eq(send(fd, f + i, bytewise ? 1 : n, 0), bytewise ? 1 : (ssize_t)n);
	free(f);
}

START_TEST(test_tcp_session)
{
	ps *s = ps_start(NULL);
	lm_frame_reader *r;
	Lm__Lasmap__Envelope *env;
	uint8_t buf[16];
	int fd = tcp_connect(s);

	ck_assert_int_eq(lm_frame_reader_new(&r, LM_PROTO_DEFAULT_MAX_FRAME), 0);
	send_hello(fd, 1);
	env = tcp_read(fd, r);
	ck_assert_ptr_nonnull(env);
	ck_assert_int_eq(env->body_case, LM__LASMAP__ENVELOPE__BODY_WELCOME);
	ck_assert_uint_eq(env->in_reply_to, 9);
	ck_assert_uint_eq(env->welcome->protocol_version, 1);
	ck_assert_ptr_nonnull(env->welcome->laser);
	lm_proto_envelope_free(env);
	ck_assert_int_eq(send(fd, buf, pack_ping(buf, sizeof(buf), 77, 3), 0), 10);
	env = tcp_read(fd, r);
	ck_assert_ptr_nonnull(env);
	ck_assert_int_eq(env->body_case, LM__LASMAP__ENVELOPE__BODY_PONG);
	ck_assert_uint_eq(env->pong->nonce, 77);
	lm_proto_envelope_free(env);
	close(fd);
	lm_frame_reader_free(r);
	ps_stop(s);
}
END_TEST

/* What the server answers to bad frames: a fatal error, then the end. */
static void expect_fatal(ps *s, const uint8_t *bytes, size_t n, int hello, int code)
{
	lm_frame_reader *r;
	Lm__Lasmap__Envelope *env;
	int fd = tcp_connect(s);

	ck_assert_int_eq(lm_frame_reader_new(&r, LM_PROTO_DEFAULT_MAX_FRAME), 0);
	if (hello) {
		send_hello(fd, 0);
		env = tcp_read(fd, r);
		ck_assert_ptr_nonnull(env);
		lm_proto_envelope_free(env);
	}
	ck_assert_int_eq(send(fd, bytes, n, 0), (ssize_t)n);
	env = tcp_read(fd, r);
	ck_assert_ptr_nonnull(env);
	ck_assert_int_eq(env->body_case, LM__LASMAP__ENVELOPE__BODY_ERROR);
	ck_assert_int_eq(env->error->code, code);
	ck_assert(env->error->fatal);
	lm_proto_envelope_free(env);
	ck_assert_ptr_null(tcp_read(fd, r));
	close(fd);
	lm_frame_reader_free(r);
}

START_TEST(test_tcp_bad_frames)
{
	static const uint8_t big[] = { 0x01, 0x00, 0x01, 0x00 };
	static const uint8_t junk[] = { 2, 0, 0, 0, 0x0a, 0x05 };
	uint8_t ping[16];
	size_t n;
	ps *s = ps_start(NULL);

	expect_fatal(s, big, sizeof(big), 1, LM_PROTO_ERR_FRAME_TOO_LARGE);
	expect_fatal(s, junk, sizeof(junk), 1, LM_PROTO_ERR_MALFORMED);
	n = pack_ping(ping, sizeof(ping), 1, 1);
	expect_fatal(s, ping, n, 0, LM_PROTO_ERR_NOT_WELCOMED);
	ps_stop(s);
}
END_TEST

static Suite *protocol_suite(void)
{
	Suite *s = suite_create("protocol");
	TCase *codec = tcase_create("codec"), *reader = tcase_create("reader"),
	      *tcp = tcase_create("tcp");

	tcase_add_test(codec, test_frame_bytes);
	tcase_add_test(codec, test_roundtrip);
	tcase_add_test(codec, test_scan_messages);
	tcase_add_test(codec, test_encode_limits);
	tcase_add_test(codec, test_names);
	suite_add_tcase(s, codec);
	tcase_add_test(reader, test_reader_chunks);
	tcase_add_test(reader, test_reader_limit);
	tcase_add_test(reader, test_reader_malformed);
	suite_add_tcase(s, reader);
	tcase_add_test(tcp, test_tcp_session);
	tcase_add_test(tcp, test_tcp_bad_frames);
	suite_add_tcase(s, tcp);
	return s;
}

int main(void)
{
	return tu_run(protocol_suite());
}
