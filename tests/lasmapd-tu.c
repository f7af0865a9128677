/* The harness of lasmapd's integration tests. */
#include "config.h"

#include <check.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <poll.h>
#include <time.h>
#include <unistd.h>

#include "lasmapd-tu.h"

#define LASMAPD TOP_BUILDDIR "/src/lasmapd/lasmapd"

double ltu_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static void sleep_s(double s)
{
	struct timespec ts = { (time_t)s, (long)((s - (double)(time_t)s) * 1e9) };

	while (nanosleep(&ts, &ts) < 0 && errno == EINTR)
		;
}

const char *ltu_log_tail(ltu_server *s)
{
	static char buf[2048];
	FILE *f = fopen(s->log, "r");
	long size;
	size_t n;

	buf[0] = '\0';
	if (!f)
		return buf;
	fseek(f, 0, SEEK_END);
	size = ftell(f);
	fseek(f, size > (long)sizeof(buf) - 1 ? size - (long)sizeof(buf) + 1 : 0, SEEK_SET);
	n = fread(buf, 1, sizeof(buf) - 1, f);
	buf[n] = '\0';
	fclose(f);
	return buf;
}

void ltu_start(ltu_server *s, const char *const *args)
{
	const char *tmp = getenv("TMPDIR");
	char port_file[300], *argv[64];
	int in[2], out[2], argc = 0, i;
	double t0;
	int have_start = 0, have_world = 0;

	memset(s, 0, sizeof(*s));
	snprintf(s->dir, sizeof(s->dir), "%s/lasmapd-test-XXXXXX", tmp && *tmp ? tmp : "/tmp");
	ck_assert_ptr_nonnull(mkdtemp(s->dir));
	snprintf(port_file, sizeof(port_file), "%s/port", s->dir);
	snprintf(s->log, sizeof(s->log), "%s/log", s->dir);
	for (i = 0; args && args[i]; i++) {
		if (strcmp(args[i], "--start") == 0)
			have_start = 1;
		if (args[i][0] != '-' && (i == 0 || strcmp(args[i - 1], "--sim") == 0))
			have_world = 1;
	}
	argv[argc++] = (char *)LASMAPD;
	argv[argc++] = (char *)"--sim";
	if (!have_world)
		argv[argc++] = (char *)TOP_SRCDIR "/data/office.yaml";
	if (!have_start) {
		argv[argc++] = (char *)"--start";
		argv[argc++] = (char *)"8,3.5,0";
	}
	argv[argc++] = (char *)"--listen";
	argv[argc++] = (char *)"127.0.0.1:0";
	argv[argc++] = (char *)"--port-file";
	argv[argc++] = port_file;
	argv[argc++] = (char *)"--sim-control";
	argv[argc++] = (char *)"--verbose";
	for (i = 0; args && args[i] && argc < 63; i++)
		argv[argc++] = (char *)args[i];
	argv[argc] = NULL;
	ck_assert_int_eq(pipe(in), 0);
	ck_assert_int_eq(pipe(out), 0);
	s->pid = fork();
	ck_assert_int_ge(s->pid, 0);
	if (s->pid == 0) {
		int fd = open(s->log, O_WRONLY | O_CREAT | O_TRUNC, 0600);

		prctl(PR_SET_PDEATHSIG, SIGKILL);
		dup2(in[0], STDIN_FILENO);
		dup2(out[1], STDOUT_FILENO);
		if (fd >= 0)
			dup2(fd, STDERR_FILENO);
		close(in[1]);
		close(out[0]);
		execv(argv[0], argv);
		_exit(127);
	}
	close(in[0]);
	close(out[1]);
	s->ctl = in[1];
	s->out = out[0];
	signal(SIGPIPE, SIG_IGN);
	for (t0 = ltu_now(); ltu_now() - t0 < 60.0; sleep_s(0.05)) {
		FILE *f = fopen(port_file, "r");
		unsigned port = 0;
		int status;

		if (f) {
			if (fscanf(f, "%u", &port) == 1 && port > 0) {
				fclose(f);
				snprintf(s->addr, sizeof(s->addr), "127.0.0.1:%u", port);
				return;
			}
			fclose(f);
		}
		if (waitpid(s->pid, &status, WNOHANG) == s->pid) {
			s->pid = 0;
			ck_abort_msg("lasmapd exited at start: %s", ltu_log_tail(s));
		}
	}
	ck_abort_msg("lasmapd did not listen within 60 s: %s", ltu_log_tail(s));
}

