/* The LMS 2xx driver: requests and replies, initialisation, streaming. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <poll.h>
#include <stdlib.h>
#include <string.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lm-sick-emu-proto.h"
#include "lm-sick-serial.h"
#include "lm-sick.h"

#define QUEUE_CAP 16
#define MODE_SWITCH_MS 3000   /* a mode change may take 3 s */
#define CONFIG_WRITE_MS 15000 /* an EEPROM write may take 7-15 s */
#define PROBE_MS 250          /* a probe's answer time, beyond one telegram's */
#define NAK_PAUSE_MS 30       /* wait at least 30 ms after a NAK */
#define STALE_MS 50           /* an LMS leaves at most 14 ms between bytes */

struct lm_sick {
	char *path;
	lm_sick_options opt;
	int fd;
	struct termios saved;
	lm_sick_parser *parser;
	lm_sick_info info;
	lm_sick_stats st;
	uint8_t rx[4096];
	size_t rx_len, rx_off;
	double rx_time;
	int streaming;
	lm_scan *q[QUEUE_CAP];
	size_t qhead, qlen;
	lm_sick_interlace il;
	/* Telegram-index bookkeeping. */
	int have_index;
	uint8_t last_index;
	double last_index_t, interval;
	uint64_t index_drops;
	uint8_t config[LM__SICK_CONFIG_LEN];
	lm_sick_telegram t;
	lm_sick_b0 b0;
};

