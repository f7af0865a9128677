/* The binary scan-set format: a 64-byte little-endian header, then per
 * scan 3 float64 (pose) and N float32 (ranges). Values are assembled byte
 * by byte so that files are the same on any host. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "lasmap/errors.h"
#include "lm-le.h"
#include "scanset-private.h"

enum { HEADER_SIZE = 64, FORMAT_VERSION = 1, FLAGS_OFFSET = 20, COUNT_OFFSET = 24 };

/* Header flag: a world block follows the last scan (scanset-world.c). */
#define FLAG_WORLD 1u

static const char magic[8] = { 'L', 'M', 'S', 'C', 'N', 'S', 'E', 'T' };

/* Records read a call by lm__scanset_bin_block(): 256, some 370 kB at
 * 361 rays. */
#define BLOCK_RECORDS 256

static size_t record_size(size_t rays)
{
	return 24 + 4 * rays;
}

/* ------------------------------------------------------------ writer */

int lm__scanset_bin_begin(lm_scanset_writer *w)
{
	unsigned char h[HEADER_SIZE];

	memset(h, 0, sizeof(h));
	memcpy(h, magic, sizeof(magic));
	lm__put_u32(h + 8, FORMAT_VERSION);
	lm__put_u32(h + 12, HEADER_SIZE);
	lm__put_u32(h + 16, (uint32_t)w->info.rays);
	lm__put_u64(h + COUNT_OFFSET, 0); /* patched on close */
	lm__put_f64(h + 32, w->info.start_angle);
	lm__put_f64(h + 40, w->info.step);
	lm__put_f64(h + 48, w->info.max_range);
	w->rec = malloc(record_size(w->info.rays));
	if (!w->rec)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", w->out.path);
	setvbuf(w->out.f, NULL, _IOFBF, 1 << 20);
	if (fwrite(h, 1, sizeof(h), w->out.f) != sizeof(h))
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(errno));
	return 0;
}

int lm__scanset_bin_add(lm_scanset_writer *w, const lm_pose *pose,
			const float *ranges)
{
	unsigned char *p = w->rec;
	size_t size = record_size(w->info.rays);

	lm__put_f64(p, pose->x);
	lm__put_f64(p + 8, pose->y);
	lm__put_f64(p + 16, pose->theta);
	lm__put_f32s(p + 24, ranges, w->info.rays);
	if (fwrite(w->rec, 1, size, w->out.f) != size)
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(errno));
	return 0;
}

int lm__scanset_bin_finish(lm_scanset_writer *w)
{
	unsigned char c[12];
	int rc;

	if (w->world && (rc = lm__scanset_world_bin_write(w->out.f, w->world, w->out.path)) < 0)
		return rc;
	lm__put_u32(c, w->world ? FLAG_WORLD : 0);
	lm__put_u64(c + 4, w->count);
	if (fflush(w->out.f) != 0 || fseeko(w->out.f, FLAGS_OFFSET, SEEK_SET) != 0 ||
	    fwrite(c, 1, sizeof(c), w->out.f) != sizeof(c))
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(errno));
	return 0;
}

/* ------------------------------------------------------------ reader */

