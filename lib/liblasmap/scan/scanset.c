/* Scan sets: checks, the format-neutral reader/writer layer, conversion. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-hot.h"
#include "scan-private.h"
#include "scanset-private.h"

int lm__scanset_check_info(const lm_scanset_info *info, int code,
			   const char *where)
{
	if (info->rays < 1 || info->rays > LM_SCAN_MAX_RAYS)
		return lm_error_set(code, "%s: rays per scan must be 1..%d, not %zu",
				    where, LM_SCAN_MAX_RAYS, info->rays);
	if (!isfinite(info->start_angle))
		return lm_error_set(code, "%s: the start angle must be finite",
				    where);
	if (!isfinite(info->step) || !(info->step > 0.0))
		return lm_error_set(code,
				    "%s: the angular step must be finite and positive",
				    where);
	if (!isfinite(info->max_range) || !(info->max_range > 0.0))
		return lm_error_set(code,
				    "%s: the maximum range must be finite and positive",
				    where);
	return 0;
}

/* Every range in [0, max] or +inf (NaN fails every comparison): one
 * pass without branches, so that reading a set is not held up here. */
LM_VECTORIZED static int all_valid(const float *r, size_t n, float maxf)
{
	int bad = 0;
	size_t i;

	for (i = 0; i < n; i++) {
		float v = r[i];

		bad |= (v != v) | (v < 0.0f) | ((v > maxf) & (v != INFINITY));
	}
	return !bad;
}

int lm__scanset_check_scan(const lm_scanset_info *info, const lm_pose *pose,
			   const float *ranges, size_t *ray, const char **why)
{
	const float maxf = (float)info->max_range;
	size_t i;

	if (!isfinite(pose->x) || !isfinite(pose->y) || !isfinite(pose->theta)) {
		*ray = info->rays;
		*why = "pose is not finite";
		return LM_EINVAL;
	}
	if (all_valid(ranges, info->rays, maxf))
		return 0;
	for (i = 0; i < info->rays; i++) {
		float v = ranges[i];

		if (v >= 0.0f && v <= maxf)
			continue;
		if (v == INFINITY)
			continue;
		*ray = i;
		*why = isnan(v) ? "is NaN" : v < 0.0f ? "is negative"
						   : "exceeds the maximum range";
		return LM_EINVAL;
	}
	return 0;
}

/* ------------------------------------------------------------ writer */

int lm_scanset_writer_open(lm_scanset_writer **out, const char *path,
			   const lm_scanset_info *info, lm_scanset_format format)
{
	lm_scanset_writer *w;
	int rc;

	if (!out || !path || !info)
		return lm_error_set(LM_EINVAL, "scan set: no file or geometry given");
	if (format != LM_SCANSET_BINARY && format != LM_SCANSET_TEXT)
		return lm_error_set(LM_EINVAL, "%s: unknown scan-set format %d",
				    path, (int)format);
	if ((rc = lm__scanset_check_info(info, LM_EINVAL, path)) < 0)
		return rc;
	w = calloc(1, sizeof(*w));
	if (!w)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	w->format = format;
	w->info = *info;
	w->info.count = 0;
	if ((rc = lm__wfile_open_staged(&w->out, path)) < 0) {
		free(w);
		return rc;
	}
	rc = format == LM_SCANSET_BINARY ? lm__scanset_bin_begin(w)
					 : lm__scanset_text_begin(w);
	if (rc < 0) {
		lm_scanset_writer_abort(w);
		return rc;
	}
	*out = w;
	return 0;
}

int lm_scanset_writer_add(lm_scanset_writer *w, const lm_pose *pose,
			  const float *ranges)
{
	const char *why;
	size_t ray;
	int rc;

	if (!w || !pose || !ranges)
		return lm_error_set(LM_EINVAL, "scan set: no writer, pose or ranges");
	if (w->failed)
		return lm_error_set(LM_EINVAL, "%s: an earlier scan failed",
				    w->out.path);
	if (lm__scanset_check_scan(&w->info, pose, ranges, &ray, &why) < 0) {
		w->failed = 1;
		if (ray == w->info.rays)
			return lm_error_set(LM_EINVAL, "%s: scan %llu: %s", w->out.path,
					    (unsigned long long)w->count + 1, why);
		return lm_error_set(LM_EINVAL, "%s: scan %llu: ray %zu %s",
				    w->out.path, (unsigned long long)w->count + 1,
				    ray, why);
	}
	rc = w->format == LM_SCANSET_BINARY ? lm__scanset_bin_add(w, pose, ranges)
					    : lm__scanset_text_add(w, pose, ranges);
	if (rc < 0) {
		w->failed = 1;
		return rc;
	}
	w->count++;
	return 0;
}

