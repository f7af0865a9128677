/* SICK telegram codec: CRC vectors, framing, the resynchronising parser,
 * measured-value telegrams and interlaced scans. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "lm-sick-b0.h"
#include "lm-sick-telegram.h"
#include "test-util.h"

/* The fact sheet's vectors, as hex text: every one must carry a CRC that
 * lm_sick_crc16() reproduces over the bytes before it. */
static const char *const vectors[] = {
	"02 00 01 00 31 15 12",
	"02 00 02 00 20 24 34 08",
	"02 00 02 00 20 25 35 08",
	"02 00 02 00 20 40 50 08",
	"02 00 02 00 20 41 51 08",
	"02 00 02 00 20 42 52 08",
	"02 00 02 00 20 48 58 08",
	"02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 53 BE C5",
	"02 00 05 00 3B 64 00 64 00 1D 0F",
	"02 00 05 00 3B 64 00 32 00 B1 59",
	"02 00 05 00 3B 64 00 19 00 E7 72",
	"02 00 05 00 3B B4 00 64 00 97 49",
	"02 00 05 00 3B B4 00 32 00 3B 1F",
	"02 00 02 00 30 01 31 18",
	"02 00 01 00 74 50 12",
	"02 00 01 00 3A 1E 12",
	"02 00 02 00 66 01 9D 4E",
	"02 00 02 00 66 02 9E 4E",
	"02 00 21 00 77 00 00 00 00 00 00 01 00 00 02 02 00 00 00 00 00 00 00 00 00"
	" 00 00 00 00 00 00 00 00 00 00 00 00 FC 7E",
	"02 80 03 00 A0 00 10 16 0A",
	"02 81 03 00 A0 00 10 36 1A",
	"02 80 07 00 BB 01 B4 00 32 00 10 03 9D",
	"02 80 07 00 BB 01 B4 00 64 00 10 5B 30",
	"02 80 07 00 BB 01 64 00 19 00 10 BB 46",
	"02 80 03 00 A0 01 10 14 0B",
	"02 80 02 00 92 10 7F 33",
	"02 80 02 00 91 10 79 30",
};

static size_t unhex(uint8_t *out, const char *s)
{
	size_t n = 0;

	while (*s) {
		char *end;
		unsigned long v = strtoul(s, &end, 16);

		ck_assert_ptr_ne(end, s);
		out[n++] = (uint8_t)v;
		s = end;
		while (*s == ' ')
			s++;
	}
	return n;
}

START_TEST(test_crc_vectors)
{
	uint8_t buf[64], enc[64];
	size_t n = unhex(buf, vectors[_i]), len;
	uint16_t crc = lm_sick_crc16(buf, n - 2);

	ck_assert_uint_eq(crc & 0xFF, buf[n - 2]);
	ck_assert_uint_eq(crc >> 8, buf[n - 1]);
	/* The encoder rebuilds the whole telegram from address, code, data. */
	ck_assert_int_eq(lm_sick_encode(enc, sizeof(enc), &len, buf[1], buf[4],
					buf + 5, n - 7), 0);
	ck_assert_uint_eq(len, n);
	ck_assert_mem_eq(enc, buf, n);
}
END_TEST

START_TEST(test_crc_detects_single_byte_errors)
{
	uint8_t buf[64];
	size_t n = unhex(buf, vectors[7]), i;
	unsigned v;

	for (i = 0; i < n - 2; i++)
		for (v = 1; v < 256; v++) {
			buf[i] ^= (uint8_t)v;
			ck_assert_uint_ne(lm_sick_crc16(buf, n - 2),
					  (unsigned)(buf[n - 2] | (buf[n - 1] << 8)));
			buf[i] ^= (uint8_t)v;
		}
}
END_TEST

