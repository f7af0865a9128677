/**
 * @file lasmap/pose.h
 * @brief Composition and inversion of 2-D poses (REP-103 frames).
 */
#ifndef LASMAP_POSE_H
#define LASMAP_POSE_H

#include "lasmap/common.h"

LM_BEGIN_DECL

/** Wrap an angle to (-pi, pi] (rad). */
LM_EXTERN(double) lm_angle_wrap(double rad);

/**
 * Compose two poses: the pose @p b, given in the frame of @p a, expressed
 * in the frame @p a is given in (a ⊕ b).
 */
LM_EXTERN(lm_pose) lm_pose_compose(const lm_pose *a, const lm_pose *b);

/** The inverse pose: a ⊕ inverse(a) is the identity. */
LM_EXTERN(lm_pose) lm_pose_inverse(const lm_pose *a);

/** The pose of @p b in the frame of @p a (inverse(a) ⊕ b). */
LM_EXTERN(lm_pose) lm_pose_between(const lm_pose *a, const lm_pose *b);

/** Map a point given in the frame of @p p into the frame @p p is given in. */
LM_EXTERN(lm_point) lm_pose_apply(const lm_pose *p, lm_point q);

/**
 * Fuse two estimates of one pose by their information (inverse
 * covariance): the minimum of (x-a)ᵀA(x-a) + (x-b)ᵀB(x-b), angles taken
 * as the small difference between them. Where one estimate is
 * unconstrained (its information is small in some direction) the other
 * decides there.
 * @param out receives the fused pose
 * @param a, info_a first estimate and its row-major 3×3 information over
 *        (x, y, theta), in 1/m², 1/(m·rad), 1/rad²
 * @param b, info_b second estimate and its information
 * @return 0, or LM_EINVAL when A + B is singular (out untouched)
 */
LM_EXTERN(int) lm_pose_fuse(lm_pose *out, const lm_pose *a, const double info_a[9],
			    const lm_pose *b, const double info_b[9]);

LM_END_DECL

#endif
