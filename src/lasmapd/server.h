/* The server: an epoll event loop over the listening socket, the
 * clients, the laser's eventfd, a periodic timer and the signals. The
 * loop is the only thread that touches clients and the motors' holder;
 * the laser has its reader thread, the drive its deadman thread, the
 * simulation its motion thread. */
#ifndef LMD_SERVER_H
#define LMD_SERVER_H

#include <stddef.h>
#include <stdint.h>

#include <lasmap.h>
#include <lasmap/protocol.h>

#include "laser.h"
#include "motors.h"
#include "outq.h"
#include "settings.h"
#include "sim-robot.h"
#include "token.h"

struct Lm__Lasmap__Envelope;

typedef struct lmd_conn {
	int fd;                    /* -1 for a connection fed by hand (fuzzing) */
	uint32_t id;
	char name[65];             /* Hello.client_name, for the holder message */
	char peer[64];             /* address, for the log */
	int welcomed;
	unsigned subs;             /* LM_DEVICE_* bits */
	lm_frame_reader *reader;
	lmd_outq out;
	size_t peer_max_frame;     /* largest frame the client takes */
	double t_open, t_rx;       /* monotonic */
	double bucket, bucket_t;   /* rate limit: frames allowed, refilled at max_rate */
	double t_rate_error;       /* last rate-limit error sent */
	uint64_t dropped_told;     /* dropped scans the client was told of */
	int closing;               /* a fatal error was queued: flush, then close */
	double close_by;           /* close even if unflushed past this */
	int want_out;              /* EPOLLOUT is being watched */
	unsigned laser_changes;    /* laser state last told */
	int dead;                  /* closed; freed at the end of the loop's turn */
	struct lmd_conn *next, *prev;
} lmd_conn;

typedef struct lmd_server {
	const lmd_config *cfg;
	int epfd, listen_fd, event_fd, timer_fd, signal_fd, control_fd;
	char token[LMD_TOKEN_MAX + 1];
	int need_token;
	lmd_conn *conns;
	lmd_conn *dead;            /* closed this turn (epoll may still name them) */
	int nconns;
	uint32_t next_id;
	/* devices */
	lmd_laser *laser;          /* NULL: no laser */
	lmd_motors *motors;        /* NULL: no motors */
	lmd_sim *sim;              /* NULL: the real robot */
	lmd_conn *holder;          /* client holding the motors */
	/* state */
	uint64_t scan_seq, state_seq;
	unsigned laser_changes;    /* last laser state change broadcast */
	lmd_laser_state laser_state;
	int motors_fault;
	double last_tick;
	int stopping;
	uint64_t scans_in;
	/* a laser reconfiguration in progress */
	uint64_t config_ticket, config_seen;
	uint32_t config_conn, config_req;
	unsigned bound_port;
	/* the laser's geometry, from the first scan and initialisation */
	unsigned rays;
	double start_angle, step, max_range, scan_rate_hz, last_scan_ts;
} lmd_server;

/* Set up: listening socket (unless cfg->listen is NULL: fuzzing), event
 * sources; the devices are attached by the caller before running. */
int lmd_server_init(lmd_server *s, const lmd_config *cfg, char *err, size_t errlen);
void lmd_server_fini(lmd_server *s);

/* Run until SIGINT/SIGTERM; stops the motors and says goodbye. */
int lmd_server_run(lmd_server *s);

/* A connection on @p fd (-1: fed by hand). NULL when out of memory. */
lmd_conn *lmd_conn_add(lmd_server *s, int fd, const char *peer);
void lmd_conn_close(lmd_server *s, lmd_conn *c, const char *why);
/* Free the connections closed since the last call. */
void lmd_server_reap(lmd_server *s);

/* Bytes from the peer: frames are cut, decoded and handled. Returns 0,
 * or -1 when the connection must close (a fatal error was queued). */
int lmd_conn_feed(lmd_server *s, lmd_conn *c, const uint8_t *data, size_t len);

/* Queue a frame and try to write it at once. Returns 0 or -1 (close). */
int lmd_conn_send(lmd_server *s, lmd_conn *c, lmd_frame *f, lmd_kind kind);
/* Encode @p env for @p c and queue it. */
int lmd_conn_send_env(lmd_server *s, lmd_conn *c, struct Lm__Lasmap__Envelope *env, lmd_kind kind);
/* An Error reply; @p fatal also closes the connection after it. */
int lmd_conn_error(lmd_server *s, lmd_conn *c, uint32_t in_reply_to, int code, int fatal,
		   const char *holder, const char *fmt, ...) __attribute__((format(printf, 7, 8)));

/* session.c: one decoded message from @p c. */
int lmd_session_handle(lmd_server *s, lmd_conn *c, struct Lm__Lasmap__Envelope *env);
/* The motors' holder went away or gave them up: stop them. */
void lmd_session_release(lmd_server *s, lmd_conn *c, const char *why);

/* broadcast.c */
void lmd_broadcast_scans(lmd_server *s);
void lmd_broadcast_state(lmd_server *s);
void lmd_broadcast_laser_status(lmd_server *s);
void lmd_broadcast_motor_status(lmd_server *s);
/* The laser was set up again: answer the request, tell the subscribers. */
void lmd_broadcast_laser_config(lmd_server *s);
int lmd_send_state(lmd_server *s, lmd_conn *c);
int lmd_send_device_status(lmd_server *s, lmd_conn *c, unsigned device);
/* Fill the laser and motor descriptions of a Welcome / LaserInfo. */
struct Lm__Lasmap__LaserInfo;
struct Lm__Lasmap__MotorInfo;
void lmd_fill_laser_info(lmd_server *s, struct Lm__Lasmap__LaserInfo *li, char *model, size_t modellen);
void lmd_fill_motor_info(lmd_server *s, struct Lm__Lasmap__MotorInfo *mi);

/* sim-control.c: one command line of --sim-control; output on stdout. */
void lmd_sim_control_line(lmd_server *s, char *line);

#endif
