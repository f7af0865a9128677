/* Occupancy grids: storage, geometry and queries. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/scanset.h"
#include "lm-io.h"
#include "world-private.h"

int lm_world_new(lm_world **out, size_t width, size_t height,
		 double resolution, const lm_pose *origin)
{
	lm_world *w;

	if (!out || !origin)
		return lm_error_set(LM_EINVAL, "world: no output or origin");
	if (width < 1 || height < 1 || width > ((size_t)-1) / 4 / height)
		return lm_error_set(LM_EINVAL, "world: bad size %zu x %zu",
				    width, height);
	if (!isfinite(resolution) || !(resolution > 0.0))
		return lm_error_set(LM_EINVAL,
				    "world: the resolution must be positive (m per cell)");
	if (!isfinite(origin->x) || !isfinite(origin->y) ||
	    !isfinite(origin->theta))
		return lm_error_set(LM_EINVAL, "world: the origin must be finite");
	w = calloc(1, sizeof(*w));
	if (!w || !(w->cell = calloc(width * height, 1))) {
		free(w);
		return lm_error_set(LM_ENOMEM, "world: out of memory for %zu x %zu cells",
				    width, height);
	}
	w->width = width;
	w->height = height;
	w->resolution = resolution;
	w->origin = *origin;
	w->cos_o = cos(origin->theta);
	w->sin_o = sin(origin->theta);
	*out = w;
	return 0;
}

/* The world a scan set records (lasmap/scanset.h). */
static int load_from_set(lm_world **out, const char *file, size_t max_cells)
{
	lm_scanset_reader *r;
	lm_world *w;
	int rc;

	if ((rc = lm_scanset_reader_open(&r, file)) < 0)
		return rc;
	rc = lm_scanset_reader_world(&w, r);
	lm_scanset_reader_close(r);
	if (rc < 0)
		return rc;
	if (w->width * w->height > max_cells) {
		lm_world_free(w);
		return lm_error_set(LM_ERANGE, "%s: the world holds more than %zu cells", file,
				    max_cells);
	}
	*out = w;
	return 0;
}

int lm_world_load(lm_world **out, const char *path, const lm_world_options *opt)
{
	static const lm_world_options defaults = LM_WORLD_OPTIONS_INIT;
	unsigned char head[14] = { 0 };
	lm__pgm_rule rule;
	lm__input in;
	FILE *f;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "world: no file given");
	if (!opt)
		opt = &defaults;
	if ((rc = lm__input_open(&in, path)) < 0)
		return rc;
	f = fopen(in.path, "rb");
	if (!f) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
		goto out;
	}
	if (fread(head, 1, sizeof(head), f) < 2)
		head[0] = 0;
	fclose(f);
	/* A scan set (binary, text or gzip'd text) gives the world it carries. */
	if (memcmp(head, "LMSCNSET", 8) == 0 || memcmp(head, "LASMAP-SCANSET", 14) == 0 ||
	    (head[0] == 0x1f && head[1] == 0x8b)) {
		rc = load_from_set(out, in.path, opt->max_cells);
		goto out;
	}
	if (!(head[0] == 'P' && head[1] >= '0' && head[1] <= '9')) {
		rc = lm__world_load_yaml(out, in.path, path, opt->max_cells);
		goto out;
	}
	if (!(opt->free_thresh >= 0.0 && opt->free_thresh <= opt->occupied_thresh &&
	      opt->occupied_thresh <= 1.0)) {
		rc = lm_error_set(LM_EINVAL,
				  "%s: need 0 <= free_thresh <= occupied_thresh <= 1",
				  path);
		goto out;
	}
	rule.negate = opt->negate;
	rule.occupied_thresh = opt->occupied_thresh;
	rule.free_thresh = opt->free_thresh;
	rc = lm__world_load_pgm(out, in.path, path, &rule, opt->max_cells,
				opt->resolution, &opt->origin);
out:
	lm__input_close(&in);
	return rc;
}

int lm_world_copy(lm_world **out, const lm_world *w)
{
	lm_world *c;
	int rc;

	if (!out || !w)
		return lm_error_set(LM_EINVAL, "world: nothing to copy");
	if ((rc = lm_world_new(&c, w->width, w->height, w->resolution,
			       &w->origin)) < 0)
		return rc;
	memcpy(c->cell, w->cell, w->width * w->height);
	*out = c;
	return 0;
}

void lm_world_free(lm_world *w)
{
	if (!w)
		return;
	free(w->cell);
	free(w);
}

size_t lm_world_width(const lm_world *w)
{
	return w->width;
}

size_t lm_world_height(const lm_world *w)
{
	return w->height;
}

double lm_world_resolution(const lm_world *w)
{
	return w->resolution;
}

lm_pose lm_world_origin(const lm_world *w)
{
	return w->origin;
}

