/* The server's event loop and connections. */
#include "config.h"

#include <arpa/inet.h>
#include <errno.h>
#include <fcntl.h>
#include <math.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <signal.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/signalfd.h>
#include <sys/socket.h>
#include <sys/timerfd.h>
#include <unistd.h>

#include "lasmap.pb-c.h"

#include "cli.h"
#include "clock.h"
#include "log.h"
#include "server.h"

#define READ_CHUNK 16384
#define MAX_OTHER_FRAMES 256  /* replies waiting before a peer that reads nothing is cut */
#define CLOSE_GRACE_S 2.0     /* a fatal error's frame gets this long to go out */
#define TICK_MS 10            /* timer period: motors, deadlines, state pacing */

/* epoll tags: the low pointers stand for the fixed sources. */
enum { TAG_LISTEN = 1, TAG_EVENT, TAG_TIMER, TAG_SIGNAL, TAG_CONTROL };

static int is_loopback(const struct sockaddr *sa)
{
	if (sa->sa_family == AF_INET)
		return (ntohl(((const struct sockaddr_in *)sa)->sin_addr.s_addr) >> 24) == 127;
	if (sa->sa_family == AF_INET6) {
		const struct in6_addr *a = &((const struct sockaddr_in6 *)sa)->sin6_addr;

		return IN6_IS_ADDR_LOOPBACK(a) ||
		       (IN6_IS_ADDR_V4MAPPED(a) && a->s6_addr[12] == 127);
	}
	return 0;
}

static int open_listener(lmd_server *s, char *err, size_t errlen)
{
	char host[256], portstr[16];
	struct addrinfo hints, *res = NULL, *ai;
	unsigned port;
	int fd = -1, rc, one = 1;

	if (lmd_split_hostport(s->cfg->listen, host, sizeof(host), &port) < 0) {
		snprintf(err, errlen, _("bad listening address '%s' (HOST:PORT)"), s->cfg->listen);
		return -1;
	}
	snprintf(portstr, sizeof(portstr), "%u", port);
	memset(&hints, 0, sizeof(hints));
	hints.ai_family = AF_UNSPEC;
	hints.ai_socktype = SOCK_STREAM;
	hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
	if ((rc = getaddrinfo(host, portstr, &hints, &res)) != 0) {
		snprintf(err, errlen, _("cannot resolve %s: %s"), host, gai_strerror(rc));
		return -1;
	}
	for (ai = res; ai; ai = ai->ai_next) {
		if (!is_loopback(ai->ai_addr) && !s->need_token) {
			snprintf(err, errlen,
				 _("%s is not a loopback address: listening there needs --token-file"),
				 s->cfg->listen);
			freeaddrinfo(res);
			return -1;
		}
		fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
		if (fd < 0)
			continue;
		setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
		if (bind(fd, ai->ai_addr, ai->ai_addrlen) == 0 && listen(fd, 64) == 0)
			break;
		snprintf(err, errlen, _("cannot listen on %s: %s"), s->cfg->listen, strerror(errno));
		close(fd);
		fd = -1;
	}
	freeaddrinfo(res);
	if (fd < 0) {
		if (!*err)
			snprintf(err, errlen, _("cannot listen on %s"), s->cfg->listen);
		return -1;
	}
	{
		struct sockaddr_storage ss;
		socklen_t sl = sizeof(ss);

		if (getsockname(fd, (struct sockaddr *)&ss, &sl) == 0)
			s->bound_port = ntohs(ss.ss_family == AF_INET6 ?
						      ((struct sockaddr_in6 *)&ss)->sin6_port :
						      ((struct sockaddr_in *)&ss)->sin_port);
	}
	s->listen_fd = fd;
	return 0;
}

static int watch(lmd_server *s, int fd, uint32_t events, void *tag)
{
	struct epoll_event ev;

	memset(&ev, 0, sizeof(ev));
	ev.events = events;
	ev.data.ptr = tag;
	return epoll_ctl(s->epfd, EPOLL_CTL_ADD, fd, &ev);
}

