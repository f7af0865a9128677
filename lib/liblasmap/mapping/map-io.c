/* The map file (docs/formats.md, "LasMap map file"): a line-oriented,
 * versioned text format that keeps every reading and ray status. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/map.h"
#include "lm-io.h"
#include "scan-private.h"

#define MAGIC "LASMAP-MAP"

/* ------------------------------------------------------------ writing */

static int put_pose(FILE *f, const char *kw, const lm_pose *p)
{
	int bad = fputs(kw, f) == EOF;

	bad |= lm__fprint_double(f, " ", p->x) < 0;
	bad |= lm__fprint_double(f, " ", p->y) < 0;
	bad |= lm__fprint_double(f, " ", p->theta) < 0;
	bad |= fputc('\n', f) == EOF;
	return bad ? LM_EIO : 0;
}

static int put_scan(FILE *f, size_t idx, const lm_scan *s, const lm_pose *pose)
{
	lm_pose sp = s->pose;
	int bad = 0;
	size_t i;

	if (s->polar) {
		bad |= lm__fprintf(f, "SCAN %zu POLAR %zu", idx, s->n) < 0;
		bad |= lm__fprint_double(f, " ", s->start_angle) < 0;
		bad |= lm__fprint_double(f, " ", s->step) < 0;
	} else {
		bad |= lm__fprintf(f, "SCAN %zu POINTS %zu", idx, s->n) < 0;
	}
	bad |= lm__fprint_double(f, " ", s->max_range) < 0;
	bad |= fputc('\n', f) == EOF;
	bad |= put_pose(f, "POSE", pose) < 0;
	bad |= put_pose(f, "SCAN_POSE", &sp) < 0;
	bad |= lm__fprint_double(f, "TIME ", s->timestamp) < 0;
	bad |= fputs(s->polar ? "\nRANGES" : "\nXY", f) == EOF;
	for (i = 0; i < s->n && !bad; i++) {
		if (s->polar) {
			bad |= lm__fprint_double(f, " ", s->range[i]) < 0;
		} else {
			bad |= lm__fprint_double(f, " ", s->point[i].x) < 0;
			bad |= lm__fprint_double(f, " ", s->point[i].y) < 0;
		}
	}
	bad |= fputs("\nSTATUS ", f) == EOF;
	for (i = 0; i < s->n && !bad; i++)
		bad |= fputc('0' + s->status[i], f) == EOF;
	bad |= fputc('\n', f) == EOF;
	return bad ? LM_EIO : 0;
}

int lm_map_save(const lm_map *m, const char *path)
{
	lm__wfile w;
	size_t i, n;
	int rc, bad = 0;

	if (!m || !path)
		return lm_error_set(LM_EINVAL, "no map or file given");
	if ((rc = lm__wfile_open(&w, path)) < 0)
		return rc;
	n = lm_map_count(m);
	bad |= lm__fprintf(w.f, MAGIC " %d\n"
			   "# LasMap map file, see docs/formats.md: one SCAN block per scan,\n"
			   "# poses in metres and radians, readings in metres.\n"
			   "SCANS %zu\n", LM_MAP_FILE_VERSION, n) < 0;
	for (i = 0; i < n && !bad; i++) {
		lm_pose p = lm_map_pose(m, i);

		bad |= put_scan(w.f, i, lm_map_scan(m, i), &p) < 0;
	}
	bad |= fputs("END\n", w.f) == EOF;
	if (bad) {
		rc = lm_error_set(LM_EIO, "%s: %s", path, strerror(errno ? errno : EIO));
		lm__wfile_abort(&w);
		return rc;
	}
	return lm__wfile_commit(&w);
}

/* ------------------------------------------------------------ reading */

typedef struct reader {
	lm__lines r;
	const char *path;
} reader;

static const char *skip_blanks(const char *p)
{
	while (*p == ' ' || *p == '\t')
		p++;
	return p;
}

static int at_end(const char *p)
{
	p = skip_blanks(p);
	return *p == '\0' || *p == '#';
}

/* The next line that is not blank or a comment; running out of lines
 * means the file was cut short. */
