/* Point-to-line least squares with robust (Cauchy) weights. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "align-private.h"

/* The largest residual t such that any median residual up to t leaves a
 * refinement's kernel at floor_keep (3σ below it, σ = 1.4826 × median)
 * and, when tighten, its search at the 0.1 m floor (6σ + 5 cm at most
 * 0.1 m), as rounded: the products are monotonic, so t itself is checked. */
static double median_matters_above(double floor_keep, int tighten)
{
	double t = floor_keep / (3.0 * 1.4826);

	if (tighten && t > 0.05 / (6.0 * 1.4826))
		t = 0.05 / (6.0 * 1.4826);
	while (t > 0.0 && !(3.0 * (1.4826 * t) <= floor_keep &&
			    (!tighten || 6.0 * (1.4826 * t) + 0.05 <= 0.1)))
		t = nextafter(t, 0.0);
	return t;
}

/* Solve the 3×3 symmetric system A x = b (Cholesky, with a little damping
 * so a corridor's unconstrained direction stays put instead of drifting). */
static int solve3(double A[3][3], const double b[3], double x[3])
{
	double L[3][3] = { { 0 } }, y[3], tr = A[0][0] + A[1][1] + A[2][2];
	int i, j, k;

	for (i = 0; i < 3; i++)
		A[i][i] += 1e-6 * tr + 1e-12;
	for (i = 0; i < 3; i++)
		for (j = 0; j <= i; j++) {
			double s = A[i][j];

			for (k = 0; k < j; k++)
				s -= L[i][k] * L[j][k];
			if (i == j) {
				if (s <= 0.0)
					return -1;
				L[i][i] = sqrt(s);
			} else {
				L[i][j] = s / L[j][j];
			}
		}
	for (i = 0; i < 3; i++) {
		double s = b[i];

		for (k = 0; k < i; k++)
			s -= L[i][k] * y[k];
		y[i] = s / L[i][i];
	}
	for (i = 2; i >= 0; i--) {
		double s = y[i];

		for (k = i + 1; k < 3; k++)
			s -= L[k][i] * x[k];
		x[i] = s / L[i][i];
	}
	return 0;
}

/* Pairs a refinement keeps on the stack (a scan of up to 721 beams);
 * larger point sets take the heap. */
#define STACK_PAIRS 768

/* Coarse to fine (lm__refine()): at most every COARSE_STRIDE-th point, no
 * fewer than COARSE_POINTS a level; a level ends with a step under
 * COARSE_STEP_M and COARSE_STEP_RAD; the last FINE_LAST iterations that
 * max_iter allows take all points. */
#define COARSE_STRIDE 4
#define COARSE_POINTS 100
#define COARSE_STEP_M 5e-3
#define COARSE_STEP_RAD 5e-3
#define FINE_LAST 2

/* A refinement's stop: a step under half a millimetre and 0.006°, well
 * under what the pose is known to (a centimetre's noise over a few
 * hundred points: about a millimetre); the steps shrink about fourfold
 * an iteration by then, so what is left is under a fifth of a millimetre. */
#define STEP_M 5e-4
#define STEP_RAD 1e-4
/* The poses a refinement remembers, to tell a cycle (of 2 or 3). */
#define CYCLE_SEEN 3

/* Whether pose p at iteration it is back within a stop's step of where
 * it was 2 or 3 iterations ago (seen[k % CYCLE_SEEN]: the pose after
 * iteration k); if so, p becomes the mean of the cycle's poses. */
static int cycled(const lm_pose seen[CYCLE_SEEN], unsigned int it, lm_pose *p)
{
	unsigned int period, k;

	for (period = 2; period <= CYCLE_SEEN && period <= it; period++) {
		const lm_pose *q = &seen[(it - period) % CYCLE_SEEN];
		lm_pose sum = *p;

		if (!(fabs(p->x - q->x) < STEP_M && fabs(p->y - q->y) < STEP_M &&
		      fabs(p->theta - q->theta) < STEP_RAD))
			continue;
		for (k = 1; k < period; k++) {
			const lm_pose *r = &seen[(it - k) % CYCLE_SEEN];

			sum.x += r->x;
			sum.y += r->y;
			sum.theta += r->theta;
		}
		p->x = sum.x / period;
		p->y = sum.y / period;
		p->theta = sum.theta / period;
		return 1;
	}
	return 0;
}

