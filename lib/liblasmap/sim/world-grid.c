/* The positions of a grid of scans over a world: a lattice, and the
 * places it misses. A lattice cut back from the walls by a margin has no
 * point in a doorway or a passage narrower than the step plus twice the
 * margin unless one happens to fall there, and a scan taken there would
 * then be a step or more from every grid scan. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "lasmap/world.h"
#include "grow.h"

typedef struct positions {
	lm_point *p;
	size_t n, cap;
	/* Buckets of one step over the world's bounding box: a position
	 * within a step of a point lies in its bucket or a neighbour. */
	long *head, *next;
	size_t next_cap;
	long bw, bh;
	double x0, y0, step;
} positions;

static int bucket_of(const positions *s, double x, double y, long *bx, long *by)
{
	double fx = floor((x - s->x0) / s->step), fy = floor((y - s->y0) / s->step);

	if (!(fx >= 0.0 && fy >= 0.0 && fx < (double)s->bw && fy < (double)s->bh))
		return -1;
	*bx = (long)fx;
	*by = (long)fy;
	return 0;
}

static int add(positions *s, double x, double y)
{
	lm_point *np = lm__grown(s->p, &s->cap, s->n, sizeof(*np), 1024);
	long bx, by;

	if (!np)
		return lm_error_set(LM_ENOMEM, "out of memory");
	s->p = np;
	if (s->head) {
		long *nn = lm__grown(s->next, &s->next_cap, s->n, sizeof(*nn), 1024);

		if (!nn)
			return lm_error_set(LM_ENOMEM, "out of memory");
		s->next = nn;
		if (bucket_of(s, x, y, &bx, &by) == 0) {
			s->next[s->n] = s->head[by * s->bw + bx];
			s->head[by * s->bw + bx] = (long)s->n;
		}
	}
	s->p[s->n].x = x;
	s->p[s->n].y = y;
	s->n++;
	return 0;
}

/* Whether some position lies within a step of (x, y). */
static int covered(const positions *s, double x, double y)
{
	long bx, by, ix, iy;
	double r2 = s->step * s->step;

	if (bucket_of(s, x, y, &bx, &by) < 0)
		return 1; /* outside the world's box: not a place to fill */
	for (iy = by - 1; iy <= by + 1; iy++)
		for (ix = bx - 1; ix <= bx + 1; ix++) {
			long k;

			if (ix < 0 || iy < 0 || ix >= s->bw || iy >= s->bh)
				continue;
			for (k = s->head[iy * s->bw + ix]; k >= 0; k = s->next[k]) {
				double dx = s->p[k].x - x, dy = s->p[k].y - y;

				if (dx * dx + dy * dy <= r2)
					return 1;
			}
		}
	return 0;
}

static int clear(const lm_world *w, double x, double y, double margin)
{
	long cx, cy;

	return lm_world_locate(w, x, y, &cx, &cy) == 0 &&
	       lm_world_cell(w, cx, cy) == LM_CELL_FREE &&
	       lm_world_clearance(w, x, y, margin) >= margin;
}

static int lattice(positions *s, const lm_world *w, const lm_world_grid_options *o)
{
	lm_bbox b = lm_world_bbox(w);
	long i0 = (long)ceil(b.xmin / o->step_m), i1 = (long)floor(b.xmax / o->step_m);
	long j0 = (long)ceil(b.ymin / o->step_m), j1 = (long)floor(b.ymax / o->step_m);
	long i, j;
	int rc;

	for (j = j0; j <= j1; j++)
		for (i = i0; i <= i1; i++) {
			double x = (double)i * o->step_m, y = (double)j * o->step_m;

			if (clear(w, x, y, o->margin_m) && (rc = add(s, x, y)) < 0)
				return rc;
		}
	return 0;
}

static int fill_gaps(positions *s, const lm_world *w, const lm_world_grid_options *o)
{
	lm_bbox b = lm_world_bbox(w);
	double bw = ceil((b.xmax - b.xmin) / o->step_m) + 1.0;
	double bh = ceil((b.ymax - b.ymin) / o->step_m) + 1.0;
	size_t nb, k;
	long cx, cy;
	int rc;

	if (!(bw * bh <= LM_WORLD_GRID_MAX_LOOKED))
		return lm_error_set(LM_EINVAL, "a grid step of %g m is too small for the map",
				    o->step_m);
	s->bw = (long)bw;
	s->bh = (long)bh;
	s->x0 = b.xmin;
	s->y0 = b.ymin;
	s->step = o->step_m;
	nb = (size_t)s->bw * (size_t)s->bh;
	if (!(s->head = malloc(nb * sizeof(*s->head))) ||
	    !(s->next = malloc((s->n ? s->n : 1) * sizeof(*s->next))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	s->next_cap = s->n ? s->n : 1;
	for (k = 0; k < nb; k++)
		s->head[k] = -1;
	for (k = 0; k < s->n; k++) {
		long bx, by;

		s->next[k] = -1;
		if (bucket_of(s, s->p[k].x, s->p[k].y, &bx, &by) == 0) {
			s->next[k] = s->head[by * s->bw + bx];
			s->head[by * s->bw + bx] = (long)k;
		}
	}
	for (cy = 0; cy < (long)lm_world_height(w); cy++)
		for (cx = 0; cx < (long)lm_world_width(w); cx++) {
			lm_point c;

			if (lm_world_cell(w, cx, cy) != LM_CELL_FREE)
				continue;
			c = lm_world_cell_center(w, cx, cy);
			if (!covered(s, c.x, c.y) && clear(w, c.x, c.y, o->margin_m) &&
			    (rc = add(s, c.x, c.y)) < 0)
				return rc;
		}
	return 0;
}

int lm_world_grid(lm_point **out, size_t *count, const lm_world *w,
		  const lm_world_grid_options *options)
{
	lm_world_grid_options def = LM_WORLD_GRID_OPTIONS_INIT;
	const lm_world_grid_options *o = options ? options : &def;
	positions s = { 0 };
	lm_bbox b;
	double looked;
	int rc;

	if (!out || !count || !w)
		return lm_error_set(LM_EINVAL, "no output or no world");
	if (o->version != LM_WORLD_GRID_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "grid options version %u, expected %u", o->version,
				    LM_WORLD_GRID_OPTIONS_VERSION);
	if (!(o->step_m > 0.0) || !isfinite(o->step_m) || !(o->margin_m >= 0.0) ||
	    !isfinite(o->margin_m))
		return lm_error_set(LM_EINVAL,
				    "the grid step must be positive and the margin at least 0 (not %g, %g m)",
				    o->step_m, o->margin_m);
	b = lm_world_bbox(w);
	looked = (floor(b.xmax / o->step_m) - ceil(b.xmin / o->step_m) + 1.0) *
		 (floor(b.ymax / o->step_m) - ceil(b.ymin / o->step_m) + 1.0);
	if (!(looked <= LM_WORLD_GRID_MAX_LOOKED))
		return lm_error_set(LM_EINVAL, "a grid step of %g m makes more than %.0e points",
				    o->step_m, LM_WORLD_GRID_MAX_LOOKED);
	if ((rc = lattice(&s, w, o)) == 0 && o->fill_gaps)
		rc = fill_gaps(&s, w, o);
	free(s.head);
	free(s.next);
	if (rc < 0) {
		free(s.p);
		return rc;
	}
	if (s.n == 0) {
		free(s.p);
		s.p = NULL;
	}
	*out = s.p;
	*count = s.n;
	return 0;
}
