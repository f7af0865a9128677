/* The LMS emulator: a pty, a thread, line pacing, scans and faults. */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lm-sick-emu-proto.h"
#include "lm-sick-emu.h"
#include "lm-sick-serial.h"

#define MIRROR_HZ 75.0
#define QUEUE_CAP 8

typedef struct frame {
	uint8_t bytes[LM_SICK_MAX_TELEGRAM + 1];
	size_t len, pos;
	long switch_baud;
	int reset;
	uint64_t scan_number; /* 0: not a scan */
	double t_ready;       /* when the scanner had it ready to send */
	int started, damaged;
} frame;

enum { REQ_NONE, REQ_DISAPPEAR, REQ_REAPPEAR };

struct lm_sick_emu {
	pthread_t thread;
	pthread_mutex_t mu;
	pthread_cond_t cv;
	int wake[2];
	/* Shared with the callers, under mu. */
	int quit, req, req_rc;
	lm_pose pose;
	lm_sick_emu_faults faults;
	int faults_changed;
	double stall_until;
	lm_sick_emu_stats st;
	char path[256];
	/* Owned by the thread (and by start/free around it). */
	lm_sick_emu_options opt;
	char *link;
	int master, keep, present;
	lm__sick_lms lms;
	lm_sick_parser *parser;
	frame q[QUEUE_CAP];
	size_t qhead, qlen;
	double line_t, t0, boot_at;
	double next_tick, next_k; /* the scheduled scan (0: none) */
	double t_write;           /* wall time of the last write() */
	lm_sick_emu_faults active;
	uint64_t rng, scan_number;
	uint16_t values[LM_SICK_MAX_VALUES];
};

/* xorshift64*: the fault generator. */
static uint64_t next_rand(uint64_t *s)
{
	*s ^= *s >> 12;
	*s ^= *s << 25;
	*s ^= *s >> 27;
	return *s * 2685821657736338717ULL;
}

/* splitmix64 of the seed, so that small seeds start well mixed. */
static uint64_t seed_rand(uint64_t seed)
{
	uint64_t z = seed + 0x9E3779B97F4A7C15ULL;

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	z ^= z >> 31;
	return z ? z : 1;
}

static double rand01(uint64_t *s)
{
	return (double)(next_rand(s) >> 11) * 0x1.0p-53;
}

static void wake_thread(lm_sick_emu *e)
{
	char c = 1;

	if (write(e->wake[1], &c, 1) < 0) {
		/* The pipe is full: the thread is already due to wake. */
	}
}

/* ------------------------------------------------------------ the pty */

/* Whether path may be (re)placed by the link to a slave: nothing there,
 * a dangling link, or a link to a pseudo-terminal (one this emulator,
 * or an earlier one, made). Anything else is someone's file. */
static int link_replaceable(const char *path)
{
	char to[256];
	struct stat st;
	ssize_t n;

	if (lstat(path, &st) != 0)
		return errno == ENOENT;
	if (!S_ISLNK(st.st_mode))
		return 0;
	if (stat(path, &st) != 0)
		return 1;
	n = readlink(path, to, sizeof(to) - 1);
	if (n < 0)
		return 0;
	to[n] = '\0';
	return strncmp(to, "/dev/pts/", 9) == 0 && S_ISCHR(st.st_mode);
}

static void close_pty(lm_sick_emu *e)
{
	struct stat st;

	if (e->master >= 0)
		close(e->master);
	if (e->keep >= 0)
		close(e->keep);
	e->master = e->keep = -1;
	if (e->link && lstat(e->link, &st) == 0 && S_ISLNK(st.st_mode))
		unlink(e->link);
	e->present = 0;
}

