/*
 * bench/lasmapd: lasmapd serving many clients at the LMS's fastest rate.
 *
 *   bench/lasmapd [SECONDS [CLIENTS]]     (default 60 s, 50 clients)
 *
 * The bench runs the LMS emulator itself (drivers/sick, on a real pty, at
 * 500000 baud with 1 degree steps: 75 scans/s, the mirror's rate) and
 * starts `lasmapd --lms PTY` on a free loopback port. CLIENTS - 1 clients
 * of the client library subscribe to the laser and read every scan on
 * this thread; one more subscribes and then reads nothing at all. It
 * reports, for the readers, scans received and missed (gaps in the
 * server's sequence numbers, and scans the server says it dropped), the
 * latency from the emulator's write() of a telegram's last byte to the
 * client's event (CLOCK_REALTIME at both ends, matched exactly: each scan
 * carries its number in beam 0), and the server's resident memory sampled
 * every second. Exit status 1 if a reader missed a scan, or if the server
 * did not drop scans for the client that reads nothing.
 */
#include "config.h"

#include <math.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <lasmap.h>
#include <lasmap/client.h>
#include <lasmap/protocol.h>

#include "lasmap.pb-c.h"

#include "bench-clock.h"
#include "lm-sick-emu.h"

#define MAX_SCANS 8000 /* beam 0 carries k % MAX_SCANS in mm */
#define MAX_CLIENTS 200
#define MAX_SAMPLES 2000000

typedef struct sent_log {
	pthread_mutex_t mu;
	uint64_t calls;
	double sent[MAX_SCANS];
} sent_log;

static sent_log sl = { PTHREAD_MUTEX_INITIALIZER, 0, { 0 } };

static int numbered_source(void *payload, const lm_pose *pose, lm_scan *scan)
{
	uint64_t k;

	(void)payload;
	pthread_mutex_lock(&sl.mu);
	k = ++sl.calls;
	pthread_mutex_unlock(&sl.mu);
	lm_sick_emu_room_source(NULL, pose, scan);
	return lm_scan_set_range(scan, 0, (double)(k % MAX_SCANS) / 1000.0 + 0.001);
}

static void on_sent(void *payload, uint64_t k, double t)
{
	(void)payload;
	pthread_mutex_lock(&sl.mu);
	sl.sent[k % MAX_SCANS] = t;
	pthread_mutex_unlock(&sl.mu);
}

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

static long rss_kb(pid_t pid)
{
	char path[64], line[256];
	long kb = -1;
	FILE *f;

	snprintf(path, sizeof(path), "/proc/%d/status", (int)pid);
	if (!(f = fopen(path, "r")))
		return -1;
	while (fgets(line, sizeof(line), f))
		if (sscanf(line, "VmRSS: %ld", &kb) == 1)
			break;
	fclose(f);
	return kb;
}

/* The client that reads nothing: a raw socket with a small receive
 * buffer, so that the backlog stays in the server, which says Hello and
 * subscribes, then never reads until the end. */
static int slow_connect(unsigned port)
{
	Lm__Lasmap__Envelope e = LM__LASMAP__ENVELOPE__INIT;
	Lm__Lasmap__Hello h = LM__LASMAP__HELLO__INIT;
	Lm__Lasmap__Subscribe sub = LM__LASMAP__SUBSCRIBE__INIT;
	Lm__Lasmap__Device dev = LM__LASMAP__DEVICE__DEVICE_LASER;
	struct sockaddr_in sa;
	uint8_t buf[512];
	size_t n1, n2;
	int fd = socket(AF_INET, SOCK_STREAM, 0), small = 4096;

	setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
	memset(&sa, 0, sizeof(sa));
	sa.sin_family = AF_INET;
	sa.sin_port = htons((uint16_t)port);
	sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
	if (connect(fd, (struct sockaddr *)&sa, sizeof(sa)) < 0)
		return -1;
	h.has_protocol_version = 1;
	h.protocol_version = LM_PROTO_VERSION;
	h.client_name = "bench-reads-nothing";
	e.body_case = LM__LASMAP__ENVELOPE__BODY_HELLO;
	e.hello = &h;
	if (lm_proto_frame_pack(&n1, buf, sizeof(buf), &e) < 0)
		return -1;
	sub.n_devices = 1;
	sub.devices = &dev;
	e.body_case = LM__LASMAP__ENVELOPE__BODY_SUBSCRIBE;
	e.subscribe = &sub;
	if (lm_proto_frame_pack(&n2, buf + n1, sizeof(buf) - n1, &e) < 0 ||
	    send(fd, buf, n1 + n2, 0) != (ssize_t)(n1 + n2))
		return -1;
	return fd;
}

