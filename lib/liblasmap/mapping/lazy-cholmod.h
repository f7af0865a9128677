/* CHOLMOD's entry points the pose graph uses, opened on first use
 * (lazy-lib.h): only a run that closes loops needs them. */
#ifndef LM_LAZY_CHOLMOD_H
#define LM_LAZY_CHOLMOD_H

#include <suitesparse/cholmod.h>

/* __typeof__ keeps each pointer's type the header's own. */
typedef struct lm__cholmod_api {
	__typeof__(cholmod_start) *start;
	__typeof__(cholmod_finish) *finish;
	__typeof__(cholmod_allocate_sparse) *allocate_sparse;
	__typeof__(cholmod_free_sparse) *free_sparse;
	__typeof__(cholmod_zeros) *zeros;
	__typeof__(cholmod_free_dense) *free_dense;
	__typeof__(cholmod_analyze) *analyze;
	__typeof__(cholmod_analyze_p) *analyze_p;
	__typeof__(cholmod_amd) *amd;
	__typeof__(cholmod_factorize) *factorize;
	__typeof__(cholmod_solve) *solve;
	__typeof__(cholmod_free_factor) *free_factor;
} lm__cholmod_api;

/* Filled by lm__cholmod_load(); read only after it returned 0. */
extern lm__cholmod_api lm__cholmod;

/* 0 once CHOLMOD is loaded, else LM_EEXTERNAL naming the library. Any
 * thread may call it, as often as it likes. */
int lm__cholmod_load(void);

#endif