START_TEST(test_encode_limits)
{
	static uint8_t data[LM_SICK_MAX_TELEGRAM], out[LM_SICK_MAX_TELEGRAM + 8];
	size_t len = 7;

	ck_assert_int_eq(lm_sick_encode(out, sizeof(out), &len, 0x80, 0xB0, data,
					LM_SICK_MAX_TELEGRAM - 7), 0);
	ck_assert_uint_eq(len, LM_SICK_MAX_TELEGRAM);
	ck_assert_int_eq(lm_sick_encode(out, sizeof(out), &len, 0x80, 0xB0, data,
					LM_SICK_MAX_TELEGRAM - 6), LM_ERANGE);
	ck_assert_int_eq(lm_sick_encode(out, 8, &len, 0x00, 0x31, data, 3), LM_ERANGE);
	ck_assert_uint_eq(len, LM_SICK_MAX_TELEGRAM); /* untouched on failure */
}
END_TEST

/* Feed everything, collecting telegrams and events. */
typedef struct collected {
	lm_sick_telegram t[64];
	int nt, acks, naks, bad;
} collected;

static void drain(lm_sick_parser *p, collected *c)
{
	lm_sick_event ev;

	while ((ev = lm_sick_parser_next(p, &c->t[c->nt < 63 ? c->nt : 63])) !=
	       LM_SICK_EV_NONE) {
		if (ev == LM_SICK_EV_TELEGRAM)
			c->nt++;
		c->acks += ev == LM_SICK_EV_ACK;
		c->naks += ev == LM_SICK_EV_NAK;
		c->bad += ev == LM_SICK_EV_BAD_FRAME;
	}
}

static void feed_all(lm_sick_parser *p, const uint8_t *buf, size_t n,
		     size_t chunk, collected *c)
{
	size_t off = 0;

	while (off < n) {
		off += lm_sick_parser_feed(p, buf + off, n - off < chunk ? n - off : chunk);
		drain(p, c);
	}
	/* Then the line goes quiet: frames still open are not telegrams. */
	while (lm_sick_parser_expire(p))
		drain(p, c);
}

START_TEST(test_parser_stream)
{
	static collected c;
	uint8_t buf[256];
	size_t n = 0, chunk = (size_t)_i + 1;
	lm_sick_parser *p;
	lm_sick_parser_stats st;

	/* A reply, another address, an ACK, garbage with lone STX bytes, a
	 * damaged reply, a truncated one (lost bytes), then two good replies. */
	buf[n++] = LM_SICK_NAK; /* before any telegram: maybe data, not a NAK */
	n += unhex(buf + n, vectors[19]);
	n += unhex(buf + n, vectors[20]); /* another scanner's: ignored */
	buf[n++] = LM_SICK_ACK;
	n += unhex(buf + n, "02 02 41 02 80 FF 02 80 03");
	n += unhex(buf + n, "02 80 07 00 BB 01 B4 00 32 01 10 03 9D");
	n += unhex(buf + n, "02 80 07 00 BB 01 B4 00 10 5B");
	n += unhex(buf + n, vectors[22]);
	buf[n++] = LM_SICK_NAK;
	n += unhex(buf + n, vectors[25]);
	memset(&c, 0, sizeof(c));
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_LMS), 0);
	feed_all(p, buf, n, chunk, &c);
	ck_assert_int_eq(c.nt, 3);
	ck_assert_uint_eq(c.t[0].cmd, 0xA0);
	ck_assert_uint_eq(c.t[0].ndata, 2);
	ck_assert_uint_eq(c.t[1].cmd, 0xBB);
	ck_assert_uint_eq(c.t[1].data[3], 0x64);
	ck_assert_uint_eq(c.t[2].cmd, 0x92);
	ck_assert_int_eq(c.acks, 1);
	ck_assert_int_eq(c.naks, 1);
	st = lm_sick_parser_stats_get(p);
	ck_assert_uint_eq(st.telegrams, 3);
	ck_assert_uint_eq(st.bytes, n);
	ck_assert_uint_ge(st.bad_frames, 1);
	ck_assert_uint_ge(st.dropped_bytes, 9);
	ck_assert_uint_eq(lm_sick_parser_pending(p), 0);
	lm_sick_parser_free(p);
}
END_TEST