/* At the end: read what waits for the slow client, and the largest
 * "dropped" count its scans carry. */
static unsigned long long slow_drain(int fd, unsigned long long *scans)
{
	static uint8_t buf[65536];
	lm_frame_reader *r;
	unsigned long long dropped = 0;
	double t0 = bench_wall_s();

	if (lm_frame_reader_new(&r, 1u << 20) < 0)
		return 0;
	fcntl(fd, F_SETFL, O_NONBLOCK);
	while (bench_wall_s() - t0 < 1.0) {
		ssize_t n = recv(fd, buf, sizeof(buf), 0);
		const uint8_t *p = buf;
		size_t len;
		Lm__Lasmap__Envelope *e;

		if (n <= 0) {
			usleep(10000);
			continue;
		}
		len = (size_t)n;
		while (lm_frame_reader_next(r, &e, &p, &len) == 1) {
			if (e->body_case == LM__LASMAP__ENVELOPE__BODY_SCAN) {
				++*scans;
				if (e->scan->has_dropped && e->scan->dropped > dropped)
					dropped = e->scan->dropped;
			}
			lm_proto_envelope_free(e);
		}
	}
	lm_frame_reader_free(r);
	return dropped;
}

typedef struct reader {
	lm_client *c;
	unsigned long long last_seq, scans, gaps, server_dropped, drop_events;
} reader;

