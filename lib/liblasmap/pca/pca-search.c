/* The original's localization: the scans of the set nearest to a
 * projected scan in eigenspace, one query with sgemv, many with sgemm. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lazy-blas.h"
#include "parallel.h"
#include "pca-private.h"

/* The fast distances |f|² − 2 q·f + |q|² lose a few float digits to
 * cancellation, so a few more than asked are kept and re-measured
 * exactly. */
#define MARGIN 8

/* ----------------------------------------------------- the best k */

/* A max-heap on d of the best `cap` (d, index) pairs seen. */
typedef struct topk {
	float *d;
	size_t *idx;
	size_t n, cap;
} topk;

static int topk_init(topk *t, size_t cap)
{
	t->d = malloc(cap * sizeof(*t->d));
	t->idx = malloc(cap * sizeof(*t->idx));
	t->n = 0;
	t->cap = cap;
	if (!t->d || !t->idx) {
		free(t->d);
		free(t->idx);
		t->d = NULL;
		t->idx = NULL;
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	return 0;
}

static void topk_free(topk *t)
{
	free(t->d);
	free(t->idx);
}

static void swap(topk *t, size_t a, size_t b)
{
	float d = t->d[a];
	size_t x = t->idx[a];

	t->d[a] = t->d[b];
	t->idx[a] = t->idx[b];
	t->d[b] = d;
	t->idx[b] = x;
}

static void sift_down(topk *t, size_t i)
{
	for (;;) {
		size_t l = 2 * i + 1, r = l + 1, big = i;

		if (l < t->n && t->d[l] > t->d[big])
			big = l;
		if (r < t->n && t->d[r] > t->d[big])
			big = r;
		if (big == i)
			return;
		swap(t, i, big);
		i = big;
	}
}

static void topk_push(topk *t, float d, size_t idx)
{
	size_t i;

	if (t->n == t->cap) {
		if (!(d < t->d[0]))
			return;
		t->d[0] = d;
		t->idx[0] = idx;
		sift_down(t, 0);
		return;
	}
	i = t->n++;
	t->d[i] = d;
	t->idx[i] = idx;
	while (i > 0 && t->d[(i - 1) / 2] < t->d[i]) {
		swap(t, i, (i - 1) / 2);
		i = (i - 1) / 2;
	}
}

/* Offer scans first..first+m, dots[j] = q·f of scan first + j. They
 * rank by |f|² − 2 q·f: the squared distance less |q|², the same for all
 * of one query's scans. */
static void topk_offer(topk *t, const lm_pca *p, const float *dots, size_t first,
		       size_t m)
{
	const float *nr = p->norms + first;
	float top = t->n < t->cap ? INFINITY : t->d[0];
	size_t j;

	for (j = 0; j < m; j++) {
		float d = nr[j] - 2.0f * dots[j];

		if (d < top) {
			topk_push(t, d, first + j);
			top = t->n < t->cap ? INFINITY : t->d[0];
		}
	}
}

int lm__pca_hit_up(const void *a, const void *b)
{
	const lm__pca_hit *x = a, *y = b;

	if (x->key != y->key)
		return x->key < y->key ? -1 : 1;
	return x->pos < y->pos ? -1 : x->pos > y->pos;
}

double lm__pca_distance2(const lm_pca *p, const float *q, size_t j)
{
	double s = 0.0;
	size_t i;

	const float *f = p->final_data + j * p->k;

	for (i = 0; i < p->k; i++) {
		double e = (double)q[i] - (double)f[i];

		s += e * e;
	}
	return s;
}

/* Re-measure the heap's entries exactly, sort them, keep k. */
static size_t topk_finish(const topk *t, const lm_pca *p, const float *q,
			  size_t k, size_t *idx, double *d2, lm__pca_hit *tmp)
{
	size_t i, n = t->n < k ? t->n : k;

	for (i = 0; i < t->n; i++) {
		tmp[i].pos = t->idx[i];
		tmp[i].key = lm__pca_distance2(p, q, t->idx[i]);
	}
	qsort(tmp, t->n, sizeof(*tmp), lm__pca_hit_up);
	for (i = 0; i < n; i++) {
		idx[i] = tmp[i].pos;
		d2[i] = tmp[i].key;
	}
	return n;
}

/* ---------------------------------------------------------- queries */

/* Scans per share of the search on one thread, a multiple of this. */
#define SHARE_ROWS 4096

int lm__pca_lead_build(lm__pca_lead *x, const lm_pca *p, size_t l)
{
	size_t j, i;

	x->l = l < p->k ? l : p->k;
	x->f = malloc(p->m * x->l * sizeof(*x->f));
	x->norm = malloc(p->m * sizeof(*x->norm));
	if (!x->f || !x->norm) {
		lm__pca_lead_free(x);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (j = 0; j < p->m; j++) {
		const float *f = p->final_data + j * p->k;
		double s = 0.0;

		for (i = 0; i < x->l; i++) {
			x->f[j * x->l + i] = f[i];
			s += (double)f[i] * (double)f[i];
		}
		x->norm[j] = (float)s;
	}
	return 0;
}

void lm__pca_lead_free(lm__pca_lead *x)
{
	free(x->f);
	free(x->norm);
	x->f = NULL;
	x->norm = NULL;
}

/* One query's search on threads: each share of the set's scans fills
 * its part of `dots` and a heap of its own best. Over the leading
 * coordinates only, the distance found is a lower bound of the whole. */
typedef struct nearest_work {
	const float *rows, *norm; /* m × cols, m */
	size_t cols;
	const float *q;
	float *dots;               /* m: |f|² − 2 q·f over the columns used */
	topk *parts;
	size_t chunk;
} nearest_work;

static void nearest_range(void *ctx, size_t begin, size_t end)
{
	nearest_work *w = ctx;
	topk *t = &w->parts[begin / w->chunk];
	float top;
	size_t j;

	/* dots (rows) = rows (rows × cols, scan after scan) · q */
	lm__blas.sgemv(CblasRowMajor, CblasNoTrans, (int)(end - begin), (int)w->cols, 1.0f,
		       w->rows + begin * w->cols, (int)w->cols, w->q, 1, 0.0f, w->dots + begin, 1);
	top = t->n < t->cap ? INFINITY : t->d[0];
	for (j = begin; j < end; j++) {
		float d = w->norm[j] - 2.0f * w->dots[j];

		w->dots[j] = d;
		if (d < top) {
			topk_push(t, d, j);
			top = t->n < t->cap ? INFINITY : t->d[0];
		}
	}
}

/* The shares' best, offered in the set's order as one pass would have:
 * the same best. tmp: room for t->cap. */
static void merge_parts(topk *t, topk *parts, size_t n, lm__pca_hit *tmp)
{
	size_t i, j;

	for (i = 0; i < n; i++) {
		topk *h = &parts[i];

		for (j = 0; j < h->n; j++) {
			tmp[j].key = (double)h->idx[j];
			tmp[j].pos = j;
		}
		qsort(tmp, h->n, sizeof(*tmp), lm__pca_hit_up);
		for (j = 0; j < h->n; j++) {
			float d = h->d[tmp[j].pos];

			if (t->n < t->cap || d < t->d[0])
				topk_push(t, d, h->idx[tmp[j].pos]);
		}
	}
}

/* A max-heap of hits on (key, pos): the worst on top. */
static int hit_worse(const lm__pca_hit *a, const lm__pca_hit *b)
{
	return a->key > b->key || (a->key == b->key && a->pos > b->pos);
}

static void hits_sift_down(lm__pca_hit *h, size_t n, size_t i)
{
	for (;;) {
		size_t l = 2 * i + 1, r = l + 1, w = i;
		lm__pca_hit t;

		if (l < n && hit_worse(&h[l], &h[w]))
			w = l;
		if (r < n && hit_worse(&h[r], &h[w]))
			w = r;
		if (w == i)
			return;
		t = h[i];
		h[i] = h[w];
		h[w] = t;
		i = w;
	}
}

/* With the leading coordinates: the k best by their exact distance are
 * among the scans whose partial distance (a lower bound of it) is at
 * most the k-th best exact distance found so far, starting from the
 * cap best partial ones. partial[j] is the partial distance less
 * |q_lead|² (qlead); those measured are marked +inf in it. */
static void finish_lead(size_t *out_n, topk *t, const lm_pca *p, const float *q,
			float *partial, double qlead, size_t k, size_t *idx, double *d2,
			lm__pca_hit *tmp)
{
	size_t i, n = t->n < k ? t->n : k, j;

	for (i = 0; i < t->n; i++) {
		tmp[i].pos = t->idx[i];
		tmp[i].key = lm__pca_distance2(p, q, t->idx[i]);
		partial[t->idx[i]] = INFINITY;
	}
	qsort(tmp, t->n, sizeof(*tmp), lm__pca_hit_up);
	*out_n = n;
	if (n == 0)
		return;
	/* tmp[0..n) as a max-heap: the worst of the best n on top. */
	for (i = n / 2; i-- > 0;)
		hits_sift_down(tmp, n, i);
	for (j = 0; j < p->m; j++) {
		double worst = tmp[0].key, e;
		lm__pca_hit h;

		/* The float partial distances lose a few digits: a margin. */
		if (!((double)partial[j] + qlead <= worst + 1e-4 * (worst + qlead) + 1e-6))
			continue;
		e = lm__pca_distance2(p, q, j);
		h.key = e;
		h.pos = j;
		if (hit_worse(&tmp[0], &h)) {
			tmp[0] = h;
			hits_sift_down(tmp, n, 0);
		}
	}
	qsort(tmp, n, sizeof(*tmp), lm__pca_hit_up);
	for (i = 0; i < n; i++) {
		idx[i] = tmp[i].pos;
		d2[i] = tmp[i].key;
	}
}

int lm__pca_nearest(const lm_pca *p, const lm__pca_lead *lead, const float *q,
		    size_t k, size_t *idx, double *d2, float *dots, unsigned threads)
{
	size_t cap = k + MARGIN < p->m ? k + MARGIN : p->m, n = 0, parts, i;
	float *own = dots ? NULL : malloc(p->m * sizeof(*own));
	lm__pca_hit *tmp = NULL;
	nearest_work w;
	double qlead = 0.0;
	topk t;
	int rc = 0;

	if (threads < 1)
		threads = 1;
	/* A share per thread, whole blocks of SHARE_ROWS scans. */
	w.chunk = (p->m + threads - 1) / threads;
	w.chunk = (w.chunk + SHARE_ROWS - 1) / SHARE_ROWS * SHARE_ROWS;
	parts = (p->m + w.chunk - 1) / w.chunk;
	w.rows = lead ? lead->f : p->final_data;
	w.norm = lead ? lead->norm : p->norms;
	w.cols = lead ? lead->l : p->k;
	w.q = q;
	w.dots = dots ? dots : own;
	w.parts = calloc(parts, sizeof(*w.parts));
	t.d = NULL;
	t.idx = NULL;
	if (!w.dots || !w.parts || topk_init(&t, cap) < 0 ||
	    !(tmp = malloc(cap * sizeof(*tmp)))) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto done;
	}
	for (i = 0; i < parts; i++)
		if ((rc = topk_init(&w.parts[i], cap)) < 0)
			goto done;
	lm__parallel_for(p->m, w.chunk, threads, nearest_range, &w);
	merge_parts(&t, w.parts, parts, tmp);
	if (lead) {
		for (i = 0; i < lead->l; i++)
			qlead += (double)q[i] * (double)q[i];
		finish_lead(&n, &t, p, q, w.dots, qlead, k, idx, d2, tmp);
	} else {
		n = topk_finish(&t, p, q, k, idx, d2, tmp);
	}
done:
	if (w.parts)
		for (i = 0; i < parts; i++)
			if (w.parts[i].d)
				topk_free(&w.parts[i]);
	free(w.parts);
	if (t.d)
		topk_free(&t);
	free(own);
	free(tmp);
	return rc < 0 ? rc : (int)n;
}

static void fill(lm_pca_candidate *out, const lm_pca *p, const size_t *idx,
		 const double *d2, size_t n)
{
	size_t i;

	for (i = 0; i < n; i++) {
		out[i].pose = p->poses[idx[i]];
		out[i].distance = sqrt(d2[i]);
		out[i].score = -1.0;
		out[i].index = idx[i];
	}
}

int lm_pca_localize(lm_pca_candidate *out, size_t k, const lm_pca *p,
		    const float *ranges)
{
	float q[LM_SCAN_MAX_RAYS];
	size_t *idx;
	double *d2;
	int n;

	if (!out || !p || !ranges || k < 1)
		return lm_error_set(LM_EINVAL, "localize: no output, PCA or ranges, or k = 0");
	if (k > p->m)
		k = p->m;
	idx = malloc(k * sizeof(*idx));
	d2 = malloc(k * sizeof(*d2));
	if (!idx || !d2) {
		free(idx);
		free(d2);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	lm_pca_project(p, q, ranges);
	n = lm__pca_nearest(p, NULL, q, k, idx, d2, NULL, 1);
	if (n > 0)
		fill(out, p, idx, d2, (size_t)n);
	free(idx);
	free(d2);
	return n;
}

/* Queries per sgemm, and set columns per tile of the distance matrix
 * (a 2 MB tile: fresh memory is costly to touch, so it stays small). */
#define BATCH 256
#define TILE 2048

typedef struct batch {
	const lm_pca *p;
	lm_pca_candidate *out;
	const float *ranges;
	size_t n, k, kk, cap;
	int failed;
} batch;

/* Queries [b0·BATCH, b1·BATCH) on one thread with buffers of its own. */
static void batch_range(void *ctx, size_t b0, size_t b1)
{
	batch *bt = ctx;
	const lm_pca *p = bt->p;
	float *rows = malloc(BATCH * p->n * sizeof(*rows));
	float *proj = malloc(BATCH * p->k * sizeof(*proj));
	float *dots = malloc((size_t)BATCH * TILE * sizeof(*dots));
	size_t *idx = malloc(bt->kk * sizeof(*idx)), b, i;
	double *d2 = malloc(bt->kk * sizeof(*d2));
	lm__pca_hit *tmp = malloc(bt->cap * sizeof(*tmp));
	topk heaps[BATCH];

	memset(heaps, 0, sizeof(heaps));
	if (!rows || !proj || !dots || !idx || !d2 || !tmp)
		goto fail;
	for (i = 0; i < BATCH; i++)
		if (topk_init(&heaps[i], bt->cap) < 0)
			goto fail;
	for (b = b0; b < b1; b++) {
		size_t first = b * BATCH, nb = bt->n - first < BATCH ? bt->n - first : BATCH, t0;

		memcpy(rows, bt->ranges + first * p->n, nb * p->n * sizeof(*rows));
		lm__pca_clamp_inplace(rows, nb * p->n, p->geom.max_range);
		/* proj (nb × k): query after query */
		lm__pca_project_rows(p, proj, rows, p->n, nb);
		for (i = 0; i < nb; i++)
			heaps[i].n = 0;
		for (t0 = 0; t0 < p->m; t0 += TILE) {
			size_t nt = p->m - t0 < TILE ? p->m - t0 : TILE;

			/* dots (nb × nt) = proj (nb × k) · scans t0.. (nt × k)^T */
			lm__blas.sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)nb,
				       (int)nt, (int)p->k, 1.0f, proj, (int)p->k,
				       p->final_data + t0 * p->k, (int)p->k, 0.0f, dots,
				       (int)nt);
			for (i = 0; i < nb; i++)
				topk_offer(&heaps[i], p, dots + i * nt, t0, nt);
		}
		for (i = 0; i < nb; i++) {
			size_t got = topk_finish(&heaps[i], p, proj + i * p->k, bt->kk, idx,
						 d2, tmp);

			fill(bt->out + (first + i) * bt->k, p, idx, d2, got);
		}
	}
	goto done;
fail:
	bt->failed = 1;
done:
	for (i = 0; i < BATCH; i++)
		if (heaps[i].d)
			topk_free(&heaps[i]);
	free(rows);
	free(proj);
	free(dots);
	free(idx);
	free(d2);
	free(tmp);
}

int lm_pca_localize_batch(lm_pca_candidate *out, size_t k, const lm_pca *p,
			  const float *ranges, size_t n)
{
	size_t blocks, per;
	unsigned threads = lm__online_cpus();
	batch bt;

	if (!out || !p || (!ranges && n > 0) || k < 1)
		return lm_error_set(LM_EINVAL, "localize: no output, PCA or ranges, or k = 0");
	bt.p = p;
	bt.out = out;
	bt.ranges = ranges;
	bt.n = n;
	bt.k = k;
	bt.kk = k < p->m ? k : p->m;
	bt.cap = bt.kk + MARGIN < p->m ? bt.kk + MARGIN : p->m;
	bt.failed = 0;
	/* One contiguous share of the blocks per thread, so that each
	 * allocates its buffers once. */
	blocks = (n + BATCH - 1) / BATCH;
	per = (blocks + threads - 1) / threads;
	lm__parallel_for(blocks, per ? per : 1, threads, batch_range, &bt);
	if (bt.failed)
		return lm_error_set(LM_ENOMEM, "out of memory");
	return (int)bt.kk;
}
