/* A surface's per-point loops, vectorized: the range quantum's test, the
 * links between neighbours and the normals. Every test is a selection and both sides are computed, so
 * that GCC makes them four points at a time on AVX2 and two on the
 * baseline, picked at load time. The values are those of the scalar code
 * they replace, operation for operation: IEEE, no contraction (the AVX2
 * clone has no FMA), each point's sums in their own order. Built without
 * traps or errno (lanes.mk): the lanes whose answer is not taken may
 * divide by zero or take the root of a negative number. */
#include "config.h"

#include <math.h>
#include <stddef.h>

#include "surface-lanes.h"
#include "lm-hot.h"

LM_LANES
static size_t quantum_count(const double *restrict r, size_t n, double q)
{
	size_t i, on = 0;

	for (i = 0; i < n; i++) {
		double u = r[i] / q, f = floor(u + 0.5);

		on += fabs(u - f) < 1e-3;
	}
	return on;
}

size_t lm__quantum_count(const double *r, size_t n, double q)
{
	return quantum_count(r, n, q);
}

/* Point i's neighbours from o = -PAD to PAD, the fit's window a selection
 * of them; its size (half either side) as the scalar loop grew it. */
LM_LANES
static void normals(double *restrict xy, const double *restrict x, const double *restrict y,
		    const double *restrict a, const double *restrict b,
		    const double *restrict fx, const double *restrict fy,
		    const double *restrict lx, const double *restrict ly, size_t n,
		    double tol_m, double tol_per_m, double span2)
{
	/* Signed: the neighbours before the first point are at negative
	 * indices (the padding). */
	ptrdiff_t i, np = (ptrdiff_t)n;

	for (i = 0; i < np; i++) {
		double ai = a[i], bi = b[i], half = 5.0, done = 0.0, lo, hi, m;
		double mx = 0, my = 0, sxx = 0, sxy = 0, syy = 0;
		double r, tol, hh, lmin, c2, s2, rr, ca, sa, cb, sb, cc, sc, zero;
		int o, h;

		/* Two either side, more while they span less than span2,
		 * unless the run ends on both sides first. */
#pragma GCC unroll 4
		for (h = 2; h < 5; h++) {
			double dh = (double)h;
			double lox = ai >= dh ? x[i - h] : fx[i], loy = ai >= dh ? y[i - h] : fy[i];
			double hix = bi >= dh ? x[i + h] : lx[i], hiy = bi >= dh ? y[i + h] : ly[i];
			double dx = hix - lox, dy = hiy - loy;
			double stop = dx * dx + dy * dy >= span2 ? 1.0 : 0.0;

			stop = ai < dh && bi < dh ? 1.0 : stop;
			half = done == 0.0 && stop != 0.0 ? dh : half;
			done = stop != 0.0 ? 1.0 : done;
		}
		lo = ai < half ? ai : half;
		hi = bi < half ? bi : half;
		m = lo + hi + 1.0;
#pragma GCC unroll 11
		for (o = -LM__NORMAL_PAD; o <= LM__NORMAL_PAD; o++) {
			double in = o < 0 ? (double)-o <= lo : (double)o <= hi;

			mx = in != 0.0 ? mx + x[i + o] : mx;
			my = in != 0.0 ? my + y[i + o] : my;
		}
		mx /= m;
		my /= m;
#pragma GCC unroll 11
		for (o = -LM__NORMAL_PAD; o <= LM__NORMAL_PAD; o++) {
			double in = o < 0 ? (double)-o <= lo : (double)o <= hi;
			double dx = x[i + o] - mx, dy = y[i + o] - my;

			sxx = in != 0.0 ? sxx + dx * dx : sxx;
			sxy = in != 0.0 ? sxy + dx * dy : sxy;
			syy = in != 0.0 ? syy + dy * dy : syy;
		}
		/* The spread across the principal axis against the tolerance. */
		r = sqrt(x[i] * x[i] + y[i] * y[i]);
		tol = tol_m + tol_per_m * r;
		hh = 0.5 * (sxx - syy);
		lmin = 0.5 * (sxx + syy) - sqrt(hh * hh + sxy * sxy);
		zero = m < 2.0 ? 1.0 : 0.0;
		zero = m >= 3.0 && lmin > m * tol * tol / 4.0 ? 1.0 : zero;
		/* The normal across the principal axis by the half-angle
		 * formulas: the larger of sine and cosine from 1 ± cos 2a. */
		c2 = sxx - syy;
		s2 = 2.0 * sxy;
		rr = sqrt(c2 * c2 + s2 * s2);
		cb = sqrt(0.5 * (1.0 + c2 / rr));
		sb = s2 / (2.0 * rr * cb);
		sc = copysign(sqrt(0.5 * (1.0 - c2 / rr)), s2);
		cc = s2 / (2.0 * rr * sc);
		ca = c2 >= 0.0 ? cb : cc;
		sa = c2 >= 0.0 ? sb : sc;
		ca = rr > 0.0 ? ca : 1.0;
		sa = rr > 0.0 ? sa : 0.0;
		xy[2 * i] = zero != 0.0 ? 0.0 : -sa;
		xy[2 * i + 1] = zero != 0.0 ? 0.0 : ca;
	}
}

void lm__normals_fit(double *xy, const lm__normal_in *in)
{
	normals(xy, in->x, in->y, in->a, in->b, in->fx, in->fy, in->lx, in->ly, in->n,
		in->tol_m, in->tol_per_m, in->span2);
}

/* Consecutive points are one surface when the gap is what a surface seen
 * at up to ~80° incidence leaves between two rays (6 r step, within 0.2
 * to 1 m; 0.2 m for a point scan, step 0), and one missing ray between
 * them is tolerated, not more (polar scans). */
LM_LANES
static void links(unsigned char *restrict link, const double *restrict xy,
		  const double *restrict r, const double *restrict ray, size_t n, double polar,
		  double step)
{
	size_t i;

	for (i = 0; i + 1 < n; i++) {
		double dx = xy[2 * i + 2] - xy[2 * i], dy = xy[2 * i + 3] - xy[2 * i + 1];
		double g = polar != 0.0 ? 6.0 * r[i] * step : 0.0;
		double near;

		g = g < 0.2 ? 0.2 : g;
		g = g > 1.0 ? 1.0 : g;
		near = polar == 0.0 || ray[i + 1] - ray[i] <= 2.0 ? 1.0 : 0.0;
		link[i] = near != 0.0 && dx * dx + dy * dy <= g * g;
	}
}

void lm__surface_links(unsigned char *link, const double *xy, const double *r,
		       const double *ray, size_t n, int polar, double step)
{
	links(link, xy, r, ray, n, polar ? 1.0 : 0.0, step);
}
