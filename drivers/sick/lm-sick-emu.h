/**
 * @file lm-sick-emu.h
 * @brief An LMS 2xx emulator on a pseudo-terminal, running on its own
 *        thread: tests, the `lms-emulator` program and the simulated robot
 *        server run it in-process. Part of drivers/sick (not installed).
 *
 * The emulator opens a pty pair and behaves like a scanner on the slave
 * side: power-on telegram and rate (9600 baud unless told otherwise),
 * the requests of lm-sick-emu-proto.h with their real reply lengths,
 * continuous output at the rate the mirror (75 Hz) and the line allow.
 * It honours baud switches: on Linux tcgetattr() on a pty master reports
 * the termios the host set on the slave, so the emulator reads the host's
 * rate there, garbles both directions while it differs from its own,
 * and paces its output at rate/10 bytes per second (8N1).
 */
#ifndef LM_SICK_EMU_H
#define LM_SICK_EMU_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/scan.h"
#include "lm-sick-b0.h"

LM_BEGIN_DECL

/**
 * A scan source: fill @p scan (its geometry is the scanner's current
 * variant, its maximum range the format's) with what the scanner sees
 * from @p pose, using lm_scan_set_range() and lm_scan_invalidate().
 * Called on the emulator's thread once per scan.
 * @return 0, or a negative status (the scan is then all "no echo")
 */
typedef int (*lm_sick_emu_source_fn)(void *payload, const lm_pose *pose,
				     lm_scan *scan);

/** Called on the emulator's thread when the last byte of scan telegram
 *  number @p scan_number (from 1) was written, at @p t_s (s, CLOCK_REALTIME). */
typedef void (*lm_sick_emu_sent_fn)(void *payload, uint64_t scan_number,
				    double t_s);

/** Start-up settings. */
typedef struct lm_sick_emu_options {
	long power_on_baud;    /**< rate at power-on: 9600, or a rate made
				    permanent (19200, 38400, 500000) */
	int streaming;         /**< 1: start streaming, like a scanner a previous
				    program left running */
	lm_sick_unit unit;     /**< unit of the stored configuration */
	const char *link_path; /**< if set, a symbolic link to the slave kept
				    up to date (a stable device name across
				    lm_sick_emu_reappear()) */
	lm_sick_emu_source_fn source; /**< NULL: lm_sick_emu_room_source() */
	void *source_payload;  /**< passed to @p source */
	lm_pose pose;          /**< initial pose (m, m, rad) */
	lm_sick_emu_sent_fn sent; /**< optional, see lm_sick_emu_sent_fn */
	void *sent_payload;    /**< passed to @p sent */
	double boot_s;         /**< delay before the power-on telegram after a
				    reset (s; a real LMS takes 30 s) */
} lm_sick_emu_options;

#define LM_SICK_EMU_OPTIONS_INIT \
	{ 9600, 0, LM_SICK_UNIT_CM, NULL, NULL, NULL, { 0.0, 0.0, 0.0 }, NULL, NULL, 0.5 }

/** Fault switches; they take effect at the next telegram boundary and
 *  restart the fault generator from @p seed, so a run is repeatable. */
typedef struct lm_sick_emu_faults {
	double corrupt;  /**< fraction of sent bytes replaced by another value */
	double drop;     /**< fraction of sent bytes left out */
	int nak_cmd;     /**< answer this request code with a NAK; -1: none */
	uint64_t seed;   /**< seed of the fault generator */
} lm_sick_emu_faults;

#define LM_SICK_EMU_FAULTS_INIT { 0.0, 0.0, -1, 1 }

/** What the emulator did. */
typedef struct lm_sick_emu_stats {
	uint64_t requests;     /**< well-formed requests received */
	uint64_t naks;         /**< NAKs sent */
	uint64_t scans;        /**< scan telegrams sent completely */
	uint64_t damaged_scans;/**< of those, telegrams with a corrupted or
				    dropped byte */
	uint64_t bytes_out;    /**< bytes written to the pty */
	uint64_t bytes_lost;   /**< bytes nobody read (pty full) */
	uint64_t garbled_in;   /**< bytes received at a wrong host rate */
	long baud;             /**< the scanner's rate (baud) */
	long host_baud;        /**< the rate the host set on the pty (baud) */
	int mode;              /**< operating mode (0x25, 0x24, ...) */
	int fov_deg;           /**< variant (deg) */
	int res_cdeg;          /**< variant (1/100 deg) */
	int unit;              /**< lm_sick_unit of the configuration */
	int present;           /**< 0 after lm_sick_emu_disappear() */
} lm_sick_emu_stats;

