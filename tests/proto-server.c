/* The suites' small protocol server (see proto-server.h). One thread
 * polls the listening socket, a wake-up pipe and the connections; the
 * test thread's requests (kick, inject, burst) are flags it picks up. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <lasmap.h>

#include "lasmap.pb-c.h"
#include "proto-server.h"

#define MAX_CONN 16

/* Not ck_assert: the server also runs outside Check (tests/proto-serve). */
#define PS_CHECK(cond)                                                        \
	do {                                                                  \
		if (!(cond)) {                                                \
			fprintf(stderr, "proto-server: %s failed: %s\n", #cond,    \
				strerror(errno));                             \
			abort();                                              \
		}                                                             \
	} while (0)

typedef struct conn {
	int fd;
	int num;
	int welcomed;
	unsigned subs;
	char name[80];
	lm_frame_reader *reader;
	double *last_sent_ms;   /* the server's ps_stats.last_sent_ms */
} conn;

struct ps {
	ps_options opt;
	int lfd, port;
	int wake[2];
	pthread_t th;
	pthread_mutex_t mu;
	int quit, kick, silent, deaf;
	uint8_t *inject;
	size_t inject_len;
	int burst;
	unsigned long long burst_dropped;
	conn c[MAX_CONN];
	int next_num;
	ps_stats st;
	unsigned long long seq;
	double next_scan, next_pos;
	char addr[32];
	unsigned res_cdeg;
};

double ps_now_ms(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return ts.tv_sec * 1e3 + ts.tv_nsec * 1e-6;
}

static void send_all(int fd, const uint8_t *p, size_t n)
{
	while (n) {
		ssize_t w = send(fd, p, n, MSG_NOSIGNAL);

		if (w < 0 && errno == EINTR)
			continue;
		if (w <= 0)
			return; /* the peer went away: its read side will see it */
		p += w;
		n -= (size_t)w;
	}
}

static void send_env(conn *k, Lm__Lasmap__Envelope *env)
{
	uint8_t *f;
	size_t n;

	if (lm_proto_frame_encode(&f, &n, env, 0) == 0) {
		send_all(k->fd, f, n);
		free(f);
		*k->last_sent_ms = ps_now_ms();
	}
}

static void close_conn(ps *s, conn *k)
{
	if (s->st.holder_conn == k->num) {
		s->st.holder_conn = 0;
		s->st.released_on_close++;
	}
	close(k->fd);
	lm_frame_reader_free(k->reader);
	memset(k, 0, sizeof(*k));
	k->fd = -1;
}

static void send_error(conn *k, uint32_t req, int code, const char *text,
		       int fatal, const char *holder)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Error e = LM__LASMAP__ERROR__INIT;

	e.has_code = 1;
	e.code = (Lm__Lasmap__ErrorCode)code;
	e.message = (char *)text;
	e.has_fatal = 1;
	e.fatal = fatal;
	e.holder = (char *)holder;
	env.has_in_reply_to = req != 0;
	env.in_reply_to = req;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_ERROR;
	env.error = &e;
	send_env(k, &env);
}

static void send_ok(conn *k, uint32_t req)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Ok ok = LM__LASMAP__OK__INIT;

	if (!req)
		return;
	env.has_in_reply_to = 1;
	env.in_reply_to = req;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_OK;
	env.ok = &ok;
	send_env(k, &env);
}

static void fill_laser(ps *s, Lm__Lasmap__LaserInfo *l)
{
	unsigned rays = s->opt.rays ? s->opt.rays : 181;

	l->has_available = l->available = 1;
	l->model = "LMS200;test";
	l->has_rays = 1;
	l->rays = rays;
	l->has_start_angle_rad = 1;
	l->start_angle_rad = -M_PI / 2;
	l->has_step_rad = 1;
	l->step_rad = M_PI / (rays - 1);
	l->has_max_range_m = 1;
	l->max_range_m = 8.0;
	l->has_resolution_cdeg = 1;
	l->resolution_cdeg = s->res_cdeg;
	l->has_fov_deg = 1;
	l->fov_deg = 180;
	l->has_units = 1;
	l->units = LM__LASMAP__RANGE_UNITS__UNITS_MM;
}

