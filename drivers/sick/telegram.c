/* SICK telegram framing: CRC16, encoder and the resynchronising parser. */
#include "config.h"

#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-sick-telegram.h"

uint16_t lm_sick_crc16(const uint8_t *buf, size_t n)
{
	uint16_t crc = 0;
	uint8_t prev = 0;
	size_t i;

	for (i = 0; i < n; i++) {
		uint16_t window = (uint16_t)((prev << 8) | buf[i]);

		prev = buf[i];
		if (crc & 0x8000)
			crc = (uint16_t)(((crc & 0x7FFF) << 1) ^ 0x8005);
		else
			crc = (uint16_t)(crc << 1);
		crc ^= window;
	}
	return crc;
}

int lm_sick_encode(uint8_t *out, size_t cap, size_t *len, uint8_t addr,
		   uint8_t cmd, const uint8_t *data, size_t ndata)
{
	size_t total = ndata + 7;
	uint16_t crc;

	if (total > cap || total > LM_SICK_MAX_TELEGRAM)
		return lm_error_set(LM_ERANGE,
				    "a telegram of %zu bytes does not fit (%zu)",
				    total, cap < LM_SICK_MAX_TELEGRAM ?
				    cap : (size_t)LM_SICK_MAX_TELEGRAM);
	out[0] = LM_SICK_STX;
	out[1] = addr;
	out[2] = (uint8_t)((ndata + 1) & 0xFF);
	out[3] = (uint8_t)((ndata + 1) >> 8);
	out[4] = cmd;
	if (ndata)
		memcpy(out + 5, data, ndata);
	crc = lm_sick_crc16(out, total - 2);
	out[total - 2] = (uint8_t)(crc & 0xFF);
	out[total - 1] = (uint8_t)(crc >> 8);
	*len = total;
	return 0;
}

/* Two telegrams' worth: once a frame's header is in, the whole frame fits
 * behind it, so the parser always decides before the buffer fills. */
#define BUF_CAP (2 * LM_SICK_MAX_TELEGRAM)

struct lm_sick_parser {
	uint8_t addr;
	uint8_t buf[BUF_CAP];
	size_t len;
	/* Leading bytes that belonged to a frame that failed its CRC: an 0x06
	 * or 0x15 among them is data, not an ACK or NAK, and a header found
	 * there is a false start rather than a telegram lost. */
	size_t suspect;
	/* Until a first good telegram the bytes may be the tail of one that
	 * was under way when we started listening: no ACK or NAK there. */
	int synced;
	lm_sick_parser_stats st;
};

int lm_sick_parser_new(lm_sick_parser **out, uint8_t addr)
{
	lm_sick_parser *p = calloc(1, sizeof(*p));

	if (!p)
		return lm_error_set(LM_ENOMEM, "out of memory");
	p->addr = addr;
	*out = p;
	return 0;
}

void lm_sick_parser_free(lm_sick_parser *p)
{
	free(p);
}

size_t lm_sick_parser_feed(lm_sick_parser *p, const uint8_t *buf, size_t n)
{
	size_t room = BUF_CAP - p->len;

	if (n > room)
		n = room;
	memcpy(p->buf + p->len, buf, n);
	p->len += n;
	p->st.bytes += n;
	return n;
}

static void consume(lm_sick_parser *p, size_t n)
{
	memmove(p->buf, p->buf + n, p->len - n);
	p->len -= n;
	p->suspect = p->suspect > n ? p->suspect - n : 0;
}

/* Drop the 0x02 at the head: the frame it started was not a telegram. */
static void reject_start(lm_sick_parser *p)
{
	if (p->suspect)
		p->st.false_starts++;
	p->st.dropped_bytes++;
	consume(p, 1);
}

/* 0 if the header is still plausible (or not yet complete enough to
 * tell), -1 if it cannot start a telegram. */
static int check_header(const lm_sick_parser *p, size_t *frame_len)
{
	size_t lenf, minlen = (p->addr & 0x80) ? 2 : 1;

	if (p->len < 2)
		return 0;
	if (p->buf[1] != p->addr)
		return -1;
	if (p->len < 4)
		return 0;
	lenf = (size_t)p->buf[2] | ((size_t)p->buf[3] << 8);
	if (lenf < minlen || lenf > LM_SICK_MAX_LEN)
		return -1;
	/* A measured-value telegram states its value count: LEN must be
	 * 2n + 4, or 2n + 6 with real-time indices. */
	if ((p->addr & 0x80) && p->len >= 7 && p->buf[4] == 0xB0) {
		size_t n = ((size_t)p->buf[5] | ((size_t)p->buf[6] << 8)) & 0x3FF;

		if (lenf != 2 * n + 4 && lenf != 2 * n + 6)
			return -1;
	}
	*frame_len = lenf + 6;
	return 0;
}

lm_sick_event lm_sick_parser_next(lm_sick_parser *p, lm_sick_telegram *out)
{
	for (;;) {
		size_t flen = 0;
		uint16_t crc;
		uint8_t b;

		if (p->len == 0)
			return LM_SICK_EV_NONE;
		b = p->buf[0];
		if (b != LM_SICK_STX) {
			int fresh = p->suspect == 0 && p->synced;

			consume(p, 1);
			if (fresh && b == LM_SICK_ACK) {
				p->st.acks++;
				return LM_SICK_EV_ACK;
			}
			if (fresh && b == LM_SICK_NAK) {
				p->st.naks++;
				return LM_SICK_EV_NAK;
			}
			p->st.dropped_bytes++;
			continue;
		}
		if (check_header(p, &flen) < 0) {
			reject_start(p);
			continue;
		}
		if (flen == 0 || p->len < flen)
			return LM_SICK_EV_NONE;
		crc = (uint16_t)(p->buf[flen - 2] | (p->buf[flen - 1] << 8));
		if (crc != lm_sick_crc16(p->buf, flen - 2)) {
			int fresh = p->suspect == 0;

			reject_start(p);
			if (fresh)
				p->st.bad_frames++;
			/* The rest of this frame's span is suspect data. */
			if (p->suspect < flen - 1)
				p->suspect = flen - 1;
			if (fresh)
				return LM_SICK_EV_BAD_FRAME;
			continue;
		}
		out->addr = p->buf[1];
		out->cmd = p->buf[4];
		out->ndata = flen - 7;
		memcpy(out->data, p->buf + 5, out->ndata);
		/* A good telegram ends any suspicion about what it covered. */
		consume(p, flen);
		p->suspect = 0;
		p->synced = 1;
		p->st.telegrams++;
		return LM_SICK_EV_TELEGRAM;
	}
}

int lm_sick_parser_expire(lm_sick_parser *p)
{
	if (p->len == 0 || p->buf[0] != LM_SICK_STX)
		return 0;
	reject_start(p);
	return 1;
}

void lm_sick_parser_reset(lm_sick_parser *p)
{
	p->st.dropped_bytes += p->len;
	p->len = 0;
	p->suspect = 0;
	p->synced = 0;
}

size_t lm_sick_parser_pending(const lm_sick_parser *p)
{
	return p->len;
}

lm_sick_parser_stats lm_sick_parser_stats_get(const lm_sick_parser *p)
{
	return p->st;
}
