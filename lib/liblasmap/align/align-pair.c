/* The projective pairing of a block of placed points, four points at a
 * time in AVX2 lanes: each point's ray (lm__surface_ray()) and the
 * nearest of the four rays about it (lm__surface_pair_ray()), with the
 * same doubles and the same choice, ties included. GCC 12 does not
 * vectorize the scalar loop (the table lookups keep it from if-converting
 * it), so the lanes are written out; the scalar expressions remain the
 * baseline and do a block's last few points. */
#include "config.h"

#include <math.h>

#include "align-private.h"

/* One point by the scalar expressions: the reference for the lanes. */
static void pair_one(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t t,
		     double dmax, double half_gap)
{
	lm_point q = { b->x[t], b->y[t] };
	long k = lm__surface_ray(s, b->a[t]);
	double r = dmax + half_gap * b->rho[t];

	o->j[t] = k == LM__NO_RAY ? -1 : lm__surface_pair_ray(s, q, k, r * r, &o->d2[t]);
}

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#include <immintrin.h>
#define PAIR_LANES 1

/* Two rays' points for each of four lanes, at xy[k0], .., xy[k3] (x y x y
 * each), turned into a vector per ray and axis: (xa, ya) the first ray's
 * of every lane, (xb, yb) the second's. */
__attribute__((target("avx2"), always_inline))
static inline void rays2(__m256d *xa, __m256d *ya, __m256d *xb, __m256d *yb,
			 const double *xy, long k0, long k1, long k2, long k3)
{
	__m256d l0 = _mm256_loadu_pd(xy + k0), l1 = _mm256_loadu_pd(xy + k1);
	__m256d l2 = _mm256_loadu_pd(xy + k2), l3 = _mm256_loadu_pd(xy + k3);
	__m256d t0 = _mm256_unpacklo_pd(l0, l1), t1 = _mm256_unpackhi_pd(l0, l1);
	__m256d t2 = _mm256_unpacklo_pd(l2, l3), t3 = _mm256_unpackhi_pd(l2, l3);

	*xa = _mm256_permute2f128_pd(t0, t2, 0x20);
	*xb = _mm256_permute2f128_pd(t0, t2, 0x31);
	*ya = _mm256_permute2f128_pd(t1, t3, 0x20);
	*yb = _mm256_permute2f128_pd(t1, t3, 0x31);
}

/* Four points a step; returns how many points it did (a multiple of 4).
 * Every operation is the scalar one's, in IEEE double lanes: multiplies
 * and adds apart (no FMA: the target is AVX2 alone, and the lanes' build
 * has -ffp-contract=off), the floor of a value taken exactly, the choice
 * among the four rays the same sequence of <= tests. */
