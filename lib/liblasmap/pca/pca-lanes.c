/* A binary set's two passes split between threads ("lanes"): each lane
 * reads, checks, prepares and multiplies every lanes-th block itself,
 * with BLAS on its own thread, so that every core does all three kinds of
 * work and none waits for another (one thread reading beside one BLAS
 * thread left a core idle half the time: docs/BENCHMARKS.md). The sums
 * are each lane's own, added at the end: for a given number of lanes the
 * result does not depend on the timing. */
#include "config.h"

#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lazy-blas.h"
#include "pca-build-private.h"
#include "pca-private.h"
#include "scanset-private.h"

/* Records read and prepared a chunk at a time: some 0.7 MB at 361 rays,
 * so that the preparation finds them still in the cache the kernel
 * copied them through. */
#define RAW_CHUNK 512

typedef struct lane {
	lm__pca_build *b;
	lm_pca *p;              /* pass 2's PCA; NULL in pass 1 */
	size_t *stop_at;        /* the first block found bad so far (atomic):
				 * later ones need not be read, earlier ones
				 * must, so that the error said is the first */
	size_t index, lanes;
	unsigned char *recs;    /* one block's records, a float of room after */
	float *prod;            /* pass 1: (n + 1)², one block's ssyrk */
	double *acc;            /* pass 1: (n + 1)², this lane's sums */
	size_t done;            /* scans done (atomic: the caller's progress) */
	double read_s;
	int rc;
	size_t failed_block;
	char detail[512];
	pthread_t tid;
	int running;
} lane;

/* The reader's own words for a record the preparation refused, from the
 * record as the file holds it (the one here may be centred by now). */
static int refused(lm__pca_build *b, size_t scan)
{
	int rc = lm__scanset_bin_check_at(b->src->reader, scan);

	return rc < 0 ? rc : lm_error_set(LM_ECORRUPT, "scan %zu changed while it was read",
					 scan + 1);
}

static int read_raw(lm__pca_build *b, unsigned char *at, size_t first, size_t want)
{
	size_t got;
	int rc = lm__scanset_bin_raw_at(b->src->reader, first, at, want, &got);

	if (rc == 0 && got < want)
		rc = lm_error_set(LM_ECORRUPT, "the set ended after %zu of its %zu scans",
				  first + got, b->m);
	return rc;
}

/* The first block whole: the poses, the shift (its mean), its rows
 * centred with a 1 after each. */
static int first_block(lm__pca_build *b, unsigned char *recs, size_t want)
{
	size_t bad;
	int rc;

	if ((rc = read_raw(b, recs, 0, want)) < 0)
		return rc;
	if (lm__pca_records_poses(b->poses, recs, want, &b->rg, &bad) < 0 ||
	    lm__pca_records_mean(b->shift, recs, want, &b->rg, &bad) < 0 ||
	    lm__pca_records_centre(recs, want, b->shift, &b->rg, &bad) < 0)
		return refused(b, bad);
	lm__pca_records_ones(recs, 0, want, &b->rg);
	return 0;
}

/* A block of records into recs a chunk at a time, each checked as the
 * reader would: pass 1 takes the poses, then centres the ranges in place
 * with a 1 after each row; pass 2 clamps them. */
static int raw_block(lm__pca_build *b, unsigned char *recs, size_t first, size_t want,
		     int first_pass)
{
	size_t bytes = b->rg.stride * sizeof(float), done = 0, k, bad;
	int rc;

	while (done < want) {
		unsigned char *at = recs + done * bytes;

		k = want - done < RAW_CHUNK ? want - done : RAW_CHUNK;
		if ((rc = read_raw(b, at, first + done, k)) < 0)
			return rc;
		if (!first_pass) {
			if (lm__pca_records_clamp(at, k, &b->rg, &bad) < 0)
				return refused(b, first + done + bad);
		} else {
			if (lm__pca_records_poses(b->poses + first + done, at, k, &b->rg, &bad) < 0 ||
			    lm__pca_records_centre(at, k, b->shift, &b->rg, &bad) < 0)
				return refused(b, first + done + bad);
			/* Each row's 1 lies over the next record's pose: now
			 * taken for every row of the chunk but its last. */
			lm__pca_records_ones(recs, done ? done - 1 : 0, done + k - 1, &b->rg);
		}
		done += k;
	}
	if (first_pass && done)
		lm__pca_records_ones(recs, done - 1, done, &b->rg);
	return 0;
}

static void add_products(lane *l, const unsigned char *recs, size_t got)
{
	size_t n1 = l->b->n + 1, i, j;

	lm__blas.ssyrk(CblasRowMajor, CblasUpper, CblasTrans, (int)n1, (int)got, 1.0f,
		       lm__pca_records_rows((unsigned char *)recs), (int)l->b->rg.stride, 0.0f,
		       l->prod, (int)n1);
	for (i = 0; i < n1; i++)
		for (j = i; j < n1; j++)
			l->acc[i * n1 + j] += l->prod[i * n1 + j];
}

static size_t blocks(const lm__pca_build *b)
{
	return (b->m + b->block - 1) / b->block;
}

/* One block of this lane's; 0 or a status, the lane stopped and the
 * others told. */
static int lane_block(lane *l, size_t blk)
{
	lm__pca_build *b = l->b;
	size_t first = blk * b->block;
	size_t want = b->m - first < b->block ? b->m - first : b->block;
	double t0 = lm__pca_now_s();

	l->rc = raw_block(b, l->recs, first, want, !l->p);
	l->read_s += lm__pca_now_s() - t0;
	if (l->rc < 0) {
		l->failed_block = blk;
		snprintf(l->detail, sizeof(l->detail), "%s", lm_error_detail());
		{
			size_t seen = __atomic_load_n(l->stop_at, __ATOMIC_RELAXED);

			while (blk < seen &&
			       !__atomic_compare_exchange_n(l->stop_at, &seen, blk, 0,
							    __ATOMIC_RELAXED, __ATOMIC_RELAXED))
				;
		}
		return l->rc;
	}
	if (l->p)
		lm__pca_project_rows(l->p, l->p->final_data + first * l->p->k,
				     lm__pca_records_rows(l->recs), b->rg.stride, want);
	else
		add_products(l, l->recs, want);
	__atomic_add_fetch(&l->done, want, __ATOMIC_RELAXED);
	return 0;
}