static void send_position(ps *s, conn *k)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__PositionState p = LM__LASMAP__POSITION_STATE__INIT;
	Lm__Lasmap__Pose pose = LM__LASMAP__POSE__INIT;
	const char *holder = "";
	int i;

	for (i = 0; i < MAX_CONN; i++)
		if (s->c[i].fd >= 0 && s->c[i].num == s->st.holder_conn)
			holder = s->c[i].name;
	pose.has_x_m = pose.has_y_m = pose.has_theta_rad = 1;
	pose.x_m = 1.5;
	pose.y_m = -0.25;
	pose.theta_rad = 0.5;
	p.odometry = &pose;
	p.has_v_mps = 1;
	p.v_mps = s->st.last_v;
	p.has_w_radps = 1;
	p.w_radps = s->st.last_w;
	p.holder = (char *)holder;
	p.has_holder_id = 1;
	p.holder_id = (uint32_t)s->st.holder_conn;
	p.has_you_hold = 1;
	p.you_hold = s->st.holder_conn == k->num;
	p.has_bus_ok = p.bus_ok = 1;
	p.has_deadman_ms = 1;
	p.deadman_ms = 500;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_POSITION_STATE;
	env.position_state = &p;
	send_env(k, &env);
}

static void broadcast_position(ps *s)
{
	int i;

	for (i = 0; i < MAX_CONN; i++)
		if (s->c[i].fd >= 0 && (s->c[i].subs & LM_DEVICE_POSITION))
			send_position(s, &s->c[i]);
}

static void send_scan(ps *s, conn *k, unsigned long long dropped)
{
	Lm__Lasmap__Envelope env = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Scan m = LM__LASMAP__SCAN__INIT;
	Lm__Lasmap__Pose pose = LM__LASMAP__POSE__INIT;
	unsigned rays = s->opt.rays ? s->opt.rays : 181, i;
	float r[1081];
	uint32_t st[1081];
	struct timespec ts;

	for (i = 0; i < rays; i++) {
		r[i] = 1.0f + 0.01f * (float)i;
		st[i] = i % 10 == 9 ? LM_RAY_OUT_OF_RANGE : LM_RAY_VALID;
		if (st[i] != LM_RAY_VALID)
			r[i] = 8.0f;
	}
	clock_gettime(CLOCK_MONOTONIC, &ts);
	m.has_seq = 1;
	m.seq = s->seq;
	m.has_timestamp_s = 1;
	m.timestamp_s = 1.7e9 + (double)s->seq * 0.1;
	m.has_start_angle_rad = m.has_step_rad = m.has_max_range_m = 1;
	m.start_angle_rad = -M_PI / 2;
	m.step_rad = M_PI / (rays - 1);
	m.max_range_m = 8.0;
	m.n_ranges_m = m.n_status = rays;
	m.ranges_m = r;
	m.status = st;
	m.has_telegram_rx_mono_s = 1;
	m.telegram_rx_mono_s = ts.tv_sec + ts.tv_nsec * 1e-9;
	m.has_dropped = dropped != 0;
	m.dropped = dropped;
	pose.has_x_m = 1;
	pose.x_m = (double)s->seq * 0.01;
	m.odometry = &pose;
	env.body_case = LM__LASMAP__ENVELOPE__BODY_SCAN;
	env.scan = &m;
	send_env(k, &env);
	s->st.scans_sent++;
}

static void scans_to_all(ps *s, unsigned long long dropped)
{
	int i;

	s->seq++;
	for (i = 0; i < MAX_CONN; i++)
		if (s->c[i].fd >= 0 && (s->c[i].subs & LM_DEVICE_LASER))
			send_scan(s, &s->c[i], dropped);
}