static int open_pty(lm_sick_emu *e)
{
	struct termios t;
	char slave[128];
	int m, k, e_;

	m = posix_openpt(O_RDWR | O_NOCTTY | O_CLOEXEC);
	if (m < 0)
		return lm_error_set(LM_EIO, "posix_openpt: %s", strerror(errno));
	if (grantpt(m) < 0 || unlockpt(m) < 0 || ptsname_r(m, slave, sizeof(slave)) != 0) {
		e_ = errno;
		close(m);
		return lm_error_set(LM_EIO, "pty set-up: %s", strerror(e_));
	}
	/* Hold the slave open so the master never sees a hang-up between
	 * hosts, and start it raw: nothing may echo before a host sets it. */
	k = open(slave, O_RDWR | O_NOCTTY | O_CLOEXEC | O_NONBLOCK);
	if (k < 0 || tcgetattr(k, &t) < 0) {
		e_ = errno;
		if (k >= 0)
			close(k);
		close(m);
		return lm_error_set(LM_EIO, "%s: %s", slave, strerror(e_));
	}
	cfmakeraw(&t);
	t.c_cflag |= CLOCAL | CREAD;
	cfsetispeed(&t, B9600);
	cfsetospeed(&t, B9600);
	if (tcsetattr(k, TCSANOW, &t) < 0 ||
	    fcntl(m, F_SETFL, fcntl(m, F_GETFL) | O_NONBLOCK) < 0) {
		e_ = errno;
		close(k);
		close(m);
		return lm_error_set(LM_EIO, "%s: %s", slave, strerror(e_));
	}
	if (e->link) {
		char tmp[4096];

		if (!link_replaceable(e->link)) {
			close(k);
			close(m);
			return lm_error_set(LM_EIO, "%s: already exists and is not a link to "
					    "a pseudo-terminal: not replaced", e->link);
		}
		/* A name of our own: never someone's "LINK.tmp". */
		snprintf(tmp, sizeof(tmp), "%s.tmp-%ld", e->link, (long)getpid());
		e_ = 0;
		if (symlink(slave, tmp) < 0) {
			e_ = errno;
		} else if (rename(tmp, e->link) < 0) {
			e_ = errno;
			unlink(tmp);
		}
		if (e_) {
			close(k);
			close(m);
			return lm_error_set(LM_EIO, "%s: %s", e->link, strerror(e_));
		}
	}
	e->master = m;
	e->keep = k;
	e->present = 1;
	snprintf(e->path, sizeof(e->path), "%s", e->link ? e->link : slave);
	return 0;
}

/* ------------------------------------------------------------ output */

static frame *push_frame(lm_sick_emu *e)
{
	frame *f;

	if (e->qlen == QUEUE_CAP)
		return NULL; /* a host flooding requests loses replies */
	f = &e->q[(e->qhead + e->qlen++) % QUEUE_CAP];
	f->len = f->pos = 0;
	f->switch_baud = 0;
	f->reset = 0;
	f->scan_number = 0;
	f->t_ready = lm__sick_mono();
	f->started = f->damaged = 0;
	return f;
}

static void queue_reply(lm_sick_emu *e, const lm__sick_reply *r)
{
	frame *f;

	if (r->len == 0 || !(f = push_frame(e)))
		return;
	memcpy(f->bytes, r->bytes, r->len);
	f->len = r->len;
	f->switch_baud = r->switch_baud;
	f->reset = r->reset;
}

