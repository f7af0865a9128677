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

/* The same for the refinement: the pair added to o. */
static void pair_one_full(lm__pairs *o, const lm__surface *s, const lm__placed *b, size_t t,
			  double dmax, double half_gap)
{
	lm_point p = { b->x[t], b->y[t] };
	long k = lm__surface_ray(s, b->a[t]), j = -1;
	double r = dmax + half_gap * b->rho[t], d2;

	if (k != LM__NO_RAY)
		j = lm__surface_pair_ray(s, p, k, r * r, &d2);
	if (j >= 0)
		lm__pairs_add(o, p, s->p[j], s->normal[j], d2);
}

/* The refinement's two Cauchy weights of residual r, each by its own
 * expression: the centroid's at kernel width keep, the normal
 * equations' with ik2 = 1 / keep². */
static inline double centroid_weight(double r, double keep)
{
	return 1.0 / (1.0 + (r / keep) * (r / keep));
}

static inline double equations_weight(double r, double ik2)
{
	return 1.0 / (1.0 + r * r * ik2);
}

/* Pair i's terms in the normal equations: the point about the centroid
 * (ux, uy), its weight, its offset from its pair (ex, ey), the normal,
 * and with one (line) the Jacobian's turn term j2 and the signed
 * residual e. */
typedef struct pair_terms {
	double ux, uy, w, ex, ey, nx, ny, j2, e;
	int line;
} pair_terms;

static inline __attribute__((always_inline)) pair_terms
terms_of(const lm__pairs *o, double ik2, size_t i, double cx, double cy)
{
	pair_terms t;

	t.ux = o->px[i] - cx;
	t.uy = o->py[i] - cy;
	t.w = equations_weight(o->r[i], ik2);
	t.ex = o->px[i] - o->qx[i];
	t.ey = o->py[i] - o->qy[i];
	t.nx = o->nx[i];
	t.ny = o->ny[i];
	t.line = t.nx != 0.0 || t.ny != 0.0;
	if (t.line) {
		t.j2 = -t.nx * t.uy + t.ny * t.ux;
		t.e = t.nx * t.ex + t.ny * t.ey;
	} else {
		t.j2 = t.e = 0.0;
	}
	return t;
}

/* The normal equations of o's pairs by the scalar expressions: the six
 * distinct entries of A and b, each a serial sum in pair order. */
void lm__pairs_normal_equations_scalar(double ab[9], const lm__pairs *o, double ik2,
				       double cx, double cy)
{
	double a00 = 0, a01 = 0, a02 = 0, a11 = 0, a12 = 0, a22 = 0;
	double b0 = 0, b1 = 0, b2 = 0;
	size_t i;

	for (i = 0; i < o->m; i++) {
		pair_terms T = terms_of(o, ik2, i, cx, cy);
		const double ux = T.ux, uy = T.uy, w = T.w, ex = T.ex, ey = T.ey;

		if (T.line) {
			const double j0 = T.nx, j1 = T.ny, j2 = T.j2, e = T.e;

			a00 += w * j0 * j0;
			a01 += w * j0 * j1;
			a02 += w * j0 * j2;
			a11 += w * j1 * j1;
			a12 += w * j1 * j2;
			a22 += w * j2 * j2;
			b0 -= w * j0 * e;
			b1 -= w * j1 * e;
			b2 -= w * j2 * e;
		} else {
			/* Isolated points pull less than surfaces:
			 * both rows at half, so a quarter of the weight. */
			double v = 0.25 * w;

			a00 += v;
			a02 -= v * uy;
			a11 += v;
			a12 += v * ux;
			a22 += v * (ux * ux + uy * uy);
			b0 -= v * ex;
			b1 -= v * ey;
			b2 -= v * (-uy * ex + ux * ey);
		}
	}
	ab[0] = a00; ab[1] = a01; ab[2] = a02; ab[3] = a11; ab[4] = a12; ab[5] = a22;
	ab[6] = b0; ab[7] = b1; ab[8] = b2;
}

/* The centroid's sums of o's pairs by the scalar expressions: the
 * weighted x and y and the weights, each a serial sum in pair order. */
