/* Scan files: the original's point format and the polar format. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-io.h"
#include "scan-private.h"

static const char *status_word[] = {
	NULL, "max", "none", "dazzle", "filtered"
};

static int word_status(const char *tok, size_t len)
{
	int i;

	for (i = 1; i <= LM_RAY_FILTERED; i++)
		if (strlen(status_word[i]) == len &&
		    strncmp(tok, status_word[i], len) == 0)
			return i;
	return -1;
}

static int read_points(lm_scan **out, lm__lines *r, char *line)
{
	lm_point *pts;
	size_t n = 0;
	int rc;

	pts = malloc(LM_SCAN_MAX_RAYS * sizeof(*pts));
	if (!pts)
		return lm_error_set(LM_ENOMEM, "out of memory");
	do {
		double v[2];
		size_t cnt;
		const char *bad = NULL;

		if (lm__line_is_blank(line))
			continue;
		rc = lm__parse_doubles(line, v, 2, &cnt, &bad);
		if (rc == LM_ERANGE || (rc == 0 && cnt != 2)) {
			rc = lm_error_set(LM_EFORMAT,
					  "%s:%zu: expected two numbers \"x y\"",
					  r->path, r->lineno);
			goto out;
		}
		if (rc < 0) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: not a number: \"%.20s\"",
					  r->path, r->lineno, bad);
			goto out;
		}
		if (!isfinite(v[0]) || !isfinite(v[1])) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: coordinates must be finite",
					  r->path, r->lineno);
			goto out;
		}
		if (!(hypot(v[0], v[1]) <= LM_SCAN_RANGE_LIMIT_M)) {
			rc = lm_error_set(LM_EFORMAT,
					  "%s:%zu: the point lies beyond the %g m a scan can hold",
					  r->path, r->lineno, LM_SCAN_RANGE_LIMIT_M);
			goto out;
		}
		if (n == LM_SCAN_MAX_RAYS) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: more than %d points",
					  r->path, r->lineno, LM_SCAN_MAX_RAYS);
			goto out;
		}
		pts[n].x = v[0];
		pts[n].y = v[1];
		n++;
	} while ((rc = lm__lines_next(r, &line)) > 0);
	if (rc < 0)
		goto out;
	if (n == 0) {
		rc = lm_error_set(LM_EFORMAT, "%s: no points", r->path);
		goto out;
	}
	rc = lm_scan_new_points(out, pts, n);
out:
	free(pts);
	return rc;
}

static int parse_readings(lm_scan *s, const char *line, const lm__lines *r)
{
	const char *p = line;
	size_t n = 0;

	for (;;) {
		const char *tok, *e;
		double v;
		int st;

		while (*p == ' ' || *p == '\t')
			p++;
		if (*p == '\0' || *p == '#')
			break;
		tok = p;
		while (*p && *p != ' ' && *p != '\t' && *p != '#')
			p++;
		if (n == s->n)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: more than the %zu readings the header gives",
					    r->path, r->lineno, s->n);
		st = word_status(tok, (size_t)(p - tok));
		if (st > 0) {
			s->range[n] = st == LM_RAY_OUT_OF_RANGE ? s->max_range : 0.0;
			lm_scan_invalidate(s, n, (lm_ray_status)st);
		} else if (lm__strtod(tok, &e, &v) == 0 && e == p && !isnan(v)) {
			if (v < 0.0)
				return lm_error_set(LM_EFORMAT,
						    "%s:%zu: reading %zu is negative",
						    r->path, r->lineno, n + 1);
			lm_scan_set_range(s, n, v);
		} else {
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: reading %zu is not a number: \"%.*s\"",
					    r->path, r->lineno, n + 1,
					    (int)((p - tok) > 20 ? 20 : (p - tok)), tok);
		}
		n++;
	}
	if (n != s->n)
		return lm_error_set(LM_EFORMAT,
				    "%s:%zu: expected %zu readings, found %zu",
				    r->path, r->lineno, s->n, n);
	return 0;
}

static int read_polar(lm_scan **out, lm__lines *r, const char *header)
{
	double h[4];
	size_t cnt;
	const char *bad = NULL;
	lm_scan *s = NULL;
	char *line;
	int rc, got = 0;

	rc = lm__parse_doubles(header + 5, h, 4, &cnt, &bad);
	if (rc < 0 || cnt != 4)
		return lm_error_set(LM_EFORMAT,
				    "%s:%zu: expected \"POLAR N START_DEG STEP_DEG MAX_RANGE_M\"",
				    r->path, r->lineno);
	if (h[0] != floor(h[0]) || h[0] < 1 || h[0] > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EFORMAT, "%s:%zu: N must be a whole number 1..%d",
				    r->path, r->lineno, LM_SCAN_MAX_RAYS);
	if (!isfinite(h[1]))
		return lm_error_set(LM_EFORMAT,
				    "%s:%zu: the start angle must be a finite number, not %g",
				    r->path, r->lineno, h[1]);
	if (!(h[2] > 0.0) || !isfinite(h[2]) || !(h[3] > 0.0) || !isfinite(h[3]))
		return lm_error_set(LM_EFORMAT,
				    "%s:%zu: the step and maximum range must be positive",
				    r->path, r->lineno);
	if ((rc = lm_scan_new(&s, (size_t)h[0], LM_DEG2RAD(h[1]), LM_DEG2RAD(h[2]),
			      h[3])) < 0)
		return rc;
	while ((rc = lm__lines_next(r, &line)) > 0) {
		if (lm__line_is_blank(line))
			continue;
		if (got) {
			rc = lm_error_set(LM_EFORMAT,
					  "%s:%zu: the readings must be on one line",
					  r->path, r->lineno);
			goto fail;
		}
		if ((rc = parse_readings(s, line, r)) < 0)
			goto fail;
		got = 1;
	}
	if (rc < 0)
		goto fail;
	if (!got) {
		rc = lm_error_set(LM_EFORMAT, "%s: no readings after the header",
				  r->path);
		goto fail;
	}
	*out = s;
	return 0;
fail:
	lm_scan_free(s);
	return rc;
}

int lm_scan_load(lm_scan **out, const char *path, lm_scan_format format)
{
	lm__lines r;
	char *line;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no file given");
	if ((rc = lm__lines_open(&r, path)) < 0)
		return rc;
	while ((rc = lm__lines_next(&r, &line)) > 0 && lm__line_is_blank(line))
		;
	if (rc == 0)
		rc = lm_error_set(LM_EFORMAT, "%s: empty file", path);
	if (rc < 0)
		goto out;
	while (*line == ' ' || *line == '\t')
		line++;
	if (strncmp(line, "POLAR", 5) == 0 &&
	    (line[5] == ' ' || line[5] == '\t')) {
		if (format == LM_SCAN_FORMAT_POINTS)
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: a polar scan, not points",
					  path, r.lineno);
		else
			rc = read_polar(out, &r, line);
	} else if (format == LM_SCAN_FORMAT_POLAR) {
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: expected a POLAR header",
				  path, r.lineno);
	} else {
		rc = read_points(out, &r, line);
	}
out:
	lm__lines_close(&r);
	return rc;
}

static int write_points(FILE *f, const lm_scan *s)
{
	size_t i;

	for (i = 0; i < s->n; i++)
		if (s->status[i] == LM_RAY_VALID &&
		    lm__fprintf(f, "%.6f %.6f\n", s->point[i].x, s->point[i].y) < 0)
			return LM_EIO;
	return 0;
}

/* Copies what @path holds into @to, ending it with a newline; a missing
 * file copies nothing. */