static int next_line(reader *rd, char **line, const char *expected)
{
	int rc;

	while ((rc = lm__lines_next(&rd->r, line)) > 0)
		if (!lm__line_is_blank(*line))
			return 0;
	if (rc < 0)
		return rc;
	return lm_error_set(LM_EFORMAT, "%s:%zu: truncated: expected %s",
			    rd->path, rd->r.lineno + 1, expected);
}

/* The line must start with keyword @kw; *rest is what follows it. */
static int keyword(reader *rd, const char *line, const char *kw,
		   const char **rest)
{
	size_t len = strlen(kw);

	line = skip_blanks(line);
	if (strncmp(line, kw, len) != 0 ||
	    (line[len] != ' ' && line[len] != '\t' && line[len] != '\0'))
		return lm_error_set(LM_EFORMAT, "%s:%zu: expected %s, found \"%.20s\"",
				    rd->path, rd->r.lineno, kw, line);
	*rest = line + len;
	return 0;
}

static const char *token_end(const char *p)
{
	while (*p && *p != ' ' && *p != '\t' && *p != '#')
		p++;
	return p;
}

/* Exactly @n numbers; with @finite, NaN and infinities are refused. */
static int numbers(reader *rd, const char **pp, double *out, size_t n,
		   const char *what, int finite)
{
	const char *p = *pp;
	size_t i;

	for (i = 0; i < n; i++) {
		const char *tok = skip_blanks(p), *end = token_end(tok), *e;
		int rc;

		if (tok == end)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: %s: expected %zu numbers, found %zu",
					    rd->path, rd->r.lineno, what, n, i);
		rc = lm__strtod(tok, &e, &out[i]);
		if (rc < 0 || e != end)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: %s: %s: \"%.*s\"", rd->path,
					    rd->r.lineno, what,
					    rc == LM_ERANGE ? "number out of range" :
					    "not a number",
					    (int)(end - tok > 24 ? 24 : end - tok), tok);
		if (finite && !isfinite(out[i]))
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: %s: value %zu is not finite",
					    rd->path, rd->r.lineno, what, i + 1);
		p = end;
	}
	*pp = p;
	return 0;
}

/* A whole number in [0, max]. */
static int count(reader *rd, const char **pp, size_t max, size_t *out,
		 const char *what)
{
	const char *tok = skip_blanks(*pp), *end = token_end(tok), *q;
	size_t v = 0;

	if (tok == end)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s is missing",
				    rd->path, rd->r.lineno, what);
	for (q = tok; q < end; q++) {
		if (*q < '0' || *q > '9' || v > (max - (size_t)(*q - '0')) / 10)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: %s must be a whole number up to %zu: \"%.*s\"",
					    rd->path, rd->r.lineno, what, max,
					    (int)(end - tok > 24 ? 24 : end - tok), tok);
		v = v * 10 + (size_t)(*q - '0');
	}
	*out = v;
	*pp = end;
	return 0;
}

static int line_done(reader *rd, const char *p, const char *what)
{
	if (!at_end(p))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: unexpected \"%.20s\"",
				    rd->path, rd->r.lineno, what, skip_blanks(p));
	return 0;
}

static int read_header(reader *rd, size_t *nscans)
{
	const char *rest;
	char *line;
	size_t version;
	int rc;

	if ((rc = next_line(rd, &line, "the " MAGIC " header")) < 0)
		return rc;
	if (keyword(rd, line, MAGIC, &rest) < 0)
		return lm_error_set(LM_EFORMAT, "%s:%zu: not a LasMap map file "
				    "(no " MAGIC " header)", rd->path, rd->r.lineno);
	if ((rc = count(rd, &rest, 1000000, &version, "the format version")) < 0 ||
	    (rc = line_done(rd, rest, MAGIC)) < 0)
		return rc;
	if (version != LM_MAP_FILE_VERSION)
		return lm_error_set(LM_EUNSUPPORTED,
				    "%s:%zu: map format version %zu is not supported "
				    "(this library reads version %d)", rd->path,
				    rd->r.lineno, version, LM_MAP_FILE_VERSION);
	if ((rc = next_line(rd, &line, "SCANS")) < 0 ||
	    (rc = keyword(rd, line, "SCANS", &rest)) < 0 ||
	    (rc = count(rd, &rest, (size_t)-1, nscans, "the number of scans")) < 0)
		return rc;
	return line_done(rd, rest, "SCANS");
}