/** Opaque emulator. */
typedef struct lm_sick_emu lm_sick_emu;

/**
 * Open a pty, power the scanner on and start its thread.
 * @return 0, LM_EIO (no pty), LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_sick_emu_start(lm_sick_emu **out, const lm_sick_emu_options *o);

/** Stop the thread, close the pty, remove the link; NULL is ignored. */
LM_EXTERN(void) lm_sick_emu_free(lm_sick_emu *e);

/** The device a host opens: the link if one was asked for, else the
 *  slave's path (valid until the next lm_sick_emu_reappear()). */
LM_EXTERN(const char *) lm_sick_emu_path(const lm_sick_emu *e);

/** Move the scanner; the next scan is taken from @p pose. Thread-safe. */
LM_EXTERN(void) lm_sick_emu_set_pose(lm_sick_emu *e, const lm_pose *pose);

/** Change the fault switches (see lm_sick_emu_faults). Thread-safe. */
LM_EXTERN(void) lm_sick_emu_set_faults(lm_sick_emu *e, const lm_sick_emu_faults *f);

/** Send nothing for @p seconds from now (the scanner goes silent). */
LM_EXTERN(void) lm_sick_emu_stall(lm_sick_emu *e, double seconds);

/** Unplug: close the pty (the host's descriptor hangs up) and remove the
 *  link. Returns once done. */
LM_EXTERN(void) lm_sick_emu_disappear(lm_sick_emu *e);

/** Plug back in: a new pty, the link moved to it, the scanner powered on
 *  afresh. @return 0 or LM_EIO */
LM_EXTERN(int) lm_sick_emu_reappear(lm_sick_emu *e);

/** A consistent copy of the counters and state. */
LM_EXTERN(lm_sick_emu_stats) lm_sick_emu_stats_get(lm_sick_emu *e);

/** An analytic rectangular room: walls at x = xmin, xmax and y = ymin,
 *  ymax (m, world frame). */
typedef struct lm_sick_emu_room {
	double xmin, ymin, xmax, ymax; /**< (m) */
} lm_sick_emu_room;

/** The default room: 8 m by 6 m centred on the origin. */
#define LM_SICK_EMU_ROOM_INIT { -4.0, -3.0, 4.0, 3.0 }

/**
 * Source for an lm_sick_emu_room (payload): exact distances to the walls
 * from the pose, out of range beyond the format's maximum; a pose outside
 * the room sees nothing. A NULL payload is the default room.
 */
LM_EXTERN(int) lm_sick_emu_room_source(void *payload, const lm_pose *pose,
				       lm_scan *scan);

/**
 * Source for a ray caster (payload, an lm_raycaster from
 * lasmap/raycast.h): each beam is lm_raycast() from the pose up to the
 * format's maximum range; nothing within it reads as out of range.
 */
LM_EXTERN(int) lm_sick_emu_raycast_source(void *payload, const lm_pose *pose,
					  lm_scan *scan);

/** A scan set replayed scan after scan (lasmap/scanset.h). */
typedef struct lm_sick_emu_replay lm_sick_emu_replay;

/**
 * Open a scan set for replay.
 * @return 0, LM_EEMPTY (no scans), or lm_scanset_reader_open()'s errors
 */
LM_EXTERN(int) lm_sick_emu_replay_open(lm_sick_emu_replay **out, const char *path);
LM_EXTERN(void) lm_sick_emu_replay_free(lm_sick_emu_replay *p);
/** Scans handed out so far. */
LM_EXTERN(uint64_t) lm_sick_emu_replay_served(const lm_sick_emu_replay *p);

/**
 * Source for an lm_sick_emu_replay (payload): the next scan of the set,
 * from the first again after the last, whatever the pose. Each beam takes
 * the recorded ray nearest in bearing within half a beam step, so a 361-ray
 * recording also feeds the 181 and 100° variants; beams without one read
 * as no echo, +inf as out of range.
 */
LM_EXTERN(int) lm_sick_emu_replay_source(void *payload, const lm_pose *pose,
					 lm_scan *scan);

LM_END_DECL

#endif
