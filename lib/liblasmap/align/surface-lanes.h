/* The per-point loops of a surface's build (align-surface.c), built apart
 * with the flags that let them vectorize (lanes.mk). Not installed. */
#ifndef LM_ALIGN_SURFACE_LANES_H
#define LM_ALIGN_SURFACE_LANES_H

#include <stddef.h>

/* How many of the ranges r[0..n-1] lie on a whole multiple of q: u = r/q
 * within 1e-3 of floor(u + 0.5) (lm__range_quantum()'s test, the same
 * doubles). */
size_t lm__quantum_count(const double *r, size_t n, double q);

/* link[i] for the n points xy (x, y interleaved) of ranges r and rays
 * ray (as doubles), i < n - 1: whether points i and i + 1 are one
 * surface (lm__surface_build()'s test, the same doubles); polar: a polar
 * scan of that step (rad), else a scan of points. */
void lm__surface_links(unsigned char *link, const double *xy, const double *r,
		       const double *ray, size_t n, int polar, double step);

/* Padding either side of the point arrays lm__normals_fit() reads: the
 * widest fit reaches this many points from its own. */
#define LM__NORMAL_PAD 5

/* The arrays of lm__normals_fit(), n points each: x, y (padded by
 * LM__NORMAL_PAD either side, any finite value there), and per point how
 * many points of its run of linked points lie before it (a) and after it
 * (b), and the run's first (fx, fy) and last (lx, ly) points. */
typedef struct lm__normal_in {
	const double *x, *y, *a, *b, *fx, *fy, *lx, *ly;
	size_t n;
	/* The surface's tolerance (m, m per m of range) and the squared span
	 * below which a fit takes more neighbours. */
	double tol_m, tol_per_m, span2;
} lm__normal_in;

/* The normal of every point (xy: x, y interleaved), as
 * align-surface.c's fit_normal() of old computed it one point at a time:
 * the same neighbours, sums in the same order, the same doubles. */
void lm__normals_fit(double *xy, const lm__normal_in *in);

#endif