static void sleep_ms(int ms)
{
	struct timespec ts = { ms / 1000, (long)(ms % 1000) * 1000000L };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

static int unplugged(lm_sick *s)
{
	if (s->fd >= 0)
		lm__sick_serial_close(s->fd, NULL);
	s->fd = -1;
	s->streaming = 0;
	return lm_error_set(LM_ENODEV, "%s: device unplugged (the descriptor went away)",
			    s->path);
}

/* Wait up to timeout_ms for bytes and read what is there into rx. */
static int read_some(lm_sick *s, int timeout_ms)
{
	struct pollfd p;
	ssize_t n;

	if (s->fd < 0)
		return unplugged(s);
	p.fd = s->fd;
	p.events = POLLIN;
	p.revents = 0;
	if (poll(&p, 1, timeout_ms) < 0)
		return errno == EINTR ? 0 : lm_error_set(LM_EIO, "%s: poll: %s", s->path,
							  strerror(errno));
	if (p.revents & POLLNVAL)
		return unplugged(s);
	if (!(p.revents & (POLLIN | POLLHUP | POLLERR)))
		return 0;
	n = read(s->fd, s->rx, sizeof(s->rx));
	if (n > 0) {
		s->rx_time = lm__sick_wall();
		s->rx_len = (size_t)n;
		s->rx_off = 0;
		s->st.bytes += (uint64_t)n;
		return 1;
	}
	if (n < 0 && (errno == EAGAIN || errno == EINTR))
		return 0;
	/* End of file on a tty, EIO: the device hung up. */
	return unplugged(s);
}

/* read_some(), and after 50 ms of silence give up on a frame still
 * open: the telegrams it swallowed come out (lm_sick_parser_expire()). */
static int wait_bytes(lm_sick *s, int timeout_ms)
{
	int rc = read_some(s, timeout_ms < STALE_MS ? timeout_ms : STALE_MS);

	if (rc == 0 && timeout_ms >= STALE_MS)
		lm_sick_parser_expire(s->parser);
	return rc;
}

/* The next parser event from the bytes already read. */
static lm_sick_event next_event(lm_sick *s)
{
	for (;;) {
		lm_sick_event ev = lm_sick_parser_next(s->parser, &s->t);

		if (ev != LM_SICK_EV_NONE) {
			if (ev == LM_SICK_EV_TELEGRAM)
				s->st.telegrams++;
			return ev;
		}
		if (s->rx_off == s->rx_len)
			return LM_SICK_EV_NONE;
		s->rx_off += lm_sick_parser_feed(s->parser, s->rx + s->rx_off,
						 s->rx_len - s->rx_off);
	}
}

static void drop_input(lm_sick *s)
{
	if (s->fd >= 0)
		tcflush(s->fd, TCIFLUSH);
	s->rx_len = s->rx_off = 0;
	lm_sick_parser_reset(s->parser);
}

/* ------------------------------------------------------------ scans */

static void enqueue(lm_sick *s, lm_scan *scan)
{
	if (s->qlen == QUEUE_CAP) {
		lm_scan_free(s->q[s->qhead]);
		s->qhead = (s->qhead + 1) % QUEUE_CAP;
		s->qlen--;
		s->st.overruns++;
	}
	s->q[(s->qhead + s->qlen++) % QUEUE_CAP] = scan;
	s->st.scans++;
}

/* When the telegram just parsed ended: the read's time less the line
 * time of the bytes that came after it in the same read. When the host
 * reads late, several telegrams come in one read; each keeps its own
 * time rather than all taking the read's. */
static double telegram_end_time(const lm_sick *s)
{
	size_t tail = lm_sick_parser_pending(s->parser) + (s->rx_len - s->rx_off);

	if (s->info.baud <= 0)
		return s->rx_time;
	return s->rx_time - (double)tail * 10.0 / (double)s->info.baud;
}

/* Count the telegrams missing before this index. The index wraps at 256,
 * so a long silence is measured in telegram intervals as well. */
static void count_index(lm_sick *s, uint8_t idx, double t)
{
	if (s->have_index) {
		unsigned gap = (uint8_t)(idx - s->last_index - 1);
		double dt = t - s->last_index_t;

		if (gap == 0 && dt > 0.0 && (s->interval == 0.0 || dt < s->interval * 4.0))
			s->interval = s->interval == 0.0 ? dt : 0.9 * s->interval + 0.1 * dt;
		if (s->interval > 0.0) {
			double missed = dt / s->interval - 1.0;
			double wraps = floor((missed - gap) / 256.0 + 0.5);

			if (wraps > 0.0)
				gap += 256u * (unsigned)wraps;
		}
		s->index_drops += gap;
	}
	s->have_index = 1;
	s->last_index = idx;
	s->last_index_t = t;
}

static void take_scan(lm_sick *s)
{
	const lm_sick_format *f = &s->info.format;
	lm_sick_b0 *b = &s->b0;
	lm_scan *scan = NULL;
	double t = telegram_end_time(s);
	int rc;

	if (lm_sick_b0_parse(b, &s->t) < 0 || b->unit != f->unit) {
		s->st.rejected++;
		return;
	}
	if (b->has_indices)
		count_index(s, b->telegram_index, t);
	if (s->opt.interlaced) {
		uint64_t before = s->il.incomplete;

		rc = lm_sick_interlace_add(&s->il, b, f);
		s->st.incomplete += s->il.incomplete - before;
		if (rc == 1)
			rc = lm_sick_values_to_scan(&scan, s->il.values,
						    lm_sick_variant_values(f->fov_deg, f->res_cdeg),
						    f, t);
	} else if (b->partial) {
		rc = LM_EMISMATCH;
	} else {
		rc = lm_sick_values_to_scan(&scan, b->values, b->n, f, t);
	}
	if (rc < 0)
		s->st.rejected++;
	else if (scan)
		enqueue(s, scan);
}

/* ------------------------------------------------------------ requests */

/*
 * Send request @p cmd and wait for the reply @p want (any telegram when
 * @p want is 0): up to @p tries sends, each waiting @p timeout_ms; a NAK
 * is answered by sending again after 30 ms.
 */
static int transact(lm_sick *s, uint8_t cmd, const uint8_t *data, size_t n,
		    uint8_t want, int timeout_ms, int tries)
{
	uint8_t buf[64];
	size_t len;
	int try, rc, last_nak = 0;

	if ((rc = lm_sick_encode(buf, sizeof(buf), &len, LM_SICK_ADDR_HOST, cmd,
				 data, n)) < 0)
		return rc;
	for (try = 0; try < tries; try++) {
		double deadline;

		if (s->fd < 0)
			return unplugged(s);
		rc = lm__sick_serial_write(s->fd, buf, len, s->info.baud, 1000);
		if (rc == LM_ENODEV)
			return unplugged(s);
		if (rc < 0)
			return lm_error_set(rc, "%s: %s", s->path, lm_error_detail());
		deadline = lm__sick_mono() + timeout_ms / 1000.0;
		last_nak = 0;
		for (;;) {
			lm_sick_event ev = next_event(s);
			int left;

			if (ev == LM_SICK_EV_TELEGRAM) {
				if (want == 0 || s->t.cmd == want)
					return 0;
				if (s->t.cmd == 0x92)
					return lm_error_set(LM_EPROTO,
							    "%s: NAK for command 0x%02X (the scanner calls it incorrect)",
							    s->path, cmd);
				if (s->t.cmd == 0xB0 && s->streaming)
					take_scan(s);
				continue;
			}
			if (ev == LM_SICK_EV_NAK) {
				last_nak = 1;
				sleep_ms(NAK_PAUSE_MS);
				break;
			}
			if (ev != LM_SICK_EV_NONE)
				continue;
			left = (int)ceil((deadline - lm__sick_mono()) * 1000.0);
			if (left <= 0)
				break;
			if ((rc = wait_bytes(s, left)) < 0)
				return rc;
		}
	}
	if (last_nak)
		return lm_error_set(LM_EPROTO, "%s: NAK for command 0x%02X", s->path, cmd);
	return lm_error_set(LM_ETIMEOUT, "%s: no reply to command 0x%02X at %ld baud",
			    s->path, cmd, s->info.baud);
}

static int set_mode(lm_sick *s, uint8_t mode)
{
	int rc = transact(s, 0x20, &mode, 1, 0xA0, MODE_SWITCH_MS, 3);

	if (rc < 0)
		return rc;
	if (s->t.ndata < 2 || s->t.data[0] != 0)
		return lm_error_set(LM_EPROTO, "%s: the scanner refused mode 0x%02X (result %u)",
				    s->path, mode, s->t.ndata ? s->t.data[0] : 0u);
	return 0;
}

static int set_host_baud(lm_sick *s, long baud)
{
	int rc = lm__sick_serial_set_baud(s->fd, baud);

	if (rc < 0)
		return lm_error_set(rc, "%s: %s", s->path, lm_error_detail());
	s->info.baud = baud;
	drop_input(s);
	return 0;
}

/* Try each rate until something valid comes back. */
static int find_baud(lm_sick *s)
{
	long rates[5] = { s->opt.baud, 9600, 38400, 19200, 500000 };
	uint8_t stop = LM__SICK_MODE_MONITOR;
	int i, j, rc;

	for (i = 0; i < 5; i++) {
		for (j = 0; j < i; j++)
			if (rates[j] == rates[i])
				break;
		if (j < i)
			continue;
		if ((rc = set_host_baud(s, rates[i])) < 0)
			return rc;
		/* "Stop output" is harmless at any state, and any good telegram
		 * (a streaming scanner's scans too) proves the rate. Allow for
		 * two whole scan telegrams (11 bits a byte): the probe may land
		 * just after one began, and the answer or the next whole scan
		 * follows it; one telegram's allowance left a loaded host
		 * a few hundred milliseconds at 19200 baud. */
		rc = transact(s, 0x20, &stop, 1, 0,
			      PROBE_MS + (int)(2.2e4 * LM_SICK_MAX_TELEGRAM / rates[i]), 1);
		if (rc == 0 || rc == LM_EPROTO) {
			s->info.found_baud = rates[i];
			return 0;
		}
		if (rc != LM_ETIMEOUT)
			return rc;
	}
	return lm_error_set(LM_ETIMEOUT,
			    "%s: no reply at any baud rate (9600, 19200, 38400, 500000)",
			    s->path);
}

static int read_status(lm_sick *s)
{
	const uint8_t *d = s->t.data;
	int rc = transact(s, 0x31, NULL, 0, 0xB1, s->opt.timeout_ms, 3);

	if (rc < 0)
		return rc;
	if (s->t.ndata < 131)
		return lm_error_set(LM_EPROTO, "%s: status reply of %zu bytes", s->path,
				    s->t.ndata);
	/* Offsets in the reply count from the reply code at 0. */
	s->info.status_mode = d[8 - 1];
	s->info.status_unit = d[122 - 1];
	switch (d[116 - 1] | (d[117 - 1] << 8)) {
	case 0x8001: s->info.status_baud = 500000; break;
	case 0x8019: s->info.status_baud = 38400; break;
	case 0x8033: s->info.status_baud = 19200; break;
	case 0x8067: s->info.status_baud = 9600; break;
	default: s->info.status_baud = 0; break;
	}
	return 0;
}

static int switch_baud(lm_sick *s, long baud)
{
	uint8_t mode = (uint8_t)lm__sick_baud_mode(baud);
	int rc;

	if ((rc = set_mode(s, mode)) < 0)
		return rc;
	tcdrain(s->fd);
	sleep_ms(s->opt.settle_ms);
	return set_host_baud(s, baud);
}

static int set_variant(lm_sick *s)
{
	uint8_t d[4] = { (uint8_t)s->opt.fov_deg, 0, (uint8_t)s->opt.res_cdeg, 0 };
	int rc = transact(s, 0x3B, d, 4, 0xBB, s->opt.timeout_ms, 3);

	if (rc < 0)
		return rc;
	if (s->t.ndata < 6 || s->t.data[0] != 1 || s->t.data[1] != d[0] ||
	    s->t.data[3] != d[2])
		return lm_error_set(LM_EPROTO, "%s: the scanner refused variant %d°/%.2f°",
				    s->path, s->opt.fov_deg, s->opt.res_cdeg / 100.0);
	return 0;
}

/* Read the configuration and write it only if it differs: every write is
 * an EEPROM cycle. */
static int set_units(lm_sick *s)
{
	static const uint8_t password[9] = { 0x00, 'S', 'I', 'C', 'K', '_', 'L', 'M', 'S' };
	uint8_t unit = s->opt.units == LM_SICK_UNITS_MM_8M ? 1 : 0;
	uint8_t avail = s->opt.realtime_indices ? 0x02 : 0x00;
	size_t len;
	int rc;

	if ((rc = transact(s, 0x74, NULL, 0, 0xF4, s->opt.timeout_ms, 3)) < 0)
		return rc;
	len = s->t.ndata - 1;
	if (len != 32 && len != 34)
		return lm_error_set(LM_EPROTO, "%s: configuration of %zu bytes", s->path, len);
	memcpy(s->config, s->t.data, len);
	if (s->config[5] != 0 || s->config[6] != unit || (s->config[4] & 0x02) != avail) {
		s->config[5] = 0;
		s->config[6] = unit;
		s->config[4] = (uint8_t)((s->config[4] & ~0x02) | avail);
		rc = transact(s, 0x20, password, sizeof(password), 0xA0, MODE_SWITCH_MS, 3);
		if (rc < 0)
			return rc;
		if (s->t.data[0] != 0)
			return lm_error_set(LM_EPROTO, "%s: the scanner refused the setup password",
					    s->path);
		if ((rc = transact(s, 0x77, s->config, len, 0xF7, CONFIG_WRITE_MS, 1)) < 0)
			return rc;
		if (s->t.ndata < 2 || s->t.data[0] != 1)
			return lm_error_set(LM_EPROTO, "%s: the scanner refused the configuration",
					    s->path);
		if ((rc = set_mode(s, LM__SICK_MODE_MONITOR)) < 0)
			return rc;
	}
	s->info.format.fov_deg = s->opt.fov_deg;
	s->info.format.res_cdeg = s->opt.res_cdeg;
	s->info.format.unit = unit ? LM_SICK_UNIT_MM : LM_SICK_UNIT_CM;
	s->info.format.meas_mode = s->config[5];
	return 0;
}

static int initialise(lm_sick *s)
{
	int rc;

	s->streaming = 0;
	if ((rc = find_baud(s)) < 0)
		return rc;
	if ((rc = set_mode(s, LM__SICK_MODE_MONITOR)) < 0)
		return rc;
	/* The status request after a switch proves the new rate. */
	if (s->opt.baud != s->info.found_baud &&
	    ((rc = switch_baud(s, s->opt.baud)) < 0 || (rc = read_status(s)) < 0))
		return rc;
	if ((rc = transact(s, 0x3A, NULL, 0, 0xBA, s->opt.timeout_ms, 3)) < 0)
		return rc;
	{
		size_t n = s->t.ndata ? s->t.ndata - 1 : 0;

		if (n >= sizeof(s->info.type))
			n = sizeof(s->info.type) - 1;
		memcpy(s->info.type, s->t.data, n);
		s->info.type[n] = '\0';
	}
	if ((rc = set_variant(s)) < 0 || (rc = set_units(s)) < 0 ||
	    (rc = read_status(s)) < 0)
		return rc;
	memset(&s->il, 0, sizeof(s->il));
	s->have_index = 0;
	s->interval = 0.0;
	rc = set_mode(s, s->opt.interlaced ? LM__SICK_MODE_PARTIAL : LM__SICK_MODE_STREAM);
	if (rc < 0)
		return rc;
	s->streaming = 1;
	return 0;
}

static int connect_device(lm_sick *s)
{
	int rc = lm__sick_serial_open(&s->fd, s->path, &s->saved);

	if (rc < 0) {
		s->fd = -1;
		return rc;
	}
	drop_input(s);
	if ((rc = initialise(s)) < 0 && s->fd >= 0) {
		lm__sick_serial_close(s->fd, &s->saved);
		s->fd = -1;
	}
	return rc;
}

/* ------------------------------------------------------------ API */

static int check_options(const lm_sick_options *o)
{
	if (lm__sick_baud_mode(o->baud) < 0)
		return lm_error_set(LM_EINVAL, "%ld baud: the LMS runs at 9600, 19200, 38400 or 500000",
				    o->baud);
	if (!lm_sick_variant_values(o->fov_deg, o->res_cdeg))
		return lm_error_set(LM_EINVAL, "no LMS variant %d°/%.2f° (0.25° needs 100°)",
				    o->fov_deg, o->res_cdeg / 100.0);
	if (o->units != LM_SICK_UNITS_CM_80M && o->units != LM_SICK_UNITS_MM_8M)
		return lm_error_set(LM_EINVAL, "unknown units %d", (int)o->units);
	if (o->interlaced && o->res_cdeg != 100 && o->baud != 500000) {
		/* Each revolution (75 Hz) measures one part of an interlaced
		 * scan and is sent at once; the parts of a scan must come from
		 * consecutive revolutions. Below 500000 baud one part's telegram
		 * outlasts several revolutions, so the parts that get through
		 * are far apart in time (or always the same one). */
		size_t part = lm_sick_variant_values(o->fov_deg, 100);
		double ms = (double)(2 * part + 10) * 10.0 / (double)o->baud * 1e3;

		return lm_error_set(LM_EINVAL,
				    "interlaced scans at %.2f° need 500000 baud: at %ld baud "
				    "one revolution's telegram (%zu bytes) takes %.0f ms, "
				    "%.1f revolutions of the mirror (13.3 ms each)",
				    o->res_cdeg / 100.0, o->baud, 2 * part + 10, ms, ms / (1e3 / 75.0));
	}
	if (o->timeout_ms <= 0 || o->settle_ms < 0)
		return lm_error_set(LM_EINVAL, "timeouts must be positive");
	return 0;
}

int lm_sick_open(lm_sick **out, const char *device, const lm_sick_options *o)
{
	lm_sick_options def = LM_SICK_OPTIONS_INIT;
	lm_sick *s;
	int rc;

	if (!o)
		o = &def;
	if (!out || !device)
		return lm_error_set(LM_EINVAL, "no device given");
	if ((rc = check_options(o)) < 0)
		return rc;
	s = calloc(1, sizeof(*s));
	if (!s || !(s->path = strdup(device))) {
		free(s);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	s->opt = *o;
	s->fd = -1;
	if ((rc = lm_sick_parser_new(&s->parser, LM_SICK_ADDR_LMS)) < 0 ||
	    (rc = connect_device(s)) < 0) {
		lm_sick_parser_free(s->parser);
		free(s->path);
		free(s);
		return rc;
	}
	/* The probes' timeouts are not this call's failure. */
	lm_error_clear();
	*out = s;
	return 0;
}

void lm_sick_close(lm_sick *s)
{
	if (!s)
		return;
	if (s->fd >= 0 && s->opt.restore) {
		s->streaming = 0;
		if (set_mode(s, LM__SICK_MODE_MONITOR) == 0 &&
		    s->info.baud != s->info.found_baud &&
		    set_mode(s, (uint8_t)lm__sick_baud_mode(s->info.found_baud)) == 0)
			tcdrain(s->fd);
	}
	if (s->fd >= 0)
		lm__sick_serial_close(s->fd, &s->saved);
	while (s->qlen) {
		lm_scan_free(s->q[s->qhead]);
		s->qhead = (s->qhead + 1) % QUEUE_CAP;
		s->qlen--;
	}
	lm_sick_parser_free(s->parser);
	free(s->path);
	free(s);
}

int lm_sick_fd(const lm_sick *s)
{
	return s->fd;
}

int lm_sick_pump(lm_sick *s)
{
	int rc;

	do {
		lm_sick_event ev;

		while ((ev = next_event(s)) != LM_SICK_EV_NONE)
			if (ev == LM_SICK_EV_TELEGRAM && s->t.cmd == 0xB0 && s->streaming)
				take_scan(s);
		if ((rc = read_some(s, 0)) < 0)
			return rc;
	} while (rc > 0);
	return (int)s->qlen;
}

int lm_sick_pop_scan(lm_scan **out, lm_sick *s)
{
	if (s->qlen == 0)
		return LM_EEMPTY;
	*out = s->q[s->qhead];
	s->qhead = (s->qhead + 1) % QUEUE_CAP;
	s->qlen--;
	return 0;
}

int lm_sick_read_scan(lm_scan **out, lm_sick *s, int timeout_ms)
{
	double deadline = lm__sick_mono() + timeout_ms / 1000.0;
	int rc;

	for (;;) {
		int left = -1;

		if ((rc = lm_sick_pump(s)) < 0)
			return rc;
		if (s->qlen)
			return lm_sick_pop_scan(out, s);
		if (timeout_ms >= 0) {
			left = (int)ceil((deadline - lm__sick_mono()) * 1000.0);
			if (left <= 0)
				return lm_error_set(LM_ETIMEOUT, "%s: no scan for %d ms",
						    s->path, timeout_ms);
		}
		if ((rc = wait_bytes(s, left < 0 ? STALE_MS : left)) < 0)
			return rc;
	}
}

int lm_sick_reconnect(lm_sick *s, int timeout_ms)
{
	double deadline = lm__sick_mono() + timeout_ms / 1000.0;
	int rc;

	if (s->fd >= 0)
		lm__sick_serial_close(s->fd, NULL);
	s->fd = -1;
	for (;;) {
		if ((rc = connect_device(s)) == 0) {
			s->st.reconnects++;
			return 0;
		}
		if (rc == LM_EINVAL || lm__sick_mono() + 0.2 > deadline)
			return rc;
		sleep_ms(200);
	}
}

const lm_sick_info *lm_sick_info_get(const lm_sick *s)
{
	return &s->info;
}

lm_sick_stats lm_sick_stats_get(const lm_sick *s)
{
	lm_sick_parser_stats p = lm_sick_parser_stats_get(s->parser);
	lm_sick_stats st = s->st;

	st.bad_frames = p.bad_frames;
	st.dropped_bytes = p.dropped_bytes;
	st.dropped_telegrams = s->opt.realtime_indices ? s->index_drops : p.bad_frames;
	return st;
}
