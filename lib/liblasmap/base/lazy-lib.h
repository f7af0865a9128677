/* Libraries liblasmap opens on first use (dlopen), not at start-up: a
 * program that never solves a pose graph or builds a PCA does not pay
 * for loading CHOLMOD's or OpenBLAS's chains (some 9 ms a run). */
#ifndef LM_LAZY_LIB_H
#define LM_LAZY_LIB_H

#include <pthread.h>
#include <stdatomic.h>
#include <stddef.h>

/* One entry point: the offset of its function pointer in the table. */
typedef struct lm__lazy_sym {
	const char *name;
	size_t offset;
	int optional; /* missing: left NULL instead of failing the load */
} lm__lazy_sym;

#define LM__LAZY_SYM(type, field, sym) { #sym, offsetof(type, field), 0 }
#define LM__LAZY_OPT(type, field, sym) { #sym, offsetof(type, field), 1 }

typedef struct lm__lazy_lib {
	const char *what;   /* the library's name in the error, "CHOLMOD" */
	const char *soname; /* configure's, e.g. libcholmod.so.3 */
	const lm__lazy_sym *syms;
	size_t nsyms;
	void *table;           /* filled on success, never changed after */
	void (*loaded)(void);  /* run once after a successful load */
	pthread_mutex_t lock;
	atomic_int state;      /* 0 not tried, 1 loaded, < 0 the failure */
	char detail[256];      /* the failure's message, for every caller */
} lm__lazy_lib;

#define LM__LAZY_LIB_INIT(what, soname, syms, table, loaded)               \
	{ what, soname, syms, sizeof(syms) / sizeof((syms)[0]), table,        \
	  loaded, PTHREAD_MUTEX_INITIALIZER, 0, "" }

/* Load lib once (every thread may call it; the first does the work):
 * 0 when its table is filled, else the load's LM_EEXTERNAL again, with
 * the library's name and dlerror()'s reason in the detail. */
int lm__lazy_load(lm__lazy_lib *lib);

/* One attempt at opening soname and finding syms into table (what names
 * it in the error); the library stays open, and the table is to be used
 * only on success. For the loader and its tests. */
int lm__lazy_open(void *table, const char *what, const char *soname,
		  const lm__lazy_sym *syms, size_t nsyms);

/* Whether soname is already in the process (loaded by another library),
 * without loading it. */
int lm__lazy_present(const char *soname);

#endif