static int read_pose(reader *rd, const char *kw, lm_pose *out)
{
	const char *rest;
	char *line;
	double v[3];
	int rc;

	if ((rc = next_line(rd, &line, kw)) < 0 ||
	    (rc = keyword(rd, line, kw, &rest)) < 0 ||
	    (rc = numbers(rd, &rest, v, 3, kw, 1)) < 0 ||
	    (rc = line_done(rd, rest, kw)) < 0)
		return rc;
	out->x = v[0];
	out->y = v[1];
	out->theta = v[2];
	return 0;
}

/* The geometry line "SCAN i POLAR n start step max" or
 * "SCAN i POINTS n max"; builds the empty scan. */
static int read_scan_line(reader *rd, size_t idx, lm_scan **out)
{
	const char *rest, *kind;
	char *line;
	size_t i, n;
	double g[3];
	int rc, polar;

	if ((rc = next_line(rd, &line, "SCAN")) < 0 ||
	    (rc = keyword(rd, line, "SCAN", &rest)) < 0 ||
	    (rc = count(rd, &rest, (size_t)-1, &i, "the scan index")) < 0)
		return rc;
	if (i != idx)
		return lm_error_set(LM_EFORMAT, "%s:%zu: expected SCAN %zu, found SCAN %zu",
				    rd->path, rd->r.lineno, idx, i);
	kind = skip_blanks(rest);
	polar = strncmp(kind, "POLAR", 5) == 0 && (kind[5] == ' ' || kind[5] == '\t');
	if (!polar && !(strncmp(kind, "POINTS", 6) == 0 &&
			(kind[6] == ' ' || kind[6] == '\t')))
		return lm_error_set(LM_EFORMAT, "%s:%zu: scan kind must be POLAR or POINTS",
				    rd->path, rd->r.lineno);
	rest = kind + (polar ? 5 : 6);
	if ((rc = count(rd, &rest, LM_SCAN_MAX_RAYS, &n, "the number of rays")) < 0 ||
	    (rc = numbers(rd, &rest, g, polar ? 3 : 1, "SCAN", 1)) < 0 ||
	    (rc = line_done(rd, rest, "SCAN")) < 0)
		return rc;
	if (n == 0)
		return lm_error_set(LM_EFORMAT, "%s:%zu: a scan needs at least one ray",
				    rd->path, rd->r.lineno);
	if (polar && !(g[1] > 0.0))
		return lm_error_set(LM_EFORMAT, "%s:%zu: the angular step must be positive",
				    rd->path, rd->r.lineno);
	if (!(g[polar ? 2 : 0] > 0.0))
		return lm_error_set(LM_EFORMAT, "%s:%zu: the maximum range must be positive",
				    rd->path, rd->r.lineno);
	if (polar)
		return lm_scan_new(out, n, g[0], g[1], g[2]);
	/* A point scan: lm_scan_new_points() needs finite points, which the
	 * XY line fills in later. */
	{
		lm_point *zero = calloc(n, sizeof(*zero));

		if (!zero)
			return lm_error_set(LM_ENOMEM, "out of memory");
		rc = lm_scan_new_points(out, zero, n);
		free(zero);
		if (rc == 0)
			(*out)->max_range = fmin(g[0], LM_SCAN_RANGE_LIMIT_M);
		return rc;
	}
}

static int read_status(reader *rd, lm_scan *s)
{
	const char *rest, *p;
	char *line;
	size_t i;
	int rc;

	if ((rc = next_line(rd, &line, "STATUS")) < 0 ||
	    (rc = keyword(rd, line, "STATUS", &rest)) < 0)
		return rc;
	p = skip_blanks(rest);
	for (i = 0; i < s->n; i++, p++) {
		if (*p < '0' || *p > '0' + LM_RAY_FILTERED)
			return lm_error_set(LM_EFORMAT,
					    "%s:%zu: STATUS: expected %zu digits 0-%d, "
					    "ray %zu is '%c'", rd->path, rd->r.lineno,
					    s->n, LM_RAY_FILTERED, i + 1,
					    *p ? *p : ' ');
		s->status[i] = (unsigned char)(*p - '0');
	}
	return line_done(rd, p, "STATUS");
}

