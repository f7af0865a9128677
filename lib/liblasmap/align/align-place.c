/* Points placed by a pose and their bearings as ray indices, a block at a
 * time: the arithmetic of every projective pairing and visibility test,
 * written as plain loops over arrays so that it vectorizes. The values
 * are those of the scalar expressions they replace, operation for
 * operation (IEEE, no contraction: the AVX2 clone has no FMA), so that
 * every answer stays the same. */
#include "config.h"

#include <math.h>

#include "align-private.h"
#include "fast-math.h"
#include "lm-hot.h"

/* The loops in lanes (LM_LANES), built without traps or errno
 * (lanes.mk), so that lm__atan2()'s tests become selections. Static: GCC would export the dispatch of an extern clone whatever its
 * visibility. */
LM_LANES
static void place(lm__placed *b, const lm__surface *s, const lm_point *pts,
		  size_t n, size_t stride, const lm_pose *pose, double c, double sn)
{
	const double px = pose->x, py = pose->y, start = s->start_angle;
	size_t i;

	for (i = 0; i < n; i++) {
		double x = pts[i * stride].x, y = pts[i * stride].y;
		double qx = px + c * x - sn * y, qy = py + sn * x + c * y;

		b->x[i] = qx;
		b->y[i] = qy;
		b->rho[i] = sqrt(qx * qx + qy * qy);
		b->a[i] = lm__atan2(qy, qx) - start;
	}
}

void lm__place(lm__placed *b, const lm__surface *s, const lm_point *pts,
	       size_t n, size_t stride, const lm_pose *pose, double c, double sn)
{
	place(b, s, pts, n, stride, pose, c, sn);
}
