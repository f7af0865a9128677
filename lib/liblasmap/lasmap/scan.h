/**
 * @file lasmap/scan.h
 * @brief A laser scan: N rays with their ranges, a validity flag per ray,
 *        and the Cartesian points they give.
 *
 * Beam i points at `start_angle + i * step` (rad) in the sensor frame
 * (x forward, y left); for a SICK LMS 180° scan beam 0 is on the right,
 * at -pi/2. Ranges are the raw measurement; points are the scan's current
 * Cartesian coordinates, initially in the sensor frame, and move with
 * lm_scan_rotate() and friends. Invalid rays keep their flag and have
 * NaN points; they are never silently zero.
 */
#ifndef LASMAP_SCAN_H
#define LASMAP_SCAN_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** Most rays a scan may hold (a 270° scanner at 0.25°). */
#define LM_SCAN_MAX_RAYS 1081

/**
 * The farthest a scan's measurement may lie from its sensor (m): far
 * beyond any laser range finder (a SICK LMS 2xx reads at most 81.91 m),
 * near enough that what is computed from a scan stays small (alignment
 * histograms of a few million bins at most). A maximum range above it is
 * taken as this limit, so that a farther reading is LM_RAY_OUT_OF_RANGE;
 * point scans refuse a point farther than it from the sensor.
 */
#define LM_SCAN_RANGE_LIMIT_M 1000.0

/** Why a ray carries no usable point. */
typedef enum lm_ray_status {
	LM_RAY_VALID = 0,        /**< a measured point */
	LM_RAY_OUT_OF_RANGE = 1, /**< reading at or beyond the maximum range */
	LM_RAY_NO_ECHO = 2,      /**< nothing came back (zero reading) */
	LM_RAY_DAZZLE = 3,       /**< the sensor was dazzled */
	LM_RAY_FILTERED = 4      /**< removed by a filter (trim, projection) */
} lm_ray_status;

/** Opaque scan object. */
typedef struct lm_scan lm_scan;

/**
 * A polar scan of @p n rays, all initially LM_RAY_NO_ECHO.
 * @param out receives the new scan (caller frees with lm_scan_free())
 * @param n number of rays, 1..LM_SCAN_MAX_RAYS
 * @param start_angle angle of ray 0 in the sensor frame (rad)
 * @param step angle between consecutive rays (rad, > 0)
 * @param max_range readings at or beyond it are out of range (m, > 0,
 *        finite; above LM_SCAN_RANGE_LIMIT_M it is taken as that limit)
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_scan_new(lm_scan **out, size_t n, double start_angle,
			   double step, double max_range);

/**
 * A scan made of points only (the original's point format): every ray is
 * valid, its range and bearing derived from the point, and the scan is not
 * polar (lm_scan_is_polar() is 0).
 * @param out receives the new scan
 * @param points @p n points in the sensor frame (m), finite and at most
 *        LM_SCAN_RANGE_LIMIT_M from it (LM_EINVAL otherwise)
 * @param n 1..LM_SCAN_MAX_RAYS
 */
LM_EXTERN(int) lm_scan_new_points(lm_scan **out, const lm_point *points,
				  size_t n);

/**
 * A virtual scan: what a scanner at @p pose would see of a set of points
 * (a map): each ray takes the nearest of the points whose bearing is
 * within half a step of its own, the others see nothing (LM_RAY_NO_ECHO).
 * The rays keep the points themselves, not their projection onto the
 * ray's bearing, so no precision is lost; 360° views are allowed.
 * @param out receives the new polar scan (its pose is @p pose)
 * @param points @p n points in the frame @p pose is given in (m)
 * @param pose the virtual scanner's pose
 * @param rays, start_angle, step, max_range as lm_scan_new()
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_scan_new_view(lm_scan **out, const lm_point *points, size_t n,
				const lm_pose *pose, size_t rays,
				double start_angle, double step, double max_range);

/** A deep copy of @p s. */
LM_EXTERN(int) lm_scan_copy(lm_scan **out, const lm_scan *s);

/** Free a scan; NULL is ignored. */
LM_EXTERN(void) lm_scan_free(lm_scan *s);

/** Number of rays. */
LM_EXTERN(size_t) lm_scan_size(const lm_scan *s);
/** Number of rays whose status is LM_RAY_VALID. */
LM_EXTERN(size_t) lm_scan_valid_count(const lm_scan *s);
/** 1 if the rays are evenly spaced (start angle and step are known). */
LM_EXTERN(int) lm_scan_is_polar(const lm_scan *s);
/** Angle of ray 0 (rad); 0 for a non-polar scan. */
LM_EXTERN(double) lm_scan_start_angle(const lm_scan *s);
/** Angular step (rad); 0 for a non-polar scan. */
LM_EXTERN(double) lm_scan_step(const lm_scan *s);
/** Maximum range (m). */
LM_EXTERN(double) lm_scan_max_range(const lm_scan *s);

/**
 * Set the reading of ray @p i and recompute its point. A range in
 * (0, max_range) is valid; >= max_range or +inf is LM_RAY_OUT_OF_RANGE;
 * 0, negative or NaN is LM_RAY_NO_ECHO.
 * @return 0, or LM_EINVAL (bad index, non-polar scan)
 */
LM_EXTERN(int) lm_scan_set_range(lm_scan *s, size_t i, double range_m);

/** Set all @p n readings at once (n must equal lm_scan_size()). */
LM_EXTERN(int) lm_scan_set_ranges(lm_scan *s, const double *ranges_m,
				  size_t n);