/* Take one scan from the source and queue its telegram (part @p part). */
static void queue_scan(lm_sick_emu *e, int partial, int part, double t_ready)
{
	lm_sick_format fmt = lm__sick_lms_format(&e->lms);
	size_t n = lm_sick_variant_values(fmt.fov_deg, fmt.res_cdeg);
	double first = fmt.fov_deg == 180 ? 0.0 : 40.0;
	lm_sick_emu_source_fn src = e->opt.source ? e->opt.source : lm_sick_emu_room_source;
	lm_pose pose = e->pose;
	lm_scan *s = NULL;
	frame *f;
	size_t i;
	int rc;

	if (!n || !lm_sick_distance_mask(fmt.meas_mode) ||
	    lm_scan_new(&s, n, LM_DEG2RAD(first - 90.0),
			LM_DEG2RAD(fmt.res_cdeg / 100.0), lm_sick_max_range(&fmt)) < 0)
		return;
	pthread_mutex_unlock(&e->mu);
	rc = src(e->opt.source_payload, &pose, s);
	pthread_mutex_lock(&e->mu);
	if (rc < 0)
		for (i = 0; i < n; i++)
			lm_scan_invalidate(s, i, LM_RAY_NO_ECHO);
	lm_sick_scan_to_values(e->values, s, &fmt);
	lm_scan_free(s);
	if (!(f = push_frame(e)))
		return;
	if (lm__sick_lms_scan_telegram(&e->lms, e->values, partial, part, f->bytes,
				       sizeof(f->bytes), &f->len) < 0) {
		e->qlen--;
		return;
	}
	f->scan_number = ++e->scan_number;
	f->t_ready = t_ready;
}

static int streaming(const lm_sick_emu *e)
{
	return e->lms.mode == LM__SICK_MODE_STREAM || e->lms.mode == LM__SICK_MODE_PARTIAL;
}

/* When the line is idle, schedule the scan of the next mirror tick and
 * start it when it is due; returns the time to wake for it, or 0. */
static double schedule_scan(lm_sick_emu *e, double now)
{
	lm_sick_format fmt = lm__sick_lms_format(&e->lms);
	int parts = lm_sick_interlace_parts(&fmt);
	int partial = e->lms.mode == LM__SICK_MODE_PARTIAL;
	double rev = 1.0 / MIRROR_HZ, t_free = now, k;

	if (e->next_tick == 0.0) {
		if (e->line_t > t_free)
			t_free = e->line_t;
		if (e->stall_until > t_free)
			t_free = e->stall_until;
		/* A complete scan ends every `parts` revolutions; a partial
		 * one every revolution. */
		k = ceil((t_free - e->t0) / rev - 1e-9);
		if (!partial)
			k = ceil(k / parts) * parts;
		e->next_k = k;
		e->next_tick = e->t0 + k * rev;
	}
	if (now < e->next_tick)
		return e->next_tick;
	k = e->next_k;
	queue_scan(e, partial, partial ? (int)fmod(k, parts) : 0, e->next_tick);
	e->next_tick = 0.0;
	return 0;
}

static void finish_frame(lm_sick_emu *e, frame *f)
{
	if (f->scan_number) {
		lm_sick_emu_sent_fn cb = e->opt.sent;

		e->st.scans++;
		e->st.damaged_scans += f->damaged != 0;
		if (cb) {
			uint64_t k = f->scan_number;
			double t = e->t_write;

			pthread_mutex_unlock(&e->mu);
			cb(e->opt.sent_payload, k, t);
			pthread_mutex_lock(&e->mu);
		}
	}
	if (f->switch_baud)
		e->lms.baud = f->switch_baud;
	if (f->reset) {
		uint8_t cfg[LM__SICK_CONFIG_LEN];

		/* The configuration lives in EEPROM; mode, variant and rate do not. */
		memcpy(cfg, e->lms.config, sizeof(cfg));
		lm__sick_lms_power_on(&e->lms, e->lms.power_on_baud, LM_SICK_UNIT_CM);
		memcpy(e->lms.config, cfg, sizeof(cfg));
		e->boot_at = lm__sick_mono() + e->opt.boot_s;
	}
}