/* A point scan's pair of point v (lm__surface_nearest()) added to o. */
static void pair_nearest(lm__pairs *o, const lm__surface *s, const lm_point *v, double px,
			 double py, double c, double sn, double dmax)
{
	lm_point p;
	double d2;
	long j;

	p.x = px + c * v->x - sn * v->y;
	p.y = py + sn * v->x + c * v->y;
	j = lm__surface_nearest(s, p, dmax, &d2);
	if (j >= 0)
		lm__pairs_add(o, p, s->p[j], s->normal[j], d2);
}

/* The pairs of pts[0], pts[stride], .. (n / stride of them) placed by
 * pose (c, sn: its cosine and sine) within dmax of s (a projective
 * surface: and half the gap between rays at their range) added to o, in
 * order: the refinement's and the information's. */
static inline __attribute__((always_inline)) void
pairs_of(lm__pairs *o, const lm__surface *s, const lm_point *pts, size_t n, size_t stride,
	 const lm_pose *pose, double c, double sn, double dmax)
{
	/* Locals: the stores into the pairs could alias *pose and s. */
	const double px = pose->x, py = pose->y, half_gap = 0.5 * s->spacing;
	const int projective = s->projective;
	lm__placed blk;
	size_t base, t;

	for (base = 0; base < n; base += LM__PLACE_BLOCK * stride) {
		size_t cnt = (n - base + stride - 1) / stride;

		if (cnt > LM__PLACE_BLOCK)
			cnt = LM__PLACE_BLOCK;
		if (projective) {
			lm__place(&blk, s, pts + base, cnt, stride, pose, c, sn);
			/* within dmax + half_gap ρ: half the gap between
			 * two rays at the point's range, where a sparse
			 * surface leaves its nearest point */
			lm__pair_full(o, s, &blk, cnt, dmax, half_gap);
		} else {
			for (t = 0; t < cnt; t++)
				pair_nearest(o, s, &pts[base + t * stride], px, py, c, sn, dmax);
		}
	}
}

static unsigned int refine(const lm__surface *s, const lm_point *pts, size_t n,
			   lm_pose *pose, double max_dist, unsigned int max_iter,
			   const atomic_int *stop, unsigned int at, double min_pairs,
			   int *gave_up);

unsigned int lm__refine(const lm__surface *s, const lm_point *pts, size_t n,
			lm_pose *pose, double max_dist, unsigned int max_iter)
{
	return refine(s, pts, n, pose, max_dist, max_iter, NULL, 0, 0.0, NULL);
}

unsigned int lm__refine_unless(const lm__surface *s, const lm_point *pts, size_t n,
			       lm_pose *pose, double max_dist, unsigned int max_iter,
			       const atomic_int *stop)
{
	return refine(s, pts, n, pose, max_dist, max_iter, stop, 0, 0.0, NULL);
}

unsigned int lm__refine_floor(const lm__surface *s, const lm_point *pts, size_t n,
			      lm_pose *pose, double max_dist, unsigned int max_iter,
			      unsigned int at, double min_pairs, int *gave_up)
{
	*gave_up = 0;
	return refine(s, pts, n, pose, max_dist, max_iter, NULL, at, min_pairs, gave_up);
}

