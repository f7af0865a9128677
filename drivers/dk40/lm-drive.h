/**
 * @file lm-drive.h
 * @brief Differential-drive commands on an MD22: velocities (m/s, rad/s),
 *        the original navigation pad's commands, limits, and a deadman.
 *
 * Part of drivers/dk40 (not installed). The robot is differential: the
 * wheels of each side turn together (the original wired each side's two
 * motors in parallel on one MD22 channel). A command becomes a wheel
 * fraction per side, -1 (full reverse) .. +1 (full forward), limited to
 * the speed limit, then an MD22 output level `round(fraction x 128)`
 * clamped to -128..127: the original's `maxmotorspeed` of 128.
 *
 * Velocity commands (REP-103: v along x forward, w counter-clockwise):
 * left wheel = v - w b / 2, right wheel = v + w b / 2 (m/s), divided by the
 * maximum wheel speed; when a wheel would pass the limit both are scaled
 * down together, so the path's curvature is kept and only the pace drops.
 *
 * Pad commands (annex 4, motors.cc; speed as % of the maximum, p):
 * | command       | original callback       | left      | right     |
 * |---------------|-------------------------|-----------|-----------|
 * | FORWARD       | position_palante_cb     | p         | p         |
 * | BACK          | position_patras_cb      | -p        | -p        |
 * | FORWARD_LEFT  | position_turn_up_left_cb| c p       | p         |
 * | FORWARD_RIGHT | ..._turn_up_right_cb    | p         | c p       |
 * | BACK_LEFT     | ..._turn_down_left_cb   | -c p      | -p        |
 * | BACK_RIGHT    | ..._turn_down_right_cb  | -p        | -c p      |
 * | SPIN_LEFT     | ..._turnover_left_cb    | -p        | p         |
 * | SPIN_RIGHT    | ..._turnover_right_cb   | p         | -p        |
 * | STOP          | position_quieto_parao_cb| 0         | 0         |
 * with c = CURVE_PERCENT (0.50): one side at 100 % of the set speed, the
 * other at 50 %, so the robot curves toward the slower side (going back
 * too: the centre of the turn stays on that side).
 *
 * Deadman: a monitor thread stops the motors when no command has come for
 * `deadman_ms` (default 500 ms). A thread rather than a deadline checked
 * by a poll call, because the stop must happen exactly when the caller is
 * stuck (blocked on a dead network peer, busy in a long computation) and
 * so cannot call anything. Every motion command, and lm_drive_refresh(),
 * re-arms it; stop disarms it.
 *
 * Bus errors: any failed transfer makes the drive command stop at once
 * (retried by the monitor thread every 100 ms until it goes through) and
 * latches a fault: motion commands are refused until lm_drive_reset()
 * has re-initialised the MD22. Freeing the drive commands stop.
 *
 * Acceleration: the MD22 ramps its outputs by itself; the drive sets the
 * acceleration register at start (`accel`), so every change of speed,
 * stops included, follows that ramp.
 *
 * All functions are thread-safe.
 */
#ifndef LM_DRIVE_H
#define LM_DRIVE_H

#include "lasmap/common.h"
#include "lm-md22.h"

LM_BEGIN_DECL

/** The original's CURVE_PERCENT: the slower side's share in a curve. */
#define LM_DRIVE_CURVE_PERCENT 0.50
/** The original's maxmotorspeed: the output level of 100 % speed. */
#define LM_DRIVE_MAX_LEVEL 128

/** The navigation pad's commands. */
typedef enum lm_drive_pad_cmd {
	LM_DRIVE_PAD_STOP = 0,      /**< quieto_parao */
	LM_DRIVE_PAD_FORWARD,       /**< palante */
	LM_DRIVE_PAD_BACK,          /**< patras */
	LM_DRIVE_PAD_FORWARD_LEFT,  /**< turn_up_left */
	LM_DRIVE_PAD_FORWARD_RIGHT, /**< turn_up_right */
	LM_DRIVE_PAD_BACK_LEFT,     /**< turn_down_left */
	LM_DRIVE_PAD_BACK_RIGHT,    /**< turn_down_right */
	LM_DRIVE_PAD_SPIN_LEFT,     /**< turnover_left */
	LM_DRIVE_PAD_SPIN_RIGHT,    /**< turnover_right */
	LM_DRIVE_PAD_COUNT
} lm_drive_pad_cmd;

/** Configuration of a drive; start from LM_DRIVE_OPTIONS_INIT. */
typedef struct lm_drive_options {
	/** Distance between the left and right wheels' contact lines (m);
	 *  default 0.40. */
	double wheel_base_m;
	/** Wheel ground speed at full output, level 128 (m/s); default 0.50. */
	double max_wheel_speed_mps;
	/** Highest wheel fraction allowed, (0, 1]; default 1.0. */
	double speed_limit;
	/** The slower side's share in the pad's curves, [0, 1]; default
	 *  LM_DRIVE_CURVE_PERCENT. */
	double curve_percent;
	/** MD22 acceleration register set at start, 0..255: one output step
	 *  per accel x 64 us, so 0 -> full speed takes 128 x accel x 64 us;
	 *  default 20 (0.16 s from full speed to stop). */
	unsigned accel;
	/** Stop the motors when no command came for this long (ms),
	 *  20..60000; default 500. */
	unsigned deadman_ms;
	/** MD22 mode, LM_MD22_MODE_UNSIGNED (default) or _SIGNED. The default
	 *  is the MD22's power-up mode, so an MD22 that resets in a brown-out
	 *  still reads our bytes right instead of reversing. */
	lm_md22_mode mode;
	/** MD22 channel of the left wheels, 1 (default: the original's motor1
	 *  is IZQUIERDO) or 2; the right wheels are on the other. */
	int left_channel;
	/** Non-zero to reverse a side whose motors are wired backwards. */
	int invert_left;
	int invert_right;
} lm_drive_options;