int lmd_server_init(lmd_server *s, const lmd_config *cfg, char *err, size_t errlen)
{
	sigset_t mask;
	struct itimerspec its;

	memset(s, 0, sizeof(*s));
	s->cfg = cfg;
	s->listen_fd = s->event_fd = s->timer_fd = s->signal_fd = s->control_fd = s->epfd = -1;
	s->next_id = 1;
	s->laser_state = LMD_LASER_OK;
	err[0] = '\0';
	if (cfg->token_file) {
		int others = 0;

		if (lmd_token_load(s->token, sizeof(s->token), cfg->token_file, err, errlen, &others) < 0)
			return -1;
		if (others)
			lmd_warn("the token file %s can be read by every user (chmod o-r)", cfg->token_file);
		s->need_token = 1;
	}
	if ((s->event_fd = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC)) < 0) {
		snprintf(err, errlen, "eventfd: %s", strerror(errno));
		return -1;
	}
	if (!cfg->listen)
		return 0; /* fed by hand */
	if ((s->epfd = epoll_create1(EPOLL_CLOEXEC)) < 0) {
		snprintf(err, errlen, "epoll: %s", strerror(errno));
		return -1;
	}
	if (open_listener(s, err, errlen) < 0)
		return -1;
	sigemptyset(&mask);
	sigaddset(&mask, SIGINT);
	sigaddset(&mask, SIGTERM);
	sigprocmask(SIG_BLOCK, &mask, NULL);
	signal(SIGPIPE, SIG_IGN);
	s->signal_fd = signalfd(-1, &mask, SFD_NONBLOCK | SFD_CLOEXEC);
	s->timer_fd = timerfd_create(CLOCK_MONOTONIC, TFD_NONBLOCK | TFD_CLOEXEC);
	if (s->signal_fd < 0 || s->timer_fd < 0) {
		snprintf(err, errlen, "signalfd/timerfd: %s", strerror(errno));
		return -1;
	}
	memset(&its, 0, sizeof(its));
	its.it_interval.tv_nsec = TICK_MS * 1000000L;
	its.it_value = its.it_interval;
	timerfd_settime(s->timer_fd, 0, &its, NULL);
	if (watch(s, s->listen_fd, EPOLLIN, (void *)(uintptr_t)TAG_LISTEN) < 0 ||
	    watch(s, s->event_fd, EPOLLIN, (void *)(uintptr_t)TAG_EVENT) < 0 ||
	    watch(s, s->timer_fd, EPOLLIN, (void *)(uintptr_t)TAG_TIMER) < 0 ||
	    watch(s, s->signal_fd, EPOLLIN, (void *)(uintptr_t)TAG_SIGNAL) < 0) {
		snprintf(err, errlen, "epoll_ctl: %s", strerror(errno));
		return -1;
	}
	if (cfg->sim_control) {
		s->control_fd = STDIN_FILENO;
		fcntl(STDIN_FILENO, F_SETFL, fcntl(STDIN_FILENO, F_GETFL) | O_NONBLOCK);
		if (watch(s, s->control_fd, EPOLLIN, (void *)(uintptr_t)TAG_CONTROL) < 0)
			s->control_fd = -1;
	}
	return 0;
}

void lmd_server_fini(lmd_server *s)
{
	while (s->conns)
		lmd_conn_close(s, s->conns, NULL);
	lmd_server_reap(s);
	if (s->listen_fd >= 0)
		close(s->listen_fd);
	if (s->event_fd >= 0)
		close(s->event_fd);
	if (s->timer_fd >= 0)
		close(s->timer_fd);
	if (s->signal_fd >= 0)
		close(s->signal_fd);
	if (s->epfd >= 0)
		close(s->epfd);
	memset(s->token, 0, sizeof(s->token));
}

