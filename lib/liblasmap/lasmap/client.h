/**
 * @file lasmap/client.h
 * @brief A client of the robot server (lasmapd): connect, subscribe to the
 *        laser and the position device, receive scans and state without
 *        blocking, command the motors, survive a lost server.
 *
 * The client is a state machine driven by the caller: it owns one TCP
 * socket, which the caller watches (poll, a GLib main loop) for
 * lm_client_poll_events(), calling lm_client_process() when it is ready
 * and at the latest after lm_client_timeout_ms(). process() never blocks:
 * it reads what is there, decodes frames into a queue of events that
 * lm_client_next_event() hands out, flushes the output buffer, sends
 * keep-alives, re-sends the motion command in force and runs the
 * reconnection policy. The blocking helpers (lm_client_connect(),
 * lm_client_wait(), lm_client_request_wait(), lm_client_flush()) are that
 * loop with a deadline, for command-line tools.
 *
 * Sending never blocks: commands are encoded into a bounded output buffer
 * (lm_client_options.out_buffer_bytes) that process() flushes; a command
 * that does not fit is refused with LM_EBUSY, and nothing half-written is
 * ever queued. The event queue is bounded too: when it is full the oldest
 * scan is dropped (counted in the next LM_CLIENT_EV_DROPPED), never a
 * state, error or connection event.
 *
 * Keep-alive: the client sends a Ping when it has sent nothing for
 * keepalive_ms and declares the server lost when it has heard nothing for
 * server_timeout_ms (LM_CLIENT_EV_DISCONNECTED with LM_ETIMEOUT). With
 * the reconnect option on, a lost connection is retried after
 * reconnect_min_ms, doubling up to reconnect_max_ms, until it succeeds or
 * lm_client_disconnect() is called; after a reconnection the
 * subscriptions are restored but the motors are *not* re-acquired (the
 * robot must not start moving again by itself): the caller sees
 * LM_CLIENT_EV_CONNECTED with `reconnected` set and acquires again if it
 * wants. lm_client_reconnect() starts a reconnection at once.
 *
 * Motion: the server stops the motors when their holder sends nothing
 * for the deadman time (500 ms by default). While the client holds the
 * motors and the last motion command was not a stop, process() re-sends
 * it every motion_refresh_ms, so a pad command lasts until stop as on the
 * original's pad, and a caller that stops calling process() (hung, killed)
 * lets the deadman stop the robot.
 *
 * Thread-safety: an lm_client is not thread-safe; call it from one thread
 * at a time (the GUI's main loop). Distinct clients are independent.
 *
 * Example (blocking, error handling elided):
 * @code
 * lm_client *c;
 * lm_client_event ev = LM_CLIENT_EVENT_INIT;
 * lm_client_new(&c, "127.0.0.1:7780", NULL);
 * lm_client_connect(c, 5000);
 * lm_client_subscribe(c, LM_DEVICE_LASER);
 * while (lm_client_wait(c, 1000) == 0)
 *         while (lm_client_next_event(c, &ev) == 1) {
 *                 if (ev.type == LM_CLIENT_EV_SCAN)
 *                         use(ev.scan);   // owned by ev until cleared
 *                 lm_client_event_clear(&ev);
 *         }
 * lm_client_free(c);
 * @endcode
 */
#ifndef LASMAP_CLIENT_H
#define LASMAP_CLIENT_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lasmap/protocol.h"

LM_BEGIN_DECL