/** Defaults (documented field by field above). */
#define LM_DRIVE_OPTIONS_INIT \
	{ 0.40, 0.50, 1.0, LM_DRIVE_CURVE_PERCENT, 20, 500, \
	  LM_MD22_MODE_UNSIGNED, 1, 0, 0 }

/** What the drive is doing. */
typedef struct lm_drive_status {
	double left;            /**< wheel fraction commanded, after limits (-1..1) */
	double right;           /**< wheel fraction commanded, after limits (-1..1) */
	int level_left;         /**< MD22 level written for the left side */
	int level_right;        /**< MD22 level written for the right side */
	double v_mps;           /**< the command as a velocity (m/s) */
	double w_radps;         /**< the command as a turn rate (rad/s, CCW) */
	int moving;             /**< a non-stop command is in force */
	int clamped;            /**< the last command was cut by the speed limit */
	unsigned long deadman_stops; /**< stops made by the deadman */
	int fault;              /**< 0, or the code of the bus error that halted the drive */
	char fault_detail[256]; /**< its detail ("" when none) */
} lm_drive_status;

/** Opaque drive. */
typedef struct lm_drive lm_drive;

/**
 * Start a drive: probe the MD22, set its mode and acceleration, command
 * stop, start the deadman thread.
 * @param out receives the drive (lm_drive_free())
 * @param md22 borrowed; must outlive the drive
 * @param opt options, or NULL for the defaults
 * @return 0, LM_EINVAL (options out of range: the detail names the field),
 *         LM_ENOMEM, LM_ERROR (thread), or the bus error of the set-up
 */
LM_EXTERN(int) lm_drive_new(lm_drive **out, lm_md22 *md22,
			    const lm_drive_options *opt);

/** Command stop (best effort), end the thread, free. NULL is ignored. */
LM_EXTERN(void) lm_drive_free(lm_drive *d);

/**
 * Drive at @p v_mps forward and @p w_radps counter-clockwise.
 * @return 0 (the status tells whether the limit cut it), LM_EINVAL (not
 *         finite), the latched fault, or the bus error (motors then
 *         commanded to stop)
 */
LM_EXTERN(int) lm_drive_velocity(lm_drive *d, double v_mps, double w_radps);

/**
 * A navigation-pad command at @p speed_percent of the maximum speed
 * (0..100; clamped). LM_DRIVE_PAD_STOP ignores the speed.
 */
LM_EXTERN(int) lm_drive_pad(lm_drive *d, lm_drive_pad_cmd cmd,
			    double speed_percent);

/** Set the wheel fractions directly (-1..1, then limited). */
LM_EXTERN(int) lm_drive_wheels(lm_drive *d, double left, double right);

/** Command stop and disarm the deadman. Allowed while a fault is latched. */
LM_EXTERN(int) lm_drive_stop(lm_drive *d);

/** Re-send the command in force and re-arm the deadman. */
LM_EXTERN(int) lm_drive_refresh(lm_drive *d);

/**
 * After a fault: probe the MD22 again, set mode and acceleration, command
 * stop and clear the fault.
 */
LM_EXTERN(int) lm_drive_reset(lm_drive *d);

/** A snapshot of the drive's state. */
LM_EXTERN(void) lm_drive_get_status(lm_drive *d, lm_drive_status *out);

/** The options the drive runs with. */
LM_EXTERN(void) lm_drive_get_options(const lm_drive *d,
				     lm_drive_options *out);

/**
 * Check options; the detail names the first bad field.
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_drive_options_check(const lm_drive_options *opt);

/**
 * The wheel fractions of a pad command (before the speed limit).
 * @param speed_percent 0..100 (clamped); NaN is LM_EINVAL
 * @param curve the slower side's share, e.g. LM_DRIVE_CURVE_PERCENT
 * @return 0 or LM_EINVAL (written only on success)
 */
LM_EXTERN(int) lm_drive_pad_wheels(lm_drive_pad_cmd cmd, double speed_percent,
				   double curve, double *left, double *right);

/**
 * The wheel fractions of a velocity, limited to opt->speed_limit by
 * scaling both wheels together.
 * @param clamped set to 1 if the limit cut the command, else 0; may be NULL
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_drive_velocity_wheels(const lm_drive_options *opt,
					double v_mps, double w_radps,
					double *left, double *right,
					int *clamped);

/** The velocity (m/s, rad/s) that wheel fractions give. */
LM_EXTERN(void) lm_drive_wheels_velocity(const lm_drive_options *opt,
					 double left, double right,
					 double *v_mps, double *w_radps);

/** The MD22 level of a wheel fraction: round(f x 128) in -128..127. */
LM_EXTERN(int) lm_drive_level(double fraction);

/** The command's English name ("forward", "spin-left", ...). */
LM_EXTERN(const char *) lm_drive_pad_name(lm_drive_pad_cmd cmd);

/**
 * A pad command from its English name or the original callback's
 * ("palante", "turn_up_left", "quieto_parao", ...).
 * @return 0 or LM_EINVAL (written only on success)
 */
LM_EXTERN(int) lm_drive_pad_parse(const char *name, lm_drive_pad_cmd *out);

LM_END_DECL

#endif
