/* The emulated LMS 2xx: state, replies with real lengths, scan telegrams. */
#include "config.h"

#include <stdio.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-sick-emu-proto.h"

long lm__sick_mode_baud(int mode)
{
	switch (mode) {
	case 0x40: return 38400;
	case 0x41: return 19200;
	case 0x42: return 9600;
	case 0x48: return 500000;
	default: return 0;
	}
}

int lm__sick_baud_mode(long baud)
{
	switch (baud) {
	case 38400: return 0x40;
	case 19200: return 0x41;
	case 9600: return 0x42;
	case 500000: return 0x48;
	default: return -1;
	}
}

/* The status telegram's baud word. */
static uint16_t baud_word(long baud)
{
	switch (baud) {
	case 500000: return 0x8001;
	case 38400: return 0x8019;
	case 19200: return 0x8033;
	default: return 0x8067;
	}
}

void lm__sick_lms_power_on(lm__sick_lms *lms, long power_on_baud, lm_sick_unit unit)
{
	int nak = lms->nak_cmd;

	memset(lms, 0, sizeof(*lms));
	lms->nak_cmd = nak;
	lms->mode = LM__SICK_MODE_MONITOR;
	lms->fov_deg = 180;
	lms->res_cdeg = 50;
	lms->power_on_baud = power_on_baud;
	lms->baud = power_on_baud;
	/* Blocks H and I (multiple evaluation, restart) at their usual 2. */
	lms->config[5] = 0x00;
	lms->config[6] = (uint8_t)unit;
	lms->config[9] = 2;
	lms->config[10] = 2;
}

lm_sick_format lm__sick_lms_format(const lm__sick_lms *lms)
{
	lm_sick_format f;

	f.fov_deg = lms->fov_deg;
	f.res_cdeg = lms->res_cdeg;
	f.unit = lms->config[6] ? LM_SICK_UNIT_MM : LM_SICK_UNIT_CM;
	f.meas_mode = lms->config[5];
	return f;
}

const char *lm__sick_lms_type(const lm__sick_lms *lms)
{
	/* A real LMS200-30106 reports 3 in cm mode and 1 in mm mode. */
	return lms->config[6] ? "LMS200;301061;V02.10 " : "LMS200;301063;V02.10 ";
}

static void put16(uint8_t *p, unsigned v)
{
	p[0] = (uint8_t)(v & 0xFF);
	p[1] = (uint8_t)(v >> 8);
}

/* Queue ACK (unless nak) and a reply telegram with the status byte. */
static void reply(lm__sick_reply *out, uint8_t code, const uint8_t *data, size_t n)
{
	uint8_t body[LM_SICK_MAX_LEN];
	size_t len = 0;

	if (n)
		memcpy(body, data, n);
	body[n] = LM__SICK_STATUS_OK;
	out->bytes[out->len++] = LM_SICK_ACK;
	if (lm_sick_encode(out->bytes + out->len, sizeof(out->bytes) - out->len,
			   &len, LM_SICK_ADDR_LMS, code, body, n + 1) == 0)
		out->len += len;
}

static void incorrect(lm__sick_reply *out)
{
	reply(out, 0x92, NULL, 0);
}

/* Offsets of the status reply count from the reply code at 0. */
static void status_reply(const lm__sick_lms *lms, lm__sick_reply *out)
{
	uint8_t d[152 + 1];

	memset(d, 0, sizeof(d));
	memcpy(d + 1, "V02.10 ", 7);
	d[8] = (uint8_t)lms->mode;
	d[18] = 0x01;
	put16(d + 67, 4500); /* mirror revolutions per minute: 75 Hz */
	d[102] = lms->config[5];
	put16(d + 107, (unsigned)lms->fov_deg);
	put16(d + 109, (unsigned)lms->res_cdeg);
	d[111] = lms->config[10];
	put16(d + 116, baud_word(lms->baud));
	d[119] = lms->power_on_baud == lms->baud && lms->baud != 9600;
	d[120] = 0;
	d[122] = lms->config[6];
	d[123] = 1;
	memcpy(d + 124, "V01.00 ", 7);
	reply(out, 0xB1, d + 1, 152);
}

static void mode_request(lm__sick_lms *lms, const lm_sick_telegram *req,
			 lm__sick_reply *out)
{
	int mode = req->ndata >= 1 ? req->data[0] : -1;
	uint8_t result = 0;

	if (mode == LM__SICK_MODE_INSTALL && req->ndata == 9) {
		if (memcmp(req->data + 1, "SICK_LMS", 8) == 0)
			lms->mode = LM__SICK_MODE_INSTALL;
		else
			result = 0x01;
	} else if (req->ndata == 1 && (mode == LM__SICK_MODE_STREAM ||
				       mode == LM__SICK_MODE_MONITOR ||
				       mode == LM__SICK_MODE_PARTIAL)) {
		lms->mode = mode;
	} else if (req->ndata == 1 && lm__sick_mode_baud(mode)) {
		out->switch_baud = lm__sick_mode_baud(mode);
	} else {
		incorrect(out);
		return;
	}
	reply(out, 0xA0, &result, 1);
}

