/* CBLAS and LAPACKE, used by the PCA module only, opened on first use
 * (lazy-lib.h): the mapper never needs them. */
#ifndef LM_LAZY_BLAS_H
#define LM_LAZY_BLAS_H

#include <cblas.h>
#include <lapacke.h>

typedef struct lm__blas_api {
	__typeof__(cblas_sgemm) *sgemm;
	__typeof__(cblas_sgemv) *sgemv;
	__typeof__(cblas_ssyrk) *ssyrk;
	/* OpenBLAS's thread control: NULL in other BLAS libraries. */
	void (*set_num_threads)(int);
	int (*get_num_threads)(void);
	int (*thread_shutdown)(void);
} lm__blas_api;

typedef struct lm__lapacke_api {
	__typeof__(LAPACKE_ssyevd) *ssyevd;
} lm__lapacke_api;

/* Filled by the loads below; read only after they returned 0. */
extern lm__blas_api lm__blas;
extern lm__lapacke_api lm__lapacke;

/* 0 once the library is loaded, else LM_EEXTERNAL naming it; any
 * thread, any number of times. */
int lm__blas_load(void);
int lm__lapacke_load(void);

/* The BLAS thread count (lm_pca_blas_threads()): set now when BLAS is
 * loaded, else kept for its load. Returns the count, or a negative
 * LM_E* code. */
int lm__blas_threads(int threads);

/* Another library (CHOLMOD) may have brought BLAS into the process: if
 * so, give it the thread count asked for. */
void lm__blas_settle(void);

#endif