/* Lane i's blocks are start + i, start + i + lanes, ...: pass 1 leaves
 * the first block to the caller. */
static size_t lane_start(const lane *l)
{
	return (l->p ? 0 : 1) + l->index;
}

static void *run_lane(void *arg)
{
	lane *l = arg;
	size_t nb = blocks(l->b), blk;

	for (blk = lane_start(l); blk < nb && blk < __atomic_load_n(l->stop_at, __ATOMIC_RELAXED);
	     blk += l->lanes)
		if (lane_block(l, blk) < 0)
			break;
	return NULL;
}

static void lanes_free(lane *ls, size_t nl)
{
	size_t i;

	for (i = 0; i < nl; i++) {
		free(ls[i].recs);
		free(ls[i].prod);
		free(ls[i].acc);
	}
	free(ls);
}

static int lanes_alloc(lane **out, lm__pca_build *b, lm_pca *p, size_t *stop_at)
{
	size_t nl = b->lanes, n1 = b->n + 1, i;
	size_t bytes = b->block * b->rg.stride * sizeof(float) + sizeof(double);
	lane *ls = calloc(nl, sizeof(*ls));

	if (!ls)
		return lm_error_set(LM_ENOMEM, "out of memory for the PCA's threads");
	for (i = 0; i < nl; i++) {
		ls[i].b = b;
		ls[i].p = p;
		ls[i].stop_at = stop_at;
		ls[i].index = i;
		ls[i].lanes = nl;
		ls[i].recs = malloc(bytes);
		if (!p) {
			ls[i].prod = malloc(n1 * n1 * sizeof(float));
			ls[i].acc = calloc(n1 * n1, sizeof(double));
		}
		if (!ls[i].recs || (!p && (!ls[i].prod || !ls[i].acc))) {
			lanes_free(ls, nl);
			return lm_error_set(LM_ENOMEM, "out of memory for the PCA's blocks");
		}
	}
	*out = ls;
	return 0;
}

/* Lanes 1.. on threads of their own, lane 0 on the caller's, which also
 * reports the progress (base scans done before). A lane whose thread
 * cannot start is run after the others, on the caller's: slower, never
 * wrong. */
static int run_lanes(lane *ls, lm__pca_build *b, const char *phase, size_t base)
{
	size_t nl = b->lanes, nb = blocks(b), i, blk, worst = (size_t)-1;

	for (i = 1; i < nl; i++)
		ls[i].running = pthread_create(&ls[i].tid, NULL, run_lane, &ls[i]) == 0;
	for (blk = lane_start(&ls[0]);
	     blk < nb && blk < __atomic_load_n(ls[0].stop_at, __ATOMIC_RELAXED); blk += nl) {
		size_t d = base;

		if (lane_block(&ls[0], blk) < 0)
			break;
		for (i = 0; i < nl; i++)
			d += __atomic_load_n(&ls[i].done, __ATOMIC_RELAXED);
		lm__pca_build_progress(b, (double)d / (double)b->m, phase);
	}
	for (i = 1; i < nl; i++) {
		if (ls[i].running)
			pthread_join(ls[i].tid, NULL);
		else
			run_lane(&ls[i]);
	}
	for (i = 0; i < nl; i++) {
		b->t.read_s += ls[i].read_s;
		/* The error of the earliest block, whichever lane met it. */
		if (ls[i].rc < 0 &&
		    (worst == (size_t)-1 || ls[i].failed_block < ls[worst].failed_block))
			worst = i;
	}
	if (worst == (size_t)-1)
		return 0;
	return lm_error_set(ls[worst].rc, "%s", ls[worst].detail);
}

int lm__pca_lanes_covariance(lm__pca_build *b)
{
	size_t n1 = b->n + 1, first = b->m < b->block ? b->m : b->block, i, k;
	double t0 = lm__pca_now_s();
	size_t stop_at = (size_t)-1;
	int rc;
	lane *ls;

	if ((rc = lanes_alloc(&ls, b, NULL, &stop_at)) < 0)
		return rc;
	/* The first block before the others: its mean centres them all. */
	rc = first_block(b, ls[0].recs, first);
	b->t.read_s += lm__pca_now_s() - t0;
	if (rc == 0) {
		add_products(&ls[0], ls[0].recs, first);
		lm__pca_build_progress(b, (double)first / (double)b->m, "covariance");
		rc = run_lanes(ls, b, "covariance", first);
	}
	if (rc == 0)
		for (k = 0; k < b->lanes; k++)
			for (i = 0; i < n1 * n1; i++)
				b->acc[i] += ls[k].acc[i];
	lanes_free(ls, b->lanes);
	b->t.covariance_s = lm__pca_now_s() - t0;
	return rc;
}

int lm__pca_lanes_projection(lm__pca_build *b, lm_pca *p)
{
	double t0 = lm__pca_now_s();
	size_t stop_at = (size_t)-1;
	int rc;
	lane *ls;

	if ((rc = lanes_alloc(&ls, b, p, &stop_at)) < 0)
		return rc;
	rc = run_lanes(ls, b, "projection", 0);
	lanes_free(ls, b->lanes);
	b->t.projection_s = lm__pca_now_s() - t0;
	return rc;
}
