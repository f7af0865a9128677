/**
 * @file lm-sick.h
 * @brief SICK LMS 200/211/221/291 driver over a serial port: finds the
 *        scanner's rate, switches to the one asked for, sets the variant
 *        and the measuring units, streams scans, and gives them as
 *        lm_scan objects through a blocking call or a descriptor for a
 *        poll() loop. Part of drivers/sick (a convenience library the
 *        robot server links; not installed).
 *
 * Scans are in the sensor frame (REP-103): beam 0 on the right (-90° for
 * a 180° field), ranges in metres, the reserved codes as invalid rays,
 * and the time the telegram's last byte arrived as timestamp (s since
 * the epoch, CLOCK_REALTIME: the read's time, less the line time of the
 * bytes read after it). One lm_sick is used by one thread.
 */
#ifndef LM_SICK_H
#define LM_SICK_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lm-sick-b0.h"

LM_BEGIN_DECL

/** Measuring units and range (configuration blocks D and E). */
typedef enum lm_sick_units {
	LM_SICK_UNITS_CM_80M = 0, /**< 1 cm steps, 81.83 m (the original's range_res 10) */
	LM_SICK_UNITS_MM_8M = 1   /**< 1 mm steps, 8.183 m */
} lm_sick_units;

/** How to set the scanner up. */
typedef struct lm_sick_options {
	long baud;        /**< rate to run at: 9600, 19200, 38400 or 500000 */
	int fov_deg;      /**< field of view: 180 or 100 (deg) */
	int res_cdeg;     /**< step: 100, 50, or 25 with 100° (1/100 deg) */
	lm_sick_units units; /**< distance unit and range */
	int interlaced;   /**< 1: stream each revolution (mode 0x2A) and
			       assemble the interlaced scans here; at 0.5° and
			       0.25° only at 500000 baud, the one rate that
			       carries a telegram per revolution */
	int realtime_indices; /**< 1: ask for telegram indices, which count
				   the telegrams lost exactly */
	int timeout_ms;   /**< reply timeout of ordinary requests (ms) */
	int settle_ms;    /**< pause after a baud switch (ms) */
	int restore;      /**< 1: on close, stop the output and put the
			       scanner back at the rate it was found at */
} lm_sick_options;

/** 38400 baud, 180°/0.5°, cm/80 m (the original's Player settings),
 *  real-time indices on, 500 ms replies, 100 ms settling, restore. */
#define LM_SICK_OPTIONS_INIT \
	{ 38400, 180, 50, LM_SICK_UNITS_CM_80M, 0, 1, 500, 100, 1 }

/** What the driver knows about the scanner after initialisation. */
typedef struct lm_sick_info {
	char type[32];        /**< type string (request 0x3A), e.g. "LMS200;30106..." */
	long found_baud;      /**< rate the scanner was at when found (baud) */
	long baud;            /**< rate in use (baud) */
	lm_sick_format format;/**< variant, unit and measuring mode in use */
	int status_mode;      /**< operating mode in the status reply (0x31) */
	int status_unit;      /**< unit in the status reply */
	long status_baud;     /**< rate in the status reply (baud) */
} lm_sick_info;

/** Counters of what came in and what was thrown away. */
typedef struct lm_sick_stats {
	uint64_t bytes;          /**< bytes read */
	uint64_t telegrams;      /**< telegrams with a good CRC */
	uint64_t scans;          /**< scans delivered */
	uint64_t dropped_telegrams; /**< telegrams lost: counted from the
				     telegram indices when they are on, else
				     frames that failed the CRC */
	uint64_t bad_frames;     /**< frames that failed the CRC */
	uint64_t dropped_bytes;  /**< bytes discarded while resynchronising */
	uint64_t rejected;       /**< telegrams with a good CRC whose content
				      did not fit the set-up */
	uint64_t incomplete;     /**< interlaced scans missing a part */
	uint64_t overruns;       /**< scans discarded because nobody took them */
	uint64_t reconnects;     /**< successful lm_sick_reconnect() calls */
} lm_sick_stats;

/** Opaque driver. */
typedef struct lm_sick lm_sick;

/**
 * Open @p device and initialise the scanner: find its rate (the one asked
 * for, then 9600, 38400, 19200 and 500000), switch it to @p o->baud, set
 * the variant and, if they differ, the measuring mode and unit (setup
 * mode with the default password, configuration write), and start
 * continuous output.
 * @param out receives the driver
 * @param device e.g. "/dev/ttyS0" or an emulator's pty
 * @param o options, or NULL for LM_SICK_OPTIONS_INIT
 * @return 0; LM_EBUSY (port busy), LM_ENODEV (no such device),
 *         LM_ETIMEOUT ("no reply at any baud rate", or no reply to a
 *         request), LM_EPROTO ("NAK for command 0x3B", a refused variant
 *         or password), LM_EINVAL, LM_EIO; the detail names the device
 */
LM_EXTERN(int) lm_sick_open(lm_sick **out, const char *device,
			    const lm_sick_options *o);

/** Stop the output and restore the scanner's rate and the port's
 *  settings (when lm_sick_options.restore), then close; NULL is ignored. */
LM_EXTERN(void) lm_sick_close(lm_sick *s);

/**
 * The next scan, waiting up to @p timeout_ms (< 0: forever).
 * @param out receives a scan the caller frees
 * @return 0, LM_ETIMEOUT, or LM_ENODEV when the device went away
 *         ("device unplugged"; see lm_sick_reconnect())
 */
LM_EXTERN(int) lm_sick_read_scan(lm_scan **out, lm_sick *s, int timeout_ms);

/** The descriptor to poll for POLLIN; it changes after
 *  lm_sick_reconnect(). -1 while disconnected. */
LM_EXTERN(int) lm_sick_fd(const lm_sick *s);

/**
 * Read what the port holds without blocking and decode it.
 * @return the number of scans waiting (>= 0), or LM_ENODEV
 */
LM_EXTERN(int) lm_sick_pump(lm_sick *s);

/** Take the oldest waiting scan. @return 0, or LM_EEMPTY */
LM_EXTERN(int) lm_sick_pop_scan(lm_scan **out, lm_sick *s);

/**
 * Re-open the device and initialise the scanner again, trying every
 * 200 ms for up to @p timeout_ms, e.g. after LM_ENODEV.
 * @return 0, or the last attempt's status
 */
LM_EXTERN(int) lm_sick_reconnect(lm_sick *s, int timeout_ms);

/** What initialisation found. */
LM_EXTERN(const lm_sick_info *) lm_sick_info_get(const lm_sick *s);

/** The counters so far. */
LM_EXTERN(lm_sick_stats) lm_sick_stats_get(const lm_sick *s);

LM_END_DECL

#endif