static void welcome(ps *s, conn *k, const Lm__Lasmap__Envelope *env)
{
	Lm__Lasmap__Envelope out = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Welcome w = LM__LASMAP__WELCOME__INIT;
	Lm__Lasmap__LaserInfo l = LM__LASMAP__LASER_INFO__INIT;
	Lm__Lasmap__MotorInfo m = LM__LASMAP__MOTOR_INFO__INIT;
	const Lm__Lasmap__Hello *h = env->hello;
	uint32_t id = env->has_id ? env->id : 0;

	s->st.hellos++;
	snprintf(k->name, sizeof(k->name), "%s", h->client_name ? h->client_name : "");
	snprintf(s->st.last_name, sizeof(s->st.last_name), "%s", k->name);
	if (s->opt.refuse_version) {
		send_error(k, id, LM_PROTO_ERR_BAD_VERSION, "version 1 only", 1, NULL);
		close_conn(s, k);
		return;
	}
	if (s->opt.token &&
	    (!h->has_token || h->token.len != strlen(s->opt.token) ||
	     memcmp(h->token.data, s->opt.token, h->token.len) != 0)) {
		send_error(k, id, LM_PROTO_ERR_BAD_TOKEN, "wrong token", 1, NULL);
		close_conn(s, k);
		return;
	}
	w.has_protocol_version = 1;
	w.protocol_version = s->opt.version ? s->opt.version : 1;
	w.server_name = "proto-server test";
	w.has_client_id = 1;
	w.client_id = (uint32_t)k->num;
	w.has_max_frame_bytes = 1;
	w.max_frame_bytes = s->opt.max_frame ? s->opt.max_frame : 65536;
	w.has_deadman_ms = 1;
	w.deadman_ms = 500;
	w.has_robot = 1;
	w.robot = LM__LASMAP__ROBOT_KIND__ROBOT_SIMULATED;
	fill_laser(s, &l);
	w.laser = &l;
	m.has_wheel_base_m = 1;
	m.wheel_base_m = 0.4;
	w.motors = &m;
	out.has_in_reply_to = id != 0;
	out.in_reply_to = id;
	out.body_case = LM__LASMAP__ENVELOPE__BODY_WELCOME;
	out.welcome = &w;
	send_env(k, &out);
	k->welcomed = 1;
}

static unsigned device_set(size_t n, const Lm__Lasmap__Device *d)
{
	unsigned set = 0;
	size_t i;

	for (i = 0; i < n; i++)
		set |= d[i] == LM__LASMAP__DEVICE__DEVICE_LASER ? LM_DEVICE_LASER
		     : d[i] == LM__LASMAP__DEVICE__DEVICE_POSITION ? LM_DEVICE_POSITION
								     : 0;
	return set;
}

static int motion_allowed(ps *s, conn *k, uint32_t id)
{
	if (s->st.holder_conn == k->num)
		return 1;
	send_error(k, id, LM_PROTO_ERR_MOTORS_NOT_HELD, "acquire the motors first", 0,
		   NULL);
	return 0;
}

