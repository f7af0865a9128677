/* A view's points in its frame, vectorized. Most of a loop view's time
 * (mapping/mapper-worker.c: thousands of points each) was the bearing of
 * each point; branch-free here, so that GCC makes it four points at a
 * time on AVX2 and two on the baseline, picked at load time. No fused
 * multiply-add either way (AVX2 does not enable FMA), so every double is
 * the one the scalar code gives. The file is built with
 * -fno-trapping-math and -fno-math-errno (view.mk), which change no value:
 * they let the compiler compute lm__atan2()'s division and sqrt() for
 * every lane. */
#include "config.h"

#include <math.h>

#include "fast-math.h"
#include "scan-view.h"

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
	defined(__linux__)
__attribute__((target_clones("avx2", "default"), optimize("O3")))
#endif
static void points(double *restrict xy, double *restrict r, double *restrict a,
		   const lm_point *restrict p, size_t n, double ix, double iy, double c,
		   double sn)
{
	size_t i;

	for (i = 0; i < n; i++) {
		double x = ix + c * p[i].x - sn * p[i].y;
		double y = iy + sn * p[i].x + c * p[i].y;

		xy[2 * i] = x;
		xy[2 * i + 1] = y;
		r[i] = sqrt(x * x + y * y);
		a[i] = lm__atan2(y, x);
	}
}

void lm__view_points(double *xy, double *r, double *a, const lm_point *p, size_t n,
		     const lm_pose *inv, double c, double sn)
{
	points(xy, r, a, p, n, inv->x, inv->y, c, sn);
}

/* ray_of() for a full turn, branch-free: fmod(u, turn) is u less a turn
 * (exactly, as |u| is within one to two turns) where a lane needs it, and
 * the lanes beyond two turns are left to the caller. lm__round_away() and
 * lm__ifloor() are trunc() and floor() in doubles: the same integers. All
 * in doubles, flags too, and selects rather than || : GCC vectorizes
 * nothing less plain. */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
	defined(__linux__)
__attribute__((target_clones("avx2", "default"), optimize("O3")))
#endif
static void rays_of(double *restrict ray, const double *restrict a, size_t n,
		    double start, double step, double turn, double margin, double rays)
{
	size_t i;

	for (i = 0; i < n; i++) {
		double u = (a[i] - start) / step, au = fabs(u), f, k;
		double far = au < 2.0 * turn ? 0.0 : 1.0, near;

		u = au < turn ? u : u - copysign(turn, u);
		u = u < -0.5 ? u + turn : u;
		near = fabs(u) <= margin ? 1.0 : 0.0;
		near = fabs(u - turn) <= margin ? 1.0 : near;
		near = fabs(u - floor(u) - 0.5) <= margin ? 1.0 : near;
		au = fabs(u);
		f = trunc(au);
		f += au - f >= 0.5 ? 1.0 : 0.0;
		k = u < 0.0 ? -f : f;
		k = k == rays ? 0.0 : k;
		k = k < 0.0 ? -1.0 : k;
		k = k >= rays ? -1.0 : k;
		k = near > 0.0 ? -2.0 : k;
		ray[i] = far > 0.0 ? -2.0 : k;
	}
}

void lm__view_rays(double *ray, const double *a, size_t n, double start, double step,
		   double margin, size_t rays)
{
	rays_of(ray, a, n, start, step, 2.0 * M_PI / step, margin, (double)rays);
}
