/*
 * Internal I/O helpers shared by liblasmap's readers and writers:
 * C-locale number parsing and printing, a line reader that also reads
 * gzip input, and files written to a temporary name and renamed into
 * place. Not installed.
 */
#ifndef LM_IO_H
#define LM_IO_H

#include <stdio.h>

#include "lasmap/common.h"

/* Parse one double in the C locale. Returns 0 and sets *out and *end, or
 * LM_EFORMAT if no number starts at s (leading blanks are skipped). */
int lm__strtod(const char *s, const char **end, double *out);

/* Parse all blank-separated doubles of a line into out[0..max-1]; the
 * count found is stored in *count. Returns LM_EFORMAT (with *bad pointing
 * at the offending token) if a token is not a number, LM_ERANGE if there
 * are more than max numbers. */
int lm__parse_doubles(const char *line, double *out, size_t max,
		      size_t *count, const char **bad);

/* fprintf/snprintf with '.' decimals whatever the process locale. */
int lm__fprintf(FILE *f, const char *fmt, ...) LM_PRINTF(2, 3);
int lm__snprintf(char *buf, size_t size, const char *fmt, ...) LM_PRINTF(3, 4);

/* Print sep, then v with the fewest digits (15 to 17) that read back as
 * exactly v ("nan" for NaN), so that a saved file loads bit for bit. */
int lm__fprint_double(FILE *f, const char *sep, double v);

/* Line reader over plain or gzip-compressed files. */
typedef struct lm__lines {
	void *gz;          /* gzFile */
	char *buf;
	size_t cap;
	size_t lineno;     /* number of the line last returned (1-based) */
	const char *path;
} lm__lines;

int lm__lines_open(lm__lines *r, const char *path);
/* Next line without its newline: 1 and *line set, 0 at end of file, or a
 * negative status. A NUL byte inside a line is LM_EFORMAT. */
int lm__lines_next(lm__lines *r, char **line);
void lm__lines_close(lm__lines *r);

/* True if the line is empty, blank or a '#' comment. */
int lm__line_is_blank(const char *line);

/* A file written under a temporary name in the same directory and renamed
 * over the destination on commit, so that a failure never destroys the
 * previous file. */
typedef struct lm__wfile {
	FILE *f;
	char *tmp;
	char *path;
} lm__wfile;

int lm__wfile_open(lm__wfile *w, const char *path);
/* Flush, sync and rename; on any failure the temporary file is removed
 * and the destination left untouched. */
int lm__wfile_commit(lm__wfile *w);
void lm__wfile_abort(lm__wfile *w);

#endif