void lm__pairs_centroid_scalar(double cw[3], const lm__pairs *o, double keep)
{
	double cx = 0, cy = 0, wsum = 0;
	size_t i;

	for (i = 0; i < o->m; i++) {
		double w = centroid_weight(o->r[i], keep);

		cx += w * o->px[i];
		cy += w * o->py[i];
		wsum += w;
	}
	cw[0] = cx;
	cw[1] = cy;
	cw[2] = wsum;
}

/* One row's w J Jᵀ / v added to acc, entry by entry. */
static inline void info_row_add(double acc[9], double j0, double j1, double j2, double w,
				double v)
{
	const double wj0 = w * j0, wj1 = w * j1, wj2 = w * j2;

	acc[0] += wj0 * j0 / v;
	acc[1] += wj0 * j1 / v;
	acc[2] += wj0 * j2 / v;
	acc[3] += wj1 * j0 / v;
	acc[4] += wj1 * j1 / v;
	acc[5] += wj1 * j2 / v;
	acc[6] += wj2 * j0 / v;
	acc[7] += wj2 * j1 / v;
	acc[8] += wj2 * j2 / v;
}

void lm__info_rows_add_scalar(double acc[9], const lm__info_rows *r)
{
	size_t i;

	for (i = 0; i < r->n; i++)
		info_row_add(acc, r->j0[i], r->j1[i], r->j2[i], r->w[i], r->v[i]);
}

size_t lm__info_line_residuals_scalar(double *res, const lm__pairs *o)
{
	size_t i, m = 0;

	for (i = 0; i < o->m; i++) {
		res[m] = o->r[i];
		m += o->nx[i] != 0.0 || o->ny[i] != 0.0;
	}
	return m;
}

size_t lm__info_lines_scalar(lm__info_rows *r, const lm__pairs *o, size_t i, size_t room,
			     double keep, double x0, double y0)
{
	size_t k = r->n;

	for (; i < o->m && k < room; i++) {
		const double nx = o->nx[i], ny = o->ny[i];

		if (nx == 0.0 && ny == 0.0)
			break;
		if (o->r[i] > keep)
			continue;
		r->j0[k] = nx;
		r->j1[k] = ny;
		r->j2[k] = -nx * (o->py[i] - y0) + ny * (o->px[i] - x0);
		r->qx[k] = o->qx[i];
		r->qy[k++] = o->qy[i];
	}
	r->n = k;
	return i;
}

#if defined(__GNUC__) && defined(__x86_64__) && defined(__linux__)
#include <immintrin.h>
#include "lanes-avx2.h"
#define PAIR_LANES 1

const int lm__lanes_keep[16][8] __attribute__((aligned(32))) = {
	{ 0, 0, 0, 0, 0, 0, 0, 0 }, { 0, 1, 0, 0, 0, 0, 0, 0 },
	{ 2, 3, 0, 0, 0, 0, 0, 0 }, { 0, 1, 2, 3, 0, 0, 0, 0 },
	{ 4, 5, 0, 0, 0, 0, 0, 0 }, { 0, 1, 4, 5, 0, 0, 0, 0 },
	{ 2, 3, 4, 5, 0, 0, 0, 0 }, { 0, 1, 2, 3, 4, 5, 0, 0 },
	{ 6, 7, 0, 0, 0, 0, 0, 0 }, { 0, 1, 6, 7, 0, 0, 0, 0 },
	{ 2, 3, 6, 7, 0, 0, 0, 0 }, { 0, 1, 2, 3, 6, 7, 0, 0 },
	{ 4, 5, 6, 7, 0, 0, 0, 0 }, { 0, 1, 4, 5, 6, 7, 0, 0 },
	{ 2, 3, 4, 5, 6, 7, 0, 0 }, { 0, 1, 2, 3, 4, 5, 6, 7 },
};
const unsigned char lm__lanes_kept[16] = { 0, 1, 1, 2, 1, 2, 2, 3, 1, 2, 2, 3, 2, 3, 3, 4 };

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

/* The normals (nx, ny) of points jj[0..3] into lanes, a lane's where ok
 * and zero elsewhere (there jj is -1: point 0's is read instead). */
