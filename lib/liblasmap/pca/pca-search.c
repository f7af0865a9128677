/* The original's localization: the scans of the set nearest to a
 * projected scan in eigenspace, one query with sgemv, many with sgemm. */
#include "config.h"

#include <cblas.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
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

int lm__pca_nearest(const lm_pca *p, const float *q, size_t k, size_t *idx,
		    double *d2, float *dots)
{
	size_t cap = k + MARGIN < p->m ? k + MARGIN : p->m, n;
	float *own = dots ? NULL : malloc(p->m * sizeof(*own));
	lm__pca_hit *tmp = malloc(cap * sizeof(*tmp));
	topk t;

	if (!dots)
		dots = own;
	if (!dots || !tmp || topk_init(&t, cap) < 0) {
		free(own);
		free(tmp);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	/* dots (m) = final_data (m × k, scan after scan) · q */
	cblas_sgemv(CblasRowMajor, CblasNoTrans, (int)p->m, (int)p->k, 1.0f,
		    p->final_data, (int)p->k, q, 1, 0.0f, dots, 1);
	topk_offer(&t, p, dots, 0, p->m);
	n = topk_finish(&t, p, q, k, idx, d2, tmp);
	topk_free(&t);
	free(own);
	free(tmp);
	return (int)n;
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
	n = lm__pca_nearest(p, q, k, idx, d2, NULL);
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
		lm__pca_project_rows(p, proj, rows, nb);
		for (i = 0; i < nb; i++)
			heaps[i].n = 0;
		for (t0 = 0; t0 < p->m; t0 += TILE) {
			size_t nt = p->m - t0 < TILE ? p->m - t0 : TILE;

			/* dots (nb × nt) = proj (nb × k) · scans t0.. (nt × k)^T */
			cblas_sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)nb,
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