static unsigned int refine(const lm__surface *s, const lm_point *pts, size_t n,
			   lm_pose *pose, double max_dist, unsigned int max_iter,
			   const atomic_int *stop, unsigned int at, double min_pairs,
			   int *gave_up)
{
	/* The pairs (lm__pairs: 8 arrays) and the median's two scratch
	 * arrays: 10 arrays, each with room for 3 more. */
	const size_t cap = n + 3;
	double stack_pv[10 * (STACK_PAIRS + 3)], *pv = stack_pv;
	double *w1, *w2;
	lm__pairs pr;
	lm_pose seen[CYCLE_SEEN];
	double dmax = max_dist;
	unsigned int it;
	size_t stride = 1;

	/* A copy that the stores into the pairs cannot alias: the surface's
	 * constants stay in registers through the pairing loop. */
	const lm__surface sc = *s;

	s = &sc;
	if (n == 0)
		return 0;
	if (n > STACK_PAIRS) {
		pv = malloc(10 * cap * sizeof(*pv));
		if (!pv)
			return 0;
	}
	w1 = pv + 8 * cap;
	w2 = pv + 9 * cap;
	for (it = 0; it < CYCLE_SEEN; it++)
		seen[it] = *pose;
	/* Coarse to fine: the big moves from a far start need not every
	 * point, so the first iterations take every stride-th (no fewer
	 * than COARSE_POINTS of them); the finer levels follow as the steps
	 * shrink, and the answer is always that of all points. */
	while (n / (2 * stride) >= COARSE_POINTS && stride < COARSE_STRIDE)
		stride *= 2;
	for (it = 0; it < max_iter; it++) {
		double c, sn;
		double A[3][3] = { { 0 } }, b[3] = { 0 }, x[3], cx = 0, cy = 0;
		double sigma, keep, ik2, sched, floor_keep, small_max, wsum = 0.0;
		size_t m, small, big;
		int median_small;

		if (stop && atomic_load_explicit(stop, memory_order_relaxed))
			break;
		sched = 0.25 * pow(0.6, (double)it);
		floor_keep = fmax(s->tol_m, sched);
		small_max = median_matters_above(floor_keep, it >= 2);
		c = cos(pose->theta);
		sn = sin(pose->theta);
		lm__pairs_on(&pr, pv, cap, small_max);
		pairs_of(&pr, s, pts, n, stride, pose, c, sn, dmax);
		m = pr.m;
		small = pr.small;
		big = pr.big;
		if (gave_up && it == at && (double)m * (double)stride < min_pairs) {
			*gave_up = 1;
			break;
		}
		if (m < 3)
			goto degenerate;
		/* Robust scale from the median residual. The kernel starts wide,
		 * so that the few points that pin a corridor's length still pull
		 * from a few centimetres away, and narrows as the pose settles.
		 * A median at or below small_max gives the floor whatever its
		 * value: then it is not looked for. */
		median_small = small > m / 2;
		sigma = median_small ? 0.0
				     : 1.4826 * lm__select_kth(pr.res, big, m / 2 - small, w1, w2);
		keep = median_small ? floor_keep : fmax(3.0 * sigma, floor_keep);
		ik2 = 1.0 / (keep * keep);
		/* The weights as the sums read them, no pass of their own. */
		{
			double cw[3];

			lm__pairs_centroid(cw, &pr, keep);
			cx = cw[0];
			cy = cw[1];
			wsum = cw[2];
		}
		if (!(wsum > 0.0))
			goto degenerate;
		cx /= wsum;
		cy /= wsum;
		/* The normal equations: the one loop every pair of every
		 * iteration goes through. */
		{
			double ab[9];

			lm__pairs_normal_equations(ab, &pr, ik2, cx, cy);
			A[0][0] = ab[0]; A[0][1] = A[1][0] = ab[1]; A[0][2] = A[2][0] = ab[2];
			A[1][1] = ab[3]; A[1][2] = A[2][1] = ab[4]; A[2][2] = ab[5];
			b[0] = ab[6]; b[1] = ab[7]; b[2] = ab[8];
		}
		if (solve3(A, b, x) < 0)
			goto degenerate;
		{
			/* Turn by x[2] about the centroid, then shift by x[0..1]. */
			double cr = cos(x[2]), sr = sin(x[2]);
			double tx = pose->x - cx, ty = pose->y - cy;

			pose->x = cr * tx - sr * ty + cx + x[0];
			pose->y = sr * tx + cr * ty + cy + x[1];
			pose->theta += x[2];
		}
		/* Tighten the search once the big moves are done. */
		if (it >= 2)
			dmax = median_small ? 0.1 : fmax(fmin(dmax, 6.0 * sigma + 0.05), 0.1);
		/* Done when the pose moves by less than a stop's step more
		 * (the kernel has narrowed to the residuals by then: keep is
		 * never below sched). */
		if (stride == 1 && fabs(x[0]) < STEP_M &&
		    fabs(x[1]) < STEP_M && fabs(x[2]) < STEP_RAD)
			break;
		/* Or when it came back, within as much, to where it was two or
		 * three iterations ago: a point or two trading pairs each
		 * iteration, a cycle that would go on to max_iter. The answer
		 * is the cycle's middle. */
		if (stride == 1 && cycled(seen, it, pose))
			break;
		seen[it % CYCLE_SEEN] = *pose;
		/* The next level once a step moves less than the coarse
		 * points can tell; all points for the last iterations. */
		if (stride > 1 && ((fabs(x[0]) < COARSE_STEP_M && fabs(x[1]) < COARSE_STEP_M &&
				    fabs(x[2]) < COARSE_STEP_RAD) || it + FINE_LAST + 1 >= max_iter))
			stride = it + FINE_LAST + 1 >= max_iter ? 1 : stride / 2;
		continue;
degenerate:
		/* Too few pairs or a singular system: a sparse level saw too
		 * little, so the same iteration again on all points before
		 * giving up. */
		if (stride == 1)
			break;
		stride = 1;
		it--;
	}
	if (pv != stack_pv)
		free(pv);
	return it;
}