/* The file is open and its 8 magic bytes were read. */
int lm__scanset_bin_open(lm_scanset_reader *r)
{
	unsigned char h[HEADER_SIZE];
	uint32_t version, hsize, rays;
	struct stat st;
	uint32_t flags;
	int rc;

	memcpy(h, magic, sizeof(magic));
	if (fread(h + 8, 1, HEADER_SIZE - 8, r->f) != HEADER_SIZE - 8)
		return lm_error_set(LM_EFORMAT, "%s: truncated header", r->path);
	version = lm__get_u32(h + 8);
	hsize = lm__get_u32(h + 12);
	rays = lm__get_u32(h + 16);
	if (version != FORMAT_VERSION)
		return lm_error_set(LM_EFORMAT, "%s: version %u, only %d is known",
				    r->path, (unsigned)version, FORMAT_VERSION);
	if (hsize != HEADER_SIZE)
		return lm_error_set(LM_EFORMAT, "%s: header size %u, expected %d",
				    r->path, (unsigned)hsize, HEADER_SIZE);
	/* Flags other than the world's and reserved bytes other than 0 are
	 * a newer writer's meaning this reader would silently ignore. */
	flags = lm__get_u32(h + FLAGS_OFFSET);
	if (flags & ~FLAG_WORLD)
		return lm_error_set(LM_EFORMAT, "%s: header flags 0x%08x, only 0x%x is known",
				    r->path, (unsigned)flags, FLAG_WORLD);
	r->has_world = (flags & FLAG_WORLD) != 0;
	if (lm__get_u64(h + 56) != 0)
		return lm_error_set(LM_EFORMAT, "%s: reserved header bytes 56-63 are not 0",
				    r->path);
	r->info.rays = rays;
	r->info.count = lm__get_u64(h + COUNT_OFFSET);
	r->info.start_angle = lm__get_f64(h + 32);
	r->info.step = lm__get_f64(h + 40);
	r->info.max_range = lm__get_f64(h + 48);
	if ((rc = lm__scanset_check_info(&r->info, LM_EFORMAT, r->path)) < 0)
		return rc;
	if (fstat(fileno(r->f), &st) == 0 && S_ISREG(st.st_mode)) {
		uint64_t size = (uint64_t)st.st_size - HEADER_SIZE;
		uint64_t rec = record_size(rays);

		/* With a world, the scans end where the header says and the
		 * world block must fill the rest exactly. */
		if (r->has_world) {
			if (r->info.count > size / rec)
				return lm_error_set(LM_ECORRUPT,
						    "%s: the header gives %llu scans but the file holds %llu",
						    r->path, (unsigned long long)r->info.count,
						    (unsigned long long)(size / rec));
			r->world_off = HEADER_SIZE + r->info.count * rec;
			r->world_left = size - r->info.count * rec;
			if (fseeko(r->f, (off_t)r->world_off, SEEK_SET) != 0)
				return lm_error_set(LM_EIO, "%s: %s", r->path, strerror(errno));
			if ((rc = lm__scanset_world_bin_check(r->f, r->path, r->world_left)) < 0)
				return rc;
			if (fseeko(r->f, HEADER_SIZE, SEEK_SET) != 0)
				return lm_error_set(LM_EIO, "%s: %s", r->path, strerror(errno));
		} else if (size % rec != 0 || size / rec != r->info.count)
			return lm_error_set(LM_ECORRUPT,
					    "%s: the header gives %llu scans but the file holds %llu%s",
					    r->path,
					    (unsigned long long)r->info.count,
					    (unsigned long long)(size / rec),
					    size % rec ? " and a partial one" : "");
	}
	if (r->has_world && r->world_off == 0)
		return lm_error_set(LM_EFORMAT, "%s: the world of a set is read from a regular file",
				    r->path);
	r->rec = malloc(record_size(rays));
	if (!r->rec)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", r->path);
	setvbuf(r->f, NULL, _IOFBF, 1 << 20);
	return 0;
}

/* Decodes record p of scan `index` (0-based) and checks it: 0, or
 * LM_ECORRUPT naming the scan and the ray. */
static int decode_checked(const lm_scanset_reader *r, const unsigned char *p,
			  uint64_t index, lm_pose *pose, float *ranges)
{
	size_t ray;
	const char *why;

	pose->x = lm__get_f64(p);
	pose->y = lm__get_f64(p + 8);
	pose->theta = lm__get_f64(p + 16);
	lm__get_f32s(ranges, p + 24, r->info.rays);
	if (lm__scanset_check_scan(&r->info, pose, ranges, &ray, &why) < 0) {
		if (ray == r->info.rays)
			return lm_error_set(LM_ECORRUPT, "%s: scan %llu: %s", r->path,
					    (unsigned long long)index + 1, why);
		return lm_error_set(LM_ECORRUPT, "%s: scan %llu: ray %zu %s",
				    r->path, (unsigned long long)index + 1, ray, why);
	}
	return 0;
}

/* Checks and decodes scan r->next from its record p. */
static int decode(lm_scanset_reader *r, const unsigned char *p, lm_pose *pose,
		  float *ranges)
{
	lm_pose q;
	int rc = decode_checked(r, p, r->next, &q, ranges);

	if (rc < 0)
		return rc;
	*pose = q;
	r->next++;
	return 1;
}

static int short_read(const lm_scanset_reader *r)
{
	return lm_error_set(LM_EFORMAT, "%s: scan %llu of %llu: %s", r->path,
			    (unsigned long long)r->next + 1,
			    (unsigned long long)r->info.count,
			    ferror(r->f) ? strerror(errno) : "file truncated");
}

int lm__scanset_bin_next(lm_scanset_reader *r, lm_pose *pose, float *ranges)
{
	if (fread(r->rec, 1, record_size(r->info.rays), r->f) != record_size(r->info.rays))
		return short_read(r);
	return decode(r, r->rec, pose, ranges);
}

