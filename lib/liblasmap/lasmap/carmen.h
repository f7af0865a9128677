/**
 * @file lasmap/carmen.h
 * @brief Reading CARMEN logs: FLASER, RLASER, ROBOTLASER1 and ODOM lines.
 *
 * The reader is count-driven: it reads the number of readings a line
 * announces and then the fields that follow, so lines that add or drop
 * trailing fields (old and new CARMEN versions) read the same. Comments
 * (#), PARAM, SYNC and unknown messages are skipped; a malformed line of a
 * known message is LM_EFORMAT with "file:line: what". gzip input is read
 * transparently.
 *
 * FLASER and RLASER carry no angles: the scan is taken to span 180° with
 * beam 0 at -90°, at 180°/(n-1) per step when n is odd (both ends, as a
 * SICK gives 181 or 361) and 180°/n when n is even (180 or 360, the last
 * ray dropped).
 */
#ifndef LASMAP_CARMEN_H
#define LASMAP_CARMEN_H

#include "lasmap/common.h"
#include "lasmap/scan.h"

LM_BEGIN_DECL

/** Kind of a CARMEN record. */
typedef enum lm_carmen_kind {
	LM_CARMEN_FLASER = 1,      /**< front laser, old format */
	LM_CARMEN_RLASER = 2,      /**< rear laser, old format */
	LM_CARMEN_ROBOTLASER1 = 3, /**< laser with its geometry and poses */
	LM_CARMEN_ODOM = 4         /**< odometry */
} lm_carmen_kind;

/** One record of a log. */
typedef struct lm_carmen_record {
	lm_carmen_kind kind;
	size_t line;             /**< line number in the file (1-based) */
	double timestamp;        /**< the IPC timestamp (s); NaN when absent */
	double logger_timestamp; /**< the logger's timestamp (s); NaN when absent */
	/** Lasers: the pose logged with the scan (FLASER/RLASER: x y theta;
	 *  ROBOTLASER1: laser_pose). ODOM: the odometry pose. (m, m, rad) */
	lm_pose pose;
	/** Lasers: the odometry pose (FLASER/RLASER: odom_x…; ROBOTLASER1:
	 *  robot_pose). ODOM: the same as pose. */
	lm_pose odom;
	double tv;               /**< ODOM, ROBOTLASER1: translational velocity (m/s) */
	double rv;               /**< ODOM, ROBOTLASER1: rotational velocity (rad/s) */
	/** Lasers: the scan, borrowed: valid until the next call of
	 *  lm_carmen_next() (lm_scan_copy() to keep it); NULL for ODOM. Its
	 *  pose and timestamp are set from the record. */
	const lm_scan *scan;
} lm_carmen_record;

/** Reader options. Initialise with LM_CARMEN_OPTIONS_INIT. */
typedef struct lm_carmen_options {
	unsigned int version; /**< LM_CARMEN_OPTIONS_VERSION */
	/** Readings at or beyond this are out of range for FLASER/RLASER,
	 *  which do not say their maximum (m): 80, below the 81.83/81.91 a
	 *  SICK in cm mode logs for "no return". ROBOTLASER1 gives its own. */
	double max_range_m;
} lm_carmen_options;

#define LM_CARMEN_OPTIONS_VERSION 1
#define LM_CARMEN_OPTIONS_INIT { LM_CARMEN_OPTIONS_VERSION, 80.0 }

/** Opaque log reader. */
typedef struct lm_carmen_reader lm_carmen_reader;

/**
 * Open a log (plain or gzip).
 * @param options NULL for the defaults
 */
LM_EXTERN(int) lm_carmen_open(lm_carmen_reader **out, const char *path,
			      const lm_carmen_options *options);

/**
 * Open one of @p parts runs of a plain (uncompressed) log, for reading
 * a log on several threads: the file is cut into runs of about equal
 * bytes and part @p part (0-based) reads the records of the lines that
 * start in its run. The parts together read each line once, in the
 * log's order part after part; line numbers (in records and messages)
 * are the whole file's. A part does not check the lines before its
 * run (part 0 does).
 * @param options NULL for the defaults
 * @return 0, LM_EINVAL (no such part), LM_EUNSUPPORTED (a gzip log: read
 *         it whole with lm_carmen_open()) or LM_EIO
 */
LM_EXTERN(int) lm_carmen_open_part(lm_carmen_reader **out, const char *path,
				   const lm_carmen_options *options, unsigned part,
				   unsigned parts);

/**
 * The next record.
 * @return 1 with *rec filled, 0 at the end of the log, or a negative
 *         status (LM_EFORMAT names the line)
 */
LM_EXTERN(int) lm_carmen_next(lm_carmen_reader *r, lm_carmen_record *rec);

/**
 * The next record as lm_carmen_next() reads it, with the same checks and
 * messages, but without building its scan (rec->scan is NULL): for a
 * pass over a log that needs only each scan's largest reading.
 * @param largest on success, a laser's largest reading that its scan
 *        would hold as valid (above 0 and below the maximum range), -1
 *        when none is and for ODOM
 * @return as lm_carmen_next()
 */
LM_EXTERN(int) lm_carmen_survey(lm_carmen_reader *r, lm_carmen_record *rec,
				double *largest);

/** Close; NULL is ignored. */
LM_EXTERN(void) lm_carmen_close(lm_carmen_reader *r);

/** Opaque log writer (a temporary file renamed on lm_carmen_writer_close()). */
typedef struct lm_carmen_writer lm_carmen_writer;

/** Reading written for a ray without a point: a SICK's "no return" in cm
 *  mode, which the reader's default takes as out of range. */
#define LM_CARMEN_NO_ECHO_M 81.91

/**
 * Start writing a log to @p path (replaced atomically on close).
 * @param comment a first "# ..." line, or NULL
 */
LM_EXTERN(int) lm_carmen_writer_open(lm_carmen_writer **out, const char *path,
				     const char *comment);

/** An ODOM line: the pose, zero velocities, the timestamp @p t_s (s). */
LM_EXTERN(int) lm_carmen_write_odom(lm_carmen_writer *w, double t_s,
				    const lm_pose *odom);

/**
 * A FLASER line of @p scan's readings (invalid rays as
 * LM_CARMEN_NO_ECHO_M; the scan should span 180° from -90°, which is what
 * the reader assumes), with @p pose as its x y theta and @p odom as its
 * odometry.
 */
LM_EXTERN(int) lm_carmen_write_flaser(lm_carmen_writer *w, double t_s,
				      const lm_scan *scan, const lm_pose *pose,
				      const lm_pose *odom);

/** Finish: flush, sync and rename into place. Frees @p w in any case. */
LM_EXTERN(int) lm_carmen_writer_close(lm_carmen_writer *w);

/** Abandon the log: the temporary file is removed. NULL is ignored. */
LM_EXTERN(void) lm_carmen_writer_abort(lm_carmen_writer *w);

LM_END_DECL

#endif
