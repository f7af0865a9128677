/* PGM images (P2 text, P5 binary; maxval 1..65535, 16-bit samples big-
 * endian) read straight into a world's cells through a lookup table. */
#include "config.h"

#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "lasmap/errors.h"
#include "world-private.h"

typedef struct pgm {
	FILE *f;
	const char *path;
	size_t line;        /* current line (1-based), for messages */
	size_t num_line;    /* line of the number read last */
} pgm;

static int next_char(pgm *p)
{
	int c = getc(p->f);

	if (c == '\n')
		p->line++;
	return c;
}

static int is_space(int c)
{
	return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' ||
	       c == '\f';
}

/* The next decimal number, skipping blanks and '#' comments. For a P5
 * header *after receives the one character that ends the number. */
static int read_number(pgm *p, const char *what, unsigned long max,
		       unsigned long *out, int *after)
{
	unsigned long v = 0;
	int c, digits = 0;

	for (;;) {
		c = next_char(p);
		if (c == '#') {
			while ((c = next_char(p)) != '\n' && c != EOF)
				;
			continue;
		}
		if (!is_space(c))
			break;
	}
	p->num_line = p->line;
	while (c >= '0' && c <= '9') {
		if (v > (max - (unsigned long)(c - '0')) / 10)
			return lm_error_set(LM_EFORMAT, "%s:%zu: %s larger than %lu",
					    p->path, p->line, what, max);
		v = v * 10 + (unsigned long)(c - '0');
		digits++;
		c = next_char(p);
	}
	if (digits == 0 && c == EOF)
		return lm_error_set(LM_EFORMAT, "%s:%zu: truncated (%s missing)",
				    p->path, p->line, what);
	if (digits == 0)
		return lm_error_set(LM_EFORMAT, "%s:%zu: expected the %s",
				    p->path, p->line, what);
	if (c != EOF && !is_space(c) && c != '#')
		return lm_error_set(LM_EFORMAT, "%s:%zu: bad character after the %s",
				    p->path, p->line, what);
	if (c == '#') /* a comment right after a number: leave it unread */
		ungetc(c, p->f);
	if (after)
		*after = c;
	*out = v;
	return 0;
}

/* map_server's rule for every possible sample value. */
static unsigned char *make_table(unsigned long maxval, const lm__pgm_rule *rule)
{
	unsigned char *t = malloc(maxval + 1);
	unsigned long v;

	if (!t)
		return NULL;
	for (v = 0; v <= maxval; v++) {
		double occ = rule->negate ? (double)v / (double)maxval
					  : (double)(maxval - v) / (double)maxval;

		t[v] = occ > rule->occupied_thresh ? LM_CELL_OCCUPIED
		       : occ < rule->free_thresh  ? LM_CELL_FREE
						  : LM_CELL_UNKNOWN;
	}
	return t;
}

static int read_p5(pgm *p, lm_world *w, const unsigned char *table,
		   unsigned long maxval)
{
	size_t bps = maxval > 255 ? 2 : 1, rowbytes = w->width * bps, r, i;
	unsigned char *row;
	struct stat st;
	long here = ftell(p->f);

	/* Check the size before reading, so a lying header costs nothing. */
	if (here >= 0 && fstat(fileno(p->f), &st) == 0 && S_ISREG(st.st_mode) &&
	    (unsigned long long)(st.st_size - here) <
		    (unsigned long long)rowbytes * w->height)
		return lm_error_set(LM_EFORMAT,
				    "%s: truncated: %zu x %zu samples need %llu bytes, %llu present",
				    p->path, w->width, w->height,
				    (unsigned long long)rowbytes * w->height,
				    (unsigned long long)(st.st_size - here));
	row = malloc(rowbytes);
	if (!row)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", p->path);
	for (r = 0; r < w->height; r++) {
		unsigned char *cells = w->cell + (w->height - 1 - r) * w->width;

		if (fread(row, 1, rowbytes, p->f) != rowbytes) {
			free(row);
			return lm_error_set(LM_EFORMAT, "%s: truncated in image row %zu",
					    p->path, r);
		}
		for (i = 0; i < w->width; i++) {
			unsigned long v = bps == 2
				? (unsigned long)row[2 * i] << 8 | row[2 * i + 1]
				: row[i];

			if (v > maxval) {
				free(row);
				return lm_error_set(LM_EFORMAT,
						    "%s: image row %zu, column %zu: sample %lu above maxval %lu",
						    p->path, r, i, v, maxval);
			}
			cells[i] = table[v];
		}
	}
	free(row);
	return 0;
}

