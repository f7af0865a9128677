/*
 * libFuzzer target for the SICK telegram parser, the measured-value
 * decoder and the emulated scanner: arbitrary bytes, fed in chunks whose
 * sizes come from the input itself, through both parser directions;
 * every scanner telegram found is decoded as a scan under each format and
 * handed to the interlace assembler, every host telegram is answered by
 * the emulated LMS (whose scans are then decoded too). See fuzz/README.md.
 */
#include "config.h"

#include <stddef.h>
#include <stdint.h>

#include "lasmap/scan.h"
#include "lm-sick-b0.h"
#include "lm-sick-emu-proto.h"
#include "lm-sick-telegram.h"
#include "fuzz.h"

static const lm_sick_format formats[] = {
	{ 180, 50, LM_SICK_UNIT_MM, 0 }, { 180, 100, LM_SICK_UNIT_CM, 0 },
	{ 100, 25, LM_SICK_UNIT_MM, 4 }, { 100, 50, LM_SICK_UNIT_CM, 6 },
};

static void use_telegram(const lm_sick_telegram *t, lm_sick_interlace *il)
{
	static lm_sick_b0 b;
	size_t i;

	if (lm_sick_b0_parse(&b, t) < 0)
		return;
	for (i = 0; i < sizeof(formats) / sizeof(formats[0]); i++) {
		lm_scan *s = NULL;

		if (lm_sick_values_to_scan(&s, b.values, b.n, &formats[i], 1.0) == 0)
			lm_scan_free(s);
		if (lm_sick_interlace_add(&il[i], &b, &formats[i]) == 1 &&
		    lm_sick_values_to_scan(&s, il[i].values,
					   lm_sick_variant_values(formats[i].fov_deg,
								  formats[i].res_cdeg),
					   &formats[i], 1.0) == 0)
			lm_scan_free(s);
	}
}

/* A host request: the emulated scanner answers, and its scan telegram
 * in the state the request left goes through the host side again. */
static void use_request(const lm_sick_telegram *t, lm__sick_lms *lms,
			lm_sick_interlace *il)
{
	static lm__sick_reply r;
	static lm_sick_telegram back;
	static uint8_t out[LM_SICK_MAX_TELEGRAM];
	static uint16_t values[LM_SICK_MAX_VALUES];
	lm_sick_parser *p;
	size_t len, i;

	lm__sick_lms_handle(lms, t, &r);
	if (r.switch_baud)
		lms->baud = r.switch_baud;
	for (i = 0; i < LM_SICK_MAX_VALUES; i++)
		values[i] = (uint16_t)(i * 37u + t->cmd);
	if (lm__sick_lms_scan_telegram(lms, values, lms->mode == LM__SICK_MODE_PARTIAL,
				       (int)(t->cmd & 3), out, sizeof(out), &len) < 0 ||
	    lm_sick_parser_new(&p, LM_SICK_ADDR_LMS) < 0)
		return;
	lm_sick_parser_feed(p, r.bytes, r.len);
	while (lm_sick_parser_next(p, &back) != LM_SICK_EV_NONE)
		;
	lm_sick_parser_feed(p, out, len);
	while (lm_sick_parser_next(p, &back) != LM_SICK_EV_NONE)
		if (back.cmd == 0xB0)
			use_telegram(&back, il);
	lm_sick_parser_free(p);
}

static void run(const uint8_t *data, size_t size, uint8_t addr)
{
	static lm_sick_telegram t;
	lm__sick_lms lms;
	lm_sick_interlace il[4] = { { { 0 }, 0, 0 } };
	lm_sick_parser *p;
	size_t pos = 0, chunk = 1;

	if (lm_sick_parser_new(&p, addr) < 0)
		return;
	lms.nak_cmd = -1;
	lm__sick_lms_power_on(&lms, 9600, LM_SICK_UNIT_CM);
	while (pos < size) {
		size_t n = size - pos < chunk ? size - pos : chunk, k;
		lm_sick_event ev;

		k = lm_sick_parser_feed(p, data + pos, n);
		pos += k;
		while ((ev = lm_sick_parser_next(p, &t)) != LM_SICK_EV_NONE) {
			if (ev != LM_SICK_EV_TELEGRAM)
				continue;
			if (addr == LM_SICK_ADDR_HOST)
				use_request(&t, &lms, il);
			else
				use_telegram(&t, il);
		}
		/* The line goes quiet now and then. */
		if (chunk % 5 == 0)
			lm_sick_parser_expire(p);
		/* Vary the read sizes like a serial port does. */
		chunk = 1 + (data[pos - (k > 0)] * 7u) % 700u;
	}
	lm_sick_parser_free(p);
}

FUZZ_ENTRY(sick_telegram)
{
	run(data, size, LM_SICK_ADDR_LMS);
	run(data, size, LM_SICK_ADDR_HOST);
	return 0;
}
