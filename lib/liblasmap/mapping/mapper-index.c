/* A grid hash over the mapper's poses, for loop candidates: each node
 * sits in the array of its square cell, with its position (a query reads
 * a cell's nodes one after another, not through a list over the run's
 * nodes); a query visits only the cells a disc covers, so finding the
 * places near a pose does not look at every older one. Nodes move when
 * the pose graph corrects them. */
#include "config.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "grow.h"
#include "lasmap/errors.h"
#include "mapper-private.h"

#define NONE SIZE_MAX

/* Cells beyond this many cell sizes from the origin are clamped onto the
 * border (a pose a million cells away is nonsense, not a reason to
 * overflow). */
#define CELL_LIMIT 1000000000.0

static long cell_of(double v, double cell)
{
	double c = floor(v / cell);

	if (!(c > -CELL_LIMIT))
		c = -CELL_LIMIT;
	if (c > CELL_LIMIT)
		c = CELL_LIMIT;
	return (long)c;
}

static size_t hash_cell(long cx, long cy)
{
	uint64_t h = (uint64_t)cx * 0x9E3779B97F4A7C15u ^ (uint64_t)cy * 0xC2B2AE3D27D4EB4Fu;

	return (size_t)(h ^ (h >> 29));
}

void lm__pindex_init(lm__pindex *ix, double cell_m)
{
	memset(ix, 0, sizeof(*ix));
	ix->cell_m = cell_m;
}

void lm__pindex_free(lm__pindex *ix)
{
	size_t k;

	for (k = 0; k < ix->nslot; k++)
		free(ix->slot[k].e);
	free(ix->slot);
	free(ix->node);
	free(ix->scratch);
	memset(ix, 0, sizeof(*ix));
}

/* The slot of cell (cx, cy), or NONE. */
static size_t lookup(const lm__pindex *ix, long cx, long cy)
{
	size_t mask, s;

	if (ix->nslot == 0)
		return NONE;
	mask = ix->nslot - 1;
	for (s = hash_cell(cx, cy) & mask; ix->slot[s].used; s = (s + 1) & mask)
		if (ix->slot[s].cx == cx && ix->slot[s].cy == cy)
			return s;
	return NONE;
}

/* The slot of cell (cx, cy), a new empty one if absent; the table has
 * room (at most half full). */
static size_t find_slot(lm__pindex *ix, long cx, long cy)
{
	size_t s = lookup(ix, cx, cy), mask = ix->nslot - 1;

	if (s != NONE)
		return s;
	for (s = hash_cell(cx, cy) & mask; ix->slot[s].used; s = (s + 1) & mask)
		;
	memset(&ix->slot[s], 0, sizeof(ix->slot[s]));
	ix->slot[s].used = 1;
	ix->slot[s].cx = cx;
	ix->slot[s].cy = cy;
	ix->ncells++;
	return s;
}