int lm__scanset_bin_block(lm_scanset_reader *r, lm_pose *poses, float *ranges,
			  size_t max, size_t *got)
{
	size_t size = record_size(r->info.rays), n = 0;
	uint64_t left = r->info.count - r->next;

	if (max > left)
		max = (size_t)left;
	/* Many records a call: one copy out of the stream for all of them. */
	if (!r->blk) {
		r->blk = malloc(BLOCK_RECORDS * size);
		if (!r->blk)
			return lm_error_set(LM_ENOMEM, "%s: out of memory", r->path);
	}
	while (n < max) {
		size_t want = max - n < BLOCK_RECORDS ? max - n : BLOCK_RECORDS;
		size_t k = fread(r->blk, size, want, r->f), i;

		for (i = 0; i < k; i++, n++) {
			lm_pose p;
			int rc = decode(r, r->blk + i * size, poses ? &poses[n] : &p,
					ranges + n * r->info.rays);

			if (rc < 0)
				return rc;
		}
		if (k < want)
			return short_read(r);
	}
	*got = n;
	return 0;
}

int lm__scanset_bin_raw_at(const lm_scanset_reader *r, uint64_t first, unsigned char *recs,
			   size_t max, size_t *got)
{
	size_t size = record_size(r->info.rays), want, done = 0;
	uint64_t left = first < r->info.count ? r->info.count - first : 0;
	off_t at = (off_t)(HEADER_SIZE + first * size);
	int fd = fileno(r->f);

	want = (max > left ? (size_t)left : max) * size;
	/* Straight into the caller's memory at the records' own offset: no
	 * stdio buffer between (a copy of every byte), no decoding, no
	 * position of the stream's moved, so that threads may share it. */
	while (done < want) {
		ssize_t k = pread(fd, recs + done, want - done, at + (off_t)done);

		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return lm_error_set(k < 0 ? LM_EIO : LM_EFORMAT, "%s: scan %llu of %llu: %s",
					    r->path, (unsigned long long)(first + done / size) + 1,
					    (unsigned long long)r->info.count,
					    k < 0 ? strerror(errno) : "file truncated");
		done += (size_t)k;
	}
	*got = want / size;
	return 0;
}

int lm__scanset_bin_check_at(const lm_scanset_reader *r, uint64_t index)
{
	unsigned char rec[24 + 4 * LM_SCAN_MAX_RAYS];
	float ranges[LM_SCAN_MAX_RAYS];
	size_t size = record_size(r->info.rays), done = 0;
	off_t at = (off_t)(HEADER_SIZE + index * size);
	lm_pose pose;

	if (r->info.rays > LM_SCAN_MAX_RAYS || index >= r->info.count)
		return lm_error_set(LM_EINVAL, "%s: no scan %llu", r->path,
				    (unsigned long long)index + 1);
	while (done < size) {
		ssize_t k = pread(fileno(r->f), rec + done, size - done, at + (off_t)done);

		if (k < 0 && errno == EINTR)
			continue;
		if (k <= 0)
			return lm_error_set(LM_EIO, "%s: scan %llu: %s", r->path,
					    (unsigned long long)index + 1,
					    k < 0 ? strerror(errno) : "file truncated");
		done += (size_t)k;
	}
	return decode_checked(r, rec, index, &pose, ranges);
}

size_t lm__scanset_bin_record_size(const lm_scanset_reader *r)
{
	return record_size(r->info.rays);
}

int lm__scanset_bin_world(lm_world **out, lm_scanset_reader *r)
{
	off_t at = ftello(r->f);
	lm_world *w = NULL;
	int rc;

	/* Read from where the block is, then back to the next scan. */
	if (at < 0 || fseeko(r->f, (off_t)r->world_off, SEEK_SET) != 0)
		return lm_error_set(LM_EIO, "%s: %s", r->path, strerror(errno));
	rc = lm__scanset_world_bin_read(&w, r->f, r->path, r->world_left);
	if (fseeko(r->f, at, SEEK_SET) != 0 && rc == 0)
		rc = lm_error_set(LM_EIO, "%s: %s", r->path, strerror(errno));
	if (rc < 0) {
		lm_world_free(w);
		return rc;
	}
	*out = w;
	return 0;
}

int lm__scanset_bin_rewind(lm_scanset_reader *r)
{
	if (fseeko(r->f, HEADER_SIZE, SEEK_SET) != 0)
		return lm_error_set(LM_EIO, "%s: cannot rewind: %s", r->path,
				    strerror(errno));
	return 0;
}