int main(int argc, char **argv)
{
	double seconds = argc > 1 ? atof(argv[1]) : 60.0;
	int nclients = argc > 2 ? atoi(argv[2]) : 50, nreaders, i;
	lm_sick_emu_options eo = LM_SICK_EMU_OPTIONS_INIT;
	lm_client_options co = LM_CLIENT_OPTIONS_INIT;
	static reader rd[MAX_CLIENTS];
	static double lat[MAX_SAMPLES], drv[MAX_SAMPLES], srv[MAX_SAMPLES];
	static struct pollfd pf[MAX_CLIENTS];
	char dir[] = "/tmp/lasmapd-bench-XXXXXX", port_file[64], log_file[64], addr[64], *args[20];
	int slow = -1;
	unsigned port = 0;
	unsigned long long slow_scans = 0;
	lm_client_event ev = LM_CLIENT_EVENT_INIT;
	lm_sick_emu *emu;
	size_t nlat = 0, unmatched = 0;
	long rss_first = -1, rss_min = -1, rss_max = -1, rss_last = -1;
	double t0, t_end, next_rss, t_warm;
	unsigned long long missed = 0, total = 0, slow_dropped = 0, counted = 0;
	pid_t pid;
	int n, rc;

	if (!(seconds > 0) || nclients < 2 || nclients > MAX_CLIENTS) {
		fprintf(stderr, "usage: %s [SECONDS [CLIENTS (2..%d)]]\n", argv[0], MAX_CLIENTS);
		return 2;
	}
	nreaders = nclients - 1;
	signal(SIGPIPE, SIG_IGN);
	if (!mkdtemp(dir))
		return 1;
	eo.power_on_baud = 500000;
	eo.unit = LM_SICK_UNIT_MM;
	eo.source = numbered_source;
	eo.sent = on_sent;
	if ((rc = lm_sick_emu_start(&emu, &eo)) < 0) {
		fprintf(stderr, "emulator: %s\n", lm_error_detail());
		return 1;
	}
	snprintf(port_file, sizeof(port_file), "%s/port", dir);
	snprintf(log_file, sizeof(log_file), "%s/log", dir);
	n = 0;
	args[n++] = (char *)"lasmapd";
	args[n++] = (char *)"--lms";
	args[n++] = (char *)lm_sick_emu_path(emu);
	args[n++] = (char *)"--baud";
	args[n++] = (char *)"500000";
	args[n++] = (char *)"--resolution";
	args[n++] = (char *)"1";
	args[n++] = (char *)"--units";
	args[n++] = (char *)"mm";
	args[n++] = (char *)"--listen";
	args[n++] = (char *)"127.0.0.1:0";
	args[n++] = (char *)"--port-file";
	args[n++] = port_file;
	args[n++] = (char *)"--idle-timeout";
	args[n++] = (char *)"3600";
	args[n++] = (char *)"--max-clients";
	args[n++] = (char *)"200";
	args[n] = NULL;
	if ((pid = fork()) == 0) {
		int log = open(log_file, O_WRONLY | O_CREAT | O_TRUNC, 0600);

		prctl(PR_SET_PDEATHSIG, SIGKILL);
		if (log >= 0)
			dup2(log, STDERR_FILENO);
		execv(LASMAPD_PATH, args);
		_exit(127);
	}
	for (t0 = bench_wall_s(); access(port_file, R_OK) != 0; usleep(20000))
		if (bench_wall_s() - t0 > 60.0 || waitpid(pid, NULL, WNOHANG) == pid) {
			fprintf(stderr, "lasmapd did not start\n");
			return 1;
		}
	{
		FILE *f = fopen(port_file, "r");

		if (!f || fscanf(f, "%u", &port) != 1)
			return 1;
		fclose(f);
		snprintf(addr, sizeof(addr), "127.0.0.1:%u", port);
	}
	co.server_timeout_ms = 20000;
	for (i = 0; i < nreaders; i++) {
		lm_client *c;
		char name[32];

		snprintf(name, sizeof(name), "bench-%d", i);
		co.client_name = name;
		if (lm_client_new(&c, addr, &co) < 0 || lm_client_connect(c, 20000) < 0 ||
		    lm_client_request_wait(c, (lm_client_subscribe(c, LM_DEVICE_LASER),
					       lm_client_last_request(c)), 20000) < 0) {
			fprintf(stderr, "client %d: %s\n", i, lm_error_detail());
			return 1;
		}
		rd[i].c = c;
	}
	if ((slow = slow_connect(port)) < 0) {
		fprintf(stderr, "the slow client cannot connect\n");
		return 1;
	}
	t_warm = bench_wall_s() + 2.0; /* the first scans count after this */
	t_end = t_warm + seconds;
	next_rss = t_warm;
	while ((t0 = bench_wall_s()) < t_end) {
		for (i = 0; i < nreaders; i++) {
			pf[i].fd = lm_client_fd(rd[i].c);
			pf[i].events = lm_client_poll_events(rd[i].c);
			pf[i].revents = 0;
		}
		poll(pf, (nfds_t)nreaders, 100);
		for (i = 0; i < nreaders; i++) {
			reader *r = &rd[i];

			if (!pf[i].revents)
				continue;
			lm_client_process(r->c);
			while (lm_client_next_event(r->c, &ev) == 1) {
				double now = bench_clock_s(CLOCK_REALTIME);

				if (ev.type == LM_CLIENT_EV_DROPPED) {
					r->drop_events++;
				} else if (ev.type == LM_CLIENT_EV_SCAN) {
					double b0 = lm_scan_range(ev.scan, 0);
					long k = lround(b0 * 1000.0) - 1;
					double sent;

					if (r->scans && ev.scan_info.seq != r->last_seq + 1)
						r->gaps += ev.scan_info.seq - r->last_seq - 1;
					r->last_seq = ev.scan_info.seq;
					r->server_dropped = ev.scan_info.server_dropped;
					r->scans++;
					pthread_mutex_lock(&sl.mu);
					sent = k >= 0 && k < MAX_SCANS ? sl.sent[k] : 0.0;
					pthread_mutex_unlock(&sl.mu);
					if (t0 >= t_warm) {
						counted++;
						if (sent > 0.0 && now - sent < 10.0 && nlat < MAX_SAMPLES) {
							/* The driver's part ends at the scan's stamp. */
							drv[nlat] = ev.scan_info.timestamp_s - sent;
							srv[nlat] = now - ev.scan_info.timestamp_s;
							lat[nlat++] = now - sent;
						} else {
							unmatched++;
						}
					}
				} else if (ev.type == LM_CLIENT_EV_DISCONNECTED) {
					fprintf(stderr, "reader %d lost the server: %s\n", i, ev.text);
					return 1;
				}
				lm_client_event_clear(&ev);
			}
		}
		if (t0 >= next_rss) {
			long kb = rss_kb(pid);

			next_rss += 1.0;
			if (rss_first < 0)
				rss_first = kb;
			if (rss_min < 0 || kb < rss_min)
				rss_min = kb;
			if (kb > rss_max)
				rss_max = kb;
			rss_last = kb;
		}
	}
	for (i = 0; i < nreaders; i++) {
		missed += rd[i].gaps + rd[i].server_dropped;
		total += rd[i].scans;
	}
	/* What the slow client was told: read what waits for it now. */
	slow_dropped = slow_drain(slow, &slow_scans);
	qsort(lat, nlat, sizeof(double), cmp_double);
	qsort(drv, nlat, sizeof(double), cmp_double);
	qsort(srv, nlat, sizeof(double), cmp_double);
	printf("lasmapd bench: %d clients (%d reading, 1 reading nothing), %.0f s, "
	       "1 degree steps at 500000 baud\n", nclients, nreaders, seconds);
	printf("  scans per reader: %.1f (%.2f scans/s while measuring); missed by readers: %llu\n",
	       (double)total / nreaders, (double)counted / nreaders / seconds, missed);
	if (nlat) {
		size_t p99 = (size_t)(0.99 * (double)(nlat - 1));

		printf("  latency (ms)                       median      p99      max\n");
		printf("  telegram -> client event        %9.3f %8.3f %8.3f  (%zu samples, %zu unmatched)\n",
		       1e3 * lat[nlat / 2], 1e3 * lat[p99], 1e3 * lat[nlat - 1], nlat, unmatched);
		printf("    telegram -> driver's stamp    %9.3f %8.3f %8.3f\n", 1e3 * drv[nlat / 2],
		       1e3 * drv[p99], 1e3 * drv[nlat - 1]);
		printf("    stamp -> client event         %9.3f %8.3f %8.3f\n", 1e3 * srv[nlat / 2],
		       1e3 * srv[p99], 1e3 * srv[nlat - 1]);
	}
	printf("  server RSS (KiB): first %ld  min %ld  max %ld  last %ld\n", rss_first, rss_min,
	       rss_max, rss_last);
	printf("  the client reading nothing: %llu scans dropped for it by the server "
	       "(%llu were waiting)\n", slow_dropped, slow_scans);
	for (i = 0; i < nreaders; i++)
		lm_client_free(rd[i].c);
	close(slow);
	kill(pid, SIGTERM);
	waitpid(pid, &rc, 0);
	lm_sick_emu_free(emu);
	unlink(port_file);
	unlink(log_file);
	rmdir(dir);
	return missed == 0 && nlat > 0 && slow_dropped > 0 ? 0 : 1;
}