static int inside(const lm_world *w, long ix, long iy)
{
	return ix >= 0 && iy >= 0 && (size_t)ix < w->width &&
	       (size_t)iy < w->height;
}

lm_cell lm_world_cell(const lm_world *w, long ix, long iy)
{
	if (!inside(w, ix, iy))
		return LM_CELL_UNKNOWN;
	return (lm_cell)w->cell[(size_t)iy * w->width + (size_t)ix];
}

int lm_world_set_cell(lm_world *w, long ix, long iy, lm_cell c)
{
	if (!inside(w, ix, iy))
		return lm_error_set(LM_ERANGE, "world: cell (%ld, %ld) is off the %zu x %zu grid",
				    ix, iy, w->width, w->height);
	if (c != LM_CELL_FREE && c != LM_CELL_OCCUPIED && c != LM_CELL_UNKNOWN)
		return lm_error_set(LM_EINVAL, "world: bad cell state %d", (int)c);
	w->cell[(size_t)iy * w->width + (size_t)ix] = (unsigned char)c;
	return 0;
}

size_t lm_world_count(const lm_world *w, lm_cell c)
{
	size_t i, n = 0, total = w->width * w->height;

	for (i = 0; i < total; i++)
		n += w->cell[i] == (unsigned char)c;
	return n;
}

void lm__world_to_grid(const lm_world *w, double x, double y, double *gx,
		       double *gy)
{
	double dx = x - w->origin.x, dy = y - w->origin.y;

	*gx = (w->cos_o * dx + w->sin_o * dy) / w->resolution;
	*gy = (-w->sin_o * dx + w->cos_o * dy) / w->resolution;
}

int lm_world_locate(const lm_world *w, double x, double y, long *ix, long *iy)
{
	double gx, gy;

	lm__world_to_grid(w, x, y, &gx, &gy);
	if (!(gx >= 0.0 && gy >= 0.0 && gx < (double)w->width &&
	      gy < (double)w->height))
		return LM_ERANGE;
	*ix = (long)gx;
	*iy = (long)gy;
	return 0;
}

lm_point lm_world_cell_center(const lm_world *w, long ix, long iy)
{
	double gx = ((double)ix + 0.5) * w->resolution;
	double gy = ((double)iy + 0.5) * w->resolution;
	lm_point p;

	p.x = w->origin.x + w->cos_o * gx - w->sin_o * gy;
	p.y = w->origin.y + w->sin_o * gx + w->cos_o * gy;
	return p;
}

lm_bbox lm_world_bbox(const lm_world *w)
{
	const double cx[4] = { 0, 1, 0, 1 }, cy[4] = { 0, 0, 1, 1 };
	lm_bbox b = { INFINITY, INFINITY, -INFINITY, -INFINITY };
	int k;

	for (k = 0; k < 4; k++) {
		double gx = cx[k] * (double)w->width * w->resolution;
		double gy = cy[k] * (double)w->height * w->resolution;
		double x = w->origin.x + w->cos_o * gx - w->sin_o * gy;
		double y = w->origin.y + w->sin_o * gx + w->cos_o * gy;

		b.xmin = fmin(b.xmin, x);
		b.xmax = fmax(b.xmax, x);
		b.ymin = fmin(b.ymin, y);
		b.ymax = fmax(b.ymax, y);
	}
	return b;
}

double lm_world_clearance(const lm_world *w, double x, double y, double radius_m)
{
	double gx, gy, best = INFINITY, r;
	long ix0, ix1, iy0, iy1, ix, iy;

	if (!(radius_m >= 0.0) || !isfinite(x) || !isfinite(y))
		return INFINITY;
	lm__world_to_grid(w, x, y, &gx, &gy);
	r = radius_m / w->resolution;
	if (gx + r < 0 || gy + r < 0 || gx - r > (double)w->width ||
	    gy - r > (double)w->height)
		return INFINITY;
	ix0 = (long)fmax(0.0, floor(gx - r));
	iy0 = (long)fmax(0.0, floor(gy - r));
	ix1 = (long)fmin((double)w->width - 1, floor(gx + r));
	iy1 = (long)fmin((double)w->height - 1, floor(gy + r));
	for (iy = iy0; iy <= iy1; iy++) {
		const unsigned char *row = w->cell + (size_t)iy * w->width;
		double dy = fmax(fmax((double)iy - gy, gy - (double)(iy + 1)), 0.0);

		for (ix = ix0; ix <= ix1; ix++) {
			double dx, d2;

			if (row[ix] != LM_CELL_OCCUPIED)
				continue;
			dx = fmax(fmax((double)ix - gx, gx - (double)(ix + 1)), 0.0);
			d2 = dx * dx + dy * dy;
			if (d2 < best)
				best = d2;
		}
	}
	best = sqrt(best) * w->resolution;
	return best <= radius_m ? best : INFINITY;
}
