/* Scan sets for the PCA tests, the evaluation and the benchmark: poses
 * on a grid over a world's free space, random free poses, and people
 * standing near the robot (occluded beams). */
#ifndef LM_TEST_PCA_SIM_H
#define LM_TEST_PCA_SIM_H

#include <lasmap.h>

/* Poses at the positions of lm_world_grid() (the lattice of step_m whose
 * points are at least clearance_m from any obstacle, its gaps filled, as
 * lasmap-sim grid lays them out), each at every heading_deg from 0
 * (position-major: all headings of the first position first). *out is
 * malloc'd; returns the count. */
size_t tu_grid_poses(const lm_world *w, double step_m, double heading_deg,
		     double clearance_m, lm_pose **out);

/* A uniformly random pose (tu_uniform) in free space at least
 * clearance_m from any obstacle, any heading. */
lm_pose tu_free_pose(const lm_world *w, double clearance_m);

/* A uniformly random pose between grid points: in free space at least
 * clearance_m from obstacles, inside a square of the step_m grid whose
 * four corners are grid positions of tu_grid_poses(), any heading. */
lm_pose tu_between_pose(const lm_world *w, double step_m, double clearance_m);

/* People near the robot: replace about share × n beams, in runs of 6 to
 * 18 neighbours (a person's width at 0.5 to 2 m), by a short range
 * drawn in [near_m, far_m] plus 1 cm noise, where that is nearer than
 * what the beam saw. Returns the beams covered. */
size_t tu_occlude(float *ranges, size_t n, double share, double near_m,
		  double far_m);

#endif