__attribute__((target("avx2"), always_inline))
static inline void normals4(__m256d *nx, __m256d *ny, const double *nrm, const long long jj[4],
			    __m256d ok)
{
	const double *n0 = nrm + 2 * (jj[0] < 0 ? 0 : jj[0]), *n1 = nrm + 2 * (jj[1] < 0 ? 0 : jj[1]);
	const double *n2 = nrm + 2 * (jj[2] < 0 ? 0 : jj[2]), *n3 = nrm + 2 * (jj[3] < 0 ? 0 : jj[3]);
	__m256d a = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(n0)),
					 _mm_loadu_pd(n2), 1);
	__m256d b = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(n1)),
					 _mm_loadu_pd(n3), 1);

	/* a = (x0 y0 x2 y2), b = (x1 y1 x3 y3) */
	*nx = _mm256_and_pd(ok, _mm256_unpacklo_pd(a, b));
	*ny = _mm256_and_pd(ok, _mm256_unpackhi_pd(a, b));
}

/* The lanes of v that pk (a row of lm__lanes_keep) keeps, stored from
 * to[0] on; the rest of to[0..3] is overwritten. */
__attribute__((target("avx2"), always_inline))
static inline void keep4(double *to, __m256d v, __m256i pk)
{
	_mm256_storeu_si256((__m256i *)to, _mm256_permutevar8x32_epi32(_mm256_castpd_si256(v), pk));
}

/* Four points a step; returns how many points it did (a multiple of 4).
 * Every operation is the scalar one's, in IEEE double lanes: multiplies
 * and adds apart (no FMA: the target is AVX2 alone, and the lanes' build
 * has -ffp-contract=off), the floor of a value taken exactly, the choice
 * among the four rays the same sequence of <= tests. */
__attribute__((target("avx2"), always_inline))
static inline size_t pair_avx2(lm__paired *o, lm__pairs *f, const lm__surface *s,
			       const lm__placed *b, size_t n, double dmax, double half_gap,
			       const int full)
{
	size_t m = full ? f->m : 0, small = full ? f->small : 0, big = full ? f->big : 0;
	const __m256d vsmall = _mm256_set1_pd(full ? f->small_max : 0.0);
	const double step = s->step;
	const __m256d vstep = _mm256_set1_pd(step), zero = _mm256_setzero_pd();
	const __m256d hs = _mm256_set1_pd(0.5 * fabs(step));
	const __m256d wrap = _mm256_set1_pd(step > 0.0 ? 2.0 * M_PI : -2.0 * M_PI);
	const __m256d lo = _mm256_set1_pd(-1.5), top = _mm256_set1_pd((double)s->nrays + 0.5);
	const __m256d sign = _mm256_set1_pd(-0.0), vdmax = _mm256_set1_pd(dmax);
	const __m256d vgap = _mm256_set1_pd(half_gap), none = _mm256_set1_pd(-1.0);
	const __m256d one = _mm256_set1_pd(1.0), two = _mm256_set1_pd(2.0);
	const __m256d three = _mm256_set1_pd(3.0);
	const double *nrm = (const double *)s->normal;
	const double *xy = (const double *)s->ray_xy;
	const long long *ray_pt = (const long long *)s->ray_pt;
	size_t i;

	for (i = 0; i + 4 <= n; i += 4) {
		__m256d a = _mm256_loadu_pd(b->a + i), u, ok, uc, r, best, hit, qx, qy, px, py;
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
		px = _mm256_loadu_pd(b->x + i);
		py = _mm256_loadu_pd(b->y + i);
		hit = none;
		qx = qy = zero;
#define TRY(X, Y, C)                                                                  \
	do {                                                                            \
		__m256d dx = _mm256_sub_pd(X, px), dy = _mm256_sub_pd(Y, py);           \
		__m256d e = _mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)); \
		__m256d take = _mm256_cmp_pd(e, best, _CMP_LE_OQ);                      \
                                                                                        \
		hit = _mm256_blendv_pd(hit, C, take);                                   \
		best = _mm256_blendv_pd(best, e, take);                                 \
		if (full) {                                                             \
			qx = _mm256_blendv_pd(qx, X, take);                             \
			qy = _mm256_blendv_pd(qy, Y, take);                             \
		}                                                                       \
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
		/* Four loads, not a gather: a gather costs some times as much
		 * on the processors here. The padding holds ray -1. */
		{
			int ri[4];

			_mm_storeu_si128((__m128i *)ri, ridx);
			j = _mm256_setr_epi64x(ray_pt[ri[0]], ray_pt[ri[1]], ray_pt[ri[2]],
					       ray_pt[ri[3]]);
		}
		j = _mm256_blendv_epi8(_mm256_set1_epi64x(-1), j, _mm256_castpd_si256(ok));
		if (!full) {
			_mm256_storeu_si256((__m256i *)(o->j + i), j);
			_mm256_storeu_pd(o->d2 + i, best);
			continue;
		}
		{
			/* The pair's normal and the residual (s->p[j] is
			 * ray_xy[k - 1 + hit]), the paired lanes added in order:
			 * each vector's kept lanes moved to the front and stored
			 * at the end of its array. */
			int mk = _mm256_movemask_pd(ok);
			__m256d nx = zero, ny = zero;

			if (mk) {
				/* Each lane's (nx, ny), one load each, transposed;
				 * a lane without a pair reads point 0's (there is
				 * one: another lane paired) and is zeroed. */
				long long jj[4];

				_mm256_storeu_si256((__m256i *)jj, j);
				normals4(&nx, &ny, nrm, jj, ok);
			}
			__m256d line = _mm256_add_pd(_mm256_mul_pd(nx, _mm256_sub_pd(px, qx)),
						     _mm256_mul_pd(ny, _mm256_sub_pd(py, qy)));
			__m256d has = _mm256_or_pd(_mm256_cmp_pd(nx, zero, _CMP_NEQ_UQ),
						   _mm256_cmp_pd(ny, zero, _CMP_NEQ_UQ));
			__m256d rv = _mm256_blendv_pd(_mm256_sqrt_pd(best),
						      _mm256_andnot_pd(sign, line), has);
			int ms = mk & _mm256_movemask_pd(_mm256_cmp_pd(rv, vsmall, _CMP_LE_OQ));
			int mb = mk & ~ms;
			__m256i pk = _mm256_load_si256((const __m256i *)lm__lanes_keep[mk]);
			__m256i pb = _mm256_load_si256((const __m256i *)lm__lanes_keep[mb]);

			keep4(f->px + m, px, pk);
			keep4(f->py + m, py, pk);
			keep4(f->qx + m, qx, pk);
			keep4(f->qy + m, qy, pk);
			keep4(f->nx + m, nx, pk);
			keep4(f->ny + m, ny, pk);
			keep4(f->r + m, rv, pk);
			keep4(f->res + big, rv, pb);
			m += lm__lanes_kept[mk];
			small += lm__lanes_kept[ms];
			big += lm__lanes_kept[mb];
		}
	}
	if (full) {
		f->m = m;
		f->small = small;
		f->big = big;
	}
	return i;
}

