/**
 * @file lasmap/common.h
 * @brief Declaration macros and the geometric base types shared by every
 *        liblasmap module.
 *
 * Frames follow REP-103: metres and radians, x forward, y left, angles
 * counter-clockwise.
 */
#ifndef LASMAP_COMMON_H
#define LASMAP_COMMON_H

#include <stddef.h>

#ifdef __cplusplus
#define LM_BEGIN_DECL extern "C" {
#define LM_END_DECL }
#else
#define LM_BEGIN_DECL
#define LM_END_DECL
#endif

#if defined(__GNUC__)
#define LM_EXTERN(type) extern __attribute__((visibility("default"))) type
#define LM_PRINTF(fmt, args) __attribute__((format(printf, fmt, args)))
#else
#define LM_EXTERN(type) extern type
#define LM_PRINTF(fmt, args)
#endif

LM_BEGIN_DECL

/** A point in a plane (m). */
typedef struct lm_point {
	double x; /**< (m) */
	double y; /**< (m) */
} lm_point;

/** A 2-D pose: position (m) and heading (rad, counter-clockwise). */
typedef struct lm_pose {
	double x;     /**< (m) */
	double y;     /**< (m) */
	double theta; /**< (rad) */
} lm_pose;

/** An axis-aligned bounding box (m); the original's `map_dim_t`. */
typedef struct lm_bbox {
	double xmin; /**< (m) */
	double ymin; /**< (m) */
	double xmax; /**< (m) */
	double ymax; /**< (m) */
} lm_bbox;

/** Degrees to radians. */
#define LM_DEG2RAD(d) ((d) * 0.017453292519943295)
/** Radians to degrees. */
#define LM_RAD2DEG(r) ((r) * 57.29577951308232)

LM_END_DECL

#endif
