/**
 * @file lasmap/raycast.h
 * @brief Exact ray casting in a world's occupancy grid.
 *
 * A ray is traced through every cell it crosses (Amanatides–Woo grid
 * traversal) and stops where it enters the first occupied cell; the
 * result is the distance from the ray's origin to that point (m), or
 * +infinity ("no echo") when no occupied cell is entered within the
 * maximum range, or when the ray leaves the map first. Unknown cells do
 * not stop rays. A ray that starts inside an occupied cell returns 0; a
 * ray that starts off the map is traced from where it enters it.
 *
 * Boundaries: a point on the line between two cells belongs to the cell
 * above or to the right of it (coordinates are floored), so a ray running
 * exactly along a grid line travels in the row above it (or the column to
 * its right). A ray through a cell corner crosses into the neighbour
 * along x before the one along y.
 *
 * Speed: the caster keeps, for every cell, how far a ray may jump from any
 * point of that cell without reaching an occupied cell (from an exact
 * Euclidean distance transform), so long stretches of free space cost one
 * step; near obstacles it walks cell by cell. The jumps never pass an
 * occupied cell and the final distance is computed from the crossed cell
 * boundary exactly as the plain traversal computes it, so both give the
 * same double, bit for bit (tests/check_raycast.c checks it on many random
 * rays). The batch calls spread poses over threads.
 */
#ifndef LASMAP_RAYCAST_H
#define LASMAP_RAYCAST_H

#include "lasmap/common.h"
#include "lasmap/world.h"

LM_BEGIN_DECL

/** Opaque ray caster over one world (a snapshot: later edits of the
 *  world are not seen). */
typedef struct lm_raycaster lm_raycaster;

/** How rays are cast. */
typedef struct lm_raycast_options {
	int accelerate;   /**< 1: jump over free space (default); 0: plain
			       cell-by-cell traversal, the reference */
	unsigned threads; /**< threads for the batch calls; 0 = online CPUs */
} lm_raycast_options;

/** Defaults: accelerated, one thread per online CPU. */
#define LM_RAYCAST_OPTIONS_INIT { 1, 0 }

/**
 * Prepare a world for casting (copies its grid; the distance transform
 * takes a few tens of milliseconds on a 2000 × 2000 map).
 * @param out receives the caster (free with lm_raycaster_free())
 * @param world the map
 * @param opt options, or NULL for LM_RAYCAST_OPTIONS_INIT
 * @return 0, LM_EINVAL or LM_ENOMEM
 */
LM_EXTERN(int) lm_raycaster_new(lm_raycaster **out, const lm_world *world,
				const lm_raycast_options *opt);

/** Free a caster; NULL is ignored. */
LM_EXTERN(void) lm_raycaster_free(lm_raycaster *rc);

/** The number of threads the batch calls use (>= 1). */
LM_EXTERN(unsigned) lm_raycaster_threads(const lm_raycaster *rc);

/**
 * Cast one ray.
 * @param rc the caster
 * @param x origin (m, world frame)
 * @param y origin (m, world frame)
 * @param angle direction (rad, world frame, counter-clockwise from x)
 * @param max_range longest distance reported (m)
 * @return the distance (m), or +inf for no echo (also for non-finite
 *         arguments)
 */
LM_EXTERN(double) lm_raycast(const lm_raycaster *rc, double x, double y,
			     double angle, double max_range);

/**
 * Cast one ray cell by cell without jumps, whatever the options say: the
 * reference lm_raycast() must equal, and the baseline of bench/raycast.
 */
LM_EXTERN(double) lm_raycast_plain(const lm_raycaster *rc, double x,
				   double y, double angle, double max_range);

/**
 * Cast a fan of rays from each of @p n poses, spreading the poses over
 * the caster's threads: ray i of pose k points at
 * `poses[k].theta + start_angle + i * step`.
 * @param rc the caster
 * @param poses @p n sensor poses (m, m, rad, world frame)
 * @param n number of poses
 * @param rays rays per pose (>= 1)
 * @param start_angle angle of ray 0 in the sensor frame (rad)
 * @param step angle between rays (rad)
 * @param max_range (m, > 0)
 * @param ranges receives n × rays distances (m, +inf for no echo), the
 *        rays of pose 0 first
 * @return 0 or LM_EINVAL
 */
LM_EXTERN(int) lm_raycast_fans(const lm_raycaster *rc, const lm_pose *poses,
			       size_t n, size_t rays, double start_angle,
			       double step, double max_range, float *ranges);

LM_END_DECL

#endif
