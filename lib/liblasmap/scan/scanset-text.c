/* The text scan-set format: a keyword header, one line of ranges per
 * scan, then one pose line per scan. The writer keeps the pose lines in a
 * side file until close; the reader walks the file with two line readers,
 * one on the ranges and one on the poses. */
#include "config.h"

#include <errno.h>
#include <float.h>
#include <inttypes.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "scanset-private.h"

#define MAGIC "LASMAP-SCANSET"
enum { COUNT_WIDTH = 20 };

/* The shortest "%g" form that reads back as the same float, so that
 * text and binary convert into each other without loss. */
static int put_float(FILE *f, float v, const char *sep)
{
	char buf[32];
	int prec;

	if (v == INFINITY)
		return lm__fprintf(f, "%sinf", sep);
	for (prec = 6; prec < 9; prec++) {
		const char *end;
		double back;

		lm__snprintf(buf, sizeof(buf), "%.*g", prec, (double)v);
		if (lm__strtod(buf, &end, &back) == 0 && (float)back == v)
			break;
	}
	if (prec == 9)
		lm__snprintf(buf, sizeof(buf), "%.9g", (double)v);
	return lm__fprintf(f, "%s%s", sep, buf);
}

/* ------------------------------------------------------------ writer */

/* Keep the reason of the first failure: later calls change errno
 * (lm__fprint_double() clears it, rewind() may), and "No space left on
 * device" must not become "Success". */
static void note(int *e, int failed)
{
	if (failed && !*e)
		*e = errno ? errno : EIO;
}

int lm__scanset_text_begin(lm_scanset_writer *w)
{
	FILE *f = w->out.f;
	int e = 0;

	w->poses = tmpfile();
	if (!w->poses)
		return lm_error_set(LM_EIO, "%s: no temporary file for the poses: %s",
				    w->out.path, strerror(errno));
	setvbuf(f, NULL, _IOFBF, 1 << 20);
	note(&e, lm__fprintf(f, MAGIC " 1\nscans ") < 0);
	w->count_pos = ftell(f);
	note(&e, lm__fprintf(f, "%*d\nrays %zu\nstart_rad", COUNT_WIDTH, 0,
			     w->info.rays) < 0);
	note(&e, lm__fprint_double(f, " ", w->info.start_angle) < 0);
	note(&e, lm__fprintf(f, "\nstep_rad") < 0);
	note(&e, lm__fprint_double(f, " ", w->info.step) < 0);
	note(&e, lm__fprintf(f, "\nmax_range_m") < 0);
	note(&e, lm__fprint_double(f, " ", w->info.max_range) < 0);
	note(&e, fputc('\n', f) == EOF);
	note(&e, w->count_pos < 0);
	if (e)
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(e));
	return 0;
}

/* The end of the header, written with the first scan (or on close), so
 * that a world recorded before it goes in the header. */
static int body(lm_scanset_writer *w)
{
	int e = 0, rc;

	if (w->body)
		return 0;
	if (w->world && (rc = lm__scanset_world_text_write(w->out.f, w->world)) < 0)
		return rc == LM_EIO ? lm_error_set(LM_EIO, "%s: %s", w->out.path,
						   strerror(errno ? errno : EIO)) : rc;
	note(&e, lm__fprintf(w->out.f, "ranges\n") < 0);
	if (e)
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(e));
	w->body = 1;
	return 0;
}

int lm__scanset_text_add(lm_scanset_writer *w, const lm_pose *pose,
			 const float *ranges)
{
	size_t i;
	int e = 0, rc;

	if ((rc = body(w)) < 0)
		return rc;
	for (i = 0; i < w->info.rays && !e; i++)
		note(&e, put_float(w->out.f, ranges[i], i ? " " : "") < 0);
	note(&e, fputc('\n', w->out.f) == EOF);
	note(&e, lm__fprint_double(w->poses, "", pose->x) < 0);
	note(&e, lm__fprint_double(w->poses, " ", pose->y) < 0);
	note(&e, lm__fprint_double(w->poses, " ", pose->theta) < 0);
	note(&e, fputc('\n', w->poses) == EOF);
	if (e)
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(e));
	return 0;
}

int lm__scanset_text_finish(lm_scanset_writer *w)
{
	char buf[65536];
	size_t got;
	int e = 0, rc;

	if ((rc = body(w)) < 0)
		return rc;
	note(&e, lm__fprintf(w->out.f, "poses\n") < 0);
	note(&e, fflush(w->poses) != 0);
	rewind(w->poses);
	while (!e && (got = fread(buf, 1, sizeof(buf), w->poses)) > 0)
		note(&e, fwrite(buf, 1, got, w->out.f) != got);
	note(&e, ferror(w->poses) != 0);
	note(&e, fflush(w->out.f) != 0);
	note(&e, fseek(w->out.f, w->count_pos, SEEK_SET) != 0);
	note(&e, lm__fprintf(w->out.f, "%*" PRIu64, COUNT_WIDTH, w->count) < 0);
	if (e)
		return lm_error_set(LM_EIO, "%s: %s", w->out.path, strerror(e));
	return 0;
}

