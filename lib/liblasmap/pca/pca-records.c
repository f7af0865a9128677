/* The fused pass over a binary set's records (pca-records.h). */
#include "config.h"

#include <math.h>
#include <string.h>

#include "lasmap/scan.h"
#include "lm-hot.h"
#include "lm-le.h"
#include "pca-records.h"

int lm__pca_records_poses(lm_pose *poses, const unsigned char *recs, size_t got,
			  const lm__pca_records *g, size_t *bad)
{
	size_t i, bytes = 4 * g->stride;

	for (i = 0; i < got; i++) {
		const unsigned char *p = recs + i * bytes;
		lm_pose q = { lm__get_f64(p), lm__get_f64(p + 8), lm__get_f64(p + 16) };

		if (!isfinite(q.x) || !isfinite(q.y) || !isfinite(q.theta)) {
			*bad = i;
			return -1;
		}
		poses[i] = q;
	}
	return 0;
}

/* The reader's test (lm__scanset_check_scan()): NaN, negative, or beyond
 * the set's maximum range but not +inf (no echo). Branch-free, so that it
 * vectorizes beside the arithmetic. */
#define REFUSED(v, set_max) (((v) != (v)) | ((v) < 0.0f) | (((v) > (set_max)) & ((v) != INFINITY)))
#define CLAMPED(v, cap) ((v) > 0.0f && (v) < (cap) ? (v) : (cap))

LM_VECTORIZED static int centre_row(float *restrict r, size_t n, const float *restrict shift,
				    float set_max, float cap)
{
	int refused = 0;
	size_t j;

	for (j = 0; j < n; j++) {
		float v = r[j];

		refused |= REFUSED(v, set_max);
		r[j] = CLAMPED(v, cap) - shift[j];
	}
	return refused;
}

/* Subtracting it clamps alone. */
static const float no_shift[LM_SCAN_MAX_RAYS];

int lm__pca_records_mean(float *mean, unsigned char *recs, size_t got,
			 const lm__pca_records *g, size_t *bad)
{
	double s[LM_SCAN_MAX_RAYS];
	float *rows = lm__pca_records_rows(recs);
	size_t i, j;

	if (g->n > LM_SCAN_MAX_RAYS || got == 0) {
		*bad = 0;
		return -1;
	}
	/* Clamped in place first: centring clamps again, to the same. */
	if (lm__pca_records_clamp(recs, got, g, bad) < 0)
		return -1;
	memset(s, 0, g->n * sizeof(*s));
	for (i = 0; i < got; i++)
		for (j = 0; j < g->n; j++)
			s[j] += rows[i * g->stride + j];
	for (j = 0; j < g->n; j++)
		mean[j] = (float)(s[j] / (double)got);
	return 0;
}

int lm__pca_records_centre(unsigned char *recs, size_t got, const float *shift,
			   const lm__pca_records *g, size_t *bad)
{
	float *rows = lm__pca_records_rows(recs);
	size_t i;

	for (i = 0; i < got; i++) {
		float *r = rows + i * g->stride;

		if (centre_row(r, g->n, shift, g->set_max, g->cap)) {
			*bad = i;
			return -1;
		}
	}
	return 0;
}

void lm__pca_records_ones(unsigned char *recs, size_t from, size_t to,
			  const lm__pca_records *g)
{
	float *rows = lm__pca_records_rows(recs);
	size_t i;

	for (i = from; i < to; i++)
		rows[i * g->stride + g->n] = 1.0f;
}

int lm__pca_records_clamp(unsigned char *recs, size_t got, const lm__pca_records *g,
			  size_t *bad)
{
	float *rows = lm__pca_records_rows(recs);
	size_t i;

	for (i = 0; i < got; i++)
		if (centre_row(rows + i * g->stride, g->n, no_shift, g->set_max, g->cap)) {
			*bad = i;
			return -1;
		}
	return 0;
}