static void handle(ps *s, conn *k, const Lm__Lasmap__Envelope *env)
{
	uint32_t id = env->has_id ? env->id : 0;
	int i;

	if (s->silent)
		return;
	if (!k->welcomed && env->body_case != LM__LASMAP__ENVELOPE__BODY_HELLO) {
		send_error(k, id, LM_PROTO_ERR_NOT_WELCOMED, "hello first", 1, NULL);
		close_conn(s, k);
		return;
	}
	switch (env->body_case) {
	case LM__LASMAP__ENVELOPE__BODY_HELLO:
		welcome(s, k, env);
		return;
	case LM__LASMAP__ENVELOPE__BODY_PING: {
		Lm__Lasmap__Envelope out = LM__LASMAP__ENVELOPE__INIT;
		Lm__Lasmap__Pong pong = LM__LASMAP__PONG__INIT;

		s->st.pings++;
		pong.has_nonce = env->ping->has_nonce;
		pong.nonce = env->ping->nonce;
		out.body_case = LM__LASMAP__ENVELOPE__BODY_PONG;
		out.pong = &pong;
		send_env(k, &out);
		return;
	}
	case LM__LASMAP__ENVELOPE__BODY_SUBSCRIBE:
		k->subs |= device_set(env->subscribe->n_devices, env->subscribe->devices);
		send_ok(k, id);
		if (k->subs & LM_DEVICE_POSITION)
			send_position(s, k);
		return;
	case LM__LASMAP__ENVELOPE__BODY_UNSUBSCRIBE: {
		unsigned d = device_set(env->unsubscribe->n_devices,
					env->unsubscribe->devices);

		if ((k->subs & d) != d) {
			send_error(k, id, LM_PROTO_ERR_NOT_SUBSCRIBED, "not subscribed", 0,
				   NULL);
			return;
		}
		k->subs &= ~d;
		send_ok(k, id);
		return;
	}
	case LM__LASMAP__ENVELOPE__BODY_ACQUIRE_MOTORS:
		if (s->st.holder_conn && s->st.holder_conn != k->num) {
			const char *holder = "";

			for (i = 0; i < MAX_CONN; i++)
				if (s->c[i].fd >= 0 && s->c[i].num == s->st.holder_conn)
					holder = s->c[i].name;
			send_error(k, id, LM_PROTO_ERR_MOTORS_HELD, "motors in use", 0, holder);
			return;
		}
		s->st.holder_conn = k->num;
		send_ok(k, id);
		broadcast_position(s);
		return;
	case LM__LASMAP__ENVELOPE__BODY_RELEASE_MOTORS:
		if (s->st.holder_conn != k->num) {
			send_error(k, id, LM_PROTO_ERR_MOTORS_NOT_HELD, "not yours", 0, NULL);
			return;
		}
		s->st.holder_conn = 0;
		send_ok(k, id);
		broadcast_position(s);
		return;
	case LM__LASMAP__ENVELOPE__BODY_PAD:
		if (!motion_allowed(s, k, id))
			return;
		s->st.pads++;
		s->st.last_pad = env->pad->command;
		s->st.last_pad_speed = env->pad->speed_percent;
		send_ok(k, id);
		return;
	case LM__LASMAP__ENVELOPE__BODY_VELOCITY:
		if (!motion_allowed(s, k, id))
			return;
		s->st.velocities++;
		s->st.last_v = env->velocity->v_mps;
		s->st.last_w = env->velocity->w_radps;
		send_ok(k, id);
		return;
	case LM__LASMAP__ENVELOPE__BODY_WHEELS:
		if (!motion_allowed(s, k, id))
			return;
		s->st.wheels_cmds++;
		s->st.last_left = env->wheels->left_percent;
		s->st.last_right = env->wheels->right_percent;
		send_ok(k, id);
		return;
	case LM__LASMAP__ENVELOPE__BODY_STOP:
		s->st.stops++;
		s->st.last_v = s->st.last_w = 0;
		send_ok(k, id);
		return;
	case LM__LASMAP__ENVELOPE__BODY_SET_LASER_CONFIG: {
		Lm__Lasmap__Envelope out = LM__LASMAP__ENVELOPE__INIT;
		Lm__Lasmap__LaserInfo l = LM__LASMAP__LASER_INFO__INIT;

		if (env->set_laser_config->has_resolution_cdeg)
			s->res_cdeg = env->set_laser_config->resolution_cdeg;
		s->st.laser_res_cdeg = s->res_cdeg;
		send_ok(k, id);
		fill_laser(s, &l);
		out.body_case = LM__LASMAP__ENVELOPE__BODY_LASER_INFO;
		out.laser_info = &l;
		for (i = 0; i < MAX_CONN; i++)
			if (s->c[i].fd >= 0 && (s->c[i].subs & LM_DEVICE_LASER))
				send_env(&s->c[i], &out);
		return;
	}
	case LM__LASMAP__ENVELOPE__BODY_BYE:
		s->st.byes++;
		return;
	default:
		send_error(k, id, LM_PROTO_ERR_UNSUPPORTED, "unknown request", 0, NULL);
		return;
	}
}