START_TEST(test_parser_direction)
{
	static collected c;
	uint8_t buf[64];
	size_t n;
	lm_sick_parser *p;

	/* A scanner's parser takes host telegrams and ignores replies. */
	memset(&c, 0, sizeof(c));
	n = unhex(buf, vectors[19]);
	n += unhex(buf + n, vectors[0]);
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_HOST), 0);
	feed_all(p, buf, n, 64, &c);
	ck_assert_int_eq(c.nt, 1);
	ck_assert_uint_eq(c.t[0].cmd, 0x31);
	ck_assert_uint_eq(c.t[0].ndata, 0);
	lm_sick_parser_free(p);
}
END_TEST

static size_t make_b0(uint8_t *out, size_t n, lm_sick_unit unit, uint16_t v,
		      int idx)
{
	static lm_sick_b0 b;
	size_t i, len = 0;

	memset(&b, 0, sizeof(b));
	b.n = n;
	b.unit = unit;
	b.status = 0x10;
	b.has_indices = idx >= 0;
	b.telegram_index = (uint8_t)(idx >= 0 ? idx : 0);
	for (i = 0; i < n; i++)
		b.values[i] = v;
	ck_assert_int_eq(lm_sick_b0_encode(out, LM_SICK_MAX_TELEGRAM, &len, &b), 0);
	return len;
}

START_TEST(test_b0_vectors)
{
	uint8_t buf[LM_SICK_MAX_TELEGRAM];
	static const uint8_t head181[] = { 0x02, 0x80, 0x6E, 0x01, 0xB0, 0xB5, 0x00, 0xF4, 0x01 };
	static const uint8_t head361[] = { 0x02, 0x80, 0xD6, 0x02, 0xB0, 0x69, 0x41, 0xE8, 0x03 };
	size_t n = make_b0(buf, 181, LM_SICK_UNIT_CM, 500, -1);

	ck_assert_uint_eq(n, 372);
	ck_assert_mem_eq(buf, head181, sizeof(head181));
	ck_assert_uint_eq(buf[n - 4], 0x01);
	ck_assert_uint_eq(buf[n - 3], 0x10);
	ck_assert_uint_eq(buf[n - 2], 0xA0);
	ck_assert_uint_eq(buf[n - 1], 0x89);
	n = make_b0(buf, 361, LM_SICK_UNIT_MM, 1000, -1);
	ck_assert_uint_eq(n, 732);
	ck_assert_mem_eq(buf, head361, sizeof(head361));
	ck_assert_uint_eq(buf[n - 4], 0x03);
	ck_assert_uint_eq(buf[n - 2], 0x55);
	ck_assert_uint_eq(buf[n - 1], 0xF1);
	/* 401 values with real-time indices: the largest telegram. */
	ck_assert_uint_eq(make_b0(buf, 401, LM_SICK_UNIT_MM, 1, 5), LM_SICK_MAX_TELEGRAM);
}
END_TEST

