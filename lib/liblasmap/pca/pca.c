/* The PCA object: allocation, accessors, the variance rule, the no-echo
 * rule and the projection of one scan. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "bigmem.h"
#include "lasmap/errors.h"
#include "lazy-blas.h"
#include "lm-hot.h"
#include "lm-le.h"
#include "pca-private.h"

/* n × m elements of `size` bytes, or NULL on overflow or no memory. */
static void *alloc_array(size_t n, size_t m, size_t size)
{
	if (m != 0 && n > SIZE_MAX / m / size)
		return NULL;
	return malloc(n * m * size + (n * m == 0));
}

int lm__pca_alloc(lm_pca **out, const lm_scanset_info *geom, size_t k,
		  size_t m, int with_cov)
{
	size_t n = geom->rays;
	lm_pca *p;
	int rc;

	/* Every BLAS call works on a model: BLAS is there once one is. */
	if ((rc = lm__blas_load()) < 0)
		return rc;
	if (!(p = calloc(1, sizeof(*p))))
		return lm_error_set(LM_ENOMEM, "out of memory");
	p->geom = *geom;
	p->geom.count = m;
	p->n = n;
	p->k = k;
	p->m = m;
	p->mean = alloc_array(n, 1, sizeof(float));
	p->feature = alloc_array(k, n, sizeof(float));
	p->final_data = lm__big_array(k, m, sizeof(float));
	p->eigenvalues = alloc_array(n, 1, sizeof(float));
	p->poses = alloc_array(m, 1, sizeof(lm_pose));
	p->norms = alloc_array(m, 1, sizeof(float));
	p->fmu = alloc_array(k, 1, sizeof(float));
	if (with_cov)
		p->covariance = alloc_array(n, n, sizeof(double));
	if (!p->mean || !p->feature || !p->final_data || !p->eigenvalues ||
	    !p->poses || !p->norms || !p->fmu || (with_cov && !p->covariance)) {
		lm_pca_free(p);
		return lm_error_set(LM_ENOMEM,
				    "out of memory for a PCA of %zu scans, %zu eigenvectors",
				    m, k);
	}
	*out = p;
	return 0;
}

void lm_pca_free(lm_pca *p)
{
	if (!p)
		return;
	free(p->mean);
	free(p->feature);
	free(p->final_data);
	free(p->eigenvalues);
	free(p->poses);
	free(p->norms);
	free(p->fmu);
	free(p->covariance);
	free(p->world_path);
	free(p);
}

void lm__pca_prepare(lm_pca *p)
{
	size_t i, j;

	for (i = 0; i < p->k; i++) {
		double s = 0.0;

		for (j = 0; j < p->n; j++)
			s += (double)p->feature[i * p->n + j] * p->mean[j];
		p->fmu[i] = (float)s;
	}
}

void lm__pca_norms(lm_pca *p)
{
	size_t i, j;

	for (j = 0; j < p->m; j++) {
		const float *f = p->final_data + j * p->k;
		double s = 0.0;

		for (i = 0; i < p->k; i++)
			s += (double)f[i] * f[i];
		p->norms[j] = (float)s;
	}
}

size_t lm_pca_dim(const lm_pca *p)
{
	return p->n;
}

size_t lm_pca_eigens(const lm_pca *p)
{
	return p->k;
}

size_t lm_pca_count(const lm_pca *p)
{
	return p->m;
}

const lm_scanset_info *lm_pca_geometry(const lm_pca *p)
{
	return &p->geom;
}

const float *lm_pca_eigenvalues(const lm_pca *p)
{
	return p->eigenvalues;
}

double lm_pca_variance_held(const lm_pca *p)
{
	double kept = 0.0, total = 0.0;
	size_t i;

	for (i = 0; i < p->n; i++) {
		double v = p->eigenvalues[i] > 0.0f ? p->eigenvalues[i] : 0.0;

		total += v;
		if (i < p->k)
			kept += v;
	}
	return total > 0.0 ? kept / total : 0.0;
}

const float *lm_pca_mean(const lm_pca *p)
{
	return p->mean;
}

const float *lm_pca_feature_vector(const lm_pca *p)
{
	return p->feature;
}

const float *lm_pca_final_data(const lm_pca *p)
{
	return p->final_data;
}

const lm_pose *lm_pca_poses(const lm_pca *p)
{
	return p->poses;
}

lm_pca_timing lm_pca_build_timing(const lm_pca *p)
{
	return p->timing;
}

int lm_pca_covariance(double *out, const lm_pca *p)
{
	if (!p->covariance)
		return lm_error_set(LM_ENOTFOUND,
				    "the covariance is kept only by a PCA built in this process");
	memcpy(out, p->covariance, p->n * p->n * sizeof(*out));
	return 0;
}

int lm_pca_world(const lm_pca *p, const char **path, uint32_t *checksum)
{
	if (!p->world_path)
		return lm_error_set(LM_ENOTFOUND, "the PCA records no world map");
	if (path)
		*path = p->world_path;
	if (checksum)
		*checksum = p->world_crc;
	return 0;
}