int ltu_stop(ltu_server *s)
{
	int status = 0, killed = 0;
	double t0 = ltu_now();
	char path[300];

	if (s->pid > 0) {
		kill(s->pid, SIGTERM);
		while (waitpid(s->pid, &status, WNOHANG) != s->pid) {
			if (ltu_now() - t0 > 15.0 && !killed) {
				kill(s->pid, SIGKILL);
				killed = 1;
			}
			sleep_s(0.02);
		}
		s->pid = 0;
	}
	if (s->ctl > 0)
		close(s->ctl);
	if (s->out > 0)
		close(s->out);
	s->ctl = s->out = -1;
	if (s->dir[0]) {
		if (getenv("LASMAP_KEEP_TMP") == NULL) {
			snprintf(path, sizeof(path), "%s/log", s->dir);
			unlink(path);
			snprintf(path, sizeof(path), "%s/port", s->dir);
			unlink(path);
			rmdir(s->dir);
		}
		s->dir[0] = '\0';
	}
	if (killed || !WIFEXITED(status))
		return -1;
	return WEXITSTATUS(status);
}

void ltu_control(ltu_server *s, const char *cmd)
{
	size_t n = strlen(cmd);

	ck_assert_int_eq(write(s->ctl, cmd, n), (ssize_t)n);
	ck_assert_int_eq(write(s->ctl, "\n", 1), 1);
}

/* One line from the server's standard output, within 10 s. */
static void read_line(ltu_server *s, char *buf, size_t cap)
{
	size_t n = 0;
	double t0 = ltu_now();

	while (n + 1 < cap && ltu_now() - t0 < 10.0) {
		struct pollfd p = { s->out, POLLIN, 0 };
		char ch;

		if (poll(&p, 1, 100) <= 0)
			continue;
		if (read(s->out, &ch, 1) != 1)
			break;
		if (ch == '\n')
			break;
		buf[n++] = ch;
	}
	buf[n] = '\0';
}

void ltu_truth(ltu_server *s, lm_pose *truth, lm_pose *odom, double *v_mps)
{
	char line[512];
	double t[3], o[3], v, w;

	ltu_control(s, "state");
	read_line(s, line, sizeof(line));
	/* The line is always in the C locale ('.' decimals). */
	ck_assert_msg(sscanf(line, "truth %lf %lf %lf odom %lf %lf %lf v %lf w %lf", &t[0], &t[1],
			     &t[2], &o[0], &o[1], &o[2], &v, &w) == 8,
		      "bad state line '%s'", line);
	if (truth) {
		truth->x = t[0];
		truth->y = t[1];
		truth->theta = LM_DEG2RAD(t[2]);
	}
	if (odom) {
		odom->x = o[0];
		odom->y = o[1];
		odom->theta = LM_DEG2RAD(o[2]);
	}
	if (v_mps)
		*v_mps = v;
}

unsigned long long ltu_emulated_scans(ltu_server *s)
{
	char line[512];
	unsigned long long n = 0;
	const char *p;

	ltu_control(s, "stats");
	read_line(s, line, sizeof(line));
	p = strstr(line, " emulated ");
	ck_assert_msg(p && sscanf(p, " emulated %llu", &n) == 1, "bad stats line '%s'", line);
	return n;
}

lm_client *ltu_connect(ltu_server *s, const char *name, const char *token)
{
	lm_client_options o = LM_CLIENT_OPTIONS_INIT;
	lm_client *c = NULL;
	int rc;

	o.client_name = name;
	o.token = token;
	o.server_timeout_ms = 10000; /* a loaded machine */
	ck_assert_int_eq(lm_client_new(&c, s->addr, &o), 0);
	rc = lm_client_connect(c, 20000);
	ck_assert_msg(rc == 0, "connect to %s: %s (%s)", s->addr, lm_strerror(rc),
		      lm_error_detail());
	return c;
}

int ltu_wait_event(lm_client *c, lm_client_event *ev, int type, double timeout_s,
		   void (*each)(const lm_client_event *ev, void *arg), void *arg)
{
	double t0 = ltu_now();

	while (ltu_now() - t0 < timeout_s) {
		int left = (int)((timeout_s - (ltu_now() - t0)) * 1000.0) + 1;

		if (lm_client_wait(c, left > 200 ? 200 : left) == LM_ENODEV)
			return 0;
		while (lm_client_next_event(c, ev) == 1) {
			if ((int)ev->type == type)
				return 1;
			if (each)
				each(ev, arg);
		}
	}
	return 0;
}

int ltu_request(lm_client *c, int rc_of_call, int timeout_ms)
{
	if (rc_of_call < 0)
		return rc_of_call;
	return lm_client_request_wait(c, lm_client_last_request(c), timeout_ms);
}