__attribute__((target("avx2")))
static size_t pair_avx2_d2(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t n,
			   double dmax, double half_gap)
{
	return pair_avx2(o, NULL, s, b, n, dmax, half_gap, 0);
}

__attribute__((target("avx2")))
static size_t pair_avx2_full(lm__pairs *f, const lm__surface *s, const lm__placed *b,
			     size_t n, double dmax, double half_gap)
{
	return pair_avx2(NULL, f, s, b, n, dmax, half_gap, 1);
}
/* lm__pairs_centroid_scalar() four pairs a step: the weights and the
 * products in lanes, then each pair's (w x, w y, w, 0) added to one
 * vector of the three sums, pair after pair: each lane the same serial
 * sum. */
__attribute__((target("avx2")))
static void centroid_avx2(double cw[3], const lm__pairs *o, double keep)
{
	const __m256d vk = _mm256_set1_pd(keep), one = _mm256_set1_pd(1.0);
	const __m256d zero = _mm256_setzero_pd();
	__m256d acc = zero, t[4];
	double out[4];
	size_t i;

	for (i = 0; i + 4 <= o->m; i += 4) {
		__m256d q = _mm256_div_pd(_mm256_loadu_pd(o->r + i), vk);
		__m256d w = _mm256_div_pd(one, _mm256_add_pd(one, _mm256_mul_pd(q, q)));

		lm__transpose4(t, _mm256_mul_pd(w, _mm256_loadu_pd(o->px + i)),
			   _mm256_mul_pd(w, _mm256_loadu_pd(o->py + i)), w, zero);
		acc = _mm256_add_pd(acc, t[0]);
		acc = _mm256_add_pd(acc, t[1]);
		acc = _mm256_add_pd(acc, t[2]);
		acc = _mm256_add_pd(acc, t[3]);
	}
	_mm256_storeu_pd(out, acc);
	for (; i < o->m; i++) {
		double w = centroid_weight(o->r[i], keep);

		out[0] += w * o->px[i];
		out[1] += w * o->py[i];
		out[2] += w;
	}
	cw[0] = out[0];
	cw[1] = out[1];
	cw[2] = out[2];
}