int lm_pca_set_world(lm_pca *p, const char *world_path)
{
	lm_world *w = NULL;
	char *copy;
	int rc;

	if (!world_path || !*world_path)
		return lm_error_set(LM_EINVAL, "no world path given");
	if ((rc = lm_world_load(&w, world_path, NULL)) < 0)
		return rc;
	copy = strdup(world_path);
	if (!copy) {
		lm_world_free(w);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	free(p->world_path);
	p->world_path = copy;
	p->world_crc = lm_pca_world_checksum(w);
	lm_world_free(w);
	return 0;
}

uint32_t lm_pca_world_checksum(const lm_world *w)
{
	unsigned char head[40], row[4096];
	size_t wd = lm_world_width(w), ht = lm_world_height(w), ix, iy, fill;
	lm_pose o = lm_world_origin(w);
	uLong crc = crc32(0L, Z_NULL, 0);

	lm__put_u32(head, (uint32_t)wd);
	lm__put_u32(head + 4, (uint32_t)ht);
	lm__put_f64(head + 8, lm_world_resolution(w));
	lm__put_f64(head + 16, o.x);
	lm__put_f64(head + 24, o.y);
	lm__put_f64(head + 32, o.theta);
	crc = crc32(crc, head, sizeof(head));
	for (iy = 0; iy < ht; iy++) {
		for (ix = 0, fill = 0; ix < wd; ix++) {
			row[fill++] = (unsigned char)lm_world_cell(w, (long)ix, (long)iy);
			if (fill == sizeof(row)) {
				crc = crc32(crc, row, (uInt)fill);
				fill = 0;
			}
		}
		crc = crc32(crc, row, (uInt)fill);
	}
	return (uint32_t)crc;
}

/* --------------------------------------------------------- the method */

size_t lm_pca_eigens_for_variance(const float *ev, size_t n, double variance)
{
	double total = 0.0, sum = 0.0;
	size_t i;

	if (!ev || n == 0 || !(variance > 0.0 && variance <= 1.0))
		return 0;
	for (i = 0; i < n; i++)
		total += ev[i] > 0.0f ? ev[i] : 0.0;
	if (!(total > 0.0))
		return 0;
	for (i = 0; i < n; i++) {
		sum += ev[i] > 0.0f ? ev[i] : 0.0;
		/* A share typed as 0.8 must accept 8 of 10 despite rounding. */
		if (sum >= variance * total * (1.0 - 1e-9))
			return i + 1;
	}
	return n;
}

int lm_pca_blas_threads(int threads)
{
	return lm__blas_threads(threads);
}

LM_VECTORIZED void lm__pca_clamp_inplace(float *r, size_t n, double max_range)
{
	float mx = (float)max_range;
	size_t i;

	for (i = 0; i < n; i++)
		r[i] = r[i] > 0.0f && r[i] < mx ? r[i] : mx;
}

void lm_pca_clamp(const lm_pca *p, float *out, const float *ranges)
{
	memcpy(out, ranges, p->n * sizeof(*out));
	lm__pca_clamp_inplace(out, p->n, p->geom.max_range);
}

int lm_pca_check_geometry(const lm_pca *p, size_t rays, double start, double step)
{
	if (rays != p->n)
		return lm_error_set(LM_EMISMATCH,
				    "scans of %zu rays, the PCA was built from scans of %zu",
				    rays, p->n);
	/* Within a thousandth of a step: files round the angles. */
	if (!(fabs(step - p->geom.step) <= 1e-3 * p->geom.step) ||
	    !(fabs(start - p->geom.start_angle) <= 1e-3 * p->geom.step))
		return lm_error_set(LM_EMISMATCH,
				    "scans from %.3f deg every %.3f deg, the PCA's from %.3f every %.3f",
				    LM_RAD2DEG(start), LM_RAD2DEG(step),
				    LM_RAD2DEG(p->geom.start_angle),
				    LM_RAD2DEG(p->geom.step));
	return 0;
}

int lm_pca_scan_ranges(float *out, const lm_pca *p, const lm_scan *s)
{
	size_t i, have;
	int rc;

	if (!lm_scan_is_polar(s))
		return lm_error_set(LM_EMISMATCH,
				    "the scan has no polar geometry; the PCA needs %zu rays",
				    p->n);
	have = lm_scan_size(s);
	/* CARMEN logs keep 180 of the LMS's 181 readings: the last ray
	 * missing, the others where the PCA's are. */
	if (have + 1 == p->n)
		have = p->n;
	if ((rc = lm_pca_check_geometry(p, have, lm_scan_start_angle(s),
					lm_scan_step(s))) < 0)
		return rc;
	for (i = 0; i < p->n; i++)
		out[i] = i < lm_scan_size(s) && lm_scan_status(s, i) == LM_RAY_VALID
				 ? (float)lm_scan_range(s, i)
				 : (float)p->geom.max_range;
	lm__pca_clamp_inplace(out, p->n, p->geom.max_range);
	return 0;
}

void lm__pca_project_rows(const lm_pca *p, float *out, const float *rows,
			  size_t ld, size_t count)
{
	size_t i, j;

	/* out (count × k) = rows (count × n) · feature^T (n × k) − fmu */
	lm__blas.sgemm(CblasRowMajor, CblasNoTrans, CblasTrans, (int)count, (int)p->k,
		       (int)p->n, 1.0f, rows, (int)ld, p->feature, (int)p->n, 0.0f,
		       out, (int)p->k);
	for (i = 0; i < count; i++)
		for (j = 0; j < p->k; j++)
			out[i * p->k + j] -= p->fmu[j];
}

void lm_pca_project(const lm_pca *p, float *out, const float *ranges)
{
	float y[LM_SCAN_MAX_RAYS];
	size_t j;

	lm_pca_clamp(p, y, ranges);
	for (j = 0; j < p->n; j++)
		y[j] -= p->mean[j];
	lm__blas.sgemv(CblasRowMajor, CblasNoTrans, (int)p->k, (int)p->n, 1.0f,
		       p->feature, (int)p->n, y, 1, 0.0f, out, 1);
}