/** Mark ray @p i invalid for @p why (not LM_RAY_VALID). */
LM_EXTERN(int) lm_scan_invalidate(lm_scan *s, size_t i, lm_ray_status why);

/** The raw reading of ray @p i (m); NaN for an index out of range. */
LM_EXTERN(double) lm_scan_range(const lm_scan *s, size_t i);
/** The bearing of ray @p i in the sensor frame (rad). */
LM_EXTERN(double) lm_scan_angle(const lm_scan *s, size_t i);
/** The status of ray @p i; LM_RAY_FILTERED for an index out of range. */
LM_EXTERN(lm_ray_status) lm_scan_status(const lm_scan *s, size_t i);
/** The current point of ray @p i (m); NaN coordinates when invalid. */
LM_EXTERN(lm_point) lm_scan_point(const lm_scan *s, size_t i);

/** The pose the scan was taken from (m, m, rad), in a frame of the caller's. */
LM_EXTERN(lm_pose) lm_scan_pose(const lm_scan *s);
LM_EXTERN(void) lm_scan_set_pose(lm_scan *s, const lm_pose *pose);
/** Timestamp (s); 0 unless set. */
LM_EXTERN(double) lm_scan_timestamp(const lm_scan *s);
LM_EXTERN(void) lm_scan_set_timestamp(lm_scan *s, double t_s);

/** Rotate the points about the origin by @p angle (rad, counter-clockwise). */
LM_EXTERN(void) lm_scan_rotate(lm_scan *s, double angle);
/** Translate the points by (@p dx, @p dy) (m). */
LM_EXTERN(void) lm_scan_translate(lm_scan *s, double dx, double dy);
/** Rotate, then translate the points: each point q becomes p ⊕ q. */
LM_EXTERN(void) lm_scan_transform(lm_scan *s, const lm_pose *p);
/** Put the points back where the readings place them (sensor frame). */
LM_EXTERN(void) lm_scan_reset_points(lm_scan *s);

/**
 * Bounding box of the valid points.
 * @return 0, or LM_EEMPTY when no ray is valid (out untouched)
 */
LM_EXTERN(int) lm_scan_bbox(lm_bbox *out, const lm_scan *s);

/**
 * The original's `trim_scan`: mark LM_RAY_FILTERED the points of @p s2
 * that lie behind the line joining the first and last valid points of
 * @p s1 (the side away from the bulk of @p s1's points), which @p s1
 * cannot have seen. Both scans must be in one frame.
 * @return the number of points filtered, or LM_EEMPTY if @p s1 has fewer
 *         than two valid points
 */
LM_EXTERN(int) lm_scan_trim(lm_scan *s2, const lm_scan *s1);

/**
 * The original's `projection_filter`, with a real visibility test: with
 * @p cur placed at @p estimate in the frame of @p ref, mark LM_RAY_FILTERED
 * the points of each scan that the other scanner could not have seen:
 * outside its field of view, or beyond its own reading along that bearing
 * by more than @p tolerance_m (occluded). Both scans must be polar and
 * hold their sensor-frame points.
 * @param ref the reference scan, filtered against @p cur
 * @param cur the current scan, filtered against @p ref
 * @param estimate pose of @p cur in the frame of @p ref
 * @param tolerance_m slack allowed behind a reading (m), e.g. 0.3
 * @return the number of points filtered in both scans, or LM_EINVAL
 */
LM_EXTERN(int) lm_scan_projection_filter(lm_scan *ref, lm_scan *cur,
					 const lm_pose *estimate,
					 double tolerance_m);

/* -------------------------------------------------------------- files */

/** File formats a scan is read from or written to. */
typedef enum lm_scan_format {
	LM_SCAN_FORMAT_AUTO = 0,  /**< detect on reading */
	LM_SCAN_FORMAT_POINTS = 1,/**< one "x y" per line (m), the original's */
	LM_SCAN_FORMAT_POLAR = 2  /**< a "POLAR N START_DEG STEP_DEG MAX_M" header,
				       then one line of N readings */
} lm_scan_format;

/**
 * Read a scan file (plain or gzip). Malformed input is LM_EFORMAT with
 * "file:line: what" in lm_error_detail(); the file must hold exactly one
 * scan.
 * @param out receives the new scan
 * @param path file to read
 * @param format LM_SCAN_FORMAT_AUTO to detect
 */
LM_EXTERN(int) lm_scan_load(lm_scan **out, const char *path,
			    lm_scan_format format);

/**
 * Write the valid points, one "x y" per line (m, '.' decimals), replacing
 * @p path atomically (the original's `write_scan_to_file`).
 */
LM_EXTERN(int) lm_scan_save_points(const lm_scan *s, const char *path);

/**
 * Append the valid points to @p path, creating it if missing (the
 * original's `append_scan_to_file`). The old contents and the new points
 * are written to a temporary file that replaces @p path, so a failure
 * leaves the old file as it was.
 */
LM_EXTERN(int) lm_scan_append_points(const lm_scan *s, const char *path);

/**
 * Write a polar scan: the header line, then the N readings (m); invalid
 * rays are written as the words `max`, `none`, `dazzle` or `filtered`.
 * @return 0, LM_EINVAL for a non-polar scan, or LM_EIO
 */
LM_EXTERN(int) lm_scan_save_polar(const lm_scan *s, const char *path);

LM_END_DECL

#endif
