/* The view check's per-point work on a polar view (lm__view_check()):
 * the ray a bearing falls on, the squared distance to what the scanner
 * saw there, the biweight and the free-space tests, four points at a
 * time where the processor has AVX2. Each lane computes the doubles of
 * the scalar expressions, operation for operation (IEEE, no contraction:
 * AVX2 without FMA), and the closeness is summed in the points' order. */
#include "config.h"

#include <math.h>
#include <string.h>

#include "align-private.h"

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#define VIEW_AVX2 1
#include <immintrin.h>
#include "lanes-avx2.h"
#endif

/* The squared distance from q to ray r's segment (NaN when it has none),
 * as lm__segment_distance2(): the same operations. */
static inline double segment2(const lm__ray_rec *r, double qx, double qy)
{
	double wx = qx - r->x, wy = qy - r->y, dot = wx * r->vx + wy * r->vy, t;

	if (!(r->l2 > 0) || dot <= 0)
		return wx * wx + wy * wy;
	if (dot >= r->l2) {
		wx -= r->vx;
		wy -= r->vy;
		return wx * wx + wy * wy;
	}
	t = dot / r->l2;
	wx -= t * r->vx;
	wy -= t * r->vy;
	return wx * wx + wy * wy;
}

/* The counts of one point into out; its closeness term into *cl (0 when
 * it does not land: adding +0 to the sum, which is +0 or above, changes
 * nothing). */
static inline void point1(lm__check *out, double *cl, const lm__ray_rec *rays, double qx,
			  double qy, double rho, double a, const float *width, double d,
			  double per_m, double top, double step)
{
	const lm__ray_rec *r;
	double u = a / step, dd = d + per_m * rho, dx, dy, e, best;
	int j;

	*cl = 0.0;
	if (!(u >= -0.5 && u <= top))
		return; /* it did not look there */
	r = rays + lm__ifloor(u);
	/* The points of the two rays that bracket the bearing, and the
	 * segments from rays k - 1, k, k + 1. */
	dx = r[0].x - qx;
	dy = r[0].y - qy;
	best = dx * dx + dy * dy;
	dx = r[1].x - qx;
	dy = r[1].y - qy;
	e = dx * dx + dy * dy;
	if (e < best)
		best = e;
	for (j = -1; j <= 1; j++) {
		e = segment2(&r[j], qx, qy);
		if (e < best)
			best = e;
	}
	if (best <= dd * dd) {
		double w = 1.0 - best / (dd * dd);

		out->matched++;
		out->comparable++;
		*cl = w * w;
		return;
	}
	if (rho < r[0].lo - 2.0 * dd) {
		if (!width || (double)*width >= rho * fabs(step))
			out->conflicts++;
	} else if (rho <= r[0].hi + dd) {
		out->comparable++;
	}
}

#ifdef VIEW_AVX2
/* Fields of a ray record, in doubles. */
#define F_X 0
#define F_Y 1
#define F_VX 2
#define F_VY 3
#define F_L2 4
#define F_LO 5
#define F_HI 6
#define REC ((int)(sizeof(lm__ray_rec) / sizeof(double)))

/* Records k - 1, k, k + 1 of four lanes (k = ki[lane] / REC), field by
 * field: f[j + 1][F] holds field F of record k + j of each lane. Two
 * loads a record and a transpose: gathers cost some times as much on
 * the processors here (the view check was twice its instructions' share
 * of the time). */
typedef struct recs4 {
	__m256d f[3][8];
} recs4;

__attribute__((target("avx2"))) static inline void
load_recs4(recs4 *r, const double *base, const int ki[4])
{
	int j, h;

	for (j = 0; j < 3; j++)
		for (h = 0; h < 2; h++) {
			const int at = (j - 1) * REC + 4 * h;

			lm__transpose4(&r->f[j][4 * h], _mm256_loadu_pd(base + ki[0] + at),
				   _mm256_loadu_pd(base + ki[1] + at),
				   _mm256_loadu_pd(base + ki[2] + at),
				   _mm256_loadu_pd(base + ki[3] + at));
		}
}