lmd_conn *lmd_conn_add(lmd_server *s, int fd, const char *peer)
{
	lmd_conn *c = calloc(1, sizeof(*c));

	if (!c)
		return NULL;
	if (lm_frame_reader_new(&c->reader, s->cfg->max_frame) < 0) {
		free(c);
		return NULL;
	}
	c->fd = fd;
	c->id = s->next_id++;
	if (s->next_id == 0)
		s->next_id = 1;
	snprintf(c->peer, sizeof(c->peer), "%s", peer);
	snprintf(c->name, sizeof(c->name), "client %u", (unsigned)c->id);
	lmd_outq_init(&c->out, (size_t)s->cfg->queue_scans, MAX_OTHER_FRAMES);
	c->peer_max_frame = 1u << 20;
	c->t_open = c->t_rx = c->bucket_t = lmd_mono();
	c->bucket = s->cfg->max_rate;
	c->t_rate_error = -1e9;
	c->next = s->conns;
	if (s->conns)
		s->conns->prev = c;
	s->conns = c;
	s->nconns++;
	if (fd >= 0 && s->epfd >= 0 && watch(s, fd, EPOLLIN | EPOLLRDHUP, c) < 0) {
		lmd_conn_close(s, c, "epoll");
		return NULL;
	}
	return c;
}

static void conn_free(lmd_conn *c)
{
	lm_frame_reader_free(c->reader);
	lmd_outq_clear(&c->out);
	free(c);
}

void lmd_conn_close(lmd_server *s, lmd_conn *c, const char *why)
{
	if (c->dead)
		return;
	if (s->holder == c)
		lmd_session_release(s, c, "its holder disconnected");
	if (why)
		lmd_info("client %u (%s, %s) closed: %s", (unsigned)c->id, c->name, c->peer, why);
	if (c->fd >= 0) {
		if (s->epfd >= 0)
			epoll_ctl(s->epfd, EPOLL_CTL_DEL, c->fd, NULL);
		close(c->fd);
		c->fd = -1;
	}
	if (c->prev)
		c->prev->next = c->next;
	else
		s->conns = c->next;
	if (c->next)
		c->next->prev = c->prev;
	s->nconns--;
	c->dead = 1;
	c->prev = NULL;
	c->next = s->dead;
	s->dead = c;
	if (s->epfd < 0) /* no loop: nothing can name it any more */
		lmd_server_reap(s);
}

void lmd_server_reap(lmd_server *s)
{
	while (s->dead) {
		lmd_conn *c = s->dead;

		s->dead = c->next;
		conn_free(c);
	}
}

static void update_out_watch(lmd_server *s, lmd_conn *c)
{
	int want = !lmd_outq_empty(&c->out);
	struct epoll_event ev;

	if (c->fd < 0 || s->epfd < 0 || want == c->want_out)
		return;
	memset(&ev, 0, sizeof(ev));
	ev.events = EPOLLRDHUP | (c->closing ? 0 : EPOLLIN) | (want ? EPOLLOUT : 0);
	ev.data.ptr = c;
	epoll_ctl(s->epfd, EPOLL_CTL_MOD, c->fd, &ev);
	c->want_out = want;
}

int lmd_conn_send(lmd_server *s, lmd_conn *c, lmd_frame *f, lmd_kind kind)
{
	int was_empty = lmd_outq_empty(&c->out);

	if (lmd_outq_push(&c->out, f, kind) < 0) {
		/* Not reading its replies: nothing more can be told to it. */
		c->closing = 1;
		c->close_by = 0.0;
		return -1;
	}
	if (c->fd < 0) { /* fed by hand: the bytes go nowhere */
		lmd_outq_clear(&c->out);
		lmd_outq_init(&c->out, (size_t)s->cfg->queue_scans, MAX_OTHER_FRAMES);
		return 0;
	}
	/* Write now: waiting for EPOLLOUT would add a loop turn of latency. */
	if (was_empty && lmd_outq_flush(&c->out, c->fd) < 0) {
		c->closing = 1;
		c->close_by = 0.0;
		return -1;
	}
	update_out_watch(s, c);
	return 0;
}

int lmd_conn_send_env(lmd_server *s, lmd_conn *c, Lm__Lasmap__Envelope *env, lmd_kind kind)
{
	size_t n = lm_proto_frame_size(env);
	lmd_frame *f;
	int rc;

	if (n > c->peer_max_frame + LM_PROTO_HEADER_BYTES) {
		lmd_warn("client %u: a %zu-byte frame exceeds its limit; not sent", (unsigned)c->id, n);
		return 0;
	}
	if (!(f = lmd_frame_new(n)))
		return -1;
	if (lm_proto_frame_pack(&f->len, f->data, n, env) < 0) {
		lmd_frame_unref(f);
		return -1;
	}
	rc = lmd_conn_send(s, c, f, kind);
	lmd_frame_unref(f);
	return rc;
}

