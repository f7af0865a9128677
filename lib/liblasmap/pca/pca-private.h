/* Internals of the PCA localization: the object, shared by the build,
 * the file format, the search and the verified localization. Not
 * installed. */
#ifndef LM_PCA_PRIVATE_H
#define LM_PCA_PRIVATE_H

#include <stdint.h>

#include "lasmap/pca.h"

struct lm_pca {
	lm_scanset_info geom; /* rays = n, count = m */
	size_t n;             /* pca_mat_dim */
	size_t k;             /* num_eigens */
	size_t m;             /* num_muestras */
	float *mean;          /* n */
	float *feature;       /* k × n, row 0 the principal eigenvector */
	float *final_data;    /* k × m stored column by column: scan j's k
			       * coordinates at j·k */
	float *eigenvalues;   /* n, decreasing */
	lm_pose *poses;       /* m */
	float *norms;         /* m: squared length of each final_data column */
	float *fmu;           /* k: feature × mean, see lm__pca_prepare() */
	double *covariance;   /* n × n after a build; NULL after a load */
	char *world_path;     /* NULL when no world is recorded */
	uint32_t world_crc;
	lm_pca_timing timing;
};

/* An empty PCA of the given sizes with every array allocated (the
 * covariance only if with_cov). */
int lm__pca_alloc(lm_pca **out, const lm_scanset_info *geom, size_t k,
		  size_t m, int with_cov);

/* Fill pca->fmu once the mean and the feature vector are known. */
void lm__pca_prepare(lm_pca *pca);

/* Fill pca->norms from the final data. */
void lm__pca_norms(lm_pca *pca);

/* Project `count` rows of clamped ranges (count × n, each `ld` floats
 * after the one before, ld >= n) into out (count × k: scan after scan)
 * with sgemm: feature × row − feature × mean, which spares centring a
 * copy of the rows (the rounding stays far below the distances between
 * scans). Needs lm__pca_prepare(). */
void lm__pca_project_rows(const lm_pca *pca, float *out, const float *rows,
			  size_t ld, size_t count);

/* A key and the position it belongs to; lm__pca_hit_up() orders them by
 * increasing key, then position, for qsort. */
typedef struct lm__pca_hit {
	double key;
	size_t pos;
} lm__pca_hit;

int lm__pca_hit_up(const void *a, const void *b);

/* The leading coordinates of every column of the final data, copied
 * contiguously (m × l), and their squared lengths: the nearest search
 * reads these first, a fraction of the whole, and the whole only where
 * the partial distance, a lower bound, leaves a column in the running. */
typedef struct lm__pca_lead {
	size_t l;
	float *f;
	float *norm;
} lm__pca_lead;

/* l leading coordinates (at most k). 0 or LM_ENOMEM. */
int lm__pca_lead_build(lm__pca_lead *x, const lm_pca *pca, size_t l);
void lm__pca_lead_free(lm__pca_lead *x);

/* The k columns of the final data nearest to the projection q, nearest
 * first: their indices and exact squared distances, searched on up to
 * `threads` threads, through `lead` if not NULL. `dots` holds m floats
 * (NULL: allocated here). Returns how many (min(k, m)) or LM_ENOMEM. */
int lm__pca_nearest(const lm_pca *pca, const lm__pca_lead *lead, const float *q,
		    size_t k, size_t *idx, double *d2, float *dots, unsigned threads);

/* Exact squared distance from q to column j of the final data. */
double lm__pca_distance2(const lm_pca *pca, const float *q, size_t j);

/* The no-echo rule on n values in place. */
void lm__pca_clamp_inplace(float *r, size_t n, double max_range);

#endif
