/* The scan-set reader and writer objects, shared by the format-neutral
 * layer (scanset.c) and the two formats (scanset-bin.c, scanset-text.c).
 * Not installed. */
#ifndef LM_SCANSET_PRIVATE_H
#define LM_SCANSET_PRIVATE_H

#include <stdio.h>

#include "lasmap/scanset.h"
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
};

struct lm_scanset_reader {
	lm_scanset_format format;
	lm_scanset_info info;
	char *path;
	lm__input in;         /* what is opened: path, or a pipe's copy */
	uint64_t next;        /* index of the next scan (0-based) */
	FILE *f;              /* binary */
	unsigned char *rec;   /* binary: one encoded scan */
	lm__lines ranges;     /* text: at the next line of ranges */
	lm__lines poses;      /* text: at the next pose line */
	double *vals;         /* text: one parsed line */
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
int lm__scanset_bin_next(lm_scanset_reader *r, lm_pose *pose, float *ranges);
int lm__scanset_bin_rewind(lm_scanset_reader *r);

/* Text format (scanset-text.c). */
int lm__scanset_text_begin(lm_scanset_writer *w);
int lm__scanset_text_add(lm_scanset_writer *w, const lm_pose *pose,
			 const float *ranges);
int lm__scanset_text_finish(lm_scanset_writer *w);
int lm__scanset_text_open(lm_scanset_reader *r);
int lm__scanset_text_next(lm_scanset_reader *r, lm_pose *pose, float *ranges);
void lm__scanset_text_close(lm_scanset_reader *r);

#endif