/** Configuration of a client; start from LM_CLIENT_OPTIONS_INIT. */
typedef struct lm_client_options {
	/** Shared secret sent in the Hello (copied); NULL or "" for none.
	 *  Default NULL. */
	const char *token;
	/** Name shown to other clients as the motors' holder (copied, at
	 *  most 64 bytes kept); default "liblasmap". */
	const char *client_name;
	/** Send a Ping after this long without sending (ms), 50..60000;
	 *  default 1000. */
	int keepalive_ms;
	/** The server is lost after this long without a byte from it (ms),
	 *  > keepalive_ms, ..600000; default 3000. */
	int server_timeout_ms;
	/** Largest frame accepted from the server (bytes),
	 *  1024..LM_PROTO_MAX_FRAME_LIMIT; default 1 MiB. */
	size_t max_frame_bytes;
	/** Output buffer bound (bytes), >= 4096; default 256 KiB. */
	size_t out_buffer_bytes;
	/** Events queued before the oldest scans are dropped, 4..65536;
	 *  default 256. */
	size_t max_events;
	/** Re-send the motion command in force this often while holding the
	 *  motors (ms); 0 never (the caller refreshes); default 200. */
	int motion_refresh_ms;
	/** Non-zero: reconnect by itself after a lost connection (see the
	 *  file's description); default 0. */
	int reconnect;
	/** First reconnection delay (ms), 10..; default 250. */
	int reconnect_min_ms;
	/** Longest reconnection delay (ms), >= reconnect_min_ms; default 5000. */
	int reconnect_max_ms;
	/** TCP connection plus Hello/Welcome deadline of a non-blocking or
	 *  automatic connection attempt (ms); default 5000. */
	int connect_timeout_ms;
} lm_client_options;

/** Defaults (documented field by field above). */
#define LM_CLIENT_OPTIONS_INIT \
	{ NULL, "liblasmap", 1000, 3000, 1u << 20, 256u << 10, 256, 200, \
	  0, 250, 5000, 5000 }

/** Check options; the detail names the first bad field.
 *  @return 0 or LM_EINVAL */
LM_EXTERN(int) lm_client_options_check(const lm_client_options *opt);

/** The laser's geometry and configuration (Welcome.laser, LaserInfo). */
typedef struct lm_client_laser {
	int available;            /**< the server can deliver scans now */
	char model[64];           /**< e.g. "LMS200;30106" ("" unknown) */
	unsigned rays;            /**< rays per scan */
	double start_angle_rad;   /**< bearing of ray 0 */
	double step_rad;          /**< between rays */
	double max_range_m;
	unsigned fov_deg;         /**< 180 or 100 */
	unsigned resolution_cdeg; /**< 100, 50 or 25 (1/100 deg) */
	lm_proto_units units;
	double scan_rate_hz;
	unsigned baud;
} lm_client_laser;

/** The motors' geometry (Welcome.motors). */
typedef struct lm_client_motors {
	double wheel_base_m;
	double max_wheel_speed_mps;
	double speed_limit;     /**< highest wheel fraction (0, 1] */
	double curve_percent;   /**< slower side's share in pad curves */
} lm_client_motors;

/** What the server said in its Welcome. */
typedef struct lm_client_server_info {
	unsigned protocol_version;
	char server_name[64];
	unsigned client_id;
	unsigned max_frame_bytes;      /**< frames to the server */
	unsigned max_clients;
	unsigned max_message_rate_hz;
	unsigned idle_timeout_ms;
	unsigned deadman_ms;
	unsigned position_rate_hz;
	unsigned scan_queue;
	lm_robot_kind robot;
	int has_laser;
	lm_client_laser laser;
	int has_motors;
	lm_client_motors motors;
} lm_client_server_info;

/** The position device's state (PositionState). */
typedef struct lm_client_position {
	double timestamp_s;       /**< Unix time (s) */
	lm_pose odometry;         /**< wheel odometry (m, m, rad) */
	double v_mps;
	double w_radps;
	double left_percent;      /**< wheel command after limits */
	double right_percent;
	char holder[65];          /**< holder's client_name, "" nobody */
	unsigned holder_id;       /**< its client_id, 0 nobody */
	int you_hold;             /**< this client holds the motors */
	int moving;
	int deadman_armed;
	unsigned deadman_ms;
	unsigned long long deadman_stops;
	int bus_ok;
	char bus_fault[256];      /**< "" none */
	int clamped;
	unsigned long long seq;
} lm_client_position;