static void read_conn(ps *s, conn *k)
{
	uint8_t buf[4096];
	ssize_t n = recv(k->fd, buf, sizeof(buf), 0);
	const uint8_t *p = buf;
	size_t left;

	if (n <= 0) {
		close_conn(s, k);
		return;
	}
	left = (size_t)n;
	while (k->fd >= 0) {
		Lm__Lasmap__Envelope *env;
		int rc = lm_frame_reader_next(k->reader, &env, &p, &left);

		if (rc == 0)
			return;
		if (rc < 0) {
			send_error(k, 0, rc == LM_ERANGE ? LM_PROTO_ERR_FRAME_TOO_LARGE
							 : LM_PROTO_ERR_MALFORMED,
				   lm_error_detail(), 1, NULL);
			close_conn(s, k);
			return;
		}
		handle(s, k, env);
		lm_proto_envelope_free(env);
	}
}

static void accept_conn(ps *s)
{
	int fd = accept(s->lfd, NULL, NULL), i, one = 1;

	if (fd < 0)
		return;
	for (i = 0; i < MAX_CONN; i++)
		if (s->c[i].fd < 0)
			break;
	if (i == MAX_CONN) {
		close(fd);
		return;
	}
	setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
	s->c[i].fd = fd;
	s->c[i].num = ++s->next_num;
	s->c[i].last_sent_ms = &s->st.last_sent_ms;
	lm_frame_reader_new(&s->c[i].reader, 65536);
	s->st.connections++;
}

/* The test thread's requests, under the lock. */
static void requests(ps *s)
{
	int i;

	if (s->kick) {
		for (i = 0; i < MAX_CONN; i++)
			if (s->c[i].fd >= 0)
				close_conn(s, &s->c[i]);
		s->kick = 0;
	}
	if (s->inject) {
		for (i = 0; i < MAX_CONN; i++)
			if (s->c[i].fd >= 0 && s->c[i].welcomed)
				send_all(s->c[i].fd, s->inject, s->inject_len);
		free(s->inject);
		s->inject = NULL;
	}
	for (; s->burst > 0; s->burst--)
		scans_to_all(s, s->burst_dropped);
}

static void *loop(void *arg)
{
	ps *s = arg;

	pthread_mutex_lock(&s->mu);
	while (!s->quit) {
		struct pollfd p[MAX_CONN + 2];
		int idx[MAX_CONN + 2], n = 0, i, timeout = 1000;
		double now = ps_now_ms();

		requests(s);
		if (!s->silent && s->opt.scan_hz > 0) {
			if (now >= s->next_scan) {
				scans_to_all(s, 0);
				s->next_scan = now + 1000.0 / s->opt.scan_hz;
			}
			timeout = (int)(s->next_scan - now) + 1;
		}
		if (!s->silent && s->opt.position_hz > 0) {
			if (now >= s->next_pos) {
				broadcast_position(s);
				s->next_pos = now + 1000.0 / s->opt.position_hz;
			}
			if ((int)(s->next_pos - now) + 1 < timeout)
				timeout = (int)(s->next_pos - now) + 1;
		}
		p[n].fd = s->lfd;
		p[n].events = POLLIN;
		idx[n++] = -1;
		p[n].fd = s->wake[0];
		p[n].events = POLLIN;
		idx[n++] = -2;
		for (i = 0; i < MAX_CONN && !s->deaf; i++)
			if (s->c[i].fd >= 0) {
				p[n].fd = s->c[i].fd;
				p[n].events = POLLIN;
				idx[n++] = i;
			}
		pthread_mutex_unlock(&s->mu);
		poll(p, (nfds_t)n, timeout < 0 ? 0 : timeout);
		pthread_mutex_lock(&s->mu);
		for (i = 0; i < n; i++) {
			if (!p[i].revents)
				continue;
			if (idx[i] == -1)
				accept_conn(s);
			else if (idx[i] == -2) {
				char b[64];

				if (read(s->wake[0], b, sizeof(b)) < 0)
					continue;
			} else if (s->c[idx[i]].fd == p[i].fd)
				read_conn(s, &s->c[idx[i]]);
		}
	}
	pthread_mutex_unlock(&s->mu);
	return NULL;
}

