/* The world a scan set carries: the occupancy grid it was simulated in,
 * embedded so that the set stays usable when moved (docs/formats.md).
 * Binary: a block after the last scan, the cells zlib-compressed; text: a
 * "world" header line and one line of cells per row. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "lasmap/errors.h"
#include "lm-le.h"
#include "scanset-private.h"
#include "world-private.h"

static const char block_magic[8] = { 'L', 'M', 'S', 'S', 'W', 'R', 'L', 'D' };
static const char cell_char[3] = { '.', 'X', '?' }; /* free, occupied, unknown */

/* The geometry fields every reader checks before allocating. */
static int check_geometry(double width, double height, double res, const lm_pose *o,
			  const char *where)
{
	if (!(width >= 1.0 && height >= 1.0 && width == floor(width) && height == floor(height) &&
	      width * height <= (double)LM_WORLD_MAX_CELLS_DEFAULT))
		return lm_error_set(LM_EFORMAT, "%s: world: %.0f x %.0f cells (1 to %zu cells)",
				    where, width, height, LM_WORLD_MAX_CELLS_DEFAULT);
	if (!isfinite(res) || !(res > 0.0))
		return lm_error_set(LM_EFORMAT, "%s: world: the resolution must be positive",
				    where);
	if (!isfinite(o->x) || !isfinite(o->y) || !isfinite(o->theta))
		return lm_error_set(LM_EFORMAT, "%s: world: the origin must be finite", where);
	return 0;
}

/* ------------------------------------------------------------ binary */

int lm__scanset_world_bin_write(FILE *f, const lm_world *w, const char *path)
{
	unsigned char h[LM__SCANSET_WORLD_HEADER];
	size_t cells = w->width * w->height;
	uLongf len = compressBound((uLong)cells);
	unsigned char *z;
	int e = 0;

	if (cells > (size_t)LM_WORLD_MAX_CELLS_DEFAULT)
		return lm_error_set(LM_EINVAL, "%s: a world of %zu cells is too large to record",
				    path, cells);
	z = malloc(len);
	if (!z)
		return lm_error_set(LM_ENOMEM, "%s: out of memory for the world", path);
	if (compress2(z, &len, w->cell, (uLong)cells, 6) != Z_OK) {
		free(z);
		return lm_error_set(LM_EEXTERNAL, "%s: zlib cannot compress the world", path);
	}
	memcpy(h, block_magic, sizeof(block_magic));
	lm__put_u32(h + 8, (uint32_t)w->width);
	lm__put_u32(h + 12, (uint32_t)w->height);
	lm__put_f64(h + 16, w->resolution);
	lm__put_f64(h + 24, w->origin.x);
	lm__put_f64(h + 32, w->origin.y);
	lm__put_f64(h + 40, w->origin.theta);
	lm__put_u64(h + 48, (uint64_t)len);
	if (fwrite(h, 1, sizeof(h), f) != sizeof(h) || fwrite(z, 1, len, f) != len)
		e = errno ? errno : EIO;
	free(z);
	if (e)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
	return 0;
}

/* Read the block header at the current position; *len receives the
 * compressed length, checked against what the file has left. */
static int bin_header(FILE *f, const char *path, uint64_t left, size_t *width,
		      size_t *height, double *res, lm_pose *o, uint64_t *len)
{
	unsigned char h[LM__SCANSET_WORLD_HEADER];
	uint64_t bound;
	int rc;

	if (left < sizeof(h) || fread(h, 1, sizeof(h), f) != sizeof(h))
		return lm_error_set(LM_EFORMAT, "%s: the header announces a world but the file "
				    "ends before it", path);
	if (memcmp(h, block_magic, sizeof(block_magic)) != 0)
		return lm_error_set(LM_EFORMAT, "%s: no world block after the last scan", path);
	*res = lm__get_f64(h + 16);
	o->x = lm__get_f64(h + 24);
	o->y = lm__get_f64(h + 32);
	o->theta = lm__get_f64(h + 40);
	if ((rc = check_geometry(lm__get_u32(h + 8), lm__get_u32(h + 12), *res, o, path)) < 0)
		return rc;
	*width = lm__get_u32(h + 8);
	*height = lm__get_u32(h + 12);
	*len = lm__get_u64(h + 48);
	bound = compressBound((uLong)(*width * *height));
	if (*len == 0 || *len > bound || *len != left - sizeof(h))
		return lm_error_set(LM_ECORRUPT, "%s: world: %llu compressed bytes announced, "
				    "%llu in the file", path, (unsigned long long)*len,
				    (unsigned long long)(left - sizeof(h)));
	return 0;
}

int lm__scanset_world_bin_check(FILE *f, const char *path, uint64_t left)
{
	size_t width, height;
	double res;
	lm_pose o;
	uint64_t len;

	return bin_header(f, path, left, &width, &height, &res, &o, &len);
}