/** What lm_client_next_event() gives. */
typedef enum lm_client_event_type {
	LM_CLIENT_EV_NONE = 0,
	/** The Welcome came: `server` is filled; `reconnected` is 1 after an
	 *  automatic or lm_client_reconnect() reconnection. */
	LM_CLIENT_EV_CONNECTED,
	/** The connection ended: `status` says why (LM_ETIMEOUT lost server,
	 *  LM_EIO socket error or closed, LM_EPROTO protocol error, the
	 *  mapped error of a fatal Error), `text` the detail; `reconnect_ms`
	 *  is the delay before the next automatic attempt, -1 none. */
	LM_CLIENT_EV_DISCONNECTED,
	/** A scan: `scan` (owned by the event) with timestamp and odometry
	 *  pose set, `scan_info` its metadata. */
	LM_CLIENT_EV_SCAN,
	/** A position state: `position`. */
	LM_CLIENT_EV_POSITION,
	/** The laser's configuration changed: `laser`. */
	LM_CLIENT_EV_LASER,
	/** A request succeeded: `request` is its id. */
	LM_CLIENT_EV_OK,
	/** The server reported an error: `error` (lm_proto_error), `status`
	 *  (lm_proto_error_status()), `text`, `holder` for motors-held,
	 *  `request` the failed request's id (0: not tied to one), `fatal`. */
	LM_CLIENT_EV_ERROR,
	/** Scans were lost: `dropped` since the last such event (by the
	 *  server for this slow client, or by the full local queue),
	 *  `dropped_total` since the connection began. */
	LM_CLIENT_EV_DROPPED,
	/** A device became available or not: `device` (one lm_proto_device
	 *  flag), `available`, `text`. */
	LM_CLIENT_EV_DEVICE
} lm_client_event_type;

/** Metadata of a scan event. */
typedef struct lm_client_scan_info {
	unsigned long long seq;      /**< the server's scan counter */
	double timestamp_s;          /**< acquisition, Unix time */
	double telegram_rx_mono_s;   /**< server CLOCK_MONOTONIC at the
					  telegram's arrival; 0 unknown */
	double received_mono_s;      /**< client CLOCK_MONOTONIC when the
					  frame was decoded */
	int has_odometry;            /**< the scan's pose is the odometry */
	unsigned long long server_dropped; /**< Scan.dropped (cumulative) */
	unsigned telegram_index;
} lm_client_scan_info;

/** An event. Clear it with lm_client_event_clear() before reuse. */
typedef struct lm_client_event {
	lm_client_event_type type;
	uint32_t request;          /**< OK, ERROR: the request's id */
	int status;                /**< ERROR, DISCONNECTED: an lm_status */
	int error;                 /**< ERROR: an lm_proto_error */
	int fatal;                 /**< ERROR: the server closes after it */
	char text[256];            /**< ERROR, DISCONNECTED, DEVICE */
	char holder[65];           /**< ERROR motors-held: the holder */
	int reconnected;           /**< CONNECTED */
	int reconnect_ms;          /**< DISCONNECTED */
	int device;                /**< DEVICE */
	int available;             /**< DEVICE */
	unsigned long long dropped;        /**< DROPPED */
	unsigned long long dropped_total;  /**< DROPPED */
	lm_scan *scan;             /**< SCAN: owned; take it by setting NULL */
	lm_client_scan_info scan_info;     /**< SCAN */
	lm_client_position position;       /**< POSITION */
	lm_client_laser laser;             /**< LASER */
	lm_client_server_info server;      /**< CONNECTED */
} lm_client_event;

/** An empty event. */
#define LM_CLIENT_EVENT_INIT { LM_CLIENT_EV_NONE }

/** Free what an event owns (its scan) and make it empty. */
LM_EXTERN(void) lm_client_event_clear(lm_client_event *ev);

/** Connection state. */
typedef enum lm_client_state {
	LM_CLIENT_IDLE = 0,      /**< not connected, nothing scheduled */
	LM_CLIENT_CONNECTING,    /**< TCP connect or Hello in progress */
	LM_CLIENT_READY,         /**< welcomed: requests are accepted */
	LM_CLIENT_WAITING        /**< lost, an automatic retry is scheduled */
} lm_client_state;