START_TEST(test_b0_decode)
{
	static collected c;
	static lm_sick_b0 b;
	uint8_t buf[2 * LM_SICK_MAX_TELEGRAM];
	lm_sick_format f = { 180, 50, LM_SICK_UNIT_MM, 0 };
	lm_sick_parser *p;
	lm_scan *s;
	size_t n;

	memset(&c, 0, sizeof(c));
	n = make_b0(buf, 361, LM_SICK_UNIT_MM, 1234, 7);
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_LMS), 0);
	feed_all(p, buf, n, 100, &c);
	lm_sick_parser_free(p);
	ck_assert_int_eq(c.nt, 1);
	ck_assert_int_eq(lm_sick_b0_parse(&b, &c.t[0]), 0);
	ck_assert_uint_eq(b.n, 361);
	ck_assert_int_eq(b.unit, LM_SICK_UNIT_MM);
	ck_assert(b.has_indices);
	ck_assert_uint_eq(b.telegram_index, 7);
	ck_assert_uint_eq(b.status, 0x10);
	/* Reserved codes and flags become invalid rays, never zero ranges. */
	b.values[0] = 0x1FFF;
	b.values[1] = 0x1FFE;
	b.values[2] = 0x1FF7;
	b.values[3] = 0x1FFB;
	b.values[4] = 0x8000 | 1500;
	b.values[5] = 0x2000 | 1500; /* field A flag: still a range */
	b.values[6] = 0;
	ck_assert_int_eq(lm_sick_values_to_scan(&s, b.values, b.n, &f, 12.5), 0);
	ck_assert_int_eq(lm_scan_status(s, 0), LM_RAY_NO_ECHO);
	ck_assert_int_eq(lm_scan_status(s, 1), LM_RAY_DAZZLE);
	ck_assert_int_eq(lm_scan_status(s, 2), LM_RAY_OUT_OF_RANGE);
	ck_assert_int_eq(lm_scan_status(s, 3), LM_RAY_NO_ECHO);
	ck_assert_int_eq(lm_scan_status(s, 4), LM_RAY_DAZZLE);
	ck_assert_int_eq(lm_scan_status(s, 5), LM_RAY_VALID);
	ck_assert_double_eq_tol(lm_scan_range(s, 5), 1.5, 1e-12);
	ck_assert_int_eq(lm_scan_status(s, 6), LM_RAY_NO_ECHO);
	ck_assert_double_eq_tol(lm_scan_range(s, 360), 1.234, 1e-12);
	ck_assert_double_eq_tol(lm_scan_start_angle(s), -M_PI / 2, 1e-12);
	ck_assert_double_eq_tol(lm_scan_step(s), LM_DEG2RAD(0.5), 1e-12);
	ck_assert_double_eq_tol(lm_scan_max_range(s), 8.183, 1e-12);
	ck_assert(lm_scan_timestamp(s) == 12.5);
	/* Beam 180 looks straight ahead. */
	ck_assert_double_eq_tol(lm_scan_point(s, 180).x, 1.234, 1e-12);
	lm_scan_free(s);
	/* A count that does not fit the variant is refused. */
	ck_assert_int_eq(lm_sick_values_to_scan(&s, b.values, 181, &f, 0), LM_EMISMATCH);
	/* A 100° field spans -50°..50°; cm units reach 81.83 m. */
	f.fov_deg = 100;
	f.res_cdeg = 25;
	f.unit = LM_SICK_UNIT_CM;
	ck_assert_int_eq(lm_sick_values_to_scan(&s, b.values + 1, 401 - 40, &f, 0),
			 LM_EMISMATCH);
	f.res_cdeg = 50;
	ck_assert_int_eq(lm_sick_values_to_scan(&s, b.values + 100, 201, &f, 0), 0);
	ck_assert_double_eq_tol(lm_scan_start_angle(s), LM_DEG2RAD(-50), 1e-12);
	ck_assert_double_eq_tol(lm_scan_range(s, 0), 12.34, 1e-12);
	ck_assert_double_eq_tol(lm_scan_max_range(s), 81.83, 1e-12);
	lm_scan_free(s);
}
END_TEST

START_TEST(test_b0_malformed)
{
	static lm_sick_telegram t;
	static lm_sick_b0 b;

	memset(&t, 0, sizeof(t));
	t.cmd = 0xB0;
	t.ndata = 2 + 2 * 181 + 1;
	t.data[0] = 181;
	t.data[1] = 0x80; /* reserved unit bits */
	ck_assert_int_eq(lm_sick_b0_parse(&b, &t), LM_EFORMAT);
	t.data[1] = 0x00;
	t.ndata--;
	ck_assert_int_eq(lm_sick_b0_parse(&b, &t), LM_EFORMAT);
	t.data[0] = 0xFF;
	t.data[1] = 0x03; /* 1023 values */
	ck_assert_int_eq(lm_sick_b0_parse(&b, &t), LM_EFORMAT);
	t.cmd = 0xB1;
	ck_assert_int_eq(lm_sick_b0_parse(&b, &t), LM_EFORMAT);
}
END_TEST