/* ------------------------------------------------------------ reader */

/* The next line that is not blank or a comment: 1, 0 at the end, < 0. */
static int next_line(lm__lines *l, char **line)
{
	int rc;

	while ((rc = lm__lines_next(l, line)) > 0 && lm__line_is_blank(*line))
		;
	if (rc > 0)
		while (**line == ' ' || **line == '\t')
			(*line)++;
	return rc;
}

/* A line that is exactly `word` (trailing blanks or a comment allowed). */
static int is_word(const char *line, const char *word)
{
	size_t n = strlen(word);

	return strncmp(line, word, n) == 0 && lm__line_is_blank(line + n);
}

static int header_value(lm__lines *l, const char *line, const char *key,
			double *out)
{
	const char *bad = NULL;
	size_t n = strlen(key), cnt;
	double v;

	if (lm__parse_doubles(line + n, &v, 1, &cnt, &bad) < 0 || cnt != 1)
		return lm_error_set(LM_EFORMAT, "%s:%zu: \"%s\" needs one number",
				    l->path, l->lineno, key);
	*out = v;
	return 0;
}

static int whole(double v, double max)
{
	return v >= 0.0 && v <= max && v == floor(v);
}

/* Read the header up to the "ranges" line. A world block is read into
 * *world when world is not NULL, else checked and skipped. */
static int read_header(lm__lines *l, lm_scanset_info *info, lm_world **world,
		       int *has_world)
{
	static const char *const keys[] = {
		"scans", "rays", "start_rad", "step_rad", "max_range_m"
	};
	double v[5];
	unsigned seen = 0;
	char *line;
	int rc, k;

	if ((rc = next_line(l, &line)) <= 0)
		return rc < 0 ? rc : lm_error_set(LM_EFORMAT, "%s: empty file",
						  l->path);
	if (strncmp(line, MAGIC, strlen(MAGIC)) != 0)
		return lm_error_set(LM_EFORMAT, "%s:%zu: not a scan set (no \""
				    MAGIC "\" header)", l->path, l->lineno);
	if (!is_word(line + strlen(MAGIC), " 1"))
		return lm_error_set(LM_EFORMAT, "%s:%zu: only version 1 is known",
				    l->path, l->lineno);
	*has_world = 0;
	while ((rc = next_line(l, &line)) > 0 && !is_word(line, "ranges")) {
		if (strncmp(line, "world", 5) == 0 && (line[5] == ' ' || line[5] == '\t')) {
			if (*has_world)
				return lm_error_set(LM_EFORMAT, "%s:%zu: \"world\" given twice",
						    l->path, l->lineno);
			if ((rc = lm__scanset_world_text_read(world, l, line)) < 0)
				return rc;
			*has_world = 1;
			continue;
		}
		for (k = 0; k < 5; k++) {
			size_t n = strlen(keys[k]);

			if (strncmp(line, keys[k], n) == 0 &&
			    (line[n] == ' ' || line[n] == '\t'))
				break;
		}
		if (k == 5)
			return lm_error_set(LM_EFORMAT, "%s:%zu: unknown header line",
					    l->path, l->lineno);
		if (seen & 1u << k)
			return lm_error_set(LM_EFORMAT, "%s:%zu: \"%s\" given twice",
					    l->path, l->lineno, keys[k]);
		if ((rc = header_value(l, line, keys[k], &v[k])) < 0)
			return rc;
		seen |= 1u << k;
	}
	if (rc < 0)
		return rc;
	if (rc == 0)
		return lm_error_set(LM_EFORMAT, "%s: no \"ranges\" line", l->path);
	for (k = 0; k < 5; k++)
		if (!(seen & 1u << k))
			return lm_error_set(LM_EFORMAT, "%s: header lacks \"%s\"",
					    l->path, keys[k]);
	if (!whole(v[0], 1e18))
		return lm_error_set(LM_EFORMAT, "%s: bad number of scans", l->path);
	if (!whole(v[1], LM_SCAN_MAX_RAYS))
		return lm_error_set(LM_EFORMAT, "%s: rays per scan must be 1..%d",
				    l->path, LM_SCAN_MAX_RAYS);
	info->count = (uint64_t)v[0];
	info->rays = (size_t)v[1];
	info->start_angle = v[2];
	info->step = v[3];
	info->max_range = v[4];
	if ((rc = lm__scanset_check_info(info, LM_EFORMAT, l->path)) < 0)
		return rc;
	return 1;
}

