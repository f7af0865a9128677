/* The emulated LMS without I/O: replies byte for byte where the fact
 * sheet prints them, the real reply lengths elsewhere, and its state. */
#include "config.h"

#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

#include "lm-sick-emu-proto.h"
#include "test-util.h"

static lm__sick_lms lms;
static lm__sick_reply rep;

static size_t unhex(uint8_t *out, const char *s)
{
	size_t n = 0;

	while (*s) {
		char *end;

		out[n++] = (uint8_t)strtoul(s, &end, 16);
		s = end;
		while (*s == ' ')
			s++;
	}
	return n;
}

/* Handle the request given as hex (CRC included, checked by parsing). */
static void ask(const char *hex)
{
	static lm_sick_telegram t;
	uint8_t buf[64];
	size_t n = unhex(buf, hex), off = 0;
	lm_sick_parser *p;
	lm_sick_event ev = LM_SICK_EV_NONE;

	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_HOST), 0);
	off = lm_sick_parser_feed(p, buf, n);
	ck_assert_uint_eq(off, n);
	ev = lm_sick_parser_next(p, &t);
	lm_sick_parser_free(p);
	ck_assert_int_eq(ev, LM_SICK_EV_TELEGRAM);
	lm__sick_lms_handle(&lms, &t, &rep);
}

/* The reply must be ACK then exactly these bytes. */
static void expect(const char *hex)
{
	uint8_t want[64];
	size_t n = unhex(want, hex);

	ck_assert_uint_eq(rep.len, n + 1);
	ck_assert_uint_eq(rep.bytes[0], LM_SICK_ACK);
	ck_assert_mem_eq(rep.bytes + 1, want, n);
}

/* ACK, then a telegram with reply code @p code and LEN @p len. */
static void expect_len(uint8_t code, size_t len)
{
	ck_assert_uint_eq(rep.bytes[0], LM_SICK_ACK);
	ck_assert_uint_eq(rep.bytes[1], LM_SICK_STX);
	ck_assert_uint_eq(rep.bytes[2], LM_SICK_ADDR_LMS);
	ck_assert_uint_eq(rep.bytes[3] | (rep.bytes[4] << 8), len);
	ck_assert_uint_eq(rep.bytes[5], code);
	ck_assert_uint_eq(rep.len, 1 + len + 6);
	ck_assert_uint_eq(rep.bytes[rep.len - 3], 0x10); /* status */
}

static void setup(void)
{
	lms.nak_cmd = -1;
	lm__sick_lms_power_on(&lms, 9600, LM_SICK_UNIT_CM);
}

START_TEST(test_printed_replies)
{
	ask("02 00 02 00 20 24 34 08");
	expect("02 80 03 00 A0 00 10 16 0A");
	ck_assert_int_eq(lms.mode, 0x24);
	ask("02 00 05 00 3B B4 00 32 00 3B 1F");
	expect("02 80 07 00 BB 01 B4 00 32 00 10 03 9D");
	ck_assert_int_eq(lms.mode, 0x25); /* a variant change stops the output */
	ask("02 00 05 00 3B B4 00 64 00 97 49");
	expect("02 80 07 00 BB 01 B4 00 64 00 10 5B 30");
	ask("02 00 05 00 3B 64 00 19 00 E7 72");
	expect("02 80 07 00 BB 01 64 00 19 00 10 BB 46");
	ck_assert_int_eq(lms.fov_deg, 100);
	ck_assert_int_eq(lms.res_cdeg, 25);
	ask("02 00 0A 00 20 00 53 49 43 4B 5F 4C 4D 54 B9 C5"); /* "SICK_LMT" */
	ck_assert_uint_eq(rep.len, 10);
	ck_assert_uint_eq(rep.bytes[6], 0x01); /* refused: wrong password */
	ck_assert_int_ne(lms.mode, 0x00);
	ask("02 00 01 00 10 34 12");
	expect("02 80 02 00 91 10 79 30");
	ck_assert(rep.reset);
}
END_TEST

static void request(uint8_t cmd, const uint8_t *data, size_t n)
{
	static lm_sick_telegram t;

	t.addr = 0;
	t.cmd = cmd;
	t.ndata = n;
	if (n)
		memcpy(t.data, data, n);
	lm__sick_lms_handle(&lms, &t, &rep);
}