START_TEST(test_values_round_trip)
{
	lm_sick_format f = { 180, 100, LM_SICK_UNIT_CM, 0 };
	uint16_t v[181];
	lm_scan *s, *d;
	size_t i;

	tu_seed(42);
	ck_assert_int_eq(lm_scan_new(&s, 181, -M_PI / 2, LM_DEG2RAD(1), lm_sick_max_range(&f)), 0);
	for (i = 0; i < 181; i++)
		lm_scan_set_range(s, i, tu_uniform(0.01, 90.0));
	lm_scan_invalidate(s, 10, LM_RAY_DAZZLE);
	lm_scan_invalidate(s, 11, LM_RAY_NO_ECHO);
	ck_assert_int_eq(lm_sick_scan_to_values(v, s, &f), 0);
	ck_assert_int_eq(lm_sick_values_to_scan(&d, v, 181, &f, 0), 0);
	for (i = 0; i < 181; i++) {
		ck_assert_int_eq(lm_scan_status(d, i), lm_scan_status(s, i));
		if (lm_scan_status(s, i) == LM_RAY_VALID)
			ck_assert_double_eq_tol(lm_scan_range(d, i), lm_scan_range(s, i), 0.005 + 1e-12);
	}
	lm_scan_free(s);
	lm_scan_free(d);
}
END_TEST

START_TEST(test_interlace)
{
	lm_sick_format f = { 100, 25, LM_SICK_UNIT_MM, 0 };
	static lm_sick_interlace il;
	static lm_sick_b0 part;
	uint16_t v[401];
	int p, parts = lm_sick_interlace_parts(&f);
	size_t i;

	ck_assert_int_eq(parts, 4);
	for (i = 0; i < 401; i++)
		v[i] = (uint16_t)(100 + i);
	memset(&il, 0, sizeof(il));
	for (p = 0; p < parts; p++) {
		ck_assert_int_eq(lm_sick_interlace_part(&part, v, &f, p), 0);
		ck_assert_uint_eq(part.n, p == 0 ? 101 : 100);
		ck_assert_int_eq(part.quarter, p);
		ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), p == parts - 1);
	}
	ck_assert_mem_eq(il.values, v, sizeof(v));
	/* A lost part abandons the scan; the next complete one comes through. */
	lm_sick_interlace_part(&part, v, &f, 0);
	ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), 0);
	lm_sick_interlace_part(&part, v, &f, 2);
	ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), 0);
	ck_assert_uint_eq(il.incomplete, 1);
	lm_sick_interlace_part(&part, v, &f, 3);
	ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), 0);
	for (p = 0; p < parts; p++) {
		lm_sick_interlace_part(&part, v, &f, p);
		ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), p == parts - 1);
	}
	ck_assert_uint_eq(il.incomplete, 1);
	/* 180° at 0.5°: offsets 0 and 0.5°, 181 and 180 values. */
	f.fov_deg = 180;
	f.res_cdeg = 50;
	lm_sick_interlace_part(&part, v, &f, 1);
	ck_assert_uint_eq(part.n, 180);
	ck_assert_int_eq(part.quarter, 2);
	ck_assert_uint_eq(part.values[0], v[1]);
	part.n = 181;
	ck_assert_int_eq(lm_sick_interlace_add(&il, &part, &f), LM_EMISMATCH);
}
END_TEST

/* Damage a stream of good scans every way a serial line can and check
 * the parser returns exactly the telegrams left intact. */
