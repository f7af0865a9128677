/* The client's connection: non-blocking TCP connect, the bounded output
 * buffer, reading and decoding, timers (keep-alive, server timeout,
 * motion refresh, reconnection) and the blocking helpers built on them. */
#include "config.h"

#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "client-private.h"

/* Bytes read per process() call at most, so that a flood from the server
 * cannot keep the caller's main loop from its other sources. */
#define READ_BUDGET (1u << 20)
#define READ_CHUNK 65536

/* --------------------------------------------------------------- output */

int lm__client_flush_now(lm_client *c)
{
	while (c->fd >= 0 && c->tcp_up && c->out_off < c->out_len) {
		ssize_t n = send(c->fd, c->out + c->out_off, c->out_len - c->out_off,
				 MSG_NOSIGNAL | MSG_DONTWAIT);

		if (n < 0) {
			if (errno == EINTR)
				continue;
			if (errno == EAGAIN || errno == EWOULDBLOCK)
				return 0;
			lm__client_lose(c, LM_EIO, "sending to %s:%s: %s", c->host,
					c->port, strerror(errno));
			return LM_EIO;
		}
		c->out_off += (size_t)n;
		c->last_tx = lm__client_now();
	}
	if (c->out_off == c->out_len)
		c->out_off = c->out_len = 0;
	return 0;
}

int lm__client_send(lm_client *c, Lm__Lasmap__Envelope *env, int with_id)
{
	size_t need, len, limit;
	int rc;

	if (c->fd < 0)
		return lm_error_set(LM_ENODEV, "not connected");
	if (with_id) {
		env->has_id = 1;
		env->id = c->next_id++;
		if (c->next_id == 0)
			c->next_id = 1;
	}
	need = lm_proto_frame_size(env);
	limit = c->peer_max_frame ? c->peer_max_frame : LM_PROTO_DEFAULT_MAX_FRAME;
	if (need - LM_PROTO_HEADER_BYTES > limit)
		return lm_error_set(LM_ERANGE, "a %zu-byte frame exceeds the server's limit of %zu",
				    need, limit);
	if (c->out_off && c->out_len + need > c->opt.out_buffer_bytes) {
		memmove(c->out, c->out + c->out_off, c->out_len - c->out_off);
		c->out_len -= c->out_off;
		c->out_off = 0;
	}
	if (c->out_len + need > c->opt.out_buffer_bytes)
		return lm_error_set(LM_EBUSY, "output buffer full (%zu bytes unsent)",
				    c->out_len - c->out_off);
	rc = lm_proto_frame_pack(&len, c->out + c->out_len,
				 c->opt.out_buffer_bytes - c->out_len, env);
	if (rc < 0)
		return rc;
	c->out_len += len;
	if (with_id)
		c->last_id = env->id;
	/* Try at once: most frames leave now, without waiting for process(). */
	lm__client_flush_now(c);
	return 0;
}

/* ------------------------------------------------------------ connection */

void lm__client_close(lm_client *c, int polite)
{
	if (c->fd >= 0 && polite && c->state == LM_CLIENT_READY) {
		Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
		Lm__Lasmap__Stop stop = LM__LASMAP__STOP__INIT;
		Lm__Lasmap__Bye bye = LM__LASMAP__BYE__INIT;

		/* Best effort, never blocking: the server's own stop on
		 * disconnect is the guarantee, this only makes it sooner. */
		if (c->holds) {
			env.body_case = LM__LASMAP__ENVELOPE__BODY_STOP;
			env.stop = &stop;
			lm__client_send(c, &env, 0);
		}
		env.body_case = LM__LASMAP__ENVELOPE__BODY_BYE;
		env.bye = &bye;
		lm__client_send(c, &env, 0);
	}
	if (c->fd >= 0)
		close(c->fd);
	c->fd = -1;
	c->tcp_up = 0;
	c->out_off = c->out_len = 0;
	c->holds = 0;
	c->motion = LM__MOTION_NONE;
	c->acquire_id = c->release_id = 0;
	c->peer_max_frame = 0;
	if (c->ai)
		freeaddrinfo(c->ai);
	c->ai = c->ai_next = NULL;
	/* A fresh reader: what was half-read belongs to the old stream. */
	lm_frame_reader_free(c->reader);
	c->reader = NULL;
	lm_frame_reader_new(&c->reader, LM_PROTO_DEFAULT_MAX_FRAME);
}