/* Send what the line has carried by now; returns the time to come back. */
static double send_bytes(lm_sick_emu *e, double now, long host_baud)
{
	frame *f = &e->q[e->qhead];
	double bt = 10.0 / (double)e->lms.baud;
	uint8_t out[LM_SICK_MAX_TELEGRAM + 1];
	size_t k, i, m = 0, due, chunk;

	if (e->stall_until > now)
		return e->stall_until;
	if (!f->started) {
		f->started = 1;
		if (e->faults_changed) {
			e->active = e->faults;
			e->rng = seed_rand(e->active.seed);
			e->faults_changed = 0;
		}
		/* The line was idle: it starts when the frame was ready, even
		 * if this thread woke late, so a late start is caught up. */
		if (e->line_t < f->t_ready)
			e->line_t = f->t_ready;
	}
	due = (size_t)((now - e->line_t) / bt + 1e-9);
	k = f->len - f->pos < due ? f->len - f->pos : due;
	/* Come back for at least a millisecond's worth of bytes. */
	chunk = (size_t)ceil(0.001 / bt);
	if (chunk > f->len - f->pos)
		chunk = f->len - f->pos;
	if (k < chunk && k < f->len - f->pos && due < chunk)
		return e->line_t + (double)chunk * bt;
	for (i = 0; i < k; i++) {
		uint8_t b = f->bytes[f->pos + i];

		if (host_baud != e->lms.baud) {
			/* At another rate the host's UART reads garbage. */
			out[m++] = (uint8_t)next_rand(&e->rng);
			continue;
		}
		if (e->active.drop > 0.0 && rand01(&e->rng) < e->active.drop) {
			f->damaged = 1;
			continue;
		}
		if (e->active.corrupt > 0.0 && rand01(&e->rng) < e->active.corrupt) {
			b ^= (uint8_t)(1 + next_rand(&e->rng) % 255);
			f->damaged = 1;
		}
		out[m++] = b;
	}
	if (m > 0) {
		ssize_t w = write(e->master, out, m);

		e->t_write = lm__sick_wall();
		if (w < 0)
			w = 0;
		e->st.bytes_out += (uint64_t)w;
		/* A serial line does not wait: what the pty cannot take is lost. */
		e->st.bytes_lost += m - (size_t)w;
	}
	e->line_t += (double)k * bt;
	f->pos += k;
	if (f->pos == f->len) {
		e->qhead = (e->qhead + 1) % QUEUE_CAP;
		e->qlen--;
		finish_frame(e, f);
		return 0;
	}
	return e->line_t + (double)chunk * bt;
}

/* ------------------------------------------------------------ input */

static void handle_input(lm_sick_emu *e, const uint8_t *buf, size_t n)
{
	static _Thread_local lm_sick_telegram t;
	static _Thread_local lm__sick_reply r;
	size_t off = 0;

	while (off < n) {
		lm_sick_event ev;

		off += lm_sick_parser_feed(e->parser, buf + off, n - off);
		while ((ev = lm_sick_parser_next(e->parser, &t)) != LM_SICK_EV_NONE) {
			if (ev == LM_SICK_EV_TELEGRAM) {
				e->st.requests++;
				e->lms.nak_cmd = e->faults.nak_cmd;
				lm__sick_lms_handle(&e->lms, &t, &r);
			} else if (ev == LM_SICK_EV_BAD_FRAME) {
				lm__sick_lms_handle(&e->lms, NULL, &r);
			} else {
				continue;
			}
			if (r.len == 1 && r.bytes[0] == LM_SICK_NAK)
				e->st.naks++;
			queue_reply(e, &r);
			if (r.send_scan)
				queue_scan(e, 0, 0, lm__sick_mono());
		}
	}
}

static void power_on(lm_sick_emu *e, long baud)
{
	lm__sick_lms_power_on(&e->lms, baud, e->opt.unit);
	e->qlen = 0;
	lm_sick_parser_reset(e->parser);
	e->line_t = 0.0;
	e->boot_at = lm__sick_mono();
}

/* ------------------------------------------------------------ thread */

static void do_request(lm_sick_emu *e)
{
	if (e->req == REQ_DISAPPEAR) {
		close_pty(e);
		e->qlen = 0;
		e->req_rc = 0;
	} else if (e->req == REQ_REAPPEAR) {
		e->req_rc = e->present ? 0 : open_pty(e);
		if (e->req_rc == 0)
			power_on(e, e->lms.power_on_baud);
	}
	e->req = REQ_NONE;
	pthread_cond_broadcast(&e->cv);
}