START_TEST(test_parser_survives_damage)
{
	enum { NT = 60 };
	static uint8_t stream[NT * 420];
	static collected c;
	static lm_sick_telegram t;
	uint8_t one[LM_SICK_MAX_TELEGRAM];
	size_t n = 0, i, len;
	int intact = 0, garbage = 0, k;
	lm_sick_parser *p;

	tu_seed(7 + (unsigned long long)_i);
	for (k = 0; k < NT; k++) {
		len = make_b0(one, 181, LM_SICK_UNIT_MM, (uint16_t)(100 + k), k & 0xFF);
		switch ((int)tu_uniform(0, 5)) {
		case 0: /* a corrupted byte */
			one[(size_t)tu_uniform(0, (double)len)] ^= (uint8_t)tu_uniform(1, 256);
			break;
		case 1: /* a lost byte */
			i = (size_t)tu_uniform(0, (double)len);
			memmove(one + i, one + i + 1, len - i - 1);
			len--;
			break;
		case 2: /* garbage in front, with false starts */
			stream[n++] = LM_SICK_STX;
			stream[n++] = 0x80;
			stream[n++] = (uint8_t)tu_uniform(0, 256);
			stream[n++] = (uint8_t)tu_uniform(0, 4);
			garbage++;
			intact++;
			break;
		default:
			intact++;
			break;
		}
		memcpy(stream + n, one, len);
		n += len;
	}
	/* The line goes on: what follows settles any frame still open. */
	memset(stream + n, 0, LM_SICK_MAX_TELEGRAM);
	n += LM_SICK_MAX_TELEGRAM;
	memset(&c, 0, sizeof(c));
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_LMS), 0);
	for (i = 0; i < n;) {
		lm_sick_event ev;

		i += lm_sick_parser_feed(p, stream + i, n - i < 97 ? n - i : 97);
		while ((ev = lm_sick_parser_next(p, &t)) != LM_SICK_EV_NONE)
			if (ev == LM_SICK_EV_TELEGRAM) {
				ck_assert_uint_eq(t.cmd, 0xB0);
				c.nt++;
			}
	}
	ck_assert_int_eq(c.nt, intact);
	/* Damaged telegrams and garbage headers fail as frames, or already at
	 * their header. */
	ck_assert_uint_le(lm_sick_parser_stats_get(p).bad_frames,
			  (uint64_t)(NT - intact + garbage));
	ck_assert_uint_ge(lm_sick_parser_stats_get(p).bad_frames +
			  lm_sick_parser_stats_get(p).dropped_bytes, (uint64_t)(NT - intact));
	lm_sick_parser_free(p);
}
END_TEST

START_TEST(test_parser_random_garbage)
{
	static uint8_t buf[1 << 16];
	static lm_sick_telegram t;
	lm_sick_parser *p;
	size_t i, off = 0;

	tu_seed(99);
	for (i = 0; i < sizeof(buf); i++) {
		double u = tu_uniform(0, 1);

		/* Plenty of STX and address bytes to tempt the parser. */
		buf[i] = u < 0.1 ? LM_SICK_STX : u < 0.2 ? 0x80 : (uint8_t)tu_uniform(0, 256);
	}
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_LMS), 0);
	while (off < sizeof(buf)) {
		off += lm_sick_parser_feed(p, buf + off, sizeof(buf) - off);
		while (lm_sick_parser_next(p, &t) != LM_SICK_EV_NONE)
			ck_assert_uint_le(t.ndata, LM_SICK_MAX_LEN - 1);
		/* Memory stays bounded whatever arrives. */
		ck_assert_uint_le(lm_sick_parser_pending(p), 2 * LM_SICK_MAX_TELEGRAM);
	}
	ck_assert_uint_eq(lm_sick_parser_stats_get(p).bytes, sizeof(buf));
	lm_sick_parser_free(p);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick_telegram");
	TCase *tc = tcase_create("crc");

	tcase_add_loop_test(tc, test_crc_vectors, 0, (int)(sizeof(vectors) / sizeof(vectors[0])));
	tcase_add_test(tc, test_crc_detects_single_byte_errors);
	tcase_add_test(tc, test_encode_limits);
	suite_add_tcase(s, tc);
	tc = tcase_create("parser");
	tcase_add_loop_test(tc, test_parser_stream, 0, 40);
	tcase_add_test(tc, test_parser_direction);
	tcase_add_loop_test(tc, test_parser_survives_damage, 0, 20);
	tcase_add_test(tc, test_parser_random_garbage);
	suite_add_tcase(s, tc);
	tc = tcase_create("b0");
	tcase_add_test(tc, test_b0_vectors);
	tcase_add_test(tc, test_b0_decode);
	tcase_add_test(tc, test_b0_malformed);
	tcase_add_test(tc, test_values_round_trip);
	tcase_add_test(tc, test_interlace);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
