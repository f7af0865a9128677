/* The grid traversal (Amanatides–Woo) with free-space jumps. Two rays of
 * a fan are traced at once, one cell or jump each in turn, so that the
 * memory loads of the two overlap; a finished ray's place goes to the
 * fan's next ray. Every ray follows exactly the same arithmetic as it
 * would alone, so the pairing changes speed only. */
#include "config.h"

#include <math.h>
#include <stdint.h>

#include "raycast-private.h"

/* Jumping costs a few steps' worth of work: only jump when it saves more. */
#define JUMP_MIN 16u

typedef struct ray {
	double dx, dy;        /* unit direction */
	double inv_x, inv_y;  /* 1 / dx, 1 / dy (0 along an axis) */
	double off_x, off_y;  /* +inf along an axis, else 0 */
	double bx, by;        /* 1 when stepping up, else 0 */
	double t;             /* distance at which the current cell was entered */
	double tx, ty;        /* distance to the next x / y cell boundary */
	long ix, iy, sx, sy;
	const uint16_t *p;    /* current cell */
} ray;

/* The distance to the far boundary of column ix (row iy): the one formula
 * for cell crossings, used on every path, so the reported distance to an
 * occupied cell never depends on how the ray got there. `off` is +inf for
 * a ray parallel to that axis (inv = 0), else 0. */
static inline double cross(long i, double b, double o, double inv, double off)
{
	return ((double)i + b - o) * inv + off;
}

/* Where a ray from outside enters the map box [1, W+1) x [1, H+1) of the
 * padded grid: 1 and *t, or 0 if it misses. The box's sides are crossed
 * at distances given by the crossing formula, so that settle() agrees
 * that the ray has just entered. */
static int enter_box(const lm_raycaster *rc, const ray *r, double ox,
		     double oy, double *t)
{
	const long w = (long)rc->width, h = (long)rc->height;
	double t0 = 0.0, t1 = INFINITY;

	if (r->off_x == 0.0) {
		t0 = fmax(t0, cross(r->sx > 0 ? 0 : w + 1, r->bx, ox, r->inv_x, 0.0));
		t1 = fmin(t1, cross(r->sx > 0 ? w : 1, r->bx, ox, r->inv_x, 0.0));
	} else if (ox < 1.0 || ox >= (double)w + 1.0) {
		return 0;
	}
	if (r->off_y == 0.0) {
		t0 = fmax(t0, cross(r->sy > 0 ? 0 : h + 1, r->by, oy, r->inv_y, 0.0));
		t1 = fmin(t1, cross(r->sy > 0 ? h : 1, r->by, oy, r->inv_y, 0.0));
	} else if (oy < 1.0 || oy >= (double)h + 1.0) {
		return 0;
	}
	if (!(t0 < t1))
		return 0;
	*t = t0;
	return 1;
}

static long clamp_cell(double p, size_t n)
{
	long i = (long)floor(p);

	return i < 1 ? 1 : i > (long)n ? (long)n : i;
}

/* Put the ray in the cell the traversal itself places it in at distance
 * r->t: the column i with c(i - sx) <= t <= c(i), c being the crossing
 * formula, and the same for the row. A cell found by flooring a computed
 * point can disagree when the ray runs almost parallel to a grid line
 * close to the point: one column early, the ray would then follow the
 * wrong column for a long way; one column late, a crossing would fall
 * behind r->t and send the distance back. Moving by the crossings alone,
 * without looking at the cells, restores the traversal's own view. */
static void settle(const lm_raycaster *rc, ray *r, double ox, double oy)
{
	if (r->off_x == 0.0) {
		while (cross(r->ix, r->bx, ox, r->inv_x, 0.0) < r->t)
			r->ix += r->sx;
		while (cross(r->ix - r->sx, r->bx, ox, r->inv_x, 0.0) > r->t)
			r->ix -= r->sx;
	}
	if (r->off_y == 0.0) {
		while (cross(r->iy, r->by, oy, r->inv_y, 0.0) < r->t)
			r->iy += r->sy;
		while (cross(r->iy - r->sy, r->by, oy, r->inv_y, 0.0) > r->t)
			r->iy -= r->sy;
	}
	r->tx = cross(r->ix, r->bx, ox, r->inv_x, r->off_x);
	r->ty = cross(r->iy, r->by, oy, r->inv_y, r->off_y);
	r->p = rc->cell + r->iy * (long)rc->wp + r->ix;
}

/* Set a ray up at its first cell: 1, or 0 with *out set when it never
 * reaches the map within range. */
