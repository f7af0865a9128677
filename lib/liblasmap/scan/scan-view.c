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
#include "lm-hot.h"

LM_LANES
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

/* A scan's points at its pose (c, sn its cosine and sine): lm__view_of()'s
 * sums of old. */
LM_LANES
static void placed(lm_point *restrict w, const lm_point *restrict p, size_t n, double px,
		   double py, double c, double sn)
{
	size_t i;

	for (i = 0; i < n; i++) {
		w[i].x = px + c * p[i].x - sn * p[i].y;
		w[i].y = py + sn * p[i].x + c * p[i].y;
	}
}

/* The range NaN where the ray holds no point, so that no ray takes it:
 * a loop of its own, as one with bytes among the doubles is vectorized
 * 32 points at a time and leaves most of a scan to its scalar tail. */
LM_LANES
static void unseen(double *restrict r, const unsigned char *restrict status, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++)
		r[i] = status[i] == LM_RAY_VALID ? r[i] : NAN;
}

void lm__view_scan_points(double *xy, double *r, double *a, const lm_point *p,
			  const unsigned char *status, size_t n, const lm_pose *at,
			  double c, double sn, const lm_pose *inv, double ic, double isn)
{
	lm_point w[256];
	size_t i0;

	for (i0 = 0; i0 < n; i0 += 256) {
		size_t nb = n - i0 < 256 ? n - i0 : 256;

		placed(w, p + i0, nb, at->x, at->y, c, sn);
		points(xy + 2 * i0, r + i0, a + i0, w, nb, inv->x, inv->y, ic, isn);
		unseen(r + i0, status + i0, nb);
	}
}

/* ray_of() for a full turn, branch-free: fmod(u, turn) is u less a turn
 * (exactly, as |u| is within one to two turns) where a lane needs it, and
 * the lanes beyond two turns are left to the caller. lm__round_away() and
 * lm__ifloor() are trunc() and floor() in doubles: the same integers. All
 * in doubles, flags too, and selects rather than || : GCC vectorizes
 * nothing less plain. A range r[i] that is not within (1 mm, max_range)
 * gives -1 first: no ray takes its point. */
LM_LANES
static void rays_of(double *restrict ray, const double *restrict a,
		    const double *restrict r, size_t n, double start, double step,
		    double turn, double margin, double rays, double max_range)
{
	size_t i;

	for (i = 0; i < n; i++) {
		double u = (a[i] - start) / step, au = fabs(u), f, k;
		double in = r[i] > 1e-3 ? (r[i] < max_range ? 1.0 : 0.0) : 0.0;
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
		k = far > 0.0 ? -2.0 : k;
		ray[i] = in > 0.0 ? k : -1.0;
	}
}

void lm__view_rays(double *ray, const double *a, const double *r, size_t n, double start,
		   double step, double margin, size_t rays, double max_range)
{
	rays_of(ray, a, r, n, start, step, 2.0 * M_PI / step, margin, (double)rays, max_range);
}
