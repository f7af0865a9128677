/* The grid traversal (Amanatides–Woo), plain and with free-space jumps.
 * With jumps, three rays of a fan are traced at once, one move each in
 * turn, so that their memory loads overlap; a finished ray's place goes
 * to the fan's next ray. Every ray follows exactly the same arithmetic as
 * it would alone, and as the plain traversal does: the grouping and the
 * jumps change the speed only. */
#include "config.h"

#include <math.h>
#include <stdint.h>

#include "raycast-private.h"

/* What every ray of one trace shares, kept in registers. */
typedef struct grid {
	const uint8_t *cell;
	const double *jump;  /* jump length of each code (cells) */
	unsigned jump_min;   /* jumping costs a few steps' worth of work:
				only jump from this code up */
	long wp;             /* row length */
	double ox, oy;       /* the rays' origin */
	int inside;          /* the origin is on the map... */
	long ix0, iy0;       /* ...in this cell */
	double t0;           /* with jumps, the first one (the same for every
				ray from the origin), or 0 */
	double tmax;         /* range limit */
} grid;

typedef struct ray {
	double dx, dy;        /* unit direction */
	double inv_x, inv_y;  /* 1 / dx, 1 / dy (0 along an axis) */
	double off_x, off_y;  /* +inf along an axis, else 0 */
	double bx, by;        /* 1 when stepping up, else 0 */
	double t;             /* distance at which the current cell was entered */
	double tx, ty;        /* distance to the next x / y cell boundary */
	long ix, iy, sx, sy;
	const uint8_t *p;     /* current cell */
	int loose;            /* the cell came from a jump's landing point and
				 tx, ty are not set: settle() before stepping */
} ray;

/* The distance to the far boundary of column ix (row iy): the one formula
 * for cell crossings, used on every path, so the reported distance to an
 * occupied cell never depends on how the ray got there. `off` is +inf for
 * a ray parallel to that axis (inv = 0), else 0. */
static inline double cross(long i, double b, double o, double inv, double off)
{
	return ((double)i + b - o) * inv + off;
}

/* Put the ray in the cell the traversal itself places it in at distance
 * r->t: the column i with c(i - sx) <= t <= c(i), c being the crossing
 * formula, and the same for the row. A cell found by flooring a computed
 * point can disagree when the ray runs almost parallel to a grid line
 * close to the point: one column early, the ray would then follow the
 * wrong column for a long way; one column late, a crossing would fall
 * behind r->t and send the distance back. Moving by the crossings alone,
 * without looking at the cells, restores the traversal's own view. */
static void settle(const grid *g, ray *r)
{
	r->tx = cross(r->ix, r->bx, g->ox, r->inv_x, r->off_x);
	r->ty = cross(r->iy, r->by, g->oy, r->inv_y, r->off_y);
	if (r->off_x == 0.0) {
		for (; r->tx < r->t; r->tx = cross(r->ix, r->bx, g->ox, r->inv_x, 0.0))
			r->ix += r->sx;
		while (cross(r->ix - r->sx, r->bx, g->ox, r->inv_x, 0.0) > r->t)
			r->ix -= r->sx;
		r->tx = cross(r->ix, r->bx, g->ox, r->inv_x, 0.0);
	}
	if (r->off_y == 0.0) {
		for (; r->ty < r->t; r->ty = cross(r->iy, r->by, g->oy, r->inv_y, 0.0))
			r->iy += r->sy;
		while (cross(r->iy - r->sy, r->by, g->oy, r->inv_y, 0.0) > r->t)
			r->iy -= r->sy;
		r->ty = cross(r->iy, r->by, g->oy, r->inv_y, 0.0);
	}
	r->p = g->cell + r->iy * g->wp + r->ix;
	r->loose = 0;
}

/* Where a ray from outside enters the map box [1, W+1) x [1, H+1) of the
 * padded grid: 1 and *t, or 0 if it misses. The box's sides are crossed
 * at distances given by the crossing formula, so that settle() agrees
 * that the ray has just entered. */
