/* Grid poses scored by the fit with negative information from a table
 * of ranges cast once per position. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "parallel.h"
#include "pca-grid.h"
#include "pca-private.h"

size_t lm__grid_dirs(double step)
{
	double d = 2.0 * M_PI / step;
	double r = floor(d + 0.5);

	if (!(step > 0.0) || r < 1.0 || r > 65535.0 || fabs(r * step - 2.0 * M_PI) > 1e-6)
		return 0;
	return (size_t)r;
}

void lm__grid_free(lm__grid *gr)
{
	free(gr->x);
	free(gr->y);
	free(gr->gx);
	free(gr->gy);
	free(gr->table);
	free(gr->open);
	free(gr->cosd);
	free(gr->sind);
	gr->x = gr->y = NULL;
	gr->gx = gr->gy = gr->table = gr->open = gr->cosd = gr->sind = NULL;
	gr->npos = 0;
}

/* The open distances of position p's rays. */
static void open_row(lm__grid *gr, const lm__field *f, size_t p)
{
	const float *e = gr->table + p * gr->dirs;
	float *o = gr->open + p * gr->dirs;
	size_t j;

	/* The arguments exactly as lm__grid_fit() passed them to
	 * lm__field_crossed() before the table. */
	for (j = 0; j < gr->dirs; j++)
		o[j] = isfinite(e[j]) ? (float)lm__field_open_at(f, gr->gx[p], gr->gy[p],
								  gr->cosd[j], gr->sind[j],
								  e[j], gr->max_range)
				      : INFINITY;
}

typedef struct open_work {
	const lm__field *f;
	lm__grid *gr;
} open_work;

static void open_range(void *ctx, size_t begin, size_t end)
{
	for (; begin < end; begin++)
		open_row(((open_work *)ctx)->gr, ((open_work *)ctx)->f, begin);
}