/** Opaque client. */
typedef struct lm_client lm_client;

/**
 * A client of @p server, not yet connected.
 * @param server "HOST:PORT", "HOST" (port LM_PROTO_DEFAULT_PORT) or
 *        "[IPV6]:PORT"; HOST is a name or a numeric address
 * @param opt options (copied), or NULL for the defaults
 * @return 0, LM_EINVAL (bad address or options: the detail says which)
 *         or LM_ENOMEM
 */
LM_EXTERN(int) lm_client_new(lm_client **out, const char *server,
			     const lm_client_options *opt);

/** Close (best effort: a Stop if holding the motors, then Bye, without
 *  blocking) and free. NULL is ignored. */
LM_EXTERN(void) lm_client_free(lm_client *c);

/**
 * Connect and be welcomed, blocking at most @p timeout_ms. Name
 * resolution happens here (getaddrinfo, which may itself block).
 * @return 0, LM_ETIMEOUT, LM_EIO (refused, unreachable, closed),
 *         LM_EPROTO (bad version, malformed reply), LM_EINVAL (bad
 *         token: lm_client_last_error() is LM_PROTO_ERR_BAD_TOKEN), or the
 *         mapped status of another Error; the detail has the server's text
 */
LM_EXTERN(int) lm_client_connect(lm_client *c, int timeout_ms);

/**
 * Begin connecting without blocking (after resolving the name, which
 * may block): the caller then polls lm_client_fd() and calls
 * lm_client_process() until LM_CLIENT_EV_CONNECTED or
 * LM_CLIENT_EV_DISCONNECTED comes (within connect_timeout_ms).
 * @return 0 (in progress), or the error of an immediate failure
 */
LM_EXTERN(int) lm_client_connect_start(lm_client *c);

/**
 * Drop the connection, if any, and start a new non-blocking attempt now
 * (backoff reset). Subscriptions are restored once welcomed; the motors
 * are not re-acquired.
 */
LM_EXTERN(int) lm_client_reconnect(lm_client *c);

/** Stop (if holding the motors) and Bye, best effort without blocking,
 *  then close; no automatic reconnection follows. State becomes IDLE. */
LM_EXTERN(void) lm_client_disconnect(lm_client *c);

/** The state. */
LM_EXTERN(lm_client_state) lm_client_get_state(const lm_client *c);

/** The socket to watch, or -1 when there is none (IDLE, WAITING). */
LM_EXTERN(int) lm_client_fd(const lm_client *c);

/** The poll(2) events to watch lm_client_fd() for: POLLIN, plus POLLOUT
 *  while connecting or while output is buffered. */
LM_EXTERN(short) lm_client_poll_events(const lm_client *c);

/** Milliseconds until lm_client_process() has timed work (keep-alive,
 *  motion refresh, server timeout, reconnection); -1 none. */
LM_EXTERN(int) lm_client_timeout_ms(const lm_client *c);

/**
 * Do all that can be done without blocking: complete a connection,
 * read and decode what has arrived, flush output, timed work. A lost
 * connection is not an error of this call: it becomes an event.
 * @return 0, or LM_ENOMEM
 */
LM_EXTERN(int) lm_client_process(lm_client *c);

/**
 * Block (poll + process) until an event is queued or @p timeout_ms
 * passes; returns at once when one already is.
 * @param timeout_ms -1 for no limit
 * @return 0 (an event is queued), LM_ETIMEOUT, or LM_ENODEV when IDLE
 *         with nothing queued (nothing could ever come)
 */
LM_EXTERN(int) lm_client_wait(lm_client *c, int timeout_ms);

/**
 * Take the oldest queued event.
 * @param ev cleared first (lm_client_event_clear()), then filled
 * @return 1 (an event), 0 (none)
 */
LM_EXTERN(int) lm_client_next_event(lm_client *c, lm_client_event *ev);