int lmd_conn_error(lmd_server *s, lmd_conn *c, uint32_t in_reply_to, int code, int fatal,
		   const char *holder, const char *fmt, ...)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Error e = LM__LASMAP__ERROR__INIT;
	char msg[256];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	e.has_code = 1;
	e.code = (Lm__Lasmap__ErrorCode)code;
	e.message = msg;
	e.has_fatal = 1;
	e.fatal = fatal ? 1 : 0;
	if (holder)
		e.holder = (char *)holder;
	if (in_reply_to) {
		env.has_in_reply_to = 1;
		env.in_reply_to = in_reply_to;
	}
	env.body_case = LM__LASMAP__ENVELOPE__BODY_ERROR;
	env.error = &e;
	if (fatal)
		lmd_info("client %u (%s): %s", (unsigned)c->id, c->peer, msg);
	if (lmd_conn_send_env(s, c, &env, LMD_KIND_OTHER) < 0)
		return -1;
	if (fatal) {
		c->closing = 1;
		c->close_by = lmd_mono() + CLOSE_GRACE_S;
		update_out_watch(s, c);
		return -1;
	}
	return 0;
}

/* Token bucket: max_rate frames per second, a second's worth of burst. */
static int rate_ok(lmd_server *s, lmd_conn *c, double now)
{
	double rate = s->cfg->max_rate;

	c->bucket += (now - c->bucket_t) * rate;
	c->bucket_t = now;
	if (c->bucket > rate)
		c->bucket = rate;
	if (c->bucket < 1.0)
		return 0;
	c->bucket -= 1.0;
	return 1;
}

int lmd_conn_feed(lmd_server *s, lmd_conn *c, const uint8_t *data, size_t len)
{
	double now = lmd_mono();

	c->t_rx = now;
	while (len > 0 && !c->closing) {
		Lm__Lasmap__Envelope *env = NULL;
		int rc = lm_frame_reader_next(c->reader, &env, &data, &len);

		if (rc == 0)
			break;
		if (rc == LM_ERANGE)
			return lmd_conn_error(s, c, 0, LM__LASMAP__ERROR_CODE__ERROR_FRAME_TOO_LARGE, 1,
					      NULL, "frame over the %zu-byte limit",
					      s->cfg->max_frame);
		if (rc < 0)
			return lmd_conn_error(s, c, 0, rc == LM_ENOMEM ?
						      LM__LASMAP__ERROR_CODE__ERROR_INTERNAL :
						      LM__LASMAP__ERROR_CODE__ERROR_MALFORMED, 1, NULL,
					      "undecodable frame: %s", lm_error_detail());
		if (!rate_ok(s, c, now)) {
			if (now - c->t_rate_error >= 1.0) {
				c->t_rate_error = now;
				lmd_conn_error(s, c, env->has_id ? env->id : 0,
					       LM__LASMAP__ERROR_CODE__ERROR_RATE_LIMIT, 0, NULL,
					       "more than %.0f frames per second; frames dropped",
					       s->cfg->max_rate);
			}
			lm_proto_envelope_free(env);
			continue;
		}
		rc = lmd_session_handle(s, c, env);
		lm_proto_envelope_free(env);
		if (rc < 0)
			return -1;
	}
	return c->closing ? -1 : 0;
}