/* lm__pairs_normal_equations_scalar() with eight of its nine sums in two vectors,
 * (a00 a01 a02 a11) and (a12 a22 b0 b1): each lane the same serial sum,
 * its terms the same products (x -= t is x += -t, and -(a·b) is
 * a·(-b), exactly). A point-to-point pair adds +0 to the sums it leaves
 * alone (a01), which changes none: a sum that starts at +0 is never -0.
 * Four pairs a step: their terms in lanes (a lane a pair; the line's
 * and the point's both made, one kept per lane), turned into one vector
 * per pair and added pair after pair; the last few pairs one by one. */
__attribute__((target("avx2")))
static void normal_equations_avx2(double ab[9], const lm__pairs *o, double ik2, double cx,
				  double cy)
{
	__m256d s1 = _mm256_setzero_pd(), s2 = _mm256_setzero_pd();
	const __m256d neg_hi = _mm256_set_pd(-0.0, -0.0, 0.0, 0.0);
	const __m256d sign = _mm256_set1_pd(-0.0), zero = _mm256_setzero_pd();
	const __m256d one = _mm256_set1_pd(1.0), quarter = _mm256_set1_pd(0.25);
	const __m256d vik2 = _mm256_set1_pd(ik2), vcx = _mm256_set1_pd(cx);
	const __m256d vcy = _mm256_set1_pd(cy);
	double b2 = 0, bt[4];
	size_t i;

	for (i = 0; i + 4 <= o->m; i += 4) {
		__m256d r = _mm256_loadu_pd(o->r + i);
		__m256d px = _mm256_loadu_pd(o->px + i), py = _mm256_loadu_pd(o->py + i);
		__m256d nx = _mm256_loadu_pd(o->nx + i), ny = _mm256_loadu_pd(o->ny + i);
		__m256d w = _mm256_div_pd(one, _mm256_add_pd(one, _mm256_mul_pd(_mm256_mul_pd(r, r),
										vik2)));
		__m256d ux = _mm256_sub_pd(px, vcx), uy = _mm256_sub_pd(py, vcy);
		__m256d ex = _mm256_sub_pd(px, _mm256_loadu_pd(o->qx + i));
		__m256d ey = _mm256_sub_pd(py, _mm256_loadu_pd(o->qy + i));
		__m256d line = _mm256_or_pd(_mm256_cmp_pd(nx, zero, _CMP_NEQ_UQ),
					    _mm256_cmp_pd(ny, zero, _CMP_NEQ_UQ));
		int ml = _mm256_movemask_pd(line);
		__m256d a0, a1, a2, a3, c0, c1, c2, c3, bb, t[4];

		if (ml) {
			/* j0 = nx, j1 = ny, j2 = -nx uy + ny ux, e = nx ex + ny ey */
			__m256d j2 = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(nx, sign), uy),
						   _mm256_mul_pd(ny, ux));
			__m256d e = _mm256_add_pd(_mm256_mul_pd(nx, ex), _mm256_mul_pd(ny, ey));
			__m256d ne = _mm256_xor_pd(e, sign);
			__m256d w0 = _mm256_mul_pd(w, nx), w1 = _mm256_mul_pd(w, ny);
			__m256d w2 = _mm256_mul_pd(w, j2);

			a0 = _mm256_mul_pd(w0, nx);
			a1 = _mm256_mul_pd(w0, ny);
			a2 = _mm256_mul_pd(w0, j2);
			a3 = _mm256_mul_pd(w1, ny);
			c0 = _mm256_mul_pd(w1, j2);
			c1 = _mm256_mul_pd(w2, j2);
			c2 = _mm256_mul_pd(w0, ne);
			c3 = _mm256_mul_pd(w1, ne);
			bb = _mm256_mul_pd(w2, e);
		}
		if (ml != 0xf) {
			/* Isolated points: both rows at half, a quarter of the
			 * weight. */
			__m256d v = _mm256_mul_pd(quarter, w);
			__m256d p2 = _mm256_mul_pd(v, _mm256_add_pd(_mm256_mul_pd(ux, ux),
								    _mm256_mul_pd(uy, uy)));
			__m256d pb = _mm256_mul_pd(v, _mm256_add_pd(
							      _mm256_mul_pd(_mm256_xor_pd(uy, sign), ex),
							      _mm256_mul_pd(ux, ey)));
			__m256d p02 = _mm256_xor_pd(_mm256_mul_pd(v, uy), sign);
			__m256d p12 = _mm256_mul_pd(v, ux);
			__m256d pe0 = _mm256_xor_pd(_mm256_mul_pd(v, ex), sign);
			__m256d pe1 = _mm256_xor_pd(_mm256_mul_pd(v, ey), sign);

			if (ml) {
				a0 = _mm256_blendv_pd(v, a0, line);
				a1 = _mm256_blendv_pd(zero, a1, line);
				a2 = _mm256_blendv_pd(p02, a2, line);
				a3 = _mm256_blendv_pd(v, a3, line);
				c0 = _mm256_blendv_pd(p12, c0, line);
				c1 = _mm256_blendv_pd(p2, c1, line);
				c2 = _mm256_blendv_pd(pe0, c2, line);
				c3 = _mm256_blendv_pd(pe1, c3, line);
				bb = _mm256_blendv_pd(pb, bb, line);
			} else {
				a0 = v;
				a1 = zero;
				a2 = p02;
				a3 = v;
				c0 = p12;
				c1 = p2;
				c2 = pe0;
				c3 = pe1;
				bb = pb;
			}
		}
		lm__transpose4(t, a0, a1, a2, a3);
		s1 = _mm256_add_pd(s1, t[0]);
		s1 = _mm256_add_pd(s1, t[1]);
		s1 = _mm256_add_pd(s1, t[2]);
		s1 = _mm256_add_pd(s1, t[3]);
		lm__transpose4(t, c0, c1, c2, c3);
		s2 = _mm256_add_pd(s2, t[0]);
		s2 = _mm256_add_pd(s2, t[1]);
		s2 = _mm256_add_pd(s2, t[2]);
		s2 = _mm256_add_pd(s2, t[3]);
		_mm256_storeu_pd(bt, bb);
		b2 -= bt[0];
		b2 -= bt[1];
		b2 -= bt[2];
		b2 -= bt[3];
	}
	for (; i < o->m; i++) {
		pair_terms T = terms_of(o, ik2, i, cx, cy);

		if (T.line) {
			/* j0 = nx, j1 = ny, j2, e */
			__m256d J = _mm256_set_pd(T.e, T.j2, T.ny, T.nx);
			__m256d wj = _mm256_mul_pd(_mm256_set1_pd(T.w), J); /* w j0, w j1, w j2, . */

			/* (w j0) j0, (w j0) j1, (w j0) j2, (w j1) j1 */
			s1 = _mm256_add_pd(s1, _mm256_mul_pd(_mm256_permute4x64_pd(wj, 0x40),
							     _mm256_permute4x64_pd(J, 0x64)));
			/* (w j1) j2, (w j2) j2, (w j0)(-e), (w j1)(-e) */
			s2 = _mm256_add_pd(s2, _mm256_mul_pd(_mm256_permute4x64_pd(wj, 0x49),
							     _mm256_xor_pd(_mm256_permute4x64_pd(J, 0xfa),
									   neg_hi)));
			b2 -= T.w * T.j2 * T.e;
		} else {
			double v = 0.25 * T.w;

			s1 = _mm256_add_pd(s1, _mm256_set_pd(v, -(v * T.uy), 0.0, v));
			s2 = _mm256_add_pd(s2, _mm256_set_pd(-(v * T.ey), -(v * T.ex),
							     v * (T.ux * T.ux + T.uy * T.uy), v * T.ux));
			b2 -= v * (-T.uy * T.ex + T.ux * T.ey);
		}
	}
	_mm256_storeu_pd(ab, s1);
	_mm256_storeu_pd(ab + 4, s2);
	ab[8] = b2;
}