static int start(const lm_raycaster *rc, ray *r, double ox, double oy,
		 double dx, double dy, double tmax, double *out)
{
	r->dx = dx;
	r->dy = dy;
	r->sx = dx > 0.0 ? 1 : -1;
	r->sy = dy > 0.0 ? 1 : -1;
	r->bx = dx > 0.0 ? 1.0 : 0.0;
	r->by = dy > 0.0 ? 1.0 : 0.0;
	r->inv_x = dx != 0.0 ? 1.0 / dx : 0.0;
	r->inv_y = dy != 0.0 ? 1.0 / dy : 0.0;
	r->off_x = dx != 0.0 ? 0.0 : INFINITY;
	r->off_y = dy != 0.0 ? 0.0 : INFINITY;
	r->t = 0.0;
	if (ox >= 1.0 && oy >= 1.0 && ox < (double)rc->width + 1.0 &&
	    oy < (double)rc->height + 1.0) {
		r->ix = (long)ox;
		r->iy = (long)oy;
	} else {
		if (!enter_box(rc, r, ox, oy, &r->t) || r->t >= tmax) {
			*out = INFINITY;
			return 0;
		}
		r->ix = clamp_cell(ox + r->t * dx, rc->width);
		r->iy = clamp_cell(oy + r->t * dy, rc->height);
	}
	settle(rc, r, ox, oy);
	return 1;
}

/* One move of one ray: 1 and *out set when it is finished. */
__attribute__((always_inline)) static inline int advance(const lm_raycaster *rc, ray *r, double ox, double oy,
			  double tmax, const int jump, double *out)
{
	unsigned v = *r->p;

	if (v >= LM__CELL_EXIT) {
		*out = v == LM__CELL_OCC ? r->t : INFINITY;
		return 1;
	}
	if (jump && v >= JUMP_MIN) {
		double tn = r->t + (double)v * (1.0 / LM__JUMP_UNIT), px, py;

		px = ox + tn * r->dx;
		py = oy + tn * r->dy;
		/* Nothing in between: out of range, or well off the map (the
		 * ring of exit cells is one cell wide; rounding is far less). */
		if (!(tn < tmax && px > 0.5 && py > 0.5 &&
		      px < (double)rc->width + 1.5 && py < (double)rc->height + 1.5)) {
			*out = INFINITY;
			return 1;
		}
		r->ix = (long)px;
		r->iy = (long)py;
		r->t = tn;
		settle(rc, r, ox, oy);
		return 0;
	}
	if (!jump) {
		/* Cell by cell, branches predict well: runs of steps along
		 * the same axis repeat. */
		if (r->tx <= r->ty) {
			r->t = r->tx;
			r->ix += r->sx;
			r->p += r->sx;
			r->tx = cross(r->ix, r->bx, ox, r->inv_x, r->off_x);
		} else {
			r->t = r->ty;
			r->iy += r->sy;
			r->p += r->sy * (long)rc->wp;
			r->ty = cross(r->iy, r->by, oy, r->inv_y, r->off_y);
		}
	} else {
		/* Near obstacles, between jumps, which boundary comes first
		 * is a coin toss for the predictor: go branch-free. The
		 * crossing not taken is recomputed to the same value, as it
		 * depends on the cell index only. */
		const long mx = -(long)(r->tx <= r->ty), my = ~mx;

		r->t = r->tx <= r->ty ? r->tx : r->ty;
		r->ix += r->sx & mx;
		r->iy += r->sy & my;
		r->p += (r->sx & mx) + ((r->sy * (long)rc->wp) & my);
		r->tx = cross(r->ix, r->bx, ox, r->inv_x, r->off_x);
		r->ty = cross(r->iy, r->by, oy, r->inv_y, r->off_y);
	}
	if (r->t >= tmax) {
		*out = INFINITY;
		return 1;
	}
	return 0;
}

/* Two rays in flight: each of the pair is kept in registers (named
 * locals, not an array), and while one waits for its cell to load the
 * other moves. When one finishes it takes the fan's next ray. */
__attribute__((always_inline)) static inline void trace(
	const lm_raycaster *rc, double ox, double oy, const double *dir,
	size_t n, double tmax, const int jump, double *out)
{
	size_t next = 0, ia = 0, ib = 0;
	int la = 0, lb = 0;
	ray a, b;

	for (;;) {
		while (!la && next < n) {
			la = start(rc, &a, ox, oy, dir[2 * next], dir[2 * next + 1],
				   tmax, &out[next]);
			ia = next++;
		}
		while (!lb && next < n) {
			lb = start(rc, &b, ox, oy, dir[2 * next], dir[2 * next + 1],
				   tmax, &out[next]);
			ib = next++;
		}
		if (la && lb) {
			do {
				if (advance(rc, &a, ox, oy, tmax, jump, &out[ia]))
					la = 0;
				if (advance(rc, &b, ox, oy, tmax, jump, &out[ib]))
					lb = 0;
			} while (la && lb);
			continue;
		}
		/* The fan is exhausted: finish the one left alone. */
		if (la)
			while (!advance(rc, &a, ox, oy, tmax, jump, &out[ia]))
				;
		if (lb)
			while (!advance(rc, &b, ox, oy, tmax, jump, &out[ib]))
				;
		return;
	}
}

void lm__trace_rays(const lm_raycaster *rc, double ox, double oy,
		    const double *dir, size_t n, double tmax, int jump,
		    double *out)
{
	if (jump)
		trace(rc, ox, oy, dir, n, tmax, 1, out);
	else
		trace(rc, ox, oy, dir, n, tmax, 0, out);
}