static int enter_box(const lm_raycaster *rc, const grid *g, const ray *r,
		     double *t)
{
	const long w = (long)rc->width, h = (long)rc->height;
	double t0 = 0.0, t1 = INFINITY;

	if (r->off_x == 0.0) {
		t0 = fmax(t0, cross(r->sx > 0 ? 0 : w + 1, r->bx, g->ox, r->inv_x, 0.0));
		t1 = fmin(t1, cross(r->sx > 0 ? w : 1, r->bx, g->ox, r->inv_x, 0.0));
	} else if (g->ox < 1.0 || g->ox >= (double)w + 1.0) {
		return 0;
	}
	if (r->off_y == 0.0) {
		t0 = fmax(t0, cross(r->sy > 0 ? 0 : h + 1, r->by, g->oy, r->inv_y, 0.0));
		t1 = fmin(t1, cross(r->sy > 0 ? h : 1, r->by, g->oy, r->inv_y, 0.0));
	} else if (g->oy < 1.0 || g->oy >= (double)h + 1.0) {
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

/* Set a ray up at its first cell: 1, or 0 with *out set when it never
 * reaches the map within range. */
static int start(const lm_raycaster *rc, const grid *g, ray *r, double dx,
		 double dy, double *out)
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
	if (g->t0 > 0.0) {
		/* The first jump, as advance() would make it. */
		if (!(g->t0 < g->tmax)) {
			*out = INFINITY;
			return 0;
		}
		r->t = g->t0;
		r->ix = (long)(g->ox + g->t0 * dx);
		r->iy = (long)(g->oy + g->t0 * dy);
		r->p = g->cell + r->iy * g->wp + r->ix;
		r->loose = 1;
		return 1;
	}
	if (g->inside) {
		/* The origin's own cell: the traversal agrees by definition. */
		r->ix = g->ix0;
		r->iy = g->iy0;
		r->tx = cross(r->ix, r->bx, g->ox, r->inv_x, r->off_x);
		r->ty = cross(r->iy, r->by, g->oy, r->inv_y, r->off_y);
		r->p = g->cell + r->iy * g->wp + r->ix;
		r->loose = 0;
		return 1;
	}
	if (!enter_box(rc, g, r, &r->t) || r->t >= g->tmax) {
		*out = INFINITY;
		return 0;
	}
	r->ix = clamp_cell(g->ox + r->t * dx, rc->width);
	r->iy = clamp_cell(g->oy + r->t * dy, rc->height);
	settle(g, r);
	return 1;
}

/* One move of one ray (a jump or a step): 1 and *out set when it is
 * finished. */
__attribute__((always_inline)) static inline int
advance(const grid *g, ray *r, double *out)
{
	for (;;) {
		unsigned v = *r->p;

		if (v >= LM__CELL_EXIT) {
			if (r->loose && v == LM__CELL_EXIT) {
				/* On the ring by a rounding error, running along
				 * the map's edge? The traversal decides. */
				settle(g, r);
				continue;
			}
			*out = v == LM__CELL_OCC ? r->t : INFINITY;
			return 1;
		}
		if (v >= g->jump_min) {
			double tn = r->t + g->jump[v];
			double px = g->ox + tn * r->dx, py = g->oy + tn * r->dy;

			/* Out of range with nothing in between. Jumps stop short
			 * of the exit ring too, so the landing point is on the
			 * map. */
			if (!(tn < g->tmax)) {
				*out = INFINITY;
				return 1;
			}
			/* Jumps chain from landing point to landing point: the
			 * cell that holds the point bounds the next jump, whatever
			 * the traversal would call it; only a step needs the
			 * traversal's own cell. */
			r->ix = (long)px;
			r->iy = (long)py;
			r->t = tn;
			r->p = g->cell + r->iy * g->wp + r->ix;
			r->loose = 1;
			return 0;
		}
		if (r->loose) {
			settle(g, r);
			continue;
		}
		break;
	}
	{
		/* Near obstacles, between jumps, which boundary comes first
		 * is a coin toss for the predictor: go branch-free. The
		 * crossing not taken is recomputed to the same value, as it
		 * depends on the cell index only. */
		const long mx = -(long)(r->tx <= r->ty), my = ~mx;

		r->t = r->tx <= r->ty ? r->tx : r->ty;
		r->ix += r->sx & mx;
		r->iy += r->sy & my;
		r->p += (r->sx & mx) + ((r->sy * g->wp) & my);
		r->tx = cross(r->ix, r->bx, g->ox, r->inv_x, r->off_x);
		r->ty = cross(r->iy, r->by, g->oy, r->inv_y, r->off_y);
	}
	if (r->t >= g->tmax) {
		*out = INFINITY;
		return 1;
	}
	return 0;
}

/* The reference: every cell, one ray after the other, its state in
 * registers; runs of steps along one axis repeat, so the branches
 * predict well. */
static void trace_plain(const lm_raycaster *rc, const grid *g,
			const double *dir, size_t n, double *out)
{
	size_t i;

	for (i = 0; i < n; i++) {
		double t, tx, ty;
		long ix, iy;
		const uint8_t *p;
		ray r;

		if (!start(rc, g, &r, dir[2 * i], dir[2 * i + 1], &out[i]))
			continue;
		t = r.t;
		tx = r.tx;
		ty = r.ty;
		ix = r.ix;
		iy = r.iy;
		p = r.p;
		for (;;) {
			if (*p >= LM__CELL_EXIT) {
				out[i] = *p == LM__CELL_OCC ? t : INFINITY;
				break;
			}
			if (tx <= ty) {
				t = tx;
				ix += r.sx;
				p += r.sx;
				tx = cross(ix, r.bx, g->ox, r.inv_x, r.off_x);
			} else {
				t = ty;
				iy += r.sy;
				p += r.sy * g->wp;
				ty = cross(iy, r.by, g->oy, r.inv_y, r.off_y);
			}
			if (t >= g->tmax) {
				out[i] = INFINITY;
				break;
			}
		}
	}
}

/* With jumps, three rays in flight: while one waits for its cell to load
 * the others move. When one finishes it takes the fan's next ray. */
static void trace_jump(const lm_raycaster *rc, const grid *g,
		       const double *dir, size_t n, double *out)
{
	size_t next = 0, ia = 0, ib = 0, ic = 0;
	int la = 0, lb = 0, lc = 0;
	ray a, b, c;

#define FILL(r, l, i) \
	while (!l && next < n) { \
		l = start(rc, g, &r, dir[2 * next], dir[2 * next + 1], &out[next]); \
		i = next++; \
	}
	for (;;) {
		FILL(a, la, ia)
		FILL(b, lb, ib)
		FILL(c, lc, ic)
		if (!(la && lb && lc))
			break;
		do {
			la = !advance(g, &a, &out[ia]);
			lb = !advance(g, &b, &out[ib]);
			lc = !advance(g, &c, &out[ic]);
		} while (la && lb && lc);
	}
#undef FILL
	/* The fan is exhausted: finish the ones left. */
	while (la && !advance(g, &a, &out[ia]))
		;
	while (lb && !advance(g, &b, &out[ib]))
		;
	while (lc && !advance(g, &c, &out[ic]))
		;
}

void lm__trace_rays(const lm_raycaster *rc, double ox, double oy,
		    const double *dir, size_t n, double tmax, int jump,
		    double *out)
{
	grid g;

	g.cell = rc->cell;
	g.jump = rc->jump;
	g.jump_min = rc->jump_min;
	g.wp = (long)rc->wp;
	g.ox = ox;
	g.oy = oy;
	g.tmax = tmax;
	g.inside = ox >= 1.0 && oy >= 1.0 && ox < (double)rc->width + 1.0 &&
		   oy < (double)rc->height + 1.0;
	g.ix0 = g.inside ? (long)ox : 0;
	g.iy0 = g.inside ? (long)oy : 0;
	g.t0 = 0.0;
	if (jump && g.inside) {
		unsigned v = g.cell[g.iy0 * g.wp + g.ix0];

		if (v >= g.jump_min && v < LM__CELL_EXIT)
			g.t0 = 0.0 + g.jump[v];
	}
	if (jump)
		trace_jump(rc, &g, dir, n, out);
	else
		trace_plain(rc, &g, dir, n, out);
}