int lm__scanset_text_open(lm_scanset_reader *r)
{
	uint64_t lines = 0;
	char *line;
	int rc;

	/* The pose reader walks over the ranges once, counting them, and is
	 * left at the first pose; the range reader stops at the first scan. */
	if ((rc = lm__lines_open_as(&r->poses, r->in.path, r->path)) < 0)
		return rc;
	if ((rc = read_header(&r->poses, &r->info, r->world ? NULL : &r->world,
			      &r->has_world)) < 0)
		return rc;
	while ((rc = next_line(&r->poses, &line)) > 0 && !is_word(line, "poses"))
		lines++;
	if (rc < 0)
		return rc;
	if (rc == 0)
		return lm_error_set(LM_EFORMAT, "%s: no \"poses\" line (truncated?)",
				    r->path);
	if (lines != r->info.count)
		return lm_error_set(LM_ECORRUPT,
				    "%s: the header gives %llu scans but %llu lines of ranges follow",
				    r->path, (unsigned long long)r->info.count,
				    (unsigned long long)lines);
	if ((rc = lm__lines_open_as(&r->ranges, r->in.path, r->path)) < 0)
		return rc;
	if ((rc = read_header(&r->ranges, &r->info, NULL, &r->has_world)) < 0)
		return rc;
	if (!r->vals && !(r->vals = malloc(r->info.rays * sizeof(double))))
		return lm_error_set(LM_ENOMEM, "%s: out of memory", r->path);
	return 0;
}

static int bad_scan(lm_scanset_reader *r, int code, const lm__lines *l,
		    const char *what)
{
	return lm_error_set(code, "%s:%zu: scan %llu: %s", r->path,
			    l->lineno, (unsigned long long)r->next + 1, what);
}

int lm__scanset_text_next(lm_scanset_reader *r, lm_pose *pose, float *ranges)
{
	const lm_scanset_info *in = &r->info;
	const char *bad = NULL, *why;
	char *line, what[64];
	double p[3];
	size_t cnt, i;
	lm_pose q;
	int rc;

	if ((rc = next_line(&r->ranges, &line)) <= 0)
		return rc < 0 ? rc : bad_scan(r, LM_EFORMAT, &r->ranges, "missing");
	rc = lm__parse_doubles(line, r->vals, in->rays, &cnt, &bad);
	if (rc == LM_ERANGE || (rc == 0 && cnt != in->rays)) {
		lm__snprintf(what, sizeof(what), "expected %zu ranges", in->rays);
		return bad_scan(r, LM_EFORMAT, &r->ranges, what);
	}
	if (rc < 0)
		return bad_scan(r, LM_EFORMAT, &r->ranges, "a range is not a number");
	for (i = 0; i < in->rays; i++) {
		/* A finite value too large for a float is not "no echo". */
		if (isfinite(r->vals[i]) && !isfinite((float)r->vals[i]))
			r->vals[i] = FLT_MAX;
		ranges[i] = (float)r->vals[i];
	}
	if ((rc = next_line(&r->poses, &line)) <= 0)
		return rc < 0 ? rc : bad_scan(r, LM_EFORMAT, &r->poses, "no pose (truncated?)");
	rc = lm__parse_doubles(line, p, 3, &cnt, &bad);
	if (rc < 0 || cnt != 3)
		return bad_scan(r, LM_EFORMAT, &r->poses, "expected a pose \"x y theta\"");
	q.x = p[0];
	q.y = p[1];
	q.theta = p[2];
	if (lm__scanset_check_scan(in, &q, ranges, &i, &why) < 0) {
		if (i == in->rays)
			return bad_scan(r, LM_ECORRUPT, &r->poses, why);
		lm__snprintf(what, sizeof(what), "ray %zu %s", i, why);
		return bad_scan(r, LM_ECORRUPT, &r->ranges, what);
	}
	/* After the last scan only blank lines and comments may follow. */
	if (r->next + 1 == in->count) {
		if ((rc = next_line(&r->poses, &line)) < 0)
			return rc;
		if (rc > 0)
			return lm_error_set(LM_ECORRUPT,
					    "%s:%zu: more pose lines than the %llu scans",
					    r->path, r->poses.lineno,
					    (unsigned long long)in->count);
	}
	*pose = q;
	r->next++;
	return 1;
}

void lm__scanset_text_close(lm_scanset_reader *r)
{
	if (r->ranges.gz)
		lm__lines_close(&r->ranges);
	if (r->poses.gz)
		lm__lines_close(&r->poses);
	free(r->vals);
	r->vals = NULL;
}

int lm__scanset_text_world(lm_world **out, lm_scanset_reader *r)
{
	return lm_world_copy(out, r->world);
}
