/* CHOLMOD on first use: see lazy-cholmod.h. */
#include "config.h"

#include "lazy-blas.h"
#include "lazy-cholmod.h"
#include "lazy-lib.h"

lm__cholmod_api lm__cholmod;

#define SYM(f) LM__LAZY_SYM(lm__cholmod_api, f, cholmod_##f)
static const lm__lazy_sym cholmod_syms[] = {
	SYM(start), SYM(finish), SYM(allocate_sparse), SYM(free_sparse),
	SYM(zeros), SYM(free_dense), SYM(analyze), SYM(analyze_p), SYM(amd),
	SYM(factorize),
	SYM(solve), SYM(free_factor),
};
#undef SYM

/* CHOLMOD's LAPACK and BLAS may be OpenBLAS, whose thread pool starts
 * with it: it gets the thread count asked for before. */
static void cholmod_loaded(void)
{
	lm__blas_settle();
}

static lm__lazy_lib cholmod_lib = LM__LAZY_LIB_INIT("CHOLMOD", LM_CHOLMOD_SONAME,
						    cholmod_syms, &lm__cholmod,
						    cholmod_loaded);

int lm__cholmod_load(void)
{
#if LM_CHOLMOD_LOADS_BLAS
	/* Opened first, BLAS binds its own symbols in its own scope; as the
	 * last of CHOLMOD's dozen libraries, each of its thousands of lookups
	 * would miss in the other eleven first (19 M instructions, not 12 M).
	 * A failure is CHOLMOD's load's to report. */
	(void)lm__blas_load();
#endif
	return lm__lazy_load(&cholmod_lib);
}
