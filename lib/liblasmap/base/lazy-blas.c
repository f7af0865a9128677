/* CBLAS and LAPACKE on first use: see lazy-blas.h. */
#include "config.h"

#include "lasmap/errors.h"
#include "lazy-blas.h"
#include "lazy-lib.h"

lm__blas_api lm__blas;
lm__lapacke_api lm__lapacke;

static const lm__lazy_sym blas_syms[] = {
	LM__LAZY_SYM(lm__blas_api, sgemm, cblas_sgemm),
	LM__LAZY_SYM(lm__blas_api, sgemv, cblas_sgemv),
	LM__LAZY_SYM(lm__blas_api, ssyrk, cblas_ssyrk),
	LM__LAZY_OPT(lm__blas_api, set_num_threads, openblas_set_num_threads),
	LM__LAZY_OPT(lm__blas_api, get_num_threads, openblas_get_num_threads),
	/* OpenBLAS's own, exported for its fork handlers: it stops the
	 * thread pool, which is started again when a call needs it. */
	LM__LAZY_OPT(lm__blas_api, thread_shutdown, blas_thread_shutdown_),
};

static const lm__lazy_sym lapacke_syms[] = {
	LM__LAZY_SYM(lm__lapacke_api, ssyevd, LAPACKE_ssyevd),
};

/* The thread count asked for (0: none), under blas_lib's lock. */
static int wanted;

static void apply_threads(void)
{
	if (wanted <= 0 || !lm__blas.set_num_threads)
		return;
	lm__blas.set_num_threads(wanted);
	/* The pool started with the library spins a while waiting for work
	 * it will not get, beside the caller's own threads. */
	if (wanted == 1 && lm__blas.thread_shutdown)
		lm__blas.thread_shutdown();
}

static lm__lazy_lib blas_lib = LM__LAZY_LIB_INIT("BLAS", LM_BLAS_SONAME, blas_syms,
						 &lm__blas, apply_threads);
static lm__lazy_lib lapacke_lib = LM__LAZY_LIB_INIT("LAPACKE", LM_LAPACKE_SONAME,
						    lapacke_syms, &lm__lapacke,
						    lm__blas_settle);

int lm__blas_load(void)
{
	return lm__lazy_load(&blas_lib);
}

int lm__lapacke_load(void)
{
	return lm__lazy_load(&lapacke_lib);
}

void lm__blas_settle(void)
{
	int want;

	pthread_mutex_lock(&blas_lib.lock);
	want = wanted;
	pthread_mutex_unlock(&blas_lib.lock);
	/* Loading is cheap once the library is mapped; a failure leaves
	 * the library as it was, which is all a setting could do. */
	if (want > 0 && lm__lazy_present(LM_BLAS_SONAME))
		(void)lm__blas_load();
}

int lm__blas_threads(int threads)
{
	int rc;

	if (threads > 0) {
		pthread_mutex_lock(&blas_lib.lock);
		wanted = threads;
		rc = atomic_load(&blas_lib.state);
		if (rc == 1)
			apply_threads();
		pthread_mutex_unlock(&blas_lib.lock);
		if (rc == 0) {
			/* Not loaded: applied when it is (already in the
			 * process, by the program or another library: now). */
			lm__blas_settle();
			if (atomic_load(&blas_lib.state) != 1)
				return threads;
		}
	}
	if ((rc = lm__blas_load()) < 0)
		return rc;
	if (!lm__blas.set_num_threads || !lm__blas.get_num_threads)
		return lm_error_set(LM_EUNSUPPORTED, "the BLAS library has no thread control");
	return lm__blas.get_num_threads();
}