int lm_scanset_writer_add_scan(lm_scanset_writer *w, const lm_scan *scan)
{
	float ranges[LM_SCAN_MAX_RAYS];
	size_t i;

	if (!w || !scan)
		return lm_error_set(LM_EINVAL, "scan set: no writer or scan");
	if (scan->n != w->info.rays || !scan->polar)
		return lm_error_set(LM_EMISMATCH,
				    "%s: a polar scan of %zu rays is needed, not %zu%s",
				    w->out.path, w->info.rays, scan->n,
				    scan->polar ? "" : " points");
	for (i = 0; i < scan->n; i++)
		ranges[i] = scan->status[i] == LM_RAY_VALID ? (float)scan->range[i]
							      : INFINITY;
	return lm_scanset_writer_add(w, &scan->pose, ranges);
}

uint64_t lm_scanset_writer_count(const lm_scanset_writer *w)
{
	return w ? w->count : 0;
}

int lm_scanset_writer_set_world(lm_scanset_writer *w, const lm_world *world)
{
	lm_world *c;
	int rc;

	if (!w || !world)
		return lm_error_set(LM_EINVAL, "scan set: no writer or world");
	/* The text format keeps it in the header, before the scans. */
	if (w->count > 0 || w->body)
		return lm_error_set(LM_EINVAL, "%s: the world is recorded before the first scan",
				    w->out.path);
	if (lm_world_width(world) > UINT32_MAX || lm_world_height(world) > UINT32_MAX ||
	    lm_world_width(world) * lm_world_height(world) > LM_WORLD_MAX_CELLS_DEFAULT)
		return lm_error_set(LM_EINVAL, "%s: a world of %zu x %zu cells is too large to record",
				    w->out.path, lm_world_width(world), lm_world_height(world));
	if ((rc = lm_world_copy(&c, world)) < 0)
		return rc;
	lm_world_free(w->world);
	w->world = c;
	return 0;
}

static void writer_free(lm_scanset_writer *w)
{
	lm_world_free(w->world);
	if (w->poses)
		fclose(w->poses);
	free(w->rec);
	free(w);
}

int lm_scanset_writer_close(lm_scanset_writer *w)
{
	int rc;

	if (!w)
		return lm_error_set(LM_EINVAL, "scan set: no writer");
	if (w->failed) {
		rc = lm_error_set(LM_EIO, "%s: not written, a scan failed",
				  w->out.path);
		lm_scanset_writer_abort(w);
		return rc;
	}
	rc = w->format == LM_SCANSET_BINARY ? lm__scanset_bin_finish(w)
					    : lm__scanset_text_finish(w);
	if (rc < 0) {
		lm_scanset_writer_abort(w);
		return rc;
	}
	rc = lm__wfile_commit(&w->out);
	writer_free(w);
	return rc;
}

void lm_scanset_writer_abort(lm_scanset_writer *w)
{
	if (!w)
		return;
	lm__wfile_abort(&w->out);
	writer_free(w);
}

/* ------------------------------------------------------------ reader */

static const char bin_magic[8] = { 'L', 'M', 'S', 'C', 'N', 'S', 'E', 'T' };

int lm_scanset_reader_open(lm_scanset_reader **out, const char *path)
{
	lm_scanset_reader *r;
	unsigned char head[8];
	size_t got;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "scan set: no file given");
	r = calloc(1, sizeof(*r));
	if (r)
		r->in.fd = -1;
	if (!r || !(r->path = strdup(path))) {
		free(r);
		return lm_error_set(LM_ENOMEM, "%s: out of memory", path);
	}
	/* A pipe is read once, into a copy: the type is told by the first
	 * bytes, a text set is read in two places and readers rewind. */
	if ((rc = lm__input_open(&r->in, r->path)) < 0)
		goto fail;
	r->f = fopen(r->in.path, "rb");
	if (!r->f) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
		goto fail;
	}
	got = fread(head, 1, sizeof(head), r->f);
	if (got == sizeof(head) && memcmp(head, bin_magic, sizeof(head)) == 0) {
		r->format = LM_SCANSET_BINARY;
		rc = lm__scanset_bin_open(r);
	} else {
		fclose(r->f);
		r->f = NULL;
		r->format = LM_SCANSET_TEXT;
		rc = lm__scanset_text_open(r);
	}
	if (rc < 0)
		goto fail;
	*out = r;
	return 0;
fail:
	lm_scanset_reader_close(r);
	return rc;
}

const lm_scanset_info *lm_scanset_reader_info(const lm_scanset_reader *r)
{
	return r ? &r->info : NULL;
}

lm_scanset_format lm_scanset_reader_format(const lm_scanset_reader *r)
{
	return r ? r->format : LM_SCANSET_BINARY;
}