START_TEST(test_reply_lengths)
{
	static const uint8_t pw[9] = { 0, 'S', 'I', 'C', 'K', '_', 'L', 'M', 'S' };
	uint8_t cfg[LM__SICK_CONFIG_LEN], v[4] = { 180, 0, 25, 0 }, m;

	request(0x31, NULL, 0);
	expect_len(0xB1, 154);                  /* 152 data bytes */
	ck_assert_uint_eq(rep.bytes[5 + 8], 0x25); /* mode at offset 8 */
	ck_assert_uint_eq(rep.bytes[5 + 116] | (rep.bytes[5 + 117] << 8), 0x8067);
	request(0x3A, NULL, 0);
	expect_len(0xBA, 23);                   /* 21 data bytes */
	ck_assert_mem_eq(rep.bytes + 6, "LMS200;301063;V02.10 ", 21);
	request(0x74, NULL, 0);
	expect_len(0xF4, 36);                   /* 34 data bytes */
	memcpy(cfg, rep.bytes + 6, sizeof(cfg));
	/* Configuration only in setup mode: "incorrect command" outside. */
	request(0x77, cfg, sizeof(cfg));
	expect("02 80 02 00 92 10 7F 33");
	request(0x20, pw, sizeof(pw));
	expect("02 80 03 00 A0 00 10 16 0A");
	ck_assert_int_eq(lms.mode, 0x00);
	cfg[6] = 1;
	cfg[4] = 2;
	request(0x77, cfg, sizeof(cfg));
	expect_len(0xF7, 37);                   /* OK + 34-byte echo */
	ck_assert_uint_eq(rep.bytes[6], 1);
	ck_assert_mem_eq(rep.bytes + 7, cfg, sizeof(cfg));
	ck_assert_int_eq(lm__sick_lms_format(&lms).unit, LM_SICK_UNIT_MM);
	cfg[5] = 0x0D; /* reserved measuring mode: refused, old block echoed */
	request(0x77, cfg, sizeof(cfg));
	ck_assert_uint_eq(rep.bytes[6], 0);
	ck_assert_uint_eq(rep.bytes[7 + 5], 0);
	/* 180° at 0.25° is refused and the variant stays. */
	request(0x3B, v, 4);
	expect_len(0xBB, 7);
	ck_assert_uint_eq(rep.bytes[6], 0);
	ck_assert_int_eq(lms.res_cdeg, 50);
	request(0x32, NULL, 0);
	expect_len(0xB2, 2);
	/* Baud switch: answered at the old rate, applied after. */
	m = 0x48;
	request(0x20, &m, 1);
	expect("02 80 03 00 A0 00 10 16 0A");
	ck_assert_int_eq(rep.switch_baud, 500000);
	ck_assert_int_eq(lms.baud, 9600);
	m = 0x01;
	request(0x30, &m, 1);
	ck_assert(rep.send_scan);
	ck_assert_uint_eq(rep.len, 1);
	request(0x99, NULL, 0);
	expect("02 80 02 00 92 10 7F 33");
	request(0x10, NULL, 0);
	expect("02 80 02 00 91 10 79 30");
	ck_assert(rep.reset);
}
END_TEST

START_TEST(test_nak)
{
	lm__sick_lms_handle(&lms, NULL, &rep); /* a frame with a bad CRC */
	ck_assert_uint_eq(rep.len, 1);
	ck_assert_uint_eq(rep.bytes[0], LM_SICK_NAK);
	lms.nak_cmd = 0x3B;
	ask("02 00 05 00 3B B4 00 32 00 3B 1F");
	ck_assert_uint_eq(rep.len, 1);
	ck_assert_uint_eq(rep.bytes[0], LM_SICK_NAK);
	ck_assert_int_eq(lms.fov_deg, 180);
}
END_TEST

START_TEST(test_power_on_and_scans)
{
	static lm_sick_telegram t;
	static lm_sick_b0 b;
	uint16_t v[361];
	uint8_t out[LM_SICK_MAX_TELEGRAM];
	size_t len, i;
	lm_sick_parser *p;

	lm__sick_lms_power_on_telegram(&lms, &rep);
	ck_assert_uint_eq(rep.len, 29);
	ck_assert_uint_eq(rep.bytes[4], 0x90);
	for (i = 0; i < 361; i++)
		v[i] = (uint16_t)(1000 + i);
	ck_assert_int_eq(lm__sick_lms_scan_telegram(&lms, v, 0, 0, out, sizeof(out), &len), 0);
	ck_assert_uint_eq(len, 732);
	lms.config[4] = 0x02; /* real-time indices */
	ck_assert_int_eq(lm__sick_lms_scan_telegram(&lms, v, 1, 1, out, sizeof(out), &len), 0);
	ck_assert_uint_eq(len, 2 * 180 + 4 + 2 + 6);
	ck_assert_int_eq(lm_sick_parser_new(&p, LM_SICK_ADDR_LMS), 0);
	lm_sick_parser_feed(p, out, len);
	ck_assert_int_eq(lm_sick_parser_next(p, &t), LM_SICK_EV_TELEGRAM);
	lm_sick_parser_free(p);
	ck_assert_int_eq(lm_sick_b0_parse(&b, &t), 0);
	ck_assert(b.partial);
	ck_assert_int_eq(b.quarter, 2);
	ck_assert_uint_eq(b.telegram_index, 1);
	ck_assert_uint_eq(b.values[0], 1001);
	ck_assert_uint_eq(lms.scan_index, 2);
}
END_TEST

static Suite *suite(void)
{
	Suite *s = suite_create("sick_lms");
	TCase *tc = tcase_create("protocol");

	tcase_add_checked_fixture(tc, setup, NULL);
	tcase_add_test(tc, test_printed_replies);
	tcase_add_test(tc, test_reply_lengths);
	tcase_add_test(tc, test_nak);
	tcase_add_test(tc, test_power_on_and_scans);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(suite());
}