/* lm__info_rows_add_scalar() four rows a step: the nine entries' terms in
 * lanes (a lane a row), turned into one vector per row for the first
 * eight entries, (a00 a01 a02 a10) and (a11 a12 a20 a21), and added row
 * after row; a22's four added one by one; the last few rows by the
 * scalar code. */
/* s plus four rows' terms (v0 .. v3: a term each, a lane a row), row
 * after row. */
__attribute__((target("avx2"), always_inline))
static inline __m256d add_rows(__m256d s, __m256d v0, __m256d v1, __m256d v2, __m256d v3)
{
	__m256d t[4];

	lm__transpose4(t, v0, v1, v2, v3);
	s = _mm256_add_pd(s, t[0]);
	s = _mm256_add_pd(s, t[1]);
	s = _mm256_add_pd(s, t[2]);
	return _mm256_add_pd(s, t[3]);
}

__attribute__((target("avx2")))
static void info_rows_avx2(double acc[9], const lm__info_rows *r)
{
	__m256d s1 = _mm256_loadu_pd(acc), s2 = _mm256_loadu_pd(acc + 4);
	double a22 = acc[8], last[4];
	size_t i;

	for (i = 0; i + 4 <= r->n; i += 4) {
		__m256d j0 = _mm256_loadu_pd(r->j0 + i), j1 = _mm256_loadu_pd(r->j1 + i);
		__m256d j2 = _mm256_loadu_pd(r->j2 + i), w = _mm256_loadu_pd(r->w + i);
		__m256d v = _mm256_loadu_pd(r->v + i);
		__m256d w0 = _mm256_mul_pd(w, j0), w1 = _mm256_mul_pd(w, j1);
		__m256d w2 = _mm256_mul_pd(w, j2);

		s1 = add_rows(s1, _mm256_div_pd(_mm256_mul_pd(w0, j0), v),
			      _mm256_div_pd(_mm256_mul_pd(w0, j1), v),
			      _mm256_div_pd(_mm256_mul_pd(w0, j2), v),
			      _mm256_div_pd(_mm256_mul_pd(w1, j0), v));
		s2 = add_rows(s2, _mm256_div_pd(_mm256_mul_pd(w1, j1), v),
			      _mm256_div_pd(_mm256_mul_pd(w1, j2), v),
			      _mm256_div_pd(_mm256_mul_pd(w2, j0), v),
			      _mm256_div_pd(_mm256_mul_pd(w2, j1), v));
		_mm256_storeu_pd(last, _mm256_div_pd(_mm256_mul_pd(w2, j2), v));
		a22 += last[0];
		a22 += last[1];
		a22 += last[2];
		a22 += last[3];
	}
	_mm256_storeu_pd(acc, s1);
	_mm256_storeu_pd(acc + 4, s2);
	acc[8] = a22;
	for (; i < r->n; i++)
		info_row_add(acc, r->j0[i], r->j1[i], r->j2[i], r->w[i], r->v[i]);
}

