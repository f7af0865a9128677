/* libm's calls the alignment's inner loops would make per point, inline
 * and faster: shared by the aligner and the scans' views. Not installed. */
#ifndef LM_BASE_FAST_MATH_H
#define LM_BASE_FAST_MATH_H

#include <math.h>

/* floor() as an integer, inline: libm's is a call on baseline x86-64.
 * For |x| below LONG_MAX. */
static inline long lm__ifloor(double x)
{
	long i = (long)x;

	return i - (x < (double)i);
}

/* atan2 to within 2.1e-6 rad, several times faster than libm's: enough to
 * find the ray a bearing falls on. Inline: the pairing of every point
 * of every least-squares iteration takes one, and a view every point of
 * its map. */
static inline double lm__atan2(double y, double x)
{
	double ax = __builtin_fabs(x), ay = __builtin_fabs(y);
	int zero = (ax == 0.0) & (ay == 0.0);
	double lo = ax < ay ? ax : ay, hi = ax < ay ? ay : ax, t, t2, r;

	/* Every test a selection, both sides computed, so that loops over
	 * points vectorize it (built without FP traps: the origin's 0/0 is
	 * computed and not returned). */
	t = lo / hi;
	t2 = t * t;
	/* Odd polynomial for atan on [0, 1] (error at most 2.01e-6 rad,
	 * near t = 0.97). */
	r = t * (0.99999726 + t2 * (-0.33317492 + t2 * (0.19807498 +
	      t2 * (-0.13233769 + t2 * (0.07962581 + t2 * (-0.03360036 +
	      t2 * 0.00681183))))));
	t = M_PI_2 - r;
	r = ay > ax ? t : r;
	t = M_PI - r;
	r = x < 0.0 ? t : r;
	r = y < 0.0 ? -r : r;
	return zero ? 0.0 : r;
}

/* A bound on |lm__atan2(y, x) - atan2(y, x)| (rad), with a margin, for
 * callers that must get libm's answer where it matters. */
#define LM__ATAN2_ERR 3e-6

#endif