static int copy_old(FILE *to, const char *path)
{
	FILE *old = fopen(path, "rb");
	char buf[65536];
	size_t got;
	int last = '\n', failed;

	if (!old)
		return errno == ENOENT ? 0 : -1;
	while ((got = fread(buf, 1, sizeof(buf), old)) > 0) {
		if (fwrite(buf, 1, got, to) != got)
			break;
		last = buf[got - 1];
	}
	failed = ferror(old) || ferror(to);
	fclose(old);
	if (!failed && last != '\n' && fputc('\n', to) == EOF)
		failed = 1;
	return failed ? -1 : 0;
}

/* The scan's points into @path, after what it holds when @append. */
static int put_points(const lm_scan *s, const char *path, int append)
{
	lm__wfile w;
	int rc;

	if (!s || !path)
		return lm_error_set(LM_EINVAL, "no scan or file given");
	if ((rc = lm__wfile_open(&w, path)) < 0)
		return rc;
	if ((append && copy_old(w.f, path) < 0) || write_points(w.f, s) < 0) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
		lm__wfile_abort(&w);
		return rc;
	}
	return lm__wfile_commit(&w);
}

int lm_scan_save_points(const lm_scan *s, const char *path)
{
	return put_points(s, path, 0);
}

int lm_scan_append_points(const lm_scan *s, const char *path)
{
	return put_points(s, path, 1);
}

int lm_scan_save_polar(const lm_scan *s, const char *path)
{
	lm__wfile w;
	size_t i;
	int rc, bad = 0;

	if (!s || !path)
		return lm_error_set(LM_EINVAL, "no scan or file given");
	if (!s->polar)
		return lm_error_set(LM_EINVAL, "%s: a point scan has no polar form",
				    path);
	if ((rc = lm__wfile_open(&w, path)) < 0)
		return rc;
	bad |= lm__fprintf(w.f, "POLAR %zu %.9g %.9g %.9g\n", s->n,
			   LM_RAD2DEG(s->start_angle), LM_RAD2DEG(s->step),
			   s->max_range) < 0;
	for (i = 0; i < s->n && !bad; i++) {
		const char *sep = i ? " " : "";

		if (s->status[i] == LM_RAY_VALID)
			bad |= lm__fprintf(w.f, "%s%.6g", sep, s->range[i]) < 0;
		else
			bad |= lm__fprintf(w.f, "%s%s", sep,
					   status_word[s->status[i]]) < 0;
	}
	bad |= fputc('\n', w.f) == EOF;
	if (bad) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
		lm__wfile_abort(&w);
		return rc;
	}
	return lm__wfile_commit(&w);
}