/* Readings (polar) or points (point scan); checked against the status
 * line that follows. */
static int read_rays(reader *rd, lm_scan *s)
{
	const char *kw = s->polar ? "RANGES" : "XY", *rest;
	size_t lineno, i, nv = s->polar ? s->n : 2 * s->n;
	double *v;
	char *line;
	int rc;

	if ((rc = next_line(rd, &line, kw)) < 0 ||
	    (rc = keyword(rd, line, kw, &rest)) < 0)
		return rc;
	v = malloc(nv * sizeof(*v));
	if (!v)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = numbers(rd, &rest, v, nv, kw, 0)) < 0 ||
	    (rc = line_done(rd, rest, kw)) < 0)
		goto out;
	lineno = rd->r.lineno;
	if ((rc = read_status(rd, s)) < 0)
		goto out;
	for (i = 0; i < s->n; i++) {
		int valid = s->status[i] == LM_RAY_VALID;

		if (s->polar) {
			s->range[i] = v[i];
			if (valid && !(v[i] > 0.0 && v[i] < s->max_range)) {
				rc = lm_error_set(LM_EFORMAT,
						  "%s:%zu: ray %zu is valid but its reading "
						  "is not in (0, %g) m", rd->path, lineno,
						  i + 1, s->max_range);
				goto out;
			}
			continue;
		}
		s->point[i].x = valid ? v[2 * i] : NAN;
		s->point[i].y = valid ? v[2 * i + 1] : NAN;
		s->range[i] = hypot(s->point[i].x, s->point[i].y);
		if (valid && !(isfinite(s->range[i]) && s->range[i] < s->max_range)) {
			rc = lm_error_set(LM_EFORMAT,
					  "%s:%zu: point %zu is valid but not finite and "
					  "within the maximum range", rd->path, lineno, i + 1);
			goto out;
		}
	}
	lm_scan_reset_points(s);
out:
	free(v);
	return rc;
}

static int read_scan(reader *rd, size_t idx, lm_map *m)
{
	lm_scan *s = NULL;
	lm_pose pose, sp;
	const char *rest;
	char *line;
	double t;
	int rc;

	if ((rc = read_scan_line(rd, idx, &s)) < 0)
		return rc;
	if ((rc = read_pose(rd, "POSE", &pose)) < 0 ||
	    (rc = read_pose(rd, "SCAN_POSE", &sp)) < 0 ||
	    (rc = next_line(rd, &line, "TIME")) < 0 ||
	    (rc = keyword(rd, line, "TIME", &rest)) < 0 ||
	    (rc = numbers(rd, &rest, &t, 1, "TIME", 1)) < 0 ||
	    (rc = line_done(rd, rest, "TIME")) < 0 ||
	    (rc = read_rays(rd, s)) < 0)
		goto out;
	lm_scan_set_pose(s, &sp);
	lm_scan_set_timestamp(s, t);
	rc = lm_map_add(m, s, &pose);
out:
	lm_scan_free(s);
	return rc;
}

int lm_map_load(lm_map **out, const char *path)
{
	reader rd;
	lm_map *m = NULL;
	const char *rest;
	char *line;
	size_t i, n;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no file given");
	rd.path = path;
	if ((rc = lm__lines_open(&rd.r, path)) < 0)
		return rc;
	if ((rc = read_header(&rd, &n)) < 0 || (rc = lm_map_new(&m)) < 0)
		goto out;
	for (i = 0; i < n; i++)
		if ((rc = read_scan(&rd, i, m)) < 0)
			goto out;
	if ((rc = next_line(&rd, &line, "END")) < 0)
		goto out;
	if (keyword(&rd, line, "END", &rest) < 0) {
		rc = lm_error_set(LM_EFORMAT, "%s:%zu: expected END after %zu scans",
				  path, rd.r.lineno, n);
		goto out;
	}
	if ((rc = line_done(&rd, rest, "END")) < 0)
		goto out;
	while ((rc = lm__lines_next(&rd.r, &line)) > 0)
		if (!lm__line_is_blank(line)) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: data after END",
					  path, rd.r.lineno);
			goto out;
		}
out:
	lm__lines_close(&rd.r);
	if (rc < 0) {
		lm_map_free(m);
		return rc;
	}
	*out = m;
	return 0;
}