static void wake(ps *s)
{
	if (write(s->wake[1], "x", 1) < 0)
		return;
}

ps *ps_start(const ps_options *opt)
{
	ps_options def = PS_OPTIONS_INIT;
	ps *s = calloc(1, sizeof(*s));
	struct sockaddr_in a;
	socklen_t len = sizeof(a);
	int i, one = 1;

	PS_CHECK(s != NULL);
	s->opt = opt ? *opt : def;
	s->silent = s->opt.silent;
	s->res_cdeg = 50;
	for (i = 0; i < MAX_CONN; i++)
		s->c[i].fd = -1;
	s->lfd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
	PS_CHECK(s->lfd >= 0);
	setsockopt(s->lfd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
	memset(&a, 0, sizeof(a));
	a.sin_family = AF_INET;
	a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	PS_CHECK(bind(s->lfd, (struct sockaddr *)&a, sizeof(a)) == 0);
	PS_CHECK(listen(s->lfd, 16) == 0);
	PS_CHECK(getsockname(s->lfd, (struct sockaddr *)&a, &len) == 0);
	s->port = ntohs(a.sin_port);
	snprintf(s->addr, sizeof(s->addr), "127.0.0.1:%d", s->port);
	PS_CHECK(pipe(s->wake) == 0);
	pthread_mutex_init(&s->mu, NULL);
	PS_CHECK(pthread_create(&s->th, NULL, loop, s) == 0);
	return s;
}

int ps_port(ps *s)
{
	return s->port;
}

const char *ps_address(ps *s)
{
	return s->addr;
}

void ps_stats_get(ps *s, ps_stats *out)
{
	pthread_mutex_lock(&s->mu);
	*out = s->st;
	pthread_mutex_unlock(&s->mu);
}

void ps_kick(ps *s)
{
	pthread_mutex_lock(&s->mu);
	s->kick = 1;
	pthread_mutex_unlock(&s->mu);
	wake(s);
}

void ps_set_silent(ps *s, int silent)
{
	pthread_mutex_lock(&s->mu);
	s->silent = silent;
	pthread_mutex_unlock(&s->mu);
	wake(s);
}

void ps_set_deaf(ps *s, int deaf)
{
	pthread_mutex_lock(&s->mu);
	s->deaf = deaf;
	pthread_mutex_unlock(&s->mu);
	wake(s);
}

void ps_inject(ps *s, const void *bytes, size_t len)
{
	pthread_mutex_lock(&s->mu);
	free(s->inject);
	s->inject = malloc(len);
	memcpy(s->inject, bytes, len);
	s->inject_len = len;
	pthread_mutex_unlock(&s->mu);
	wake(s);
}

void ps_burst(ps *s, int n, unsigned long long dropped)
{
	pthread_mutex_lock(&s->mu);
	s->burst += n;
	s->burst_dropped = dropped;
	pthread_mutex_unlock(&s->mu);
	wake(s);
}

void ps_stop(ps *s)
{
	int i;

	pthread_mutex_lock(&s->mu);
	s->quit = 1;
	pthread_mutex_unlock(&s->mu);
	wake(s);
	pthread_join(s->th, NULL);
	for (i = 0; i < MAX_CONN; i++)
		if (s->c[i].fd >= 0)
			close_conn(s, &s->c[i]);
	free(s->inject);
	close(s->lfd);
	close(s->wake[0]);
	close(s->wake[1]);
	pthread_mutex_destroy(&s->mu);
	free(s);
}