/* A point's share of an independent measurement: the errors of a scan's
 * neighbouring points are anything but independent (one surface, one
 * calibration), over about LM__CORRELATION_M; points that far apart are. */
static double corr(const lm__surface *s, double range)
{
	double gap = s->spacing > 0.0 ? range * s->spacing : LM__POINT_GAP_M;
	double f = gap / LM__CORRELATION_M;

	return f < 1.0 ? f : 1.0; /* fmin(), no call */
}

/* A scan point's range: a scanner's ranges neither overflow nor
 * underflow when squared, so no hypot() (its care costs ten times the
 * square root, on every row of the information). */
static inline double range_of(double x, double y)
{
	return sqrt(x * x + y * y);
}

/* Rows the information adds at a time. */
#define INFO_ROWS 128

/* One point-to-point row into r. */
static inline void info_row(lm__info_rows *r, double j0, double j1, double j2, double w,
			    double v)
{
	size_t k = r->n++;

	r->j0[k] = j0;
	r->j1[k] = j1;
	r->j2[k] = j2;
	r->w[k] = w;
	r->v[k] = v;
}

void lm__information(double info[9], const lm__surface *s, const lm_point *pts,
		     size_t n, const lm_pose *pose)
{
	/* The pairs (lm__pairs: 8 arrays) and the median's two scratch
	 * arrays, as the refinement's; the rows a block at a time. */
	const size_t cap = n + 3;
	double stack_pv[10 * (STACK_PAIRS + 3)], *pv = stack_pv;
	double rv[7][INFO_ROWS + 3];
	lm__info_rows rows = { rv[0], rv[1], rv[2], rv[3], rv[4], rv[5], rv[6], 0 };
	double c = cos(pose->theta), sn = sin(pose->theta), acc[9] = { 0 };
	double sigma, keep, var;
	lm__pairs pr;
	size_t i, k, m;

	memset(info, 0, 9 * sizeof(*info));
	if (n > STACK_PAIRS && !(pv = malloc(10 * cap * sizeof(*pv))))
		return;
	/* Every point placed by the pose and its pair within 0.2 m (and
	 * half the rays' gap); no residual is small (res is the line pairs'
	 * alone, below). */
	lm__pairs_on(&pr, pv, cap, INFINITY);
	pairs_of(&pr, s, pts, n, 1, pose, c, sn, 0.2);
	/* The residual spread, of the point-to-line pairs. */
	m = lm__info_line_residuals(pr.res, &pr);
	sigma = m >= 3 ? 1.4826 * lm__select_kth(pr.res, m, m / 2, pv + 8 * cap, pv + 9 * cap)
		       : 0.0;
	sigma = fmax(sigma, s->tol_m / 3.0);
	keep = 3.0 * sigma;
	var = sigma * sigma;
	/* The constraints within it, pair after pair: runs of point-to-line
	 * pairs, then a point-to-point one. */
	for (i = 0; i < pr.m;) {
		size_t k0 = rows.n;

		i = lm__info_lines(&rows, &pr, i, INFO_ROWS, keep, pose->x, pose->y);
		for (k = k0; k < rows.n; k++) {
			rows.w[k] = corr(s, range_of(rows.qx[k], rows.qy[k]));
			rows.v[k] = var;
		}
		if (rows.n + 2 > INFO_ROWS) {
			lm__info_rows_add(acc, &rows);
			rows.n = 0;
		}
		if (i < pr.m && pr.nx[i] == 0.0 && pr.ny[i] == 0.0) {
			/* Point to point, at a quarter of the weight, as in
			 * the refinement; its noise is the spread (set by the
			 * point-to-line residuals) and the sampling: a point
			 * may land anywhere between two neighbours. r is
			 * √d², d² the squared distance. */
			double ux = pr.px[i] - pose->x, uy = pr.py[i] - pose->y;
			double range = range_of(pr.qx[i], pr.qy[i]), gap, v, w;

			gap = 0.5 * s->spacing * range;
			v = sigma * sigma + gap * gap / 3.0;
			if (!(pr.r[i] > 3.0 * sqrt(v))) {
				w = corr(s, range);
				info_row(&rows, 0.5, 0.0, -0.5 * uy, w, v);
				info_row(&rows, 0.0, 0.5, 0.5 * ux, w, v);
			}
			i++;
		}
	}
	lm__info_rows_add(acc, &rows);
	memcpy(info, acc, sizeof(acc));
	if (pv != stack_pv)
		free(pv);
}
