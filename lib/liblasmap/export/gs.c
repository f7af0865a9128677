/* EPS → PGM P5 with the Ghostscript C API (the original's eps2pnm).
 * libgs is opened with dlopen so that a machine without it gets a clear
 * error instead of a program that does not start; its messages are
 * captured, because the library never prints. */
#include "config.h"

#include <dlfcn.h>
#include <errno.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <ghostscript/gserrors.h>
#include <ghostscript/iapi.h>

#include "export-private.h"
#include "lasmap/errors.h"
#include "lm-io.h"

#define DEFAULT_LIBGS "libgs.so.10"
#define FALLBACK_LIBGS "libgs.so"
#define LIBGS_PACKAGE "libgs10"

typedef struct gsapi {
	PFN_gsapi_new_instance new_instance;
	PFN_gsapi_delete_instance delete_instance;
	PFN_gsapi_set_stdio set_stdio;
	PFN_gsapi_set_arg_encoding set_arg_encoding;
	PFN_gsapi_init_with_args init_with_args;
	PFN_gsapi_exit exit;
} gsapi;

/* Ghostscript allows one instance per process unless built thread-safe;
 * serialise every use. */
static pthread_mutex_t gs_lock = PTHREAD_MUTEX_INITIALIZER;

/* Open the library and find the six entry points. The handle stays open:
 * unloading libgs after use buys nothing and its globals are not meant
 * to be torn down. */