static void accept_all(lmd_server *s)
{
	for (;;) {
		struct sockaddr_storage ss;
		socklen_t sl = sizeof(ss);
		char host[INET6_ADDRSTRLEN] = "?", peer[64];
		int fd = accept4(s->listen_fd, (struct sockaddr *)&ss, &sl,
				 SOCK_NONBLOCK | SOCK_CLOEXEC), one = 1;
		lmd_conn *c;

		if (fd < 0) {
			if (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR &&
			    errno != ECONNABORTED)
				lmd_warn("accept: %s", strerror(errno));
			if (errno == EINTR || errno == ECONNABORTED)
				continue;
			return;
		}
		if (ss.ss_family == AF_INET)
			inet_ntop(AF_INET, &((struct sockaddr_in *)&ss)->sin_addr, host, sizeof(host));
		else if (ss.ss_family == AF_INET6)
			inet_ntop(AF_INET6, &((struct sockaddr_in6 *)&ss)->sin6_addr, host, sizeof(host));
		snprintf(peer, sizeof(peer), "%s", host);
		setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
		if (!(c = lmd_conn_add(s, fd, peer))) {
			close(fd);
			continue;
		}
		lmd_debug("client %u connected from %s", (unsigned)c->id, peer);
		if (s->nconns > s->cfg->max_clients)
			lmd_conn_error(s, c, 0, LM__LASMAP__ERROR_CODE__ERROR_TOO_MANY_CLIENTS, 1, NULL,
				       "the server is full (%d clients)", s->cfg->max_clients);
	}
}

static void on_readable(lmd_server *s, lmd_conn *c)
{
	uint8_t buf[READ_CHUNK];
	int rounds;

	/* A few reads per turn, so one flooding peer cannot starve the others. */
	for (rounds = 0; rounds < 4 && !c->closing; rounds++) {
		ssize_t n = recv(c->fd, buf, sizeof(buf), MSG_DONTWAIT);

		if (n == 0) {
			lmd_conn_close(s, c, "disconnected");
			return;
		}
		if (n < 0) {
			if (errno == EINTR)
				continue;
			if (errno == EAGAIN || errno == EWOULDBLOCK)
				return;
			lmd_conn_close(s, c, strerror(errno));
			return;
		}
		if (lmd_conn_feed(s, c, buf, (size_t)n) < 0)
			break;
		if ((size_t)n < sizeof(buf))
			break;
	}
	if (c->closing && (lmd_outq_empty(&c->out) || c->close_by == 0.0))
		lmd_conn_close(s, c, "closed after an error");
}

static void on_writable(lmd_server *s, lmd_conn *c)
{
	if (lmd_outq_flush(&c->out, c->fd) < 0) {
		lmd_conn_close(s, c, strerror(errno));
		return;
	}
	if (c->closing && lmd_outq_empty(&c->out)) {
		lmd_conn_close(s, c, "closed after an error");
		return;
	}
	update_out_watch(s, c);
}

/* Deadlines: the Hello, silent clients, fatal errors' grace. */
static void check_deadlines(lmd_server *s, double now)
{
	lmd_conn *c, *next;

	for (c = s->conns; c; c = next) {
		next = c->next;
		if (c->closing) {
			if (c->close_by == 0.0 || now > c->close_by || lmd_outq_empty(&c->out))
				lmd_conn_close(s, c, c->close_by == 0.0 ? "not reading" :
							     "closed after an error");
			continue;
		}
		if (!c->welcomed && now - c->t_open > s->cfg->hello_timeout_s)
			lmd_conn_error(s, c, 0, LM__LASMAP__ERROR_CODE__ERROR_NOT_WELCOMED, 1, NULL,
				       "no Hello within %.0f s", s->cfg->hello_timeout_s);
		else if (c->welcomed && now - c->t_rx > s->cfg->idle_timeout_s)
			lmd_conn_error(s, c, 0, LM__LASMAP__ERROR_CODE__ERROR_IDLE_TIMEOUT, 1, NULL,
				       "nothing heard for %.0f s", s->cfg->idle_timeout_s);
	}
}

static void on_tick(lmd_server *s)
{
	uint64_t n;
	double now = lmd_mono();

	while (read(s->timer_fd, &n, sizeof(n)) > 0)
		;
	if (s->motors && lmd_motors_tick(s->motors, now))
		lmd_broadcast_motor_status(s);
	if (now - s->last_tick >= 1.0 / s->cfg->state_hz - 0.5 * TICK_MS / 1000.0) {
		s->last_tick = now;
		lmd_broadcast_state(s);
	}
	check_deadlines(s, now);
}

static void on_event(lmd_server *s)
{
	uint64_t n;

	while (read(s->event_fd, &n, sizeof(n)) > 0)
		;
	lmd_broadcast_laser_status(s);
	lmd_broadcast_laser_config(s);
	lmd_broadcast_scans(s);
}