/** Events queued. */
LM_EXTERN(size_t) lm_client_pending_events(const lm_client *c);

/** The server's Welcome of the current connection.
 *  @return 0 or LM_ENODEV (not READY) */
LM_EXTERN(int) lm_client_get_server_info(lm_client_server_info *out,
					 const lm_client *c);

/** The lm_proto_error of the last Error received (0 none). */
LM_EXTERN(int) lm_client_last_error(const lm_client *c);

/* ---------------------------------------------------------------- requests
 *
 * Every request below is encoded and queued at once and flushed by
 * process(); each gets a new request id (lm_client_last_request()) that
 * the server's LM_CLIENT_EV_OK or LM_CLIENT_EV_ERROR carries back. They
 * return 0 (queued), LM_ENODEV (not READY), LM_EINVAL (a value not
 * finite or out of range) or LM_EBUSY (the output buffer is full).
 */

/** Subscribe to devices (LM_DEVICE_LASER | LM_DEVICE_POSITION). */
LM_EXTERN(int) lm_client_subscribe(lm_client *c, unsigned devices);
/** Unsubscribe from devices. */
LM_EXTERN(int) lm_client_unsubscribe(lm_client *c, unsigned devices);
/** The devices subscribed to (restored on reconnection). */
LM_EXTERN(unsigned) lm_client_subscriptions(const lm_client *c);

/** Ask for the motors (an error names the holder if someone has them). */
LM_EXTERN(int) lm_client_acquire_motors(lm_client *c);
/** Give the motors back (the server stops them first). */
LM_EXTERN(int) lm_client_release_motors(lm_client *c);
/** 1 if the last PositionState or Ok to an acquire said we hold them. */
LM_EXTERN(int) lm_client_holds_motors(const lm_client *c);

/** Drive at @p v_mps forward, @p w_radps counter-clockwise (as Stage). */
LM_EXTERN(int) lm_client_velocity(lm_client *c, double v_mps, double w_radps);
/** Set each side's wheels, percent of full speed, -100..100. */
LM_EXTERN(int) lm_client_wheels(lm_client *c, double left_percent,
				double right_percent);
/** A navigation-pad command at @p speed_percent (0..100) of the maximum;
 *  LM_PAD_STOP ignores the speed. */
LM_EXTERN(int) lm_client_pad(lm_client *c, lm_pad_cmd cmd,
			     double speed_percent);
/** Stop the motors (ends the motion refresh). */
LM_EXTERN(int) lm_client_stop(lm_client *c);

/** Laser settings to request; 0 fields keep the current value. */
typedef struct lm_client_laser_config {
	unsigned resolution_cdeg; /**< 100, 50, 25 (25 needs fov 100) */
	lm_proto_units units;
	unsigned fov_deg;         /**< 180 or 100 */
} lm_client_laser_config;

/** Reconfigure the laser; subscribers then get LM_CLIENT_EV_LASER. */
LM_EXTERN(int) lm_client_set_laser(lm_client *c,
				   const lm_client_laser_config *cfg);

/** A Ping now (the Pong only refreshes the server timeout). */
LM_EXTERN(int) lm_client_ping(lm_client *c);

/** The id given to the last request queued (0 before any). */
LM_EXTERN(uint32_t) lm_client_last_request(const lm_client *c);

/**
 * Block until the server answers request @p id (its OK or ERROR event is
 * consumed here; other events stay queued in order).
 * @return 0 (Ok), the mapped status of its Error (the detail has the
 *         server's text; LM_EBUSY for motors held by someone else),
 *         LM_ETIMEOUT, or LM_EIO/LM_ETIMEOUT when the connection is lost
 */
LM_EXTERN(int) lm_client_request_wait(lm_client *c, uint32_t id,
				      int timeout_ms);

/** Block until the output buffer is empty.
 *  @return 0, LM_ETIMEOUT, or LM_ENODEV when the connection is gone */
LM_EXTERN(int) lm_client_flush(lm_client *c, int timeout_ms);

LM_END_DECL

#endif