int lm__grid_build(lm__grid *gr, const lm_raycaster *rc, const lm__field *f,
		   const lm_scanset_info *g, const double *x, const double *y,
		   size_t npos, unsigned threads, int with_open)
{
	size_t dirs = lm__grid_dirs(g->step), i;
	lm_pose *at;
	int rc2;

	gr->x = gr->y = NULL;
	gr->gx = gr->gy = gr->table = gr->open = gr->cosd = gr->sind = NULL;
	gr->npos = 0;
	if (!dirs)
		return lm_error_set(LM_EINVAL,
				    "the scans' angular step does not divide the turn");
	gr->dirs = dirs;
	gr->start = g->start_angle;
	gr->step = g->step;
	gr->max_range = g->max_range;
	gr->x = malloc((npos ? npos : 1) * sizeof(*gr->x));
	gr->y = malloc((npos ? npos : 1) * sizeof(*gr->y));
	gr->gx = malloc((npos ? npos : 1) * sizeof(*gr->gx));
	gr->gy = malloc((npos ? npos : 1) * sizeof(*gr->gy));
	gr->table = malloc((npos ? npos : 1) * dirs * sizeof(*gr->table));
	if (with_open)
		gr->open = malloc((npos ? npos : 1) * dirs * sizeof(*gr->open));
	gr->cosd = malloc(dirs * sizeof(*gr->cosd));
	gr->sind = malloc(dirs * sizeof(*gr->sind));
	at = malloc((npos ? npos : 1) * sizeof(*at));
	if (!gr->x || !gr->y || !gr->gx || !gr->gy || !gr->table || (with_open && !gr->open) ||
	    !gr->cosd ||
	    !gr->sind || !at) {
		free(at);
		lm__grid_free(gr);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (i = 0; i < npos; i++) {
		double X = x[i] - f->origin.x, Y = y[i] - f->origin.y;
		double c = cos(f->origin.theta), s = sin(f->origin.theta);

		gr->x[i] = x[i];
		gr->y[i] = y[i];
		gr->gx[i] = (float)((c * X + s * Y) / f->resolution);
		gr->gy[i] = (float)((-s * X + c * Y) / f->resolution);
		at[i].x = x[i];
		at[i].y = y[i];
		at[i].theta = 0.0;
	}
	for (i = 0; i < dirs; i++) {
		double a = g->start_angle + (double)i * g->step - f->origin.theta;

		gr->cosd[i] = (float)cos(a);
		gr->sind[i] = (float)sin(a);
	}
	gr->npos = npos;
	rc2 = npos ? lm_raycast_fans(rc, at, npos, dirs, g->start_angle, g->step,
				     g->max_range, gr->table)
		   : 0;
	free(at);
	if (rc2 < 0) {
		lm__grid_free(gr);
		return rc2;
	}
	if (with_open) {
		open_work w;

		w.gr = gr;
		w.f = f;
		lm__parallel_for(npos, 16, threads ? threads : 1, open_range, &w);
	}
	return 0;
}

long lm__grid_free_positions(const lm__field *f, double step_m,
			     double clearance_m, double **xo, double **yo)
{
	lm_bbox b;
	double *x = NULL, *y = NULL, cell = 1.0 / f->resolution;
	size_t n = 0, cap = 0;
	long i, j, i0, i1, j0, j1;
	lm_pose o = f->origin;
	double c = cos(o.theta), s = sin(o.theta);
	double w = (double)f->width * f->resolution, h = (double)f->height * f->resolution;
	double cx[4], cy[4];
	int k;

	/* The grid's corners in the world frame bound the positions. */
	cx[0] = 0; cy[0] = 0; cx[1] = w; cy[1] = 0; cx[2] = 0; cy[2] = h; cx[3] = w; cy[3] = h;
	b.xmin = b.ymin = INFINITY;
	b.xmax = b.ymax = -INFINITY;
	for (k = 0; k < 4; k++) {
		double X = o.x + c * cx[k] - s * cy[k], Y = o.y + s * cx[k] + c * cy[k];

		b.xmin = fmin(b.xmin, X);
		b.xmax = fmax(b.xmax, X);
		b.ymin = fmin(b.ymin, Y);
		b.ymax = fmax(b.ymax, Y);
	}
	i0 = (long)ceil(b.xmin / step_m);
	i1 = (long)floor(b.xmax / step_m);
	j0 = (long)ceil(b.ymin / step_m);
	j1 = (long)floor(b.ymax / step_m);
	for (j = j0; j <= j1; j++)
		for (i = i0; i <= i1; i++) {
			double X = (double)i * step_m - o.x, Y = (double)j * step_m - o.y;
			double gx = (c * X + s * Y) * cell, gy = (-s * X + c * Y) * cell;
			size_t at;

			if (!(gx >= 0.0 && gy >= 0.0 && gx < (double)f->width &&
			      gy < (double)f->height))
				continue;
			at = (size_t)gy * f->width + (size_t)gx;
			/* Free or unknown, and clear: the field's distance. */
			if (!((double)f->dist_m[at] >= clearance_m) || !f->free[at])
				continue;
			if (n == cap) {
				size_t nc = cap ? 2 * cap : 1024;
				double *nx = realloc(x, nc * sizeof(*x)), *ny;

				if (!nx)
					goto oom;
				x = nx;
				ny = realloc(y, nc * sizeof(*y));
				if (!ny)
					goto oom;
				y = ny;
				cap = nc;
			}
			x[n] = (double)i * step_m;
			y[n] = (double)j * step_m;
			n++;
		}
	*xo = x;
	*yo = y;
	return (long)n;
oom:
	free(x);
	free(y);
	return lm_error_set(LM_ENOMEM, "out of memory");
}

void lm__grid_query_init(lm__grid_query *q, const lm_scanset_info *g,
			 const float *ranges, double tol_m, double penalty)
{
	size_t i;

	q->n = 0;
	q->inside = 0;
	q->tol_m = tol_m;
	q->penalty = penalty;
	for (i = 0; i < g->rays && i < LM_SCAN_MAX_RAYS; i++) {
		double r = ranges[i];

		if (!(r > 0.0) || !isfinite(r))
			continue;
		q->beam[q->n] = (uint16_t)i;
		q->r[q->n] = (float)r;
		q->cap[q->n] = (float)(r < g->max_range ? r : g->max_range);
		if (r < g->max_range)
			q->inside++;
		q->n++;
	}
}

/* The fit of pose (p, h) from the table, or, given a floor, any value
 * not above it as soon as the rays left cannot lift the fit above it
 * (each adds at most 1: -INFINITY then). The sums are those of the
 * whole fit, in the same order: a pose that is not cut off gets the
 * same value to the last bit. */
static double fit_above(const lm__grid *gr, const lm__field *f, const lm__grid_query *q,
			size_t p, size_t h, double floor_fit)
{
	/* The innermost loop of the sweep and the re-ranking: positions
	 * precomputed in cells, no division for the direction, the open
	 * distances read only when the rays' term is on. */
	const float *o = gr->open ? gr->open + p * gr->dirs : NULL;
	const float *cosd = gr->cosd, *sind = gr->sind;
	const uint8_t *like = f->like8;
	double sum = 0.0, need = floor_fit * (double)q->inside;
	unsigned long hits = 0; /* in 255ths */
	float gx = gr->gx[p], gy = gr->gy[p];
	float tol = (float)q->tol_m, pen = o ? (float)q->penalty : 0.0f;
	float fc = (float)(1.0 / f->resolution);
	float cap = (float)gr->max_range, fw = (float)f->width, fh = (float)f->height;
	size_t i, dirs = gr->dirs, width = f->width;
	int cut = isfinite(floor_fit) && q->inside > 0;

	for (i = 0; i < q->n; i++) {
		size_t j = h + q->beam[i];
		float r = q->r[i], ex, ey;

		/* Every eighth ray: can the rest still lift it above? */
		if (cut && (i & 7) == 0 && i > 0 &&
		    sum + (double)hits / 255.0 + (double)(q->n - i) <= need)
			return -INFINITY;
		while (j >= dirs)
			j -= dirs;
		/* Open space reached before the reading: seen through a wall. */
		if (pen > 0.0f && o[j] < q->cap[i] - tol) {
			sum -= pen;
			continue;
		}
		if (!(r < cap))
			continue;
		ex = gx + r * fc * cosd[j];
		ey = gy + r * fc * sind[j];
		if (!(ex >= 0.0f && ey >= 0.0f && ex < fw && ey < fh))
			continue;
		hits += like[(size_t)ey * width + (size_t)ex];
	}
	sum += (double)hits / 255.0;
	return q->inside ? sum / (double)q->inside : 0.0;
}

double lm__grid_fit(const lm__grid *gr, const lm__field *f, const lm__grid_query *q,
		    size_t p, size_t h)
{
	return fit_above(gr, f, q, p, h, -INFINITY);
}

lm_pose lm__grid_pose(const lm__grid *gr, size_t p, size_t h)
{
	lm_pose o;

	o.x = gr->x[p];
	o.y = gr->y[p];
	o.theta = (double)h * gr->step;
	return o;
}

void lm__grid_query_thin(lm__grid_query *out, const lm__grid_query *q, size_t rays,
			 double max_range)
{
	size_t i, every = rays && q->n > rays ? (q->n + rays - 1) / rays : 1;

	out->n = 0;
	out->inside = 0;
	out->tol_m = q->tol_m;
	out->penalty = q->penalty;
	for (i = 0; i < q->n; i += every) {
		out->beam[out->n] = q->beam[i];
		out->r[out->n] = q->r[i];
		out->cap[out->n] = q->cap[i];
		if ((double)q->r[i] < max_range)
			out->inside++;
		out->n++;
	}
}

/* A min-heap of the best `cap` hits (the worst on top). */
typedef struct best_hits {
	float *key;
	size_t *at;
	size_t n, cap;
} best_hits;

static void hits_push(best_hits *h, float key, size_t at)
{
	size_t i;

	if (h->n == h->cap) {
		if (!(key > h->key[0]))
			return;
		i = 0;
		for (;;) { /* sift the new root down */
			size_t l = 2 * i + 1, r = l + 1, m = i;
			float km = key;

			if (l < h->n && h->key[l] < km) {
				m = l;
				km = h->key[l];
			}
			if (r < h->n && h->key[r] < km)
				m = r;
			if (m == i)
				break;
			h->key[i] = h->key[m];
			h->at[i] = h->at[m];
			i = m;
		}
	} else {
		i = h->n++;
		while (i > 0 && h->key[(i - 1) / 2] > key) {
			h->key[i] = h->key[(i - 1) / 2];
			h->at[i] = h->at[(i - 1) / 2];
			i = (i - 1) / 2;
		}
	}
	h->key[i] = key;
	h->at[i] = at;
}

typedef struct sweep {
	const lm__grid *gr;
	const lm__field *f;
	const lm__grid_query *q;
	const uint32_t *pos;
	const uint16_t *dir;
	size_t stride, chunk;
	best_hits *parts;
} sweep;

static void sweep_range(void *ctx, size_t begin, size_t end)
{
	sweep *w = ctx;
	best_hits *h = &w->parts[begin / w->chunk];
	size_t s;

	for (s = begin; s < end; s++) {
		size_t j = s * w->stride;
		/* Once the heap is full, a pose that cannot beat its worst is
		 * cut off early: the same best, a fraction of the look-ups. */
		double floor_fit = h->n == h->cap ? (double)h->key[0] : -INFINITY;

		hits_push(h, (float)fit_above(w->gr, w->f, w->q, w->pos[j], w->dir[j], floor_fit),
			  j);
	}
}

static int hit_down(const void *a, const void *b)
{
	const lm__pca_hit *x = a, *y = b;

	if (x->key != y->key)
		return x->key > y->key ? -1 : 1;
	return x->pos < y->pos ? -1 : x->pos > y->pos;
}

long lm__grid_sweep(size_t *out, size_t keep, const lm__grid *gr, const lm__field *f,
		    const lm__grid_query *q, const uint32_t *pos, const uint16_t *dir,
		    size_t m, size_t stride, unsigned threads)
{
	size_t n = stride ? (m + stride - 1) / stride : 0, parts, i, k, got = 0;
	lm__pca_hit *all;
	sweep w;
	long rc;

	if (keep == 0 || n == 0)
		return 0;
	if (threads < 1)
		threads = 1;
	w.gr = gr;
	w.f = f;
	w.q = q;
	w.pos = pos;
	w.dir = dir;
	w.stride = stride;
	/* One chunk, and one heap, per thread. */
	w.chunk = (n + threads - 1) / threads;
	parts = (n + w.chunk - 1) / w.chunk;
	w.parts = calloc(parts, sizeof(*w.parts));
	all = malloc(parts * keep * sizeof(*all));
	if (!w.parts || !all) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto done;
	}
	for (i = 0; i < parts; i++) {
		w.parts[i].cap = keep;
		w.parts[i].key = malloc(keep * sizeof(float));
		w.parts[i].at = malloc(keep * sizeof(size_t));
		if (!w.parts[i].key || !w.parts[i].at) {
			rc = lm_error_set(LM_ENOMEM, "out of memory");
			goto done;
		}
	}
	lm__parallel_for(n, w.chunk, threads, sweep_range, &w);
	for (i = 0; i < parts; i++)
		for (k = 0; k < w.parts[i].n; k++) {
			all[got].key = w.parts[i].key[k];
			all[got].pos = w.parts[i].at[k];
			got++;
		}
	qsort(all, got, sizeof(*all), hit_down);
	if (got > keep)
		got = keep;
	for (i = 0; i < got; i++)
		out[i] = all[i].pos;
	rc = (long)got;
done:
	if (w.parts)
		for (i = 0; i < parts; i++) {
			free(w.parts[i].key);
			free(w.parts[i].at);
		}
	free(w.parts);
	free(all);
	return rc;
}
