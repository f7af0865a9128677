/* The scan-set reader and writer objects, shared by the format-neutral
 * layer (scanset.c) and the two formats (scanset-bin.c, scanset-text.c).
 * Not installed. */
#ifndef LM_SCANSET_PRIVATE_H
#define LM_SCANSET_PRIVATE_H

#include <stdio.h>

#include "lasmap/scanset.h"
#include "lasmap/world.h"
#include "lm-io.h"

struct lm_scanset_writer {
	lm_scanset_format format;
	lm_scanset_info info;
	lm__wfile out;
	uint64_t count;
	int failed;           /* an add failed: close must not commit */
	unsigned char *rec;   /* binary: one encoded scan */
	FILE *poses;          /* text: pose lines, appended on close */
	long count_pos;       /* text: offset of the fixed-width count */
	lm_world *world;      /* the world to record, or NULL */
	int body;             /* text: the "ranges" line is written */
};

struct lm_scanset_reader {
	lm_scanset_format format;
	lm_scanset_info info;
	char *path;
	lm__input in;         /* what is opened: path, or a pipe's copy */
	uint64_t next;        /* index of the next scan (0-based) */
	FILE *f;              /* binary */
	unsigned char *rec;   /* binary: one encoded scan */
	unsigned char *blk;   /* binary: records read a block at a time */
	lm__lines ranges;     /* text: at the next line of ranges */
	lm__lines poses;      /* text: at the next pose line */
	double *vals;         /* text: one parsed line */
	int has_world;        /* the set records a world */
	uint64_t world_off;   /* binary: offset of the world block */
	uint64_t world_left;  /* binary: bytes from there to the end */
	lm_world *world;      /* text: the world, read with the header */
};

/* Header checks shared by both formats: 0, or @p code with a detail that
 * starts with `where`. */
int lm__scanset_check_info(const lm_scanset_info *info, int code,
			   const char *where);

/* 0 if the pose is finite and every range in [0, max] or +inf; else
 * LM_EINVAL with *ray = the bad ray (or info->rays for the pose) and *why
 * a short reason. */
int lm__scanset_check_scan(const lm_scanset_info *info, const lm_pose *pose,
			   const float *ranges, size_t *ray, const char **why);

/* Binary format (scanset-bin.c). */
int lm__scanset_bin_begin(lm_scanset_writer *w);
int lm__scanset_bin_add(lm_scanset_writer *w, const lm_pose *pose,
			const float *ranges);
int lm__scanset_bin_finish(lm_scanset_writer *w);
int lm__scanset_bin_open(lm_scanset_reader *r);
/* Up to max scans into poses[] (or none when NULL) and ranges[]; *got
 * of them. */
int lm__scanset_bin_block(lm_scanset_reader *r, lm_pose *poses, float *ranges,
			  size_t max, size_t *got);
int lm__scanset_bin_next(lm_scanset_reader *r, lm_pose *pose, float *ranges);
/* Up to max records from scan `first` (0-based), as the file holds them
 * (lm__scanset_bin_record_size() bytes each: 3 float64 of pose, then the
 * float32 ranges, little-endian), into recs; *got of them. Unchecked:
 * the caller checks every record it uses, the way
 * lm__scanset_check_scan() does, and reports a bad one through
 * lm__scanset_bin_check_at(). For readers that fuse the decoding into
 * their own pass over the ranges (the PCA build). It does not move the
 * reader, and threads may call it at once on one reader. */
int lm__scanset_bin_raw_at(const lm_scanset_reader *r, uint64_t first, unsigned char *recs,
			   size_t max, size_t *got);
/* 0 if the record of scan `index` (0-based), read again from the file,
 * passes the reader's checks; else LM_ECORRUPT, the detail naming the
 * scan and the ray (or LM_EIO). */
int lm__scanset_bin_check_at(const lm_scanset_reader *r, uint64_t index);
size_t lm__scanset_bin_record_size(const lm_scanset_reader *r);
int lm__scanset_bin_rewind(lm_scanset_reader *r);
int lm__scanset_bin_world(lm_world **out, lm_scanset_reader *r);

/* The world a set carries (scanset-world.c). Binary: a block of
 * LM__SCANSET_WORLD_HEADER bytes (magic "LMSSWRLD", uint32 width and
 * height, float64 resolution and origin x y theta, uint64 length L), then
 * L bytes of zlib-compressed cells; `left` is the bytes from the block to
 * the end of the file, which must be exactly the block. Text: the line
 * "world W H RES X Y THETA" (already read, in `line`), then H lines of W
 * cells; out NULL = check and skip. */
#define LM__SCANSET_WORLD_HEADER 56
int lm__scanset_world_bin_write(FILE *f, const lm_world *w, const char *path);
int lm__scanset_world_bin_check(FILE *f, const char *path, uint64_t left);
int lm__scanset_world_bin_read(lm_world **out, FILE *f, const char *path, uint64_t left);
int lm__scanset_world_text_write(FILE *f, const lm_world *w);
int lm__scanset_world_text_read(lm_world **out, lm__lines *l, const char *line);

/* Text format (scanset-text.c). */
int lm__scanset_text_begin(lm_scanset_writer *w);
int lm__scanset_text_add(lm_scanset_writer *w, const lm_pose *pose,
			 const float *ranges);
int lm__scanset_text_finish(lm_scanset_writer *w);
int lm__scanset_text_open(lm_scanset_reader *r);
int lm__scanset_text_next(lm_scanset_reader *r, lm_pose *pose, float *ranges);
void lm__scanset_text_close(lm_scanset_reader *r);
int lm__scanset_text_world(lm_world **out, lm_scanset_reader *r);

#endif
