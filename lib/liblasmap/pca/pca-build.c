/* Building a PCA: the covariance streamed over blocks of scans with
 * ssyrk, its eigenvectors with ssyevd, and the projection of every scan
 * with sgemm. A binary set's records are read raw and prepared in place
 * by several threads (pca-lanes.c); other sources here, through blocks of
 * decoded rows read on a thread beside the BLAS work. */
#include "config.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>

#include "bigmem.h"
#include "lazy-blas.h"
#include "parallel.h"
#include "lasmap/errors.h"
#include "lm-hot.h"
#include "pca-build-private.h"
#include "pca-private.h"
#include "scanset-private.h"

double lm__pca_now_s(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

typedef lm__pca_source source;
typedef lm__pca_build build;

static int source_block(source *s, lm_pose *poses, float *ranges, size_t max,
			size_t *got)
{
	size_t i, take;

	if (s->reader)
		return lm_scanset_reader_read_block(s->reader, poses, ranges, max, got);
	take = s->count - s->next < max ? s->count - s->next : max;
	memcpy(ranges, s->rows + s->next * s->n, take * s->n * sizeof(*ranges));
	for (i = 0; i < take && poses; i++) {
		lm_pose zero = { 0.0, 0.0, 0.0 };

		poses[i] = s->poses ? s->poses[s->next + i] : zero;
	}
	s->next += take;
	*got = take;
	return 0;
}

static int source_rewind(source *s)
{
	s->next = 0;
	return s->reader ? lm_scanset_reader_rewind(s->reader) : 0;
}

void lm__pca_build_progress(const build *b, double f, const char *phase)
{
	if (b->o->progress)
		b->o->progress(b->o->progress_ctx, f, phase);
}

/* ------------------------------------------------------ the feeder */

/* Blocks of scans read one ahead on a thread of their own, so that the
 * reading of a block runs beside the BLAS work on the one before. */
typedef struct feeder {
	build *b;
	int first_pass;     /* pass 1: store the poses, centre the rows */
	size_t next;        /* first scan of the block being read */
	size_t done;        /* scans handed out */
	float *bufs[2];     /* b->buf and b->buf2, or rows of the cache */
	int slot;           /* buffer of the block being read */
	pthread_t tid;
	int running;
	/* what the read found */
	size_t got;
	int rc;
	double secs;
	char detail[512];
} feeder;

static float *slot_rows(const feeder *f, int slot, size_t at)
{
	return f->b->cache ? f->b->cache + at * f->b->n : f->bufs[slot];
}

/* Pass 1's preparation of a block, beside the BLAS work on the one
 * before: the no-echo rule (kept in the rows when they are the cache),
 * the first block's mean as the shift, and the centred rows with a
 * trailing 1 into the slot's work buffer. */
LM_VECTORIZED static void centre_rows(float *restrict work, const float *restrict rows,
				      size_t got, size_t n, const float *restrict shift,
				      float mx)
{
	size_t i, j;

	for (i = 0; i < got; i++) {
		const float *row = rows + i * n;
		float *w = work + i * (n + 1);

		for (j = 0; j < n; j++)
			w[j] = (row[j] > 0.0f && row[j] < mx ? row[j] : mx) - shift[j];
		w[n] = 1.0f;
	}
}

static void centre(build *b, float *rows, size_t got, size_t first, int slot)
{
	size_t i, j, n = b->n;
	const float mx = (float)b->max_range;
	float *work = b->work[slot];

	if (first == 0 || b->cache)
		lm__pca_clamp_inplace(rows, got * n, b->max_range);
	if (first == 0)
		for (j = 0; j < n; j++) {
			double s = 0.0;

			for (i = 0; i < got; i++)
				s += rows[i * n + j];
			b->shift[j] = (float)(s / (double)got);
		}
	centre_rows(work, rows, got, n, b->shift, mx);
}

static void *read_ahead(void *arg)
{
	feeder *f = arg;
	build *b = f->b;
	size_t want = b->m - f->next < b->block ? b->m - f->next : b->block;
	float *rows = slot_rows(f, f->slot, f->next);
	double t0 = lm__pca_now_s();

	f->rc = source_block(b->src, f->first_pass ? b->poses + f->next : NULL, rows,
			     want, &f->got);
	if (f->rc == 0 && f->got == 0)
		f->rc = lm_error_set(LM_ECORRUPT, "the set ended after %zu of its %zu scans",
				     f->next, b->m);
	if (f->rc < 0)
		snprintf(f->detail, sizeof(f->detail), "%s", lm_error_detail());
	else if (f->first_pass)
		centre(b, rows, f->got, f->next, f->slot);
	else
		lm__pca_clamp_inplace(rows, f->got * b->n, b->max_range);
	f->secs = lm__pca_now_s() - t0;
	return NULL;
}

static void feeder_launch(feeder *f)
{
	/* Without a thread, read here: slower, never wrong. */
	f->running = pthread_create(&f->tid, NULL, read_ahead, f) == 0;
	if (!f->running)
		read_ahead(f);
}

static void feeder_start(feeder *f, build *b, int first_pass)
{
	memset(f, 0, sizeof(*f));
	f->b = b;
	f->first_pass = first_pass;
	f->bufs[0] = b->buf;
	f->bufs[1] = b->buf2;
	feeder_launch(f);
}

/* The next block, prepared: 1 and *rows, *got, *slot set; 0 at the
 * end; or a status. */
static int feeder_next(feeder *f, float **rows, size_t *got, int *slot_out)
{
	build *b = f->b;
	int slot = f->slot;

	if (f->done >= b->m)
		return 0;
	if (f->running) {
		pthread_join(f->tid, NULL);
		f->running = 0;
	}
	b->t.read_s += f->secs;
	if (f->rc < 0)
		return lm_error_set(f->rc, "%s", f->detail);
	*rows = slot_rows(f, slot, f->next);
	*got = f->got;
	*slot_out = slot;
	f->done = f->next + f->got;
	if (f->done < b->m) {
		f->next = f->done;
		f->slot = 1 - slot;
		feeder_launch(f);
	}
	return 1;
}

/* Wait for a read still in flight (after an error). */
static void feeder_stop(feeder *f)
{
	if (f->running)
		pthread_join(f->tid, NULL);
	f->running = 0;
}

/* Pass 1: the sums and products of the rows, centred on the first
 * block's mean so that float products stay small. Each centred row gets
 * a trailing 1, so that ssyrk sums the rows too. */
static int covariance_pass(build *b)
{
	size_t done = 0, got, i, j, n1 = b->n + 1;
	float *rows;
	feeder f;
	int rc, slot;

	double t0 = lm__pca_now_s();

	if (b->lanes)
		return lm__pca_lanes_covariance(b);
	feeder_start(&f, b, 1);
	while ((rc = feeder_next(&f, &rows, &got, &slot)) > 0) {
		lm__blas.ssyrk(CblasRowMajor, CblasUpper, CblasTrans, (int)n1, (int)got,
			       1.0f, b->work[slot], (int)n1, 0.0f, b->prod, (int)n1);
		for (i = 0; i < n1; i++)
			for (j = i; j < n1; j++)
				b->acc[i * n1 + j] += b->prod[i * n1 + j];
		done += got;
		lm__pca_build_progress(b, (double)done / (double)b->m, "covariance");
	}
	feeder_stop(&f);
	b->t.covariance_s = lm__pca_now_s() - t0;
	return rc;
}

/* The covariance and the mean from the sums (in the PCA's arrays). */
static void finish_covariance(build *b, lm_pca *p)
{
	size_t i, j, n = b->n, n1 = n + 1;
	double m = (double)b->m, *mc = b->sum;

	for (j = 0; j < n; j++) {
		mc[j] = b->acc[j * n1 + n] / m;
		p->mean[j] = (float)((double)b->shift[j] + mc[j]);
	}
	for (i = 0; i < n; i++)
		for (j = i; j < n; j++) {
			double c = (b->acc[i * n1 + j] - m * mc[i] * mc[j]) / (m - 1.0);

			p->covariance[i * n + j] = c;
			p->covariance[j * n + i] = c;
		}
}

/* Eigenvectors of the covariance, decreasing; a sign fixed so that each
 * vector's largest component is positive (LAPACK's sign is arbitrary). */
static int eigen(const lm_pca *p, float *vals, float *vecs)
{
	size_t n = p->n, i, j;
	float *a = malloc(n * n * sizeof(*a)), *w = malloc(n * sizeof(*w));
	lapack_int info;

	if (!a || !w) {
		free(a);
		free(w);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	for (i = 0; i < n * n; i++)
		a[i] = (float)p->covariance[i];
	/* Divide and conquer: several times ssyev's speed for every vector. */
	info = lm__lapacke.ssyevd(LAPACK_ROW_MAJOR, 'V', 'U', (lapack_int)n, a,
			          (lapack_int)n, w);
	if (info != 0) {
		free(a);
		free(w);
		return lm_error_set(LM_EEXTERNAL, "LAPACK ssyevd failed (info %d)",
				    (int)info);
	}
	/* Column c of a is the eigenvector of w[c], w increasing. */
	for (i = 0; i < n; i++) {
		size_t c = n - 1 - i, big = 0;
		float sign;

		vals[i] = w[c];
		for (j = 1; j < n; j++)
			if (fabsf(a[j * n + c]) > fabsf(a[big * n + c]))
				big = j;
		sign = a[big * n + c] < 0.0f ? -1.0f : 1.0f;
		for (j = 0; j < n; j++)
			vecs[i * n + j] = sign * a[j * n + c];
	}
	free(a);
	free(w);
	return 0;
}

/* Pass 2: project every scan into the final data. */
static int projection_pass(build *b, lm_pca *p)
{
	size_t done = 0, got;
	double t0 = lm__pca_now_s();
	float *rows;
	feeder f;
	int rc, slot;

	if (b->lanes)
		return lm__pca_lanes_projection(b, p);
	if (b->cache) {
		/* The rows are there, clamped by pass 1. */
		for (done = 0; done < b->m; done += got) {
			got = b->m - done < b->block ? b->m - done : b->block;
			lm__pca_project_rows(p, p->final_data + done * p->k,
					     b->cache + done * b->n, b->n, got);
			lm__pca_build_progress(b, (double)(done + got) / (double)b->m, "projection");
		}
		b->t.projection_s = lm__pca_now_s() - t0;
		return 0;
	}
	if ((rc = source_rewind(b->src)) < 0)
		return rc;
	feeder_start(&f, b, 0);
	while ((rc = feeder_next(&f, &rows, &got, &slot)) > 0) {
		lm__pca_project_rows(p, p->final_data + done * p->k, rows, b->n, got);
		done += got;
		lm__pca_build_progress(b, (double)done / (double)b->m, "projection");
	}
	feeder_stop(&f);
	b->t.projection_s = lm__pca_now_s() - t0;
	return rc;
}

static int check_options(const lm_pca_options *o, size_t n)
{
	if (o->version != LM_PCA_OPTIONS_VERSION)
		return lm_error_set(LM_EINVAL, "PCA options version %u, expected %u",
				    o->version, LM_PCA_OPTIONS_VERSION);
	if (o->eigens == 0 && !(o->variance > 0.0 && o->variance <= 1.0))
		return lm_error_set(LM_EINVAL,
				    "the variance to keep must be in (0, 1], not %g",
				    o->variance);
	if (o->eigens > n)
		return lm_error_set(LM_EINVAL,
				    "%zu eigenvectors asked, the scans have only %zu rays",
				    o->eigens, n);
	if (!(o->max_range_m >= 0.0) || !isfinite(o->max_range_m))
		return lm_error_set(LM_EINVAL,
				    "the PCA's maximum range must be 0 (the set's) or positive, not %g",
				    o->max_range_m);
	if (o->block_scans < 1 || o->block_scans > ((size_t)1 << 24))
		return lm_error_set(LM_EINVAL, "the block size must be 1 to 2^24 scans");
	if (o->threads > LM_PCA_MAX_THREADS)
		return lm_error_set(LM_EINVAL, "%u threads asked, at most %d", o->threads,
				    LM_PCA_MAX_THREADS);
	return 0;
}

/* Threads for a binary set's passes: the option, or one a processor;
 * no more than there are blocks. */
static size_t lanes_for(const lm_pca_options *o, size_t nblocks)
{
	size_t t = o->threads ? o->threads : lm__online_cpus();

	if (t > LM_PCA_MAX_THREADS)
		t = LM_PCA_MAX_THREADS;
	return t < nblocks ? t : nblocks;
}

static void build_free(build *b)
{
	free(b->cache);
	free(b->buf);
	free(b->buf2);
	free(b->work[0]);
	free(b->work[1]);
	free(b->prod);
	free(b->acc);
	free(b->sum);
	free(b->shift);
}

static int run(lm_pca **out, source *src, const lm_scanset_info *set_geom,
	       size_t m, const lm_pca_options *o)
{
	lm_scanset_info capped = *set_geom, *geom = &capped;
	static const lm_pca_options defaults = LM_PCA_OPTIONS_INIT;
	build b;
	lm_pca *p = NULL, *full = NULL;
	size_t n = geom->rays, k;
	float *vals = NULL, *vecs = NULL;
	double t0;
	int rc;

	if (!o)
		o = &defaults;
	if ((rc = check_options(o, n)) < 0)
		return rc;
	if (m < 2)
		return lm_error_set(LM_EEMPTY, "a PCA needs at least 2 scans, the set has %zu", m);
	memset(&b, 0, sizeof(b));
	b.o = o;
	b.src = src;
	b.n = n;
	b.m = m;
	if (o->max_range_m > 0.0 && o->max_range_m < geom->max_range)
		geom->max_range = o->max_range_m;
	b.max_range = geom->max_range;
	b.block = o->block_scans < m ? o->block_scans : m;
	/* LAPACKE finds the eigenvectors: missing, say so before the passes. */
	if ((rc = lm__lapacke_load()) < 0)
		return rc;
	/* All arrays but the final data first: k is not known yet. */
	if ((rc = lm__pca_alloc(&full, geom, 0, m, 1)) < 0)
		return rc;
	b.poses = full->poses;
	/* A text set is slow to parse: kept, if it fits. A binary one is
	 * read again: even on huge pages, filling fresh memory with it was
	 * no faster (docs/BENCHMARKS.md). */
	if (src->reader && lm_scanset_reader_format(src->reader) == LM_SCANSET_TEXT &&
	    m <= o->cache_bytes / (n * sizeof(float)))
		b.cache = lm__big_array(m, n, sizeof(float));
	if (!b.cache && src->reader && LM__PCA_RECORDS_IN_PLACE &&
	    lm_scanset_reader_format(src->reader) == LM_SCANSET_BINARY) {
		b.rg.n = n;
		b.rg.stride = lm__scanset_bin_record_size(src->reader) / sizeof(float);
		b.rg.set_max = (float)set_geom->max_range;
		b.rg.cap = (float)b.max_range;
		b.lanes = lanes_for(o, (m + b.block - 1) / b.block);
	} else {
		if (!b.cache) {
			b.buf = malloc(b.block * n * sizeof(float));
			b.buf2 = malloc(b.block * n * sizeof(float));
		}
		b.work[0] = malloc(b.block * (n + 1) * sizeof(float));
		b.work[1] = malloc(b.block * (n + 1) * sizeof(float));
		if ((!b.cache && (!b.buf || !b.buf2)) || !b.work[0] || !b.work[1]) {
			rc = lm_error_set(LM_ENOMEM, "out of memory for the covariance");
			goto done;
		}
	}
	b.prod = malloc((n + 1) * (n + 1) * sizeof(float));
	b.acc = calloc((n + 1) * (n + 1), sizeof(double));
	b.sum = calloc(n, sizeof(double));
	b.shift = malloc(n * sizeof(float));
	vals = malloc(n * sizeof(float));
	vecs = malloc(n * n * sizeof(float));
	if (!b.prod || !b.acc || !b.sum ||
	    !b.shift || !vals || !vecs) {
		rc = lm_error_set(LM_ENOMEM, "out of memory for the covariance");
		goto done;
	}
	if ((rc = source_rewind(src)) < 0 || (rc = covariance_pass(&b)) < 0)
		goto done;
	finish_covariance(&b, full);
	lm__pca_build_progress(&b, 0.0, "eigenvectors");
	t0 = lm__pca_now_s();
	if ((rc = eigen(full, vals, vecs)) < 0)
		goto done;
	k = o->eigens ? o->eigens : lm_pca_eigens_for_variance(vals, n, o->variance);
	if (k == 0) {
		rc = lm_error_set(LM_EEMPTY, "the scans do not vary: every eigenvalue is 0");
		goto done;
	}
	b.t.eigen_s = lm__pca_now_s() - t0;
	lm__pca_build_progress(&b, 1.0, "eigenvectors");
	if ((rc = lm__pca_alloc(&p, geom, k, m, 0)) < 0)
		goto done;
	memcpy(p->mean, full->mean, n * sizeof(float));
	memcpy(p->eigenvalues, vals, n * sizeof(float));
	memcpy(p->feature, vecs, k * n * sizeof(float));
	memcpy(p->poses, full->poses, m * sizeof(lm_pose));
	p->covariance = full->covariance;
	full->covariance = NULL;
	lm__pca_prepare(p);
	if ((rc = projection_pass(&b, p)) < 0)
		goto done;
	lm__pca_norms(p);
	if (o->world_path && (rc = lm_pca_set_world(p, o->world_path)) < 0)
		goto done;
	p->timing = b.t;
	*out = p;
	p = NULL;
done:
	lm_pca_free(p);
	lm_pca_free(full);
	build_free(&b);
	free(vals);
	free(vecs);
	return rc;
}

int lm_pca_build_reader(lm_pca **out, lm_scanset_reader *r,
			const lm_pca_options *o)
{
	const lm_scanset_info *in;
	source s;

	if (!out || !r)
		return lm_error_set(LM_EINVAL, "no output or reader given");
	in = lm_scanset_reader_info(r);
	if (in->count > SIZE_MAX / in->rays)
		return lm_error_set(LM_ENOMEM, "a set of %llu scans does not fit in memory",
				    (unsigned long long)in->count);
	memset(&s, 0, sizeof(s));
	s.reader = r;
	s.n = in->rays;
	s.count = (size_t)in->count;
	return run(out, &s, in, (size_t)in->count, o);
}

int lm_pca_build(lm_pca **out, const char *path, const lm_pca_options *o)
{
	lm_scanset_reader *r = NULL;
	lm_pca *p = NULL;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no output or set path given");
	if ((rc = lm_scanset_reader_open(&r, path)) < 0)
		return rc;
	rc = lm_pca_build_reader(&p, r, o);
	/* No world given: the set's own, recorded as the set's absolute
	 * path (lm_world_load() reads a set's world), when the set is a
	 * file that can be read again. */
	if (rc == 0 && !(o && o->world_path) && lm_scanset_reader_has_world(r)) {
		char *abs = realpath(path, NULL);
		struct stat st;

		if (abs && stat(abs, &st) == 0 && S_ISREG(st.st_mode))
			rc = lm_pca_set_world(p, abs);
		free(abs);
	}
	lm_scanset_reader_close(r);
	if (rc < 0) {
		lm_pca_free(p);
		return rc;
	}
	*out = p;
	return 0;
}

int lm_pca_build_rows(lm_pca **out, const float *ranges, const lm_pose *poses,
		      size_t count, const lm_scanset_info *g,
		      const lm_pca_options *o)
{
	lm_scanset_info geom;
	source s;

	if (!out || !ranges || !g)
		return lm_error_set(LM_EINVAL, "no output, ranges or geometry given");
	if (g->rays < 1 || g->rays > LM_SCAN_MAX_RAYS || !(g->step > 0.0) ||
	    !isfinite(g->step) || !isfinite(g->start_angle) ||
	    !(g->max_range > 0.0) || !isfinite(g->max_range))
		return lm_error_set(LM_EINVAL,
				    "bad geometry: 1 to %d rays, a positive step and maximum range",
				    LM_SCAN_MAX_RAYS);
	geom = *g;
	memset(&s, 0, sizeof(s));
	s.rows = ranges;
	s.poses = poses;
	s.count = count;
	s.n = g->rays;
	return run(out, &s, &geom, count, o);
}