static void schedule_retry(lm_client *c, lm_client_event *ev)
{
	if (c->opt.reconnect && !c->blocking_connect) {
		c->state = LM_CLIENT_WAITING;
		c->next_retry = lm__client_now() + c->backoff_ms * 1e-3;
		if (ev)
			ev->reconnect_ms = c->backoff_ms;
		c->backoff_ms = c->backoff_ms * 2 > c->opt.reconnect_max_ms
					? c->opt.reconnect_max_ms
					: c->backoff_ms * 2;
		c->reconnecting = 1;
	} else {
		c->state = LM_CLIENT_IDLE;
		if (ev)
			ev->reconnect_ms = -1;
	}
}

void lm__client_lose(lm_client *c, int status, const char *fmt, ...)
{
	lm_client_event *ev = NULL;
	va_list ap;
	char text[256];

	va_start(ap, fmt);
	vsnprintf(text, sizeof(text), fmt, ap);
	va_end(ap);
	lm__client_close(c, 0);
	c->attempt_status = status;
	memcpy(c->attempt_text, text, sizeof(text));
	lm_error_set(status, "%s", text);
	/* A blocking connect returns the failure instead of an event. */
	if (!c->blocking_connect && (ev = lm__client_push(c, LM_CLIENT_EV_DISCONNECTED))) {
		ev->status = status;
		snprintf(ev->text, sizeof(ev->text), "%s", text);
	}
	schedule_retry(c, ev);
}

/* Try the next address of the list: 0 in progress, else a failure. */
static int try_next_address(lm_client *c)
{
	int last = 0;

	while (c->ai_next) {
		struct addrinfo *a = c->ai_next;
		int fd;

		c->ai_next = a->ai_next;
		fd = socket(a->ai_family, a->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC,
			    a->ai_protocol);
		if (fd < 0) {
			last = errno;
			continue;
		}
		if (connect(fd, a->ai_addr, a->ai_addrlen) == 0 || errno == EINPROGRESS) {
			int one = 1;

			/* Small frames, sent at once: no Nagle delay. */
			setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
			c->fd = fd;
			return 0;
		}
		last = errno;
		close(fd);
	}
	return lm_error_set(LM_EIO, "cannot connect to %s:%s: %s", c->host, c->port,
			    last ? strerror(last) : "no address");
}

int lm__client_start(lm_client *c)
{
	struct addrinfo hints, *ai = NULL;
	int rc;

	lm__client_close(c, 0);
	memset(&hints, 0, sizeof(hints));
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	hints.ai_flags = AI_NUMERICSERV;
	rc = getaddrinfo(c->host, c->port, &hints, &ai);
	if (rc != 0)
		return lm_error_set(LM_EIO, "cannot resolve %s: %s", c->host,
				    gai_strerror(rc));
	c->ai = ai;
	c->ai_next = ai;
	if ((rc = try_next_address(c)) < 0)
		return rc;
	c->state = LM_CLIENT_CONNECTING;
	c->attempt_status = 0;
	c->deadline = lm__client_now() + c->opt.connect_timeout_ms * 1e-3;
	c->last_rx = c->last_tx = lm__client_now();
	/* The Hello waits in the buffer until the connection is up. */
	return lm__client_send_hello(c);
}

int lm_client_connect_start(lm_client *c)
{
	int rc;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	if (c->state == LM_CLIENT_READY || c->state == LM_CLIENT_CONNECTING)
		return 0;
	c->reconnecting = 0;
	c->backoff_ms = c->opt.reconnect_min_ms;
	rc = lm__client_start(c);
	if (rc < 0) {
		lm__client_close(c, 0);
		c->state = LM_CLIENT_IDLE;
	}
	return rc;
}

int lm_client_reconnect(lm_client *c)
{
	int rc;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	lm__client_close(c, 1);
	c->reconnecting = 1;
	c->backoff_ms = c->opt.reconnect_min_ms;
	rc = lm__client_start(c);
	if (rc < 0) {
		char text[256];

		snprintf(text, sizeof(text), "%s", lm_error_detail());
		lm__client_lose(c, rc, "%s", text);
		return rc;
	}
	return 0;
}

void lm_client_disconnect(lm_client *c)
{
	if (!c)
		return;
	lm__client_close(c, 1);
	c->state = LM_CLIENT_IDLE;
	c->reconnecting = 0;
}

