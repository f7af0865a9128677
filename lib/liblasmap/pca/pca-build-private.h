/* What the PCA build's passes share (pca-build.c: the decoded rows of
 * text sets and of rows in memory; pca-lanes.c: a binary set's records,
 * read raw by several threads). */
#ifndef LM_PCA_BUILD_PRIVATE_H
#define LM_PCA_BUILD_PRIVATE_H

#include <stddef.h>

#include "lasmap/pca.h"
#include "lasmap/scanset.h"
#include "pca-records.h"

/* Where the scans come from: a reader, or rows in memory. */
typedef struct lm__pca_source {
	lm_scanset_reader *reader;
	const float *rows;
	const lm_pose *poses;
	size_t count, next, n;
} lm__pca_source;

typedef struct lm__pca_build {
	const lm_pca_options *o;
	lm__pca_source *src;
	size_t n, m, block;
	size_t lanes;     /* threads reading raw records, 0: decoded rows */
	double max_range;
	float *cache;     /* m × n clamped ranges, or NULL */
	lm__pca_records rg; /* the raw records' layout */
	float *buf;       /* block × n: rows read when there is no cache, */
	float *buf2;      /* and the next block, read meanwhile */
	float *work[2];   /* block × (n + 1): centred rows, then a 1 (one
			   * per feeder slot) */
	float *prod;      /* (n + 1)²: one block's ssyrk */
	double *acc;      /* (n + 1)²: sum of the products (upper triangle);
			   * its last column holds the sums of the centred
			   * rows, thanks to the 1s */
	double *sum;      /* n: mean of the centred rows, at the end */
	float *shift;     /* n: the first block's mean */
	lm_pose *poses;   /* m */
	lm_pca_timing t;
} lm__pca_build;

double lm__pca_now_s(void);
void lm__pca_build_progress(const lm__pca_build *b, double f, const char *phase);

/* A binary set's two passes, its records read raw (b->lanes threads):
 * pass 1 takes the poses, the shift (the first block's mean) and the
 * sums of the centred rows' products into b->acc; pass 2 projects every
 * scan into p->final_data. */
int lm__pca_lanes_covariance(lm__pca_build *b);
int lm__pca_lanes_projection(lm__pca_build *b, lm_pca *p);

#endif
