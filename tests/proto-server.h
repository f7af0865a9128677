/* A small robot-protocol server for the client and codec suites: real
 * TCP on loopback, speaking lasmap.proto through liblasmap's codec, with
 * switches for the misbehaviours the client must survive. It is not
 * lasmapd (whose own tests run the real server): it only answers as the
 * protocol says, in a thread of the test process. */
#ifndef LM_PROTO_SERVER_H
#define LM_PROTO_SERVER_H

#include <stdint.h>

typedef struct ps_options {
	const char *token;      /* required token, NULL none */
	unsigned version;       /* Welcome's version; 0: 1 */
	int refuse_version;     /* answer Hello with a fatal BAD_VERSION */
	int silent;             /* read everything, never answer */
	int scan_hz;            /* scans to laser subscribers per second; 0 none */
	unsigned rays;          /* rays per scan; 0: 181 */
	unsigned max_frame;     /* Welcome.max_frame_bytes; 0: 65536 */
	int position_hz;        /* PositionState rate; 0: only on changes */
} ps_options;

#define PS_OPTIONS_INIT { NULL, 0, 0, 0, 0, 0, 0, 0 }

/* Counters and the last commands seen, a copy taken under the lock. */
typedef struct ps_stats {
	int hellos;
	int connections;
	int pings;
	int pads, velocities, wheels_cmds, stops, byes;
	int last_pad;
	double last_pad_speed;
	double last_v, last_w, last_left, last_right;
	int holder_conn;        /* connection number holding the motors, 0 */
	int released_on_close;  /* motors freed because the holder left */
	unsigned long long scans_sent;
	char last_name[80];
	unsigned laser_res_cdeg;
	double last_sent_ms;    /* ps_now_ms() of the last message sent */
} ps_stats;

typedef struct ps ps;

/* Start on 127.0.0.1, an ephemeral port; fails the test on error. */
ps *ps_start(const ps_options *opt);
int ps_port(ps *s);
/* "127.0.0.1:PORT" (static buffer per server). */
const char *ps_address(ps *s);
void ps_stats_get(ps *s, ps_stats *out);
/* Close every client connection (a crash of the server's sessions),
 * keep listening. */
void ps_kick(ps *s);
/* Switch silence on or off for the connections to come and those open. */
void ps_set_silent(ps *s, int silent);
/* Stop (or resume) reading the connections, so that their sockets fill. */
void ps_set_deaf(ps *s, int deaf);
/* Send raw bytes to every welcomed connection (garbage, bad frames). */
void ps_inject(ps *s, const void *bytes, size_t len);
/* Send n scans at once to every laser subscriber, with Scan.dropped set
 * to @p dropped (0: absent). */
void ps_burst(ps *s, int n, unsigned long long dropped);
/* Stop listening and close everything (joins the thread). */
void ps_stop(ps *s);

/* Milliseconds of CLOCK_MONOTONIC. */
double ps_now_ms(void);

#endif