static int gs_open(gsapi *g, const char *library)
{
	const char *env = getenv("LASMAP_LIBGS");
	const char *name = library ? library : env && *env ? env : NULL;
	void *dl;

	dl = dlopen(name ? name : DEFAULT_LIBGS, RTLD_NOW | RTLD_LOCAL);
	if (!dl && !name)
		dl = dlopen(FALLBACK_LIBGS, RTLD_NOW | RTLD_LOCAL);
	if (!dl)
		return lm_error_set(LM_EEXTERNAL,
				    "Ghostscript library %s not found: install "
				    LIBGS_PACKAGE, name ? name : DEFAULT_LIBGS);
#define SYM(field, sym)                                                      \
	do {                                                                 \
		*(void **)&g->field = dlsym(dl, #sym);                        \
		if (!g->field) {                                             \
			dlclose(dl);                                         \
			return lm_error_set(LM_EEXTERNAL,                     \
					    "%s is not a Ghostscript library "  \
					    "(no " #sym ")", name ? name : DEFAULT_LIBGS); \
		}                                                            \
	} while (0)
	SYM(new_instance, gsapi_new_instance);
	SYM(delete_instance, gsapi_delete_instance);
	SYM(set_stdio, gsapi_set_stdio);
	SYM(set_arg_encoding, gsapi_set_arg_encoding);
	SYM(init_with_args, gsapi_init_with_args);
	SYM(exit, gsapi_exit);
#undef SYM
	return 0;
}

int lm__gs_check(const char *library)
{
	gsapi g;

	return gs_open(&g, library);
}

/* What Ghostscript says, kept for the error detail. */
typedef struct gs_output {
	char text[2048];
	size_t len;
} gs_output;

static int GSDLLCALL gs_in(void *h, char *buf, int len)
{
	(void)h;
	(void)buf;
	(void)len;
	return 0; /* no standard input: end of file */
}

static int GSDLLCALL gs_out(void *h, const char *str, int len)
{
	gs_output *o = h;
	size_t n = len > 0 ? (size_t)len : 0;

	if (n > sizeof(o->text) - 1 - o->len)
		n = sizeof(o->text) - 1 - o->len;
	memcpy(o->text + o->len, str, n);
	o->len += n;
	o->text[o->len] = '\0';
	return len;
}

/* The interpreter's own words: its "Error: ..." line, else its first
 * line. */
static const char *gs_message(gs_output *o)
{
	char *p = strstr(o->text, "Error: "), *e;

	if (!p) {
		p = o->text;
		while (*p == '\n' || *p == ' ')
			p++;
	}
	e = strchr(p, '\n');
	if (e)
		*e = '\0';
	return *p ? p : "no message";
}

/* A '%' in OutputFile is a page-number format: double it. */
static char *output_arg(const char *path)
{
	static const char sw[] = "-sOutputFile=";
	size_t i, n = strlen(path), k = sizeof(sw) - 1;
	char *a = malloc(k + 2 * n + 1);

	if (!a)
		return NULL;
	memcpy(a, sw, k);
	for (i = 0; i < n; i++) {
		if (path[i] == '%')
			a[k++] = '%';
		a[k++] = path[i];
	}
	a[k] = '\0';
	return a;
}

/* A file argument must not look like a switch. */
static char *file_arg(const char *path)
{
	size_t n = strlen(path);
	char *a = malloc(n + 3);

	if (!a)
		return NULL;
	if (path[0] == '-')
		memcpy(a, "./", 2);
	memcpy(a + (path[0] == '-' ? 2 : 0), path, n + 1);
	return a;
}

static int run_gs(const gsapi *g, const char *out_path, const char *eps_path,
		  int w, int h, const char *name)
{
	char geometry[64], *out_sw = output_arg(out_path), *in = file_arg(eps_path);
	char *argv[16];
	gs_output msg = { { 0 }, 0 };
	void *inst = NULL;
	int argc = 0, code, code_exit, rc = 0;

	if (!out_sw || !in) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto out;
	}
	snprintf(geometry, sizeof(geometry), "-g%dx%d", w, h);
	argv[argc++] = (char *)"lasmap";
	argv[argc++] = (char *)"-dSAFER";
	argv[argc++] = (char *)"-dBATCH";
	argv[argc++] = (char *)"-dNOPAUSE";
	argv[argc++] = (char *)"-dQUIET";
	argv[argc++] = (char *)"-sDEVICE=pgmraw";
	argv[argc++] = (char *)"-r72";
	argv[argc++] = geometry;
	argv[argc++] = (char *)"-dFIXEDMEDIA";
	argv[argc++] = (char *)"-dGraphicsAlphaBits=1";
	argv[argc++] = (char *)"-dTextAlphaBits=1";
	argv[argc++] = out_sw;
	argv[argc++] = in;

	pthread_mutex_lock(&gs_lock);
	code = g->new_instance(&inst, &msg);
	if (code < 0) {
		pthread_mutex_unlock(&gs_lock);
		rc = lm_error_set(LM_EEXTERNAL, "Ghostscript: cannot create an "
				  "instance (code %d)", code);
		goto out;
	}
	g->set_stdio(inst, gs_in, gs_out, gs_out);
	code = g->set_arg_encoding(inst, GS_ARG_ENCODING_UTF8);
	if (code == 0)
		code = g->init_with_args(inst, argc, argv);
	code_exit = g->exit(inst);
	g->delete_instance(inst);
	pthread_mutex_unlock(&gs_lock);
	if (code == gs_error_Quit)
		code = 0;
	if (code == 0)
		code = code_exit;
	if (code < 0)
		rc = lm_error_set(LM_EEXTERNAL, "%s: Ghostscript failed (code %d): %s",
				  name, code, gs_message(&msg));
out:
	free(out_sw);
	free(in);
	return rc;
}

/* Skip blanks and "#" comments in a PNM header. */
static int pnm_skip(FILE *f)
{
	int c;

	for (;;) {
		c = fgetc(f);
		if (c == '#') {
			while (c != '\n' && c != EOF)
				c = fgetc(f);
			continue;
		}
		if (c != ' ' && c != '\t' && c != '\r' && c != '\n')
			return c;
	}
}

static long pnm_number(FILE *f)
{
	int c = pnm_skip(f);
	long v = 0;

	if (c < '0' || c > '9')
		return -1;
	while (c >= '0' && c <= '9' && v < 1000000000L) {
		v = v * 10 + (c - '0');
		c = fgetc(f);
	}
	return v;
}

/* Ghostscript succeeding is not enough: the page must be there, whole. */
static int check_pgm(const char *path, const char *name, int w, int h)
{
	FILE *f = fopen(path, "rb");
	long pw, ph, maxval, start, end;
	int ok;

	if (!f)
		return lm_error_set(LM_EIO, "%s: %s", name, strerror(errno));
	ok = fgetc(f) == 'P' && fgetc(f) == '5';
	pw = ok ? pnm_number(f) : -1;
	ph = ok ? pnm_number(f) : -1;
	maxval = ok ? pnm_number(f) : -1;
	start = ftell(f);
	ok = ok && fseek(f, 0, SEEK_END) == 0;
	end = ftell(f);
	fclose(f);
	if (!ok || pw != w || ph != h || maxval != 255 ||
	    end - start != (long)w * h)
		return lm_error_set(LM_EEXTERNAL,
				    "%s: Ghostscript did not produce a %d x %d grey "
				    "page (is there a showpage?)", name, w, h);
	return 0;
}

int lm__gs_render(const char *out_path, const char *eps_path, int w, int h,
		  const char *library, const char *name)
{
	gsapi g;
	int rc;

	if (!out_path || !eps_path || w <= 0 || h <= 0)
		return lm_error_set(LM_EINVAL, "rasterizing needs files and a size");
	if ((rc = gs_open(&g, library)) < 0)
		return rc;
	if ((rc = run_gs(&g, out_path, eps_path, w, h, name)) < 0)
		return rc;
	return check_pgm(out_path, name, w, h);
}

int lm_eps_to_pgm(const char *pgm_path, const char *eps_path, int width_px,
		  int height_px, const char *ghostscript_library)
{
	lm__wfile w;
	int rc;

	if (!pgm_path || !eps_path || width_px <= 0 || height_px <= 0)
		return lm_error_set(LM_EINVAL, "rasterizing needs files and a size");
	if ((rc = lm__gs_check(ghostscript_library)) < 0)
		return rc;
	if ((rc = lm__wfile_open_staged(&w, pgm_path)) < 0)
		return rc;
	/* Ghostscript writes the temporary file by name; committing then
	 * syncs and renames it. */
	if ((rc = lm__gs_render(w.tmp, eps_path, width_px, height_px,
				ghostscript_library, pgm_path)) < 0) {
		lm__wfile_abort(&w);
		return rc;
	}
	return lm__wfile_commit(&w);
}
