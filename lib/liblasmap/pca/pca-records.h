/* The PCA build's own pass over a binary set's records, as
 * lm__scanset_bin_raw() read them: the reader's checks, the no-echo rule
 * and the centring in one go and in place, so that BLAS reads the ranges
 * where they were read to instead of from three copies. */
#ifndef LM_PCA_RECORDS_H
#define LM_PCA_RECORDS_H

#include <stddef.h>

#include "lasmap/pose.h"

/* Whether this host can use the records as they are: little-endian IEEE
 * floats, as the file holds them. */
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__ && \
	defined(__STDC_IEC_559__)
#define LM__PCA_RECORDS_IN_PLACE 1
#else
#define LM__PCA_RECORDS_IN_PLACE 0
#endif

/* Bytes of pose before a record's ranges. */
#define LM__PCA_RECORD_POSE 24

typedef struct lm__pca_records {
	size_t n;       /* rays */
	size_t stride;  /* floats from one record's ranges to the next's */
	float set_max;  /* the set's maximum range: beyond it (but +inf) is corrupt */
	float cap;      /* the PCA's maximum range: no echo and beyond count as it */
} lm__pca_records;

/* The ranges of the first record of recs, a matrix of rows `stride` floats
 * apart. recs must be aligned for a double. */
static inline float *lm__pca_records_rows(unsigned char *recs)
{
	return (float *)(void *)(recs + LM__PCA_RECORD_POSE);
}

/* The poses of got records into poses[]; 0, or -1 and *bad the first
 * record whose pose is not finite. */
int lm__pca_records_poses(lm_pose *poses, const unsigned char *recs, size_t got,
			  const lm__pca_records *g, size_t *bad);

/* The mean of the got records' ranges, clamped, into mean[n]; 0, or -1
 * and *bad the first record with a range the reader refuses. */
int lm__pca_records_mean(float *mean, unsigned char *recs, size_t got,
			 const lm__pca_records *g, size_t *bad);

/* Each record's ranges checked, clamped and less shift[]. 0, or -1 and
 * *bad the first bad record. */
int lm__pca_records_centre(unsigned char *recs, size_t got, const float *shift,
			   const lm__pca_records *g, size_t *bad);

/* A 1 after the ranges of records from..to-1, so that one ssyrk also sums
 * the rows. It lies over the first bytes of the next record's pose: take
 * that pose first. recs needs a float of room after its last record. */
void lm__pca_records_ones(unsigned char *recs, size_t from, size_t to,
			  const lm__pca_records *g);

/* Each record's ranges checked and clamped in place; 0, or -1 and *bad
 * the first bad record. */
int lm__pca_records_clamp(unsigned char *recs, size_t got, const lm__pca_records *g,
			  size_t *bad);

#endif