int lm_scanset_reader_has_world(const lm_scanset_reader *r)
{
	return r && r->has_world;
}

int lm_scanset_reader_world(lm_world **out, lm_scanset_reader *r)
{
	if (!out || !r)
		return lm_error_set(LM_EINVAL, "scan set: no reader or output");
	if (!r->has_world)
		return lm_error_set(LM_ENOTFOUND, "%s: the scan set records no world", r->path);
	return r->format == LM_SCANSET_BINARY ? lm__scanset_bin_world(out, r)
					      : lm__scanset_text_world(out, r);
}

int lm_scanset_reader_next(lm_scanset_reader *r, lm_pose *pose, float *ranges)
{
	if (!r || !pose || !ranges)
		return lm_error_set(LM_EINVAL, "scan set: no reader, pose or ranges");
	if (r->next == r->info.count)
		return 0;
	return r->format == LM_SCANSET_BINARY ? lm__scanset_bin_next(r, pose, ranges)
					      : lm__scanset_text_next(r, pose, ranges);
}

int lm_scanset_reader_next_scan(lm_scanset_reader *r, lm_scan **out)
{
	float ranges[LM_SCAN_MAX_RAYS];
	lm_pose pose;
	lm_scan *s;
	size_t i;
	int rc;

	if (!r || !out)
		return lm_error_set(LM_EINVAL, "scan set: no reader or output");
	if ((rc = lm_scanset_reader_next(r, &pose, ranges)) <= 0)
		return rc;
	if ((rc = lm_scan_new(&s, r->info.rays, r->info.start_angle, r->info.step,
			      r->info.max_range)) < 0)
		return rc;
	for (i = 0; i < r->info.rays; i++)
		lm_scan_set_range(s, i, ranges[i]);
	lm_scan_set_pose(s, &pose);
	*out = s;
	return 1;
}

int lm_scanset_reader_read_block(lm_scanset_reader *r, lm_pose *poses,
				 float *ranges, size_t max, size_t *got)
{
	size_t n;

	if (!r || !ranges || !got || max == 0)
		return lm_error_set(LM_EINVAL, "scan set: bad block arguments");
	if (r->format == LM_SCANSET_BINARY)
		return lm__scanset_bin_block(r, poses, ranges, max, got);
	for (n = 0; n < max; n++) {
		lm_pose p;
		int rc = lm_scanset_reader_next(r, poses ? &poses[n] : &p,
						ranges + n * r->info.rays);

		if (rc < 0)
			return rc;
		if (rc == 0)
			break;
	}
	*got = n;
	return 0;
}

int lm_scanset_reader_rewind(lm_scanset_reader *r)
{
	if (!r)
		return lm_error_set(LM_EINVAL, "scan set: no reader");
	r->next = 0;
	if (r->format == LM_SCANSET_BINARY)
		return lm__scanset_bin_rewind(r);
	lm__scanset_text_close(r);
	return lm__scanset_text_open(r);
}

void lm_scanset_reader_close(lm_scanset_reader *r)
{
	if (!r)
		return;
	if (r->f)
		fclose(r->f);
	lm__scanset_text_close(r);
	lm_world_free(r->world);
	lm__input_close(&r->in);
	free(r->rec);
	free(r->blk);
	free(r->path);
	free(r);
}

/* ------------------------------------------------------------ convert */

int lm_scanset_copy_world(lm_scanset_writer *w, lm_scanset_reader *r)
{
	lm_world *world;
	int rc;

	if (!w || !r)
		return lm_error_set(LM_EINVAL, "scan set: no writer or reader");
	if (!r->has_world)
		return 0;
	if ((rc = lm_scanset_reader_world(&world, r)) < 0)
		return rc;
	rc = lm_scanset_writer_set_world(w, world);
	lm_world_free(world);
	return rc;
}

int lm_scanset_convert(const char *in_path, const char *out_path,
		       lm_scanset_format format)
{
	float ranges[LM_SCAN_MAX_RAYS];
	lm_scanset_reader *r;
	lm_scanset_writer *w;
	lm_pose pose;
	int rc;

	if ((rc = lm_scanset_reader_open(&r, in_path)) < 0)
		return rc;
	if ((rc = lm_scanset_writer_open(&w, out_path, lm_scanset_reader_info(r),
					 format)) < 0) {
		lm_scanset_reader_close(r);
		return rc;
	}
	if ((rc = lm_scanset_copy_world(w, r)) == 0)
		while ((rc = lm_scanset_reader_next(r, &pose, ranges)) > 0)
			if ((rc = lm_scanset_writer_add(w, &pose, ranges)) < 0)
				break;
	lm_scanset_reader_close(r);
	if (rc < 0) {
		lm_scanset_writer_abort(w);
		return rc;
	}
	return lm_scanset_writer_close(w);
}