__attribute__((target("avx2")))
static size_t pair_avx2(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t n,
			double dmax, double half_gap)
{
	const double step = s->step;
	const __m256d vstep = _mm256_set1_pd(step), zero = _mm256_setzero_pd();
	const __m256d hs = _mm256_set1_pd(0.5 * fabs(step));
	const __m256d wrap = _mm256_set1_pd(step > 0.0 ? 2.0 * M_PI : -2.0 * M_PI);
	const __m256d lo = _mm256_set1_pd(-1.5), top = _mm256_set1_pd((double)s->nrays + 0.5);
	const __m256d sign = _mm256_set1_pd(-0.0), vdmax = _mm256_set1_pd(dmax);
	const __m256d vgap = _mm256_set1_pd(half_gap), none = _mm256_set1_pd(-1.0);
	const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
	const __m256d three = _mm256_set1_pd(3.0);
	const double *xy = (const double *)s->ray_xy;
	const long long *ray_pt = (const long long *)s->ray_pt;
	size_t i;

	for (i = 0; i + 4 <= n; i += 4) {
		__m256d a = _mm256_loadu_pd(b->a + i), u, ok, uc, r, best, hit, qx, qy;
		__m256d x0, x1, x2, x3, y0, y1, y2, y3;
		__m128i k, ridx;
		__m256i j;
		long k0, k1, k2, k3;

		/* lm__surface_ray(): across the wrap, the ray's index, in reach */
		u = _mm256_and_pd(_mm256_cmp_pd(_mm256_mul_pd(a, vstep), zero, _CMP_LT_OQ),
				  _mm256_cmp_pd(_mm256_andnot_pd(sign, a), hs, _CMP_GT_OQ));
		a = _mm256_blendv_pd(a, _mm256_add_pd(a, wrap), u);
		u = _mm256_div_pd(a, vstep);
		ok = _mm256_and_pd(_mm256_cmp_pd(u, lo, _CMP_GT_OQ), _mm256_cmp_pd(u, top, _CMP_LT_OQ));
		/* Out of reach: ray 0, whose neighbours the padding holds; the
		 * lane's answer is dropped. The floor of a value in reach is an
		 * integer below 2^31: its conversion is exact. */
		uc = _mm256_and_pd(u, ok);
		k = _mm256_cvttpd_epi32(_mm256_floor_pd(uc));
		k0 = 2L * _mm_cvtsi128_si32(k);
		k1 = 2L * _mm_extract_epi32(k, 1);
		k2 = 2L * _mm_extract_epi32(k, 2);
		k3 = 2L * _mm_extract_epi32(k, 3);
		/* The four rays k - 1 .. k + 2 of each point, two of them per
		 * load (x y x y), transposed into one vector per ray and axis. */
		rays2(&x0, &y0, &x1, &y1, xy - 2, k0, k1, k2, k3);
		rays2(&x2, &y2, &x3, &y3, xy + 2, k0, k1, k2, k3);
		/* lm__surface_pair_ray() from best = r², r = dmax + half_gap ρ:
		 * ray by ray, a squared distance at or under the best so far
		 * takes its place. */
		r = _mm256_add_pd(vdmax, _mm256_mul_pd(vgap, _mm256_loadu_pd(b->rho + i)));
		best = _mm256_mul_pd(r, r);
		qx = _mm256_loadu_pd(b->x + i);
		qy = _mm256_loadu_pd(b->y + i);
		hit = none;
#define TRY(X, Y, C)                                                                  \
	do {                                                                            \
		__m256d dx = _mm256_sub_pd(X, qx), dy = _mm256_sub_pd(Y, qy);           \
		__m256d e = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)); \
		__m256d take = _mm256_cmp_pd(e, best, _CMP_LE_OQ);                      \
                                                                                        \
		hit = _mm256_blendv_pd(hit, C, take);                                   \
		best = _mm256_blendv_pd(best, e, take);                                 \
	} while (0)
		TRY(x0, y0, zero);
		TRY(x1, y1, one);
		TRY(x2, y2, two);
		TRY(x3, y3, three);
#undef TRY
		/* The point of ray k - 1 + hit, or -1: none in reach, or no ray. */
		ok = _mm256_and_pd(ok, _mm256_cmp_pd(hit, zero, _CMP_GE_OQ));
		ridx = _mm_add_epi32(_mm_sub_epi32(k, _mm_set1_epi32(1)),
				     _mm256_cvttpd_epi32(_mm256_max_pd(hit, zero)));
		j = _mm256_i32gather_epi64(ray_pt, ridx, 8);
		j = _mm256_blendv_epi8(_mm256_set1_epi64x(-1), j, _mm256_castpd_si256(ok));
		_mm256_storeu_si256((__m256i *)(o->j + i), j);
		_mm256_storeu_pd(o->d2 + i, best);
	}
	return i;
}
#endif

void lm__pair_rays(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t n,
		   double dmax, double half_gap)
{
	size_t t = 0;

#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2"))
		t = pair_avx2(o, s, b, n, dmax, half_gap);
#endif
	for (; t < n; t++)
		pair_one(o, s, b, t, dmax, half_gap);
}