/* Segment j's squared distance for four lanes (w: q - its point; ea:
 * w's squared length), as segment2(): all three cases computed, then
 * chosen. */
__attribute__((target("avx2"))) static inline __m256d
segment4(const __m256d *rec, __m256d wx, __m256d wy, __m256d ea)
{
	__m256d vx = rec[F_VX], vy = rec[F_VY], l2 = rec[F_L2], zero = _mm256_setzero_pd();
	__m256d dot = _mm256_add_pd(_mm256_mul_pd(wx, vx), _mm256_mul_pd(wy, vy));
	__m256d bx = _mm256_sub_pd(wx, vx), by = _mm256_sub_pd(wy, vy);
	__m256d eb = _mm256_add_pd(_mm256_mul_pd(bx, bx), _mm256_mul_pd(by, by));
	__m256d t = _mm256_div_pd(dot, l2);
	__m256d mx = _mm256_sub_pd(wx, _mm256_mul_pd(t, vx));
	__m256d my = _mm256_sub_pd(wy, _mm256_mul_pd(t, vy));
	__m256d em = _mm256_add_pd(_mm256_mul_pd(mx, mx), _mm256_mul_pd(my, my));
	__m256d end_a = _mm256_or_pd(_mm256_cmp_pd(l2, zero, _CMP_NGT_UQ),
				     _mm256_cmp_pd(dot, zero, _CMP_LE_OQ));
	__m256d end_b = _mm256_cmp_pd(dot, l2, _CMP_GE_OQ);

	return _mm256_blendv_pd(_mm256_blendv_pd(em, eb, end_b), ea, end_a);
}

/* The points of b four at a time, their counts added to out's and their
 * closeness terms into cl[]; how many it took (the rest: fewer than 4). */
