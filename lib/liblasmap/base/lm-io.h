/*
 * Internal I/O helpers shared by liblasmap's readers and writers:
 * C-locale number parsing and printing, a line reader that also reads
 * gzip input, and files written to a temporary name and renamed into
 * place. Not installed.
 */
#ifndef LM_IO_H
#define LM_IO_H

#include <stdint.h>
#include <stdio.h>

#include "lasmap/common.h"

/* Parse one double in the C locale. Returns 0 and sets *out and *end, or
 * LM_EFORMAT if no number starts at s (leading blanks are skipped). */
int lm__strtod(const char *s, const char **end, double *out);

/* The fast path of lm__strtod (decimal.c): 1 and *out, *end as strtod
 * would set them when s (no leading blanks) is a plain decimal of at most
 * 19 significant digits whose value needs one exact multiply or divide;
 * 0, with nothing written, when strtod must decide. */
int lm__decimal_fast(const char *s, const char **end, double *out);

/* 10^0 .. 10^22, each exact in a double; mantissas below 2^53 are, and
 * 19 digits never wrap a 64-bit one (10^19 < 2^64). */
#define LM__DECIMAL_MANTISSA_EXACT (UINT64_C(1) << 53)
#define LM__DECIMAL_MAX_DIGITS 19
extern const double lm__pow10_exact[23];

/* short decimals, "[-]d[d...][.d...]" of at most 19 digits below 2^53,
 * in one pass and inline (for a parser's loop over a log's readings): 1
 * and strtod's double (the one exact division), or 0, nothing written,
 * for lm__decimal_fast() to decide. word: only when a blank or the end
 * follows; else whatever follows but a point or a letter ("1.2.3",
 * "1e5", "0x1p3"). */
static inline int lm__decimal_short(const char *s, const char **end, double *out, int word)
{
	const unsigned char *p = (const unsigned char *)s, *f;
	uint64_t m;
	unsigned d, c;
	int neg = *p == '-', nd, nfrac = 0;
	double v;

	p += neg;
	f = p;
	if ((d = (unsigned)*p - '0') > 9)
		return 0;
	m = d;
	while ((d = (unsigned)*++p - '0') <= 9)
		m = 10 * m + d;
	nd = (int)(p - f);
	if (*p == '.') {
		f = ++p;
		while ((d = (unsigned)*p - '0') <= 9) {
			m = 10 * m + d;
			p++;
		}
		nfrac = (int)(p - f);
		nd += nfrac;
	}
	/* Up to 19 digits m has not wrapped; below 2^53 it is exact, and
	 * nfrac <= 19 has its exact power of ten. */
	c = *p;
	if (word ? c != ' ' && c != '\t' && c != '\0'
		 : c > ' ' && (c == '.' || ((c | 0x20) >= 'a' && (c | 0x20) <= 'z')))
		return 0;
	if (nd > LM__DECIMAL_MAX_DIGITS || m >= LM__DECIMAL_MANTISSA_EXACT)
		return 0;
	v = (double)m;
	if (nfrac)
		v /= lm__pow10_exact[nfrac];
	*out = neg ? -v : v;
	*end = (const char *)p;
	return 1;
}

/* The words a log's range readings nearly all are: 1 to 3 digits, then
 * optionally a point and 1 to 4 digits, no sign, a blank or the end
 * after it. 1 and strtod's double, or 0, nothing written, for
 * lm__decimal_word() to decide. The digits are unrolled: no loop, no
 * count, no sign; 7 digits at most keep m below 10^7, exact, and
 * m / 10^k is then one correctly rounded division (m / 1 is m). */
static inline int lm__decimal_small(const char *s, const char **end, double *out)
{
	/* Its own table: lm__pow10_exact is another object's, one more
	 * load (through the GOT) a number. */
	static const double ten[5] = { 1e0, 1e1, 1e2, 1e3, 1e4 };
	const unsigned char *p = (const unsigned char *)s;
	unsigned m, d, k = 0, c;

	if ((m = (unsigned)p[0] - '0') > 9)
		return 0;
	if ((d = (unsigned)p[1] - '0') > 9) {
		p += 1;
	} else if (m = 10 * m + d, (d = (unsigned)p[2] - '0') > 9) {
		p += 2;
	} else {
		m = 10 * m + d;
		p += 3;
	}
	if (*p == '.') {
		if ((d = (unsigned)p[1] - '0') > 9)
			return 0; /* "5.", "5.e3" */
		m = 10 * m + d;
		if ((d = (unsigned)p[2] - '0') > 9) {
			k = 1;
		} else if (m = 10 * m + d, (d = (unsigned)p[3] - '0') > 9) {
			k = 2;
		} else if (m = 10 * m + d, (d = (unsigned)p[4] - '0') > 9) {
			k = 3;
		} else {
			m = 10 * m + d;
			k = 4;
		}
		p += k + 1;
	}
	/* A fourth integer digit, a fifth fraction digit, a second point,
	 * an exponent: not a blank, so strtod's or the longer paths'. */
	c = *p;
	if (c != ' ' && c != '\0' && c != '\t')
		return 0;
	*out = (double)m / ten[k];
	*end = (const char *)p;
	return 1;
}