static int read_p2(pgm *p, lm_world *w, const unsigned char *table,
		   unsigned long maxval)
{
	size_t r, i;
	int rc;

	for (r = 0; r < w->height; r++) {
		unsigned char *cells = w->cell + (w->height - 1 - r) * w->width;

		for (i = 0; i < w->width; i++) {
			unsigned long v;

			if ((rc = read_number(p, "sample", 1000000, &v, NULL)) < 0)
				return rc;
			if (v > maxval)
				return lm_error_set(LM_EFORMAT,
						    "%s:%zu: sample %lu above maxval %lu",
						    p->path, p->num_line, v, maxval);
			cells[i] = table[v];
		}
	}
	return 0;
}

int lm__world_load_pgm(lm_world **out, const char *file, const char *path,
		       const lm__pgm_rule *rule, size_t max_cells,
		       double resolution, const lm_pose *origin)
{
	unsigned long width, height, maxval;
	unsigned char *table = NULL;
	lm_world *w = NULL;
	pgm p = { NULL, path, 1, 1 };
	int rc, kind, after;

	p.f = fopen(file, "rb");
	if (!p.f)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	if (next_char(&p) != 'P') {
		rc = lm_error_set(LM_EFORMAT, "%s:1: not a PGM image", path);
		goto out;
	}
	kind = next_char(&p);
	if (kind != '2' && kind != '5') {
		rc = lm_error_set(kind >= '1' && kind <= '7' ? LM_EUNSUPPORTED : LM_EFORMAT,
				  "%s:1: \"P%c\" is not a grey-level PGM (P2 or P5)",
				  path, kind >= ' ' && kind < 127 ? kind : '?');
		goto out;
	}
	if ((rc = read_number(&p, "width", 1000000, &width, NULL)) < 0 ||
	    (rc = read_number(&p, "height", 1000000, &height, NULL)) < 0 ||
	    (rc = read_number(&p, "maxval", 65535, &maxval, &after)) < 0)
		goto out;
	if (width == 0 || height == 0) {
		rc = lm_error_set(LM_EFORMAT, "%s: empty image (%lu x %lu)", path,
				  width, height);
		goto out;
	}
	if (maxval == 0) {
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: maxval 0 (must be 1..65535)",
				  path, p.num_line);
		goto out;
	}
	if (width > max_cells / height) {
		rc = lm_error_set(LM_ERANGE,
				  "%s: a %lu x %lu image is larger than the %zu cells allowed",
				  path, width, height, max_cells);
		goto out;
	}
	if (kind == '5' && !is_space(after)) {
		rc = lm_error_set(LM_EFORMAT, after == EOF ? "%s: truncated (no data)"
				  : "%s: no blank between maxval and the data", path);
		goto out;
	}
	if ((rc = lm_world_new(&w, width, height, resolution, origin)) < 0)
		goto out;
	if (!(table = make_table(maxval, rule))) {
		rc = lm_error_set(LM_ENOMEM, "%s: out of memory", path);
		goto out;
	}
	rc = kind == '5' ? read_p5(&p, w, table, maxval) : read_p2(&p, w, table, maxval);
out:
	free(table);
	fclose(p.f);
	if (rc < 0) {
		lm_world_free(w);
		return rc;
	}
	*out = w;
	return 0;
}
