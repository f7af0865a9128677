/* Opening a library on first use: see lazy-lib.h. */
#include "config.h"

#include <dlfcn.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lazy-lib.h"

int lm__lazy_open(void *table, const char *what, const char *soname,
		  const lm__lazy_sym *syms, size_t nsyms)
{
	const char *why;
	void *dl;
	size_t i;

	dlerror();
	/* Lazy: the library's own calls are bound on first use, as at a
	 * program's start; binding OpenBLAS's every symbol now cost some
	 * 5 M instructions more. The entry points are found now. */
	dl = dlopen(soname, RTLD_LAZY | RTLD_LOCAL);
	if (!dl) {
		why = dlerror();
		return lm_error_set(LM_EEXTERNAL, "cannot load %s (%s): %s", what,
				    soname, why ? why : "unknown reason");
	}
	for (i = 0; i < nsyms; i++) {
		/* POSIX: a function's address fits in, and comes back from,
		 * the void * dlsym returns. */
		void *f = dlsym(dl, syms[i].name);

		/* Not closed: that would unload the library's chain, not all
		 * of which cleans up after itself (libgomp leaks). */
		if (!f && !syms[i].optional)
			return lm_error_set(LM_EEXTERNAL, "cannot load %s (%s): it has no %s",
					    what, soname, syms[i].name);
		memcpy((char *)table + syms[i].offset, &f, sizeof(f));
	}
	/* The handle stays open: the table points into the library. */
	return 0;
}

int lm__lazy_present(const char *soname)
{
	void *dl = dlopen(soname, RTLD_LAZY | RTLD_LOCAL | RTLD_NOLOAD);

	if (!dl)
		return 0;
	dlclose(dl); /* drops the reference NOLOAD took, not the library */
	return 1;
}

int lm__lazy_load(lm__lazy_lib *lib)
{
	int state = atomic_load_explicit(&lib->state, memory_order_acquire);

	if (state == 0) {
		pthread_mutex_lock(&lib->lock);
		state = atomic_load_explicit(&lib->state, memory_order_relaxed);
		if (state == 0) {
			state = lm__lazy_open(lib->table, lib->what, lib->soname,
					      lib->syms, lib->nsyms);
			if (state < 0) {
				/* Kept: a library that is not there now will
				 * not be there on the next call either. */
				strncpy(lib->detail, lm_error_detail(), sizeof(lib->detail) - 1);
			} else {
				state = 1;
				if (lib->loaded)
					lib->loaded();
			}
			atomic_store_explicit(&lib->state, state, memory_order_release);
		}
		pthread_mutex_unlock(&lib->lock);
	}
	if (state < 0)
		return lm_error_set(state, "%s", lib->detail);
	return 0;
}