static void *run(void *arg)
{
	lm_sick_emu *e = arg;
	uint8_t buf[512];

	pthread_mutex_lock(&e->mu);
	while (!e->quit) {
		struct pollfd pf[2];
		struct timespec ts;
		double now, wake_at = 0.0, w;
		long host_baud = 0;
		nfds_t nf = 1;

		if (e->req != REQ_NONE)
			do_request(e);
		pf[0].fd = e->wake[0];
		pf[0].events = POLLIN;
		now = lm__sick_mono();
		if (e->present) {
			host_baud = lm__sick_serial_baud_of(e->master);
			e->st.host_baud = host_baud;
			if (e->boot_at > 0.0 && now >= e->boot_at && e->qlen < QUEUE_CAP) {
				static _Thread_local lm__sick_reply r;

				lm__sick_lms_power_on_telegram(&e->lms, &r);
				queue_reply(e, &r);
				e->boot_at = 0.0;
			} else if (e->boot_at > 0.0) {
				wake_at = e->boot_at;
			}
			if (e->qlen == 0 && streaming(e))
				wake_at = schedule_scan(e, now);
			else if (!streaming(e))
				e->next_tick = 0.0;
			if (e->qlen > 0) {
				w = send_bytes(e, now, host_baud);
				if (w > 0.0 && (wake_at == 0.0 || w < wake_at))
					wake_at = w;
				if (w == 0.0)
					wake_at = now; /* next frame at once */
			}
			pf[1].fd = e->master;
			pf[1].events = POLLIN;
			nf = 2;
		}
		w = wake_at > 0.0 ? wake_at - lm__sick_mono() : 0.05;
		if (w > 0.05)
			w = 0.05;
		if (w < 0.0)
			w = 0.0;
		ts.tv_sec = (time_t)w;
		ts.tv_nsec = (long)((w - (double)ts.tv_sec) * 1e9);
		pthread_mutex_unlock(&e->mu);
		if (ppoll(pf, nf, &ts, NULL) < 0)
			pf[0].revents = pf[1].revents = 0;
		pthread_mutex_lock(&e->mu);
		if (pf[0].revents & POLLIN) {
			char junk[64];

			if (read(e->wake[0], junk, sizeof(junk)) < 0) {
				/* nothing to drain */
			}
		}
		if (nf == 2 && e->present && (pf[1].revents & POLLIN)) {
			ssize_t n = read(e->master, buf, sizeof(buf));

			if (n > 0) {
				if (lm__sick_serial_baud_of(e->master) != e->lms.baud)
					e->st.garbled_in += (uint64_t)n;
				else
					handle_input(e, buf, (size_t)n);
			}
		}
	}
	pthread_mutex_unlock(&e->mu);
	return NULL;
}

/* ------------------------------------------------------------ API */