int lm__scanset_world_bin_read(lm_world **out, FILE *f, const char *path, uint64_t left)
{
	size_t width, height, i;
	double res;
	lm_pose o;
	uint64_t len;
	unsigned char *z;
	lm_world *w;
	uLongf got;
	int rc;

	if ((rc = bin_header(f, path, left, &width, &height, &res, &o, &len)) < 0)
		return rc;
	if (!(z = malloc((size_t)len)))
		return lm_error_set(LM_ENOMEM, "%s: out of memory for the world", path);
	if (fread(z, 1, (size_t)len, f) != len) {
		free(z);
		return lm_error_set(LM_EFORMAT, "%s: world: file truncated", path);
	}
	if ((rc = lm_world_new(&w, width, height, res, &o)) < 0) {
		free(z);
		return rc;
	}
	got = (uLongf)(width * height);
	rc = uncompress(w->cell, &got, z, (uLong)len);
	free(z);
	if (rc != Z_OK || got != width * height) {
		lm_world_free(w);
		return lm_error_set(LM_ECORRUPT, "%s: world: the compressed cells are damaged "
				    "(zlib: %s)", path, rc == Z_OK ? "too short" : zError(rc));
	}
	for (i = 0; i < width * height; i++)
		if (w->cell[i] > LM_CELL_UNKNOWN) {
			unsigned v = w->cell[i];

			lm_world_free(w);
			return lm_error_set(LM_ECORRUPT, "%s: world: cell %zu holds %u, not 0, 1 or 2",
					    path, i, v);
		}
	*out = w;
	return 0;
}

/* ------------------------------------------------------------ text */

int lm__scanset_world_text_write(FILE *f, const lm_world *w)
{
	size_t ix, iy;
	char *row = malloc(w->width + 1);
	int bad = 0;

	if (!row)
		return lm_error_set(LM_ENOMEM, "out of memory for the world");
	bad |= lm__fprintf(f, "world %zu %zu", w->width, w->height) < 0;
	bad |= lm__fprint_double(f, " ", w->resolution) < 0;
	bad |= lm__fprint_double(f, " ", w->origin.x) < 0;
	bad |= lm__fprint_double(f, " ", w->origin.y) < 0;
	bad |= lm__fprint_double(f, " ", w->origin.theta) < 0;
	bad |= fputc('\n', f) == EOF;
	/* The top row first: the block reads as the map looks. */
	for (iy = w->height; iy-- > 0 && !bad;) {
		for (ix = 0; ix < w->width; ix++)
			row[ix] = cell_char[w->cell[iy * w->width + ix]];
		row[w->width] = '\n';
		bad |= fwrite(row, 1, w->width + 1, f) != w->width + 1;
	}
	free(row);
	return bad ? LM_EIO : 0;
}

int lm__scanset_world_text_read(lm_world **out, lm__lines *l, const char *line)
{
	const char *bad = NULL;
	double v[6];
	size_t cnt, width, height, ix, iy;
	lm_world *w = NULL;
	lm_pose o;
	char *row;
	int rc;

	rc = lm__parse_doubles(line + strlen("world"), v, 6, &cnt, &bad);
	if (rc < 0 || cnt != 6)
		return lm_error_set(LM_EFORMAT, "%s:%zu: \"world\" needs width, height, "
				    "resolution and origin x y theta", l->path, l->lineno);
	o.x = v[3];
	o.y = v[4];
	o.theta = v[5];
	if ((rc = check_geometry(v[0], v[1], v[2], &o, l->path)) < 0)
		return rc;
	width = (size_t)v[0];
	height = (size_t)v[1];
	if (out && (rc = lm_world_new(&w, width, height, v[2], &o)) < 0)
		return rc;
	for (iy = height; iy-- > 0;) {
		if ((rc = lm__lines_next(l, &row)) <= 0) {
			lm_world_free(w);
			return rc < 0 ? rc : lm_error_set(LM_EFORMAT, "%s: world: %zu of %zu rows",
							  l->path, height - iy - 1, height);
		}
		if (strlen(row) != width) {
			lm_world_free(w);
			return lm_error_set(LM_EFORMAT, "%s:%zu: world: a row of %zu cells, not %zu",
					    l->path, l->lineno, strlen(row), width);
		}
		for (ix = 0; ix < width; ix++) {
			const char *c = memchr(cell_char, row[ix], sizeof(cell_char));

			if (!c) {
				lm_world_free(w);
				return lm_error_set(LM_EFORMAT, "%s:%zu: world: cell %zu is '%c', "
						    "not '.', 'X' or '?'", l->path, l->lineno,
						    ix + 1, row[ix]);
			}
			if (w)
				w->cell[iy * width + ix] = (unsigned char)(c - cell_char);
		}
	}
	if (out)
		*out = w;
	return 0;
}