/* The TCP connect finished (the socket is writable): check how. */
static void finish_tcp(lm_client *c)
{
	int err = 0;
	socklen_t len = sizeof(err);
	struct pollfd p = { c->fd, POLLOUT, 0 };

	if (poll(&p, 1, 0) <= 0 || !(p.revents & (POLLOUT | POLLERR | POLLHUP)))
		return;
	if (getsockopt(c->fd, SOL_SOCKET, SO_ERROR, &err, &len) < 0)
		err = errno;
	if (err == 0) {
		c->tcp_up = 1;
		c->last_rx = lm__client_now();
		return;
	}
	close(c->fd);
	c->fd = -1;
	if (try_next_address(c) < 0)
		lm__client_lose(c, LM_EIO, "cannot connect to %s:%s: %s", c->host,
				c->port, strerror(err));
}

static void read_input(lm_client *c)
{
	uint8_t buf[READ_CHUNK];
	size_t total = 0;

	while (c->fd >= 0 && c->tcp_up && total < READ_BUDGET) {
		ssize_t n = recv(c->fd, buf, sizeof(buf), MSG_DONTWAIT);
		const uint8_t *p = buf;
		size_t left;

		if (n < 0) {
			if (errno == EINTR)
				continue;
			if (errno != EAGAIN && errno != EWOULDBLOCK)
				lm__client_lose(c, LM_EIO, "reading from %s:%s: %s",
						c->host, c->port, strerror(errno));
			return;
		}
		if (n == 0) {
			lm__client_lose(c, LM_EIO, "%s:%s closed the connection", c->host,
					c->port);
			return;
		}
		total += (size_t)n;
		c->last_rx = lm__client_now();
		left = (size_t)n;
		while (c->fd >= 0) {
			Lm__Lasmap__Envelope *env;
			int rc = lm_frame_reader_next(c->reader, &env, &p, &left);

			if (rc == 0)
				break;
			if (rc < 0) {
				lm__client_lose(c, rc == LM_ENOMEM ? LM_ENOMEM : LM_EPROTO,
						"from %s:%s: %s", c->host, c->port,
						lm_error_detail());
				return;
			}
			lm__client_handle(c, env);
			lm_proto_envelope_free(env);
		}
	}
}

static void timers(lm_client *c, double now)
{
	if (c->state == LM_CLIENT_WAITING && now >= c->next_retry) {
		if (lm__client_start(c) < 0) {
			char text[256];

			snprintf(text, sizeof(text), "%s", lm_error_detail());
			lm__client_lose(c, LM_EIO, "%s", text);
		}
		return;
	}
	if (c->state == LM_CLIENT_CONNECTING && now >= c->deadline) {
		lm__client_lose(c, LM_ETIMEOUT, "no welcome from %s:%s within %d ms",
				c->host, c->port, c->opt.connect_timeout_ms);
		return;
	}
	if (c->state != LM_CLIENT_READY)
		return;
	if (now - c->last_rx >= c->opt.server_timeout_ms * 1e-3) {
		lm__client_lose(c, LM_ETIMEOUT, "nothing from %s:%s for %d ms", c->host,
				c->port, c->opt.server_timeout_ms);
		return;
	}
	if (c->holds && c->motion != LM__MOTION_NONE && c->opt.motion_refresh_ms > 0 &&
	    now >= c->next_refresh) {
		lm__client_resend_motion(c);
		c->next_refresh = now + c->opt.motion_refresh_ms * 1e-3;
	}
	if (c->fd >= 0 && now - c->last_tx >= c->opt.keepalive_ms * 1e-3 &&
	    c->out_len == c->out_off)
		lm_client_ping(c);
}

int lm_client_process(lm_client *c)
{
	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	if (c->fd >= 0 && !c->tcp_up)
		finish_tcp(c);
	if (c->fd >= 0 && c->tcp_up) {
		lm__client_flush_now(c);
		read_input(c);
	}
	timers(c, lm__client_now());
	if (c->fd >= 0 && c->tcp_up)
		lm__client_flush_now(c);
	return 0;
}

short lm_client_poll_events(const lm_client *c)
{
	if (c->fd < 0)
		return 0;
	if (!c->tcp_up || c->out_off < c->out_len)
		return POLLIN | POLLOUT;
	return POLLIN;
}

static double min_d(double a, double b)
{
	return a < b ? a : b;
}