/* The pairs' (nx, ny) != (0, 0) of four pairs from i, as a mask vector. */
__attribute__((target("avx2"), always_inline))
static inline __m256d line_lanes(const lm__pairs *o, size_t i)
{
	const __m256d zero = _mm256_setzero_pd();

	return _mm256_or_pd(_mm256_cmp_pd(_mm256_loadu_pd(o->nx + i), zero, _CMP_NEQ_UQ),
			    _mm256_cmp_pd(_mm256_loadu_pd(o->ny + i), zero, _CMP_NEQ_UQ));
}

/* lm__info_line_residuals_scalar() four pairs a step: the line pairs'
 * lanes moved to the front and stored at the end of res. */
__attribute__((target("avx2")))
static size_t info_line_residuals_avx2(double *res, const lm__pairs *o)
{
	size_t i, m = 0;

	for (i = 0; i + 4 <= o->m; i += 4) {
		int ml = _mm256_movemask_pd(line_lanes(o, i));

		keep4(res + m, _mm256_loadu_pd(o->r + i),
		      _mm256_load_si256((const __m256i *)lm__lanes_keep[ml]));
		m += lm__lanes_kept[ml];
	}
	for (; i < o->m; i++) {
		res[m] = o->r[i];
		m += o->nx[i] != 0.0 || o->ny[i] != 0.0;
	}
	return m;
}

/* lm__info_lines_scalar() four pairs a step while all four are lines
 * and the rows have room for them: j2 in lanes, the rows kept moved to
 * the front and stored at the end of r's arrays; the scalar code from
 * the first four with a point-to-point pair on. */
