/**
 * @file lasmap/lms-model.h
 * @brief A simulated SICK LMS 2xx: its scan geometry, range limit,
 *        quantisation and noise, on top of the ray caster.
 *
 * Geometry as the real scanner's: 181 or 361 beams over 180° (1° or 0.5°),
 * or 101, 201 or 401 beams over 100° (1°, 0.5°, 0.25°); beam 0 on the
 * right, angles counter-clockwise in the sensor frame (x forward), so a
 * 180° scan starts at -90° and a 100° scan at -50°. In mm mode the
 * scanner measures up to 8.191 m in 1 mm units; in cm mode up to 81.91 m
 * in 1 cm units. A reading is the exact ray-cast distance plus Gaussian
 * noise, rounded to the unit; readings at or beyond the maximum range,
 * and rays that hit nothing, are no echo (+inf).
 *
 * Noise is reproducible: scan number k (the caller's index, e.g. the
 * position of the pose in a scan set) draws from its own stream derived
 * from the seed and k, so a scan does not depend on which thread made it
 * or on the scans simulated before it.
 */
#ifndef LASMAP_LMS_MODEL_H
#define LASMAP_LMS_MODEL_H

#include <stdint.h>

#include "lasmap/common.h"
#include "lasmap/raycast.h"
#include "lasmap/scan.h"
#include "lasmap/scanset.h"

LM_BEGIN_DECL

/** Distance units of the LMS (measuring mode). */
typedef enum lm_lms_units {
	LM_LMS_MM = 0, /**< 1 mm steps, up to 8.191 m */
	LM_LMS_CM = 1  /**< 1 cm steps, up to 81.91 m */
} lm_lms_units;

/** Maximum range in mm mode (m). */
#define LM_LMS_MAX_RANGE_MM 8.191
/** Maximum range in cm mode (m). */
#define LM_LMS_MAX_RANGE_CM 81.91

/** The simulated scanner. */
typedef struct lm_lms_model {
	size_t beams;        /**< 181 or 361 (180°); 101, 201 or 401 (100°) */
	double fov_deg;      /**< field of view: 180 or 100 (°) */
	lm_lms_units units;  /**< LM_LMS_MM or LM_LMS_CM */
	double max_range_m;  /**< 0 = the units' maximum; a smaller value
				  clips the readings (m) */
	double noise_m;      /**< σ of the Gaussian range noise (m); 0 = none */
	uint64_t seed;       /**< seed of the noise streams */
} lm_lms_model;

/** Defaults: 361 beams over 180°, mm mode, σ = 0.01 m, seed 1. */
#define LM_LMS_MODEL_INIT { 361, 180.0, LM_LMS_MM, 0.0, 0.01, 1 }

/**
 * Check a model.
 * @return 0, or LM_EINVAL with a detail naming the bad field
 */
LM_EXTERN(int) lm_lms_model_check(const lm_lms_model *m);

/**
 * The scan geometry of a model, as a scan set header (count 0).
 * @param out receives rays, start angle (rad), step (rad), maximum range (m)
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_lms_model_geometry(lm_scanset_info *out,
				     const lm_lms_model *m);

/**
 * Simulate scans from @p n poses, spread over the caster's threads.
 * @param m the scanner
 * @param rc the world's ray caster
 * @param poses @p n sensor poses (world frame)
 * @param n number of poses
 * @param first_index noise stream of poses[0]; pose k uses
 *        first_index + k
 * @param ranges receives n × m->beams readings (m, +inf for no echo),
 *        the beams of pose 0 first, beam 0 on the right
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_lms_simulate(const lm_lms_model *m, const lm_raycaster *rc,
			       const lm_pose *poses, size_t n,
			       uint64_t first_index, float *ranges);

/**
 * Simulate one scan as an lm_scan (its pose set to @p pose; rays without
 * echo are LM_RAY_OUT_OF_RANGE).
 * @param out receives the scan
 * @param index noise stream of this scan
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_lms_simulate_scan(lm_scan **out, const lm_lms_model *m,
				    const lm_raycaster *rc,
				    const lm_pose *pose, uint64_t index);

LM_END_DECL

#endif