static void on_control(lmd_server *s)
{
	static char line[512];
	static size_t used;
	ssize_t n;

	while ((n = read(s->control_fd, line + used, sizeof(line) - 1 - used)) > 0) {
		char *nl;

		used += (size_t)n;
		line[used] = '\0';
		while ((nl = strchr(line, '\n'))) {
			*nl = '\0';
			lmd_sim_control_line(s, line);
			memmove(line, nl + 1, used - (size_t)(nl + 1 - line) + 1);
			used -= (size_t)(nl + 1 - line);
		}
		if (used == sizeof(line) - 1)
			used = 0; /* an overlong line: forget it */
	}
	if (n == 0) { /* end of the commands */
		epoll_ctl(s->epfd, EPOLL_CTL_DEL, s->control_fd, NULL);
		s->control_fd = -1;
	}
}

/* Say goodbye: the motors stop first, then every client is told. */
static void shutdown_clients(lmd_server *s)
{
	lmd_conn *c;
	double until = lmd_mono() + 0.5;

	if (s->motors)
		lmd_motors_stop(s->motors);
	s->holder = NULL;
	for (c = s->conns; c; c = c->next)
		if (!c->closing)
			lmd_conn_error(s, c, 0, LM__LASMAP__ERROR_CODE__ERROR_SHUTTING_DOWN, 1, NULL,
				       "the server is stopping");
	/* Give the goodbyes a moment to leave. */
	while (s->conns && lmd_mono() < until) {
		struct epoll_event evs[64];
		int i, k = epoll_wait(s->epfd, evs, 64, 20);

		for (i = 0; i < k; i++) {
			uintptr_t tag = (uintptr_t)evs[i].data.ptr;

			if (tag > TAG_CONTROL) {
				lmd_conn *p = evs[i].data.ptr;

				if (!p->dead && (evs[i].events & EPOLLOUT))
					on_writable(s, p);
				else if (!p->dead && (evs[i].events & (EPOLLHUP | EPOLLERR | EPOLLRDHUP)))
					lmd_conn_close(s, p, NULL);
			}
		}
		lmd_server_reap(s);
	}
}

int lmd_server_run(lmd_server *s)
{
	struct epoll_event evs[64];

	lmd_info("listening on %s (port %u)%s", s->cfg->listen, s->bound_port,
		 s->need_token ? ", token required" : "");
	while (!s->stopping) {
		int i, n = epoll_wait(s->epfd, evs, 64, 1000);

		if (n < 0 && errno != EINTR) {
			lmd_error("epoll_wait: %s", strerror(errno));
			break;
		}
		for (i = 0; i < n; i++) {
			uintptr_t tag = (uintptr_t)evs[i].data.ptr;
			lmd_conn *c;

			switch (tag) {
			case TAG_LISTEN:
				accept_all(s);
				break;
			case TAG_EVENT:
				on_event(s);
				break;
			case TAG_TIMER:
				on_tick(s);
				break;
			case TAG_SIGNAL: {
				struct signalfd_siginfo si;

				if (read(s->signal_fd, &si, sizeof(si)) == sizeof(si)) {
					lmd_info("signal %u: stopping", si.ssi_signo);
					s->stopping = 1;
				}
				break;
			}
			case TAG_CONTROL:
				on_control(s);
				break;
			default:
				c = evs[i].data.ptr;
				/* Closed earlier in this batch: freed only after it. */
				if (c->dead)
					break;
				if (evs[i].events & EPOLLIN) {
					on_readable(s, c);
					break; /* c may be gone */
				}
				if (evs[i].events & (EPOLLERR | EPOLLHUP)) {
					lmd_conn_close(s, c, "hung up");
					break;
				}
				if (evs[i].events & EPOLLOUT)
					on_writable(s, c);
				else if (evs[i].events & EPOLLRDHUP)
					lmd_conn_close(s, c, "disconnected");
			}
		}
		lmd_server_reap(s);
	}
	shutdown_clients(s);
	lmd_server_reap(s);
	return 0;
}