__attribute__((target("avx2")))
static size_t info_lines_avx2(lm__info_rows *r, const lm__pairs *o, size_t i, size_t room,
			      double keep, double x0, double y0)
{
	const __m256d vkeep = _mm256_set1_pd(keep), vx0 = _mm256_set1_pd(x0);
	const __m256d vy0 = _mm256_set1_pd(y0), sign = _mm256_set1_pd(-0.0);
	size_t k = r->n;

	for (; i + 4 <= o->m && k + 4 <= room; i += 4) {
		__m256d nx, ny, j2;
		__m256i pk;
		int mk;

		if (_mm256_movemask_pd(line_lanes(o, i)) != 0xf)
			break;
		nx = _mm256_loadu_pd(o->nx + i);
		ny = _mm256_loadu_pd(o->ny + i);
		/* not above keep (NaN kept, as the scalar test keeps it) */
		mk = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_loadu_pd(o->r + i), vkeep, _CMP_NGT_UQ));
		j2 = _mm256_add_pd(
			_mm256_mul_pd(_mm256_xor_pd(nx, sign),
				      _mm256_sub_pd(_mm256_loadu_pd(o->py + i), vy0)),
			_mm256_mul_pd(ny, _mm256_sub_pd(_mm256_loadu_pd(o->px + i), vx0)));
		pk = _mm256_load_si256((const __m256i *)lm__lanes_keep[mk]);
		keep4(r->j0 + k, nx, pk);
		keep4(r->j1 + k, ny, pk);
		keep4(r->j2 + k, j2, pk);
		keep4(r->qx + k, _mm256_loadu_pd(o->qx + i), pk);
		keep4(r->qy + k, _mm256_loadu_pd(o->qy + i), pk);
		k += lm__lanes_kept[mk];
	}
	r->n = k;
	return lm__info_lines_scalar(r, o, i, room, keep, x0, y0);
}
#endif

/* Either o's pairs (f NULL) or f's. */
static void pair_block(lm__paired *o, lm__pairs *f, const lm__surface *s, const lm__placed *b,
		       size_t n, double dmax, double half_gap)
{
	size_t t = 0;

#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2"))
		t = f ? pair_avx2_full(f, s, b, n, dmax, half_gap) :
			pair_avx2_d2(o, s, b, n, dmax, half_gap);
#endif
	for (; t < n; t++)
		if (f)
			pair_one_full(f, s, b, t, dmax, half_gap);
		else
			pair_one(o, s, b, t, dmax, half_gap);
}

void lm__pair_rays(lm__paired *o, const lm__surface *s, const lm__placed *b, size_t n,
		   double dmax, double half_gap)
{
	pair_block(o, NULL, s, b, n, dmax, half_gap);
}

void lm__pair_full(lm__pairs *o, const lm__surface *s, const lm__placed *b, size_t n,
		   double dmax, double half_gap)
{
	pair_block(NULL, o, s, b, n, dmax, half_gap);
}

void lm__pairs_normal_equations(double ab[9], const lm__pairs *o, double ik2, double cx,
				double cy)
{
#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2")) {
		normal_equations_avx2(ab, o, ik2, cx, cy);
		return;
	}
#endif
	lm__pairs_normal_equations_scalar(ab, o, ik2, cx, cy);
}

void lm__pairs_centroid(double cw[3], const lm__pairs *o, double keep)
{
#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2")) {
		centroid_avx2(cw, o, keep);
		return;
	}
#endif
	lm__pairs_centroid_scalar(cw, o, keep);
}

void lm__info_rows_add(double acc[9], const lm__info_rows *r)
{
#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2")) {
		info_rows_avx2(acc, r);
		return;
	}
#endif
	lm__info_rows_add_scalar(acc, r);
}

size_t lm__info_line_residuals(double *res, const lm__pairs *o)
{
#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2"))
		return info_line_residuals_avx2(res, o);
#endif
	return lm__info_line_residuals_scalar(res, o);
}

size_t lm__info_lines(lm__info_rows *r, const lm__pairs *o, size_t i, size_t room, double keep,
		      double x0, double y0)
{
#ifdef PAIR_LANES
	if (__builtin_cpu_supports("avx2"))
		return info_lines_avx2(r, o, i, room, keep, x0, y0);
#endif
	return lm__info_lines_scalar(r, o, i, room, keep, x0, y0);
}
