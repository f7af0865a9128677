/* The client's internals, shared by its files (not installed). */
#ifndef LM_CLIENT_PRIVATE_H
#define LM_CLIENT_PRIVATE_H

#include <stdint.h>

#include "lasmap/client.h"
#include "lasmap.pb-c.h"

struct addrinfo;

/* The motion command in force, re-sent while holding the motors. */
typedef enum lm__motion {
	LM__MOTION_NONE = 0,
	LM__MOTION_VELOCITY,
	LM__MOTION_WHEELS,
	LM__MOTION_PAD
} lm__motion;

struct lm_client {
	lm_client_options opt;
	char *token;
	char *name;
	char *host;
	char *port;

	lm_client_state state;
	int fd;
	int tcp_up;          /* the TCP connection is established */
	int reconnecting;    /* the attempt in progress is a reconnection */
	int blocking_connect;/* lm_client_connect() is waiting */
	int attempt_status;  /* why the last attempt failed, 0 none */
	char attempt_text[256];
	struct addrinfo *ai; /* addresses of the attempt in progress */
	struct addrinfo *ai_next;
	lm_frame_reader *reader;

	uint8_t *out;        /* output buffer: [out_off, out_len) unsent */
	size_t out_off, out_len;
	size_t peer_max_frame;

	lm_client_event *q;  /* ring of queued events */
	size_t q_head, q_count, q_cap;

	uint32_t next_id, last_id;
	uint32_t acquire_id, release_id;
	uint32_t subscribe_id;  /* the last Subscribe, and what it asked */
	unsigned subscribe_bits;
	uint32_t resubscribe_id;/* ours, after a reconnection: no OK event */
	unsigned subs;
	int holds;
	int last_error;
	lm_client_server_info info;

	double last_rx, last_tx;     /* monotonic (s) */
	double deadline;             /* CONNECTING: give up at */
	double next_retry;           /* WAITING: try again at */
	double next_refresh;         /* motion refresh due at */
	int backoff_ms;
	uint64_t ping_nonce;

	lm__motion motion;
	double motion_a, motion_b;
	int motion_pad;

	unsigned long long server_dropped;  /* last Scan.dropped seen */
	unsigned long long dropped_total;
	unsigned long long dropped_unreported;
};

/* client.c */
double lm__client_now(void);
lm_client_event *lm__client_push(lm_client *c, lm_client_event_type type);
int lm__client_take_reply(lm_client *c, uint32_t id, int *rc);

/* client-conn.c */
int lm__client_send(lm_client *c, Lm__Lasmap__Envelope *env, int with_id);
int lm__client_start(lm_client *c);
void lm__client_lose(lm_client *c, int status, const char *fmt, ...)
	LM_PRINTF(3, 4);
void lm__client_close(lm_client *c, int polite);
int lm__client_flush_now(lm_client *c);

/* client-msg.c */
void lm__client_handle(lm_client *c, Lm__Lasmap__Envelope *env);
int lm__client_send_hello(lm_client *c);
int lm__client_send_motion(lm_client *c, lm__motion kind, double a, double b,
			   int pad, int with_id);
int lm__client_resend_motion(lm_client *c);

#endif