int lm_client_timeout_ms(const lm_client *c)
{
	double now = lm__client_now(), due;

	switch (c->state) {
	case LM_CLIENT_IDLE:
		return -1;
	case LM_CLIENT_WAITING:
		due = c->next_retry;
		break;
	case LM_CLIENT_CONNECTING:
		due = c->deadline;
		break;
	default:
		due = c->last_rx + c->opt.server_timeout_ms * 1e-3;
		due = min_d(due, c->last_tx + c->opt.keepalive_ms * 1e-3);
		if (c->holds && c->motion != LM__MOTION_NONE && c->opt.motion_refresh_ms > 0)
			due = min_d(due, c->next_refresh);
		break;
	}
	if (due <= now)
		return 0;
	return (int)((due - now) * 1e3) + 1;
}

/* Poll the socket (or sleep) for at most @p ms, then process. */
static void step(lm_client *c, int ms)
{
	int t = lm_client_timeout_ms(c);

	if (t >= 0 && (ms < 0 || t < ms))
		ms = t;
	if (c->fd >= 0) {
		struct pollfd p = { c->fd, lm_client_poll_events(c), 0 };

		poll(&p, 1, ms);
	} else if (ms != 0) {
		poll(NULL, 0, ms < 0 ? 100 : ms);
	}
	lm_client_process(c);
}

static int remaining_ms(double deadline)
{
	double left = deadline - lm__client_now();

	if (deadline < 0)
		return -1;
	return left <= 0 ? 0 : (int)(left * 1e3) + 1;
}

int lm_client_connect(lm_client *c, int timeout_ms)
{
	double deadline;
	int rc;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	if (c->state == LM_CLIENT_READY)
		return 0;
	deadline = lm__client_now() + (timeout_ms < 0 ? 1e9 : timeout_ms * 1e-3);
	c->blocking_connect = 1;
	c->reconnecting = 0;
	rc = lm__client_start(c);
	if (rc == 0 && timeout_ms >= 0 && timeout_ms < c->opt.connect_timeout_ms)
		c->deadline = deadline;
	while (rc == 0 && c->state == LM_CLIENT_CONNECTING)
		step(c, remaining_ms(deadline));
	c->blocking_connect = 0;
	if (rc < 0) {
		lm__client_close(c, 0);
		c->state = LM_CLIENT_IDLE;
		return rc;
	}
	if (c->state != LM_CLIENT_READY) {
		c->state = LM_CLIENT_IDLE;
		return lm_error_set(c->attempt_status ? c->attempt_status : LM_EIO, "%s",
				    c->attempt_text);
	}
	return 0;
}

int lm_client_wait(lm_client *c, int timeout_ms)
{
	double deadline = timeout_ms < 0 ? -1 : lm__client_now() + timeout_ms * 1e-3;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	lm_client_process(c);
	for (;;) {
		int left;

		if (lm_client_pending_events(c))
			return 0;
		if (c->state == LM_CLIENT_IDLE)
			return lm_error_set(LM_ENODEV, "not connected");
		left = remaining_ms(deadline);
		if (left == 0)
			return lm_error_set(LM_ETIMEOUT, "no event within %d ms", timeout_ms);
		step(c, left);
	}
}

int lm_client_request_wait(lm_client *c, uint32_t id, int timeout_ms)
{
	double deadline = timeout_ms < 0 ? -1 : lm__client_now() + timeout_ms * 1e-3;
	int rc;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	for (;;) {
		int left;

		if (lm__client_take_reply(c, id, &rc))
			return rc;
		if (c->state != LM_CLIENT_READY)
			return lm_error_set(c->attempt_status ? c->attempt_status : LM_EIO,
					    "no reply to request %u: %s", (unsigned)id,
					    c->attempt_text);
		left = remaining_ms(deadline);
		if (left == 0)
			return lm_error_set(LM_ETIMEOUT, "no reply to request %u within %d ms",
					    (unsigned)id, timeout_ms);
		step(c, left);
	}
}

int lm_client_flush(lm_client *c, int timeout_ms)
{
	double deadline = timeout_ms < 0 ? -1 : lm__client_now() + timeout_ms * 1e-3;

	if (!c)
		return lm_error_set(LM_EINVAL, "no client");
	for (;;) {
		int left;

		if (c->fd < 0)
			return lm_error_set(LM_ENODEV, "not connected");
		if (c->tcp_up && c->out_off == c->out_len)
			return 0;
		left = remaining_ms(deadline);
		if (left == 0)
			return lm_error_set(LM_ETIMEOUT, "output not sent within %d ms",
					    timeout_ms);
		step(c, left);
	}
}