static int rehash(lm__pindex *ix, size_t cap)
{
	lm__pindex_cell *old = ix->slot;
	size_t oldcap = ix->nslot, k, t;

	ix->slot = calloc(cap, sizeof(*ix->slot));
	if (!ix->slot) {
		ix->slot = old;
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	ix->nslot = cap;
	ix->ncells = 0;
	/* Cells keep their arrays; only their slots move, so the nodes'
	 * slot numbers are rewritten. */
	for (k = 0; k < oldcap; k++) {
		size_t s;

		if (!old[k].used)
			continue;
		s = find_slot(ix, old[k].cx, old[k].cy);
		ix->slot[s] = old[k];
		for (t = 0; t < old[k].n; t++)
			ix->node[old[k].e[t].id].slot = s;
	}
	free(old);
	return 0;
}

/* Node i at (x, y) into the cell of slot s, where its number puts it:
 * a cell's nodes are kept in the order of their numbers (a new node's is
 * the largest; a moved one may land anywhere). */
static int append(lm__pindex *ix, size_t s, size_t i, double x, double y)
{
	lm__pindex_cell *c = &ix->slot[s];
	lm__pindex_entry *e = lm__grown(c->e, &c->cap, c->n, sizeof(*e), 8);
	size_t lo = 0, hi, t;

	if (!e)
		return lm_error_set(LM_ENOMEM, "out of memory");
	c->e = e;
	hi = c->n;
	if (hi > 0 && e[hi - 1].id > i)
		while (lo < hi) {
			size_t mid = lo + (hi - lo) / 2;

			if (e[mid].id < i)
				lo = mid + 1;
			else
				hi = mid;
		}
	else
		lo = hi;
	memmove(&e[lo + 1], &e[lo], (c->n - lo) * sizeof(*e));
	e[lo].x = x;
	e[lo].y = y;
	e[lo].id = i;
	c->n++;
	for (t = lo; t < c->n; t++) {
		ix->node[e[t].id].slot = s;
		ix->node[e[t].id].at = t;
	}
	return 0;
}

/* Node i out of its cell, the order of the others kept. */
static void take_out(lm__pindex *ix, size_t i)
{
	lm__pindex_cell *c = &ix->slot[ix->node[i].slot];
	size_t at = ix->node[i].at, t;

	memmove(&c->e[at], &c->e[at + 1], (c->n - at - 1) * sizeof(*c->e));
	c->n--;
	for (t = at; t < c->n; t++)
		ix->node[c->e[t].id].at = t;
}

static int link_node(lm__pindex *ix, size_t i, double x, double y)
{
	long cx = cell_of(x, ix->cell_m), cy = cell_of(y, ix->cell_m);
	int rc;

	/* At most half full, so that probes stay short. */
	if (2 * (ix->ncells + 1) > ix->nslot &&
	    (rc = rehash(ix, ix->nslot ? 2 * ix->nslot : 64)) < 0)
		return rc;
	return append(ix, find_slot(ix, cx, cy), i, x, y);
}

int lm__pindex_add(lm__pindex *ix, double x, double y)
{
	lm__pindex_node *q = lm__grown(ix->node, &ix->cap, ix->n, sizeof(*q), 256);

	if (!q)
		return lm_error_set(LM_ENOMEM, "out of memory");
	ix->node = q;
	if (link_node(ix, ix->n, x, y) < 0)
		return LM_ENOMEM;
	ix->n++;
	return 0;
}

int lm__pindex_move(lm__pindex *ix, size_t i, double x, double y)
{
	lm__pindex_cell *c = &ix->slot[ix->node[i].slot];
	long cx = c->cx, cy = c->cy;
	lm__pindex_entry was;

	if (cx == cell_of(x, ix->cell_m) && cy == cell_of(y, ix->cell_m)) {
		c->e[ix->node[i].at].x = x;
		c->e[ix->node[i].at].y = y;
		return 0;
	}
	was = c->e[ix->node[i].at];
	take_out(ix, i);
	if (link_node(ix, i, x, y) < 0) {
		/* Back where it was, in its old cell, which has the room it
		 * left (the table may have been rehashed: looked up again). */
		(void)append(ix, lookup(ix, cx, cy), i, was.x, was.y);
		return LM_ENOMEM;
	}
	return 0;
}

/* !(hypot(dx, dy) > r), decided by the squares when they are far enough
 * from r² to decide it the same way, by hypot() only when they are not.
 * The bounds: hypot() is within an ulp of √(dx² + dy²) and the sum of
 * squares within a few ulps of its value, a billionth is far more than
 * both; radii and offsets kept between 1e-100 and 1e100 keep the squares
 * normal numbers (NaN and infinities go to hypot()). */
static int within(double dx, double dy, double r)
{
	double s = dx * dx + dy * dy, r2 = r * r;

	if (r >= 1e-100 && r <= 1e100 && fabs(dx) < 1e100 && fabs(dy) < 1e100) {
		if (s < r2 * (1.0 - 1e-9))
			return 1;
		if (s > r2 * (1.0 + 1e-9))
			return 0;
	}
	return !(hypot(dx, dy) > r);
}

/* A cell's next node to look at, in a heap on their numbers. */
typedef struct cursor {
	const lm__pindex_cell *c;
	size_t at;
} cursor;

static size_t id_at(const cursor *k)
{
	return k->c->e[k->at].id;
}

static void sift_down(cursor *h, size_t n, size_t k)
{
	for (;;) {
		size_t l = 2 * k + 1, m = k;
		cursor t;

		if (l < n && id_at(&h[l]) < id_at(&h[m]))
			m = l;
		if (l + 1 < n && id_at(&h[l + 1]) < id_at(&h[m]))
			m = l + 1;
		if (m == k)
			return;
		t = h[k];
		h[k] = h[m];
		h[m] = t;
		k = m;
	}
}

/* The cursors of the cells the disc covers (every used one when it
 * covers more cells than there are slots), into ix's scratch: how many,
 * or -1 when out of memory. */
static long disc_cells(lm__pindex *ix, double x, double y, double r)
{
	long cx0 = cell_of(x - r, ix->cell_m), cx1 = cell_of(x + r, ix->cell_m);
	long cy0 = cell_of(y - r, ix->cell_m), cy1 = cell_of(y + r, ix->cell_m), cx, cy;
	int all = (double)(cx1 - cx0 + 1) * (double)(cy1 - cy0 + 1) > (double)ix->nslot;
	size_t want = all ? ix->nslot : (size_t)((cx1 - cx0 + 1) * (cy1 - cy0 + 1)), n = 0, s;
	cursor *h = ix->scratch;

	if (want > ix->scratch_cap) {
		if (!(h = realloc(ix->scratch, want * sizeof(*h))))
			return -1;
		ix->scratch = h;
		ix->scratch_cap = want;
	}
	if (all) {
		for (s = 0; s < ix->nslot; s++)
			if (ix->slot[s].used && ix->slot[s].n > 0)
				h[n++] = (cursor){ &ix->slot[s], 0 };
		return (long)n;
	}
	for (cx = cx0; cx <= cx1; cx++)
		for (cy = cy0; cy <= cy1; cy++)
			if ((s = lookup(ix, cx, cy)) != NONE && ix->slot[s].n > 0)
				h[n++] = (cursor){ &ix->slot[s], 0 };
	return (long)n;
}

int lm__pindex_oldest(lm__pindex *ix, double x, double y, double r, size_t limit,
		      int (*visit)(void *ctx, size_t id), void *ctx)
{
	long got;
	size_t n, k;
	cursor *h;

	if (!(r >= 0.0) || ix->n == 0)
		return 0;
	if ((got = disc_cells(ix, x, y, r)) < 0)
		return lm_error_set(LM_ENOMEM, "out of memory");
	n = (size_t)got;
	h = ix->scratch;
	for (k = n / 2; k-- > 0;)
		sift_down(h, n, k);
	/* The cells' nodes merged in the order of their numbers: each cell
	 * is in that order already. */
	while (n > 0) {
		const lm__pindex_entry *e = &h[0].c->e[h[0].at];

		if (e->id >= limit)
			break;
		if (within(e->x - x, e->y - y, r) && !visit(ctx, e->id))
			break;
		if (++h[0].at == h[0].c->n)
			h[0] = h[--n];
		sift_down(h, n, 0);
	}
	return 0;
}