/* lm__decimal_short() of a word: a blank or the end after it. */
static inline int lm__decimal_word(const char *s, const char **end, double *out)
{
	return lm__decimal_short(s, end, out, 1);
}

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
	char *buf;         /* the line returned */
	size_t cap;
	char *in;          /* what was read and not yet returned: in[at..got) */
	size_t at, got;
	size_t lineno;     /* number of the line last returned (1-based) */
	const char *path;
	/* The next line's offset in the (uncompressed) file, and where
	 * reading stops: no line starting at or beyond `end` is returned. */
	unsigned long long off, end;
} lm__lines;

int lm__lines_open(lm__lines *r, const char *path);
/* Open file but name path in messages (see lm__input). */
int lm__lines_open_as(lm__lines *r, const char *file, const char *path);
/* Part `part` of `parts` (0-based) of a plain, uncompressed file, cut
 * in equal runs of bytes: the lines starting in that run, numbered as
 * in the whole file. LM_EUNSUPPORTED for a gzip file. */
int lm__lines_open_part(lm__lines *r, const char *path, unsigned part, unsigned parts);
/* Next line without its newline: 1 and *line set, 0 at end of file, or a
 * negative status. A NUL byte inside a line is LM_EFORMAT. */
int lm__lines_next(lm__lines *r, char **line);
void lm__lines_close(lm__lines *r);

/* An input opened by name: path itself when it is a regular file; for
 * a pipe, /dev/stdin or a FIFO, a copy read once into an unlinked
 * temporary file, reopened as `path` ("/proc/self/fd/N"). Messages
 * should still name the file the user gave. */
typedef struct lm__input {
	const char *path; /* what to open */
	int fd;           /* the copy, or -1 */
	char name[32];
} lm__input;

int lm__input_open(lm__input *in, const char *path);
void lm__input_close(lm__input *in);

/* True if the line is empty, blank or a '#' comment. */
int lm__line_is_blank(const char *line);

/* A file written under a temporary name in the same directory and renamed
 * over the destination on commit, so that a failure never destroys the
 * previous file; a destination that is not a regular file (a device, a
 * FIFO, /dev/stdout) is written directly instead (see lasmap/output.h). */
typedef struct lm__wfile {
	FILE *f;
	char *tmp;     /* temporary being written; NULL: writing path itself */
	char *path;    /* destination as given, for messages */
	char *target;  /* regular file tmp replaces; NULL: tmp is copied into path */
	int slot;      /* lm__temp_register() id, or 0 */
} lm__wfile;

int lm__wfile_open(lm__wfile *w, const char *path);
/* For formats that seek back or files another library writes by name
 * (w->tmp): always a temporary, copied on commit into a destination that
 * is not a regular file. */
int lm__wfile_open_staged(lm__wfile *w, const char *path);
/* Flush, sync and rename (or copy); on any failure the temporary file is
 * removed and the destination left untouched. Inside an
 * lm_output_batch the finished temporary is handed to the batch. */
int lm__wfile_commit(lm__wfile *w);
void lm__wfile_abort(lm__wfile *w);

/* Temporaries lm_output_remove_temporaries() unlinks: an id (1 or more),
 * or 0 when the table is full or the name too long (then only a signal
 * leaves the file behind). Unregistering 0 does nothing. */
int lm__temp_register(const char *path);
void lm__temp_unregister(int slot);

/* Where a write to path should go: 1 and *target (malloc'd) = the
 * regular or missing file to rename over, 0 = write path directly, or a
 * negative status. */
int lm__output_resolve(char **target, const char *path);

/* Move the finished temporary into place (rename, or copy into a
 * non-regular destination), unlink it and unregister it. */
int lm__wfile_install(const char *tmp, const char *target, const char *path,
		      int slot);

/* If a batch is open on this thread, hand it the closed, finished file
 * (ownership of its strings too) and return 1; else 0, or LM_ENOMEM. */
int lm__output_batch_take(lm__wfile *w);
/* Whether a batch is open on this thread. */
int lm__output_batch_active(void);

#endif