__attribute__((target("avx2"))) static size_t
block4(lm__check *out, double *cl, const lm__ray_rec *rays, const lm__placed *b, size_t cnt,
       const float *width, size_t stride, double d, double per_m, double top, double step)
{
	const double *base = (const double *)rays;
	const __m256d vstep = _mm256_set1_pd(step), vtop = _mm256_set1_pd(top);
	const __m256d vhalf = _mm256_set1_pd(-0.5), vd = _mm256_set1_pd(d);
	const __m256d vper = _mm256_set1_pd(per_m), vabs = _mm256_set1_pd(fabs(step));
	const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
	const __m128i lane = _mm_setr_epi32(0, 1, 2, 3);
	size_t t, matched = 0, comparable = 0, conflicts = 0;

	for (t = 0; t + 4 <= cnt; t += 4) {
		__m256d qx = _mm256_loadu_pd(b->x + t), qy = _mm256_loadu_pd(b->y + t);
		__m256d rho = _mm256_loadu_pd(b->rho + t), u = _mm256_div_pd(_mm256_loadu_pd(b->a + t), vstep);
		__m256d in = _mm256_and_pd(_mm256_cmp_pd(u, vhalf, _CMP_GE_OQ),
					   _mm256_cmp_pd(u, vtop, _CMP_LE_OQ));
		__m256d kf, wx[3], wy[3], ea[3], best, e, dd, dd2, w, m, nm, c1, conf, near;
		recs4 rec;
		int ki[4], j, hit;

		if (_mm256_movemask_pd(in) == 0) {
			_mm256_storeu_pd(cl + t, _mm256_setzero_pd());
			continue;
		}
		/* The ray at or before the bearing (floor: u lies in
		 * [-0.5, top], well within an int); ray 0 where it did not
		 * look, so that every record read lies in the table. */
		kf = _mm256_and_pd(in, _mm256_round_pd(u, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC));
		_mm_storeu_si128((__m128i *)ki, _mm_mullo_epi32(_mm256_cvttpd_epi32(kf),
								_mm_set1_epi32(REC)));
		load_recs4(&rec, base, ki);
		/* q - each ray's point: its negation of scalar code's
		 * point - q, squared alike (the same value exactly). */
#pragma GCC unroll 3
		for (j = 0; j < 3; j++) {
			wx[j] = _mm256_sub_pd(qx, rec.f[j][F_X]);
			wy[j] = _mm256_sub_pd(qy, rec.f[j][F_Y]);
			ea[j] = _mm256_add_pd(_mm256_mul_pd(wx[j], wx[j]),
					      _mm256_mul_pd(wy[j], wy[j]));
		}
		/* In the scalar code's order: ray k, ray k + 1, then the
		 * segments of rays k - 1, k, k + 1. */
		best = ea[1];
		best = _mm256_blendv_pd(best, ea[2], _mm256_cmp_pd(ea[2], best, _CMP_LT_OQ));
#pragma GCC unroll 3
		for (j = 0; j < 3; j++) {
			e = segment4(rec.f[j], wx[j], wy[j], ea[j]);
			best = _mm256_blendv_pd(best, e, _mm256_cmp_pd(e, best, _CMP_LT_OQ));
		}
		dd = _mm256_add_pd(vd, _mm256_mul_pd(vper, rho));
		dd2 = _mm256_mul_pd(dd, dd);
		m = _mm256_and_pd(in, _mm256_cmp_pd(best, dd2, _CMP_LE_OQ));
		w = _mm256_sub_pd(one, _mm256_div_pd(best, dd2));
		_mm256_storeu_pd(cl + t, _mm256_and_pd(m, _mm256_mul_pd(w, w)));
		hit = _mm256_movemask_pd(m);
		matched += (size_t)__builtin_popcount((unsigned)hit);
		comparable += (size_t)__builtin_popcount((unsigned)hit);
		/* Off its surface: in front of both readings (free space,
		 * unless its object is narrow), or at their range. */
		nm = _mm256_andnot_pd(m, in);
		if (_mm256_movemask_pd(nm) == 0)
			continue;
		c1 = _mm256_cmp_pd(rho, _mm256_sub_pd(rec.f[1][F_LO],
						      _mm256_mul_pd(two, dd)), _CMP_LT_OQ);
		conf = _mm256_and_pd(nm, c1);
		if (width && _mm256_movemask_pd(conf)) {
			__m128i wi = _mm_mullo_epi32(_mm_add_epi32(_mm_set1_epi32((int)t), lane),
						     _mm_set1_epi32((int)stride));
			__m256d wd = _mm256_cvtps_pd(_mm_i32gather_ps(width, wi, 4));

			conf = _mm256_and_pd(conf, _mm256_cmp_pd(wd, _mm256_mul_pd(rho, vabs),
								 _CMP_GE_OQ));
		}
		near = _mm256_cmp_pd(rho, _mm256_add_pd(rec.f[1][F_HI], dd), _CMP_LE_OQ);
		near = _mm256_and_pd(_mm256_andnot_pd(c1, nm), near);
		comparable += (size_t)__builtin_popcount((unsigned)_mm256_movemask_pd(near));
		conflicts += (size_t)__builtin_popcount((unsigned)_mm256_movemask_pd(conf));
	}
	out->matched += matched;
	out->comparable += comparable;
	out->conflicts += conflicts;
	return t;
}
#endif

int lm__view_block_lanes(void)
{
#ifdef VIEW_AVX2
	return __builtin_cpu_supports("avx2");
#else
	return 0;
#endif
}

void lm__view_block(lm__check *out, const lm__ray_rec *rays, const lm__placed *b, size_t cnt,
		    const float *width, size_t stride, double d, double per_m, double top,
		    double step, int lanes)
{
	double cl[LM__PLACE_BLOCK], sum = out->closeness;
	size_t t = 0;

#ifdef VIEW_AVX2
	if (lanes && __builtin_cpu_supports("avx2"))
		t = block4(out, cl, rays, b, cnt, width, stride, d, per_m, top, step);
#else
	(void)lanes;
#endif
	for (; t < cnt; t++)
		point1(out, &cl[t], rays, b->x[t], b->y[t], b->rho[t], b->a[t],
		       width ? width + t * stride : NULL, d, per_m, top, step);
	/* One by one, in the points' order, as the scalar sum. */
#pragma GCC unroll 8
	for (t = 0; t < cnt; t++)
		sum += cl[t];
	out->closeness = sum;
}