static void variant_request(lm__sick_lms *lms, const lm_sick_telegram *req,
			    lm__sick_reply *out)
{
	unsigned angle, res;
	uint8_t d[5];

	if (req->ndata != 4) {
		incorrect(out);
		return;
	}
	angle = req->data[0] | (req->data[1] << 8);
	res = req->data[2] | (req->data[3] << 8);
	d[0] = 0;
	if (lm_sick_variant_values((int)angle, (int)res)) {
		lms->fov_deg = (int)angle;
		lms->res_cdeg = (int)res;
		d[0] = 1;
		/* A variant change stops the output. */
		if (lms->mode == LM__SICK_MODE_STREAM || lms->mode == LM__SICK_MODE_PARTIAL)
			lms->mode = LM__SICK_MODE_MONITOR;
	}
	put16(d + 1, (unsigned)lms->fov_deg);
	put16(d + 3, (unsigned)lms->res_cdeg);
	reply(out, 0xBB, d, 5);
}

static void config_request(lm__sick_lms *lms, const lm_sick_telegram *req,
			   lm__sick_reply *out)
{
	uint8_t d[1 + LM__SICK_CONFIG_LEN];

	if (lms->mode != LM__SICK_MODE_INSTALL || req->ndata != LM__SICK_CONFIG_LEN) {
		incorrect(out);
		return;
	}
	d[0] = 0;
	/* Accept only what the scanner can measure: a known measuring mode
	 * and a unit of cm or mm. */
	if (lm_sick_distance_mask(req->data[5]) && req->data[6] <= 1) {
		memcpy(lms->config, req->data, LM__SICK_CONFIG_LEN);
		d[0] = 1;
	}
	memcpy(d + 1, lms->config, LM__SICK_CONFIG_LEN);
	reply(out, 0xF7, d, sizeof(d));
}

void lm__sick_lms_handle(lm__sick_lms *lms, const lm_sick_telegram *req,
			 lm__sick_reply *out)
{
	memset(out, 0, sizeof(*out));
	if (!req || (lms->nak_cmd >= 0 && req->cmd == lms->nak_cmd)) {
		out->bytes[out->len++] = LM_SICK_NAK;
		return;
	}
	switch (req->cmd) {
	case 0x10:
		out->reset = 1;
		reply(out, 0x91, NULL, 0);
		break;
	case 0x20:
		mode_request(lms, req, out);
		break;
	case 0x30:
		if (req->ndata == 1 && req->data[0] == 0x01) {
			out->bytes[out->len++] = LM_SICK_ACK;
			out->send_scan = 1;
		} else {
			incorrect(out);
		}
		break;
	case 0x31:
		status_reply(lms, out);
		break;
	case 0x32:
		reply(out, 0xB2, NULL, 0);
		break;
	case 0x3A:
		reply(out, 0xBA, (const uint8_t *)lm__sick_lms_type(lms), 21);
		break;
	case 0x3B:
		variant_request(lms, req, out);
		break;
	case 0x66:
		if (lms->mode == LM__SICK_MODE_INSTALL && req->ndata == 1 &&
		    req->data[0] <= 1) {
			uint8_t ok = 1;

			lms->power_on_baud = req->data[0] ? lms->baud : 9600;
			reply(out, 0xE6, &ok, 1);
		} else {
			incorrect(out);
		}
		break;
	case 0x74:
		reply(out, 0xF4, lms->config, LM__SICK_CONFIG_LEN);
		break;
	case 0x77:
		config_request(lms, req, out);
		break;
	default:
		incorrect(out);
		break;
	}
}

void lm__sick_lms_power_on_telegram(const lm__sick_lms *lms, lm__sick_reply *out)
{
	uint8_t d[22];
	size_t len = 0;

	memset(out, 0, sizeof(*out));
	memcpy(d, lm__sick_lms_type(lms), 21);
	d[21] = LM__SICK_STATUS_OK;
	if (lm_sick_encode(out->bytes, sizeof(out->bytes), &len, LM_SICK_ADDR_LMS,
			   0x90, d, sizeof(d)) == 0)
		out->len = len;
}

int lm__sick_lms_scan_telegram(lm__sick_lms *lms, const uint16_t *values,
			       int partial, int part, uint8_t *out, size_t cap,
			       size_t *len)
{
	lm_sick_format f = lm__sick_lms_format(lms);
	static _Thread_local lm_sick_b0 b;
	size_t n = lm_sick_variant_values(f.fov_deg, f.res_cdeg);
	int rc;

	if (partial) {
		if ((rc = lm_sick_interlace_part(&b, values, &f, part)) < 0)
			return rc;
	} else {
		memset(&b, 0, sizeof(b));
		b.n = n;
		b.unit = f.unit;
		memcpy(b.values, values, n * sizeof(*values));
	}
	b.status = LM__SICK_STATUS_OK;
	/* Availability bit 1: send the real-time indices. */
	b.has_indices = (lms->config[4] & 0x02) != 0;
	b.scan_index = lms->scan_index;
	b.telegram_index = lms->telegram_index++;
	if (!partial || part == lm_sick_interlace_parts(&f) - 1)
		lms->scan_index++;
	return lm_sick_b0_encode(out, cap, len, &b);
}