int lm_sick_emu_start(lm_sick_emu **out, const lm_sick_emu_options *o)
{
	lm_sick_emu_options def = LM_SICK_EMU_OPTIONS_INIT;
	lm_sick_emu_faults nof = LM_SICK_EMU_FAULTS_INIT;
	lm_sick_emu *e;
	int rc;

	if (!o)
		o = &def;
	if (!out || lm__sick_baud_mode(o->power_on_baud) < 0 ||
	    (o->unit != LM_SICK_UNIT_CM && o->unit != LM_SICK_UNIT_MM) ||
	    !(o->boot_s >= 0.0))
		return lm_error_set(LM_EINVAL,
				    "emulator: power-on rate %ld is not 9600, 19200, 38400 or 500000",
				    o ? o->power_on_baud : 0);
	e = calloc(1, sizeof(*e));
	if (!e)
		return lm_error_set(LM_ENOMEM, "out of memory");
	e->opt = *o;
	e->master = e->keep = e->wake[0] = e->wake[1] = -1;
	e->pose = o->pose;
	e->faults = e->active = nof;
	e->rng = 1;
	e->lms.nak_cmd = -1;
	if (o->link_path && !(e->link = strdup(o->link_path))) {
		free(e);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	e->opt.link_path = e->link;
	if ((rc = lm_sick_parser_new(&e->parser, LM_SICK_ADDR_HOST)) < 0)
		goto fail;
	if (pipe2(e->wake, O_CLOEXEC | O_NONBLOCK) < 0) {
		rc = lm_error_set(LM_EIO, "pipe: %s", strerror(errno));
		goto fail;
	}
	if ((rc = open_pty(e)) < 0)
		goto fail;
	power_on(e, o->power_on_baud);
	if (o->streaming)
		e->lms.mode = LM__SICK_MODE_STREAM;
	e->t0 = lm__sick_mono();
	pthread_mutex_init(&e->mu, NULL);
	pthread_cond_init(&e->cv, NULL);
	if (pthread_create(&e->thread, NULL, run, e) != 0) {
		pthread_mutex_destroy(&e->mu);
		pthread_cond_destroy(&e->cv);
		rc = lm_error_set(LM_EIO, "emulator thread: %s", strerror(errno));
		goto fail;
	}
	*out = e;
	return 0;
fail:
	close_pty(e);
	if (e->wake[0] >= 0) {
		close(e->wake[0]);
		close(e->wake[1]);
	}
	lm_sick_parser_free(e->parser);
	free(e->link);
	free(e);
	return rc;
}

void lm_sick_emu_free(lm_sick_emu *e)
{
	if (!e)
		return;
	pthread_mutex_lock(&e->mu);
	e->quit = 1;
	pthread_mutex_unlock(&e->mu);
	wake_thread(e);
	pthread_join(e->thread, NULL);
	close_pty(e);
	close(e->wake[0]);
	close(e->wake[1]);
	pthread_mutex_destroy(&e->mu);
	pthread_cond_destroy(&e->cv);
	lm_sick_parser_free(e->parser);
	free(e->link);
	free(e);
}

const char *lm_sick_emu_path(const lm_sick_emu *e)
{
	return e->path;
}

void lm_sick_emu_set_pose(lm_sick_emu *e, const lm_pose *pose)
{
	pthread_mutex_lock(&e->mu);
	e->pose = *pose;
	pthread_mutex_unlock(&e->mu);
}

void lm_sick_emu_set_faults(lm_sick_emu *e, const lm_sick_emu_faults *f)
{
	pthread_mutex_lock(&e->mu);
	e->faults = *f;
	e->faults_changed = 1;
	pthread_mutex_unlock(&e->mu);
	wake_thread(e);
}

void lm_sick_emu_stall(lm_sick_emu *e, double seconds)
{
	pthread_mutex_lock(&e->mu);
	e->stall_until = lm__sick_mono() + seconds;
	pthread_mutex_unlock(&e->mu);
	wake_thread(e);
}

static int request(lm_sick_emu *e, int req)
{
	int rc;

	pthread_mutex_lock(&e->mu);
	e->req = req;
	wake_thread(e);
	while (e->req != REQ_NONE)
		pthread_cond_wait(&e->cv, &e->mu);
	rc = e->req_rc;
	pthread_mutex_unlock(&e->mu);
	return rc;
}

void lm_sick_emu_disappear(lm_sick_emu *e)
{
	request(e, REQ_DISAPPEAR);
}

int lm_sick_emu_reappear(lm_sick_emu *e)
{
	return request(e, REQ_REAPPEAR);
}

lm_sick_emu_stats lm_sick_emu_stats_get(lm_sick_emu *e)
{
	lm_sick_emu_stats s;

	pthread_mutex_lock(&e->mu);
	s = e->st;
	s.baud = e->lms.baud;
	s.mode = e->lms.mode;
	s.fov_deg = e->lms.fov_deg;
	s.res_cdeg = e->lms.res_cdeg;
	s.unit = e->lms.config[6];
	s.present = e->present;
	pthread_mutex_unlock(&e->mu);
	return s;
}
