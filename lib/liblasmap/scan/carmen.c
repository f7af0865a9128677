/* CARMEN log reader. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/carmen.h"
#include "lasmap/errors.h"
#include "lm-io.h"
#include "scan-private.h"

struct lm_carmen_reader {
	lm__lines lines;
	lm_carmen_options o;
	lm_scan *scan;
	/* The scan's geometry as the log gave it, and its rays' cosines and
	 * sines (lm__scan_bearings()): a log's scans share one, so the scan
	 * and the table serve every record (the scan is only lent until the
	 * next one). */
	size_t n;
	double start, step, maxr;
	double *cs;
	char *path;
	/* lm_carmen_survey(): the record's largest valid reading, and no
	 * scan built; NULL for lm_carmen_next(). */
	double *largest;
};

/* parts 0: the whole log. */
static int open_reader(lm_carmen_reader **out, const char *path,
		       const lm_carmen_options *options, unsigned part, unsigned parts)
{
	static const lm_carmen_options defaults = LM_CARMEN_OPTIONS_INIT;
	lm_carmen_reader *r;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no log given");
	if (!options)
		options = &defaults;
	if (options->version != LM_CARMEN_OPTIONS_VERSION ||
	    !(options->max_range_m > 0.0) || !isfinite(options->max_range_m))
		return lm_error_set(LM_EINVAL, "bad CARMEN reader options");
	r = calloc(1, sizeof(*r));
	if (!r || !(r->path = strdup(path))) {
		free(r);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	r->o = *options;
	rc = parts ? lm__lines_open_part(&r->lines, r->path, part, parts)
		   : lm__lines_open(&r->lines, r->path);
	if (rc < 0) {
		free(r->path);
		free(r);
		return rc;
	}
	*out = r;
	return 0;
}

int lm_carmen_open(lm_carmen_reader **out, const char *path,
		   const lm_carmen_options *options)
{
	return open_reader(out, path, options, 0, 0);
}

int lm_carmen_open_part(lm_carmen_reader **out, const char *path,
			const lm_carmen_options *options, unsigned part, unsigned parts)
{
	if (parts == 0 || part >= parts)
		return lm_error_set(LM_EINVAL, "no part %u of %u", part, parts);
	return open_reader(out, path, options, part, parts);
}

void lm_carmen_close(lm_carmen_reader *r)
{
	if (!r)
		return;
	lm__lines_close(&r->lines);
	lm_scan_free(r->scan);
	free(r->cs);
	free(r->path);
	free(r);
}

/* A tokenizer over one line that reports which field failed. */
typedef struct tok {
	const char *p;
	const lm_carmen_reader *r;
	const char *what; /* the message, for errors */
} tok;

static int next_word(tok *t, const char **w, size_t *len)
{
	while (*t->p == ' ' || *t->p == '\t')
		t->p++;
	if (!*t->p)
		return 0;
	*w = t->p;
	while (*t->p && *t->p != ' ' && *t->p != '\t')
		t->p++;
	*len = (size_t)(t->p - *w);
	return 1;
}

static int number(tok *t, double *v, const char *field)
{
	const char *w, *e;
	size_t len;

	/* A short decimal that ends its word is lm__strtod()'s double
	 * without finding the word first. */
	while (*t->p == ' ' || *t->p == '\t')
		t->p++;
	if (lm__decimal_word(t->p, &e, v)) {
		t->p = e;
		return 0;
	}
	if (!next_word(t, &w, &len))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s line ends before %s",
				    t->r->path, t->r->lines.lineno, t->what, field);
	if (lm__strtod(w, &e, v) < 0 || e != w + len)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: %s is not a number: \"%.*s\"",
				    t->r->path, t->r->lines.lineno, t->what, field,
				    (int)(len > 20 ? 20 : len), w);
	return 0;
}

static int finite_number(tok *t, double *v, const char *field)
{
	int rc = number(t, v, field);

	if (rc == 0 && !isfinite(*v))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: %s is not finite",
				    t->r->path, t->r->lines.lineno, t->what, field);
	return rc;
}

static int count(tok *t, size_t *n, size_t max, const char *field)
{
	double v;
	int rc = number(t, &v, field);

	if (rc < 0)
		return rc;
	if (v != floor(v) || v < 0 || v > (double)max)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: %s must be a count 0..%zu, not %g",
				    t->r->path, t->r->lines.lineno, t->what, field, max, v);
	*n = (size_t)v;
	return 0;
}

static int pose3(tok *t, lm_pose *p, const char *field)
{
	int rc;

	if ((rc = finite_number(t, &p->x, field)) < 0 ||
	    (rc = finite_number(t, &p->y, field)) < 0 ||
	    (rc = finite_number(t, &p->theta, field)) < 0)
		return rc;
	return 0;
}

/* The trailer "ipc_timestamp ipc_hostname logger_timestamp"; old logs
 * stop after the first or second field, or carry none. */
static int trailer(tok *t, lm_carmen_record *rec)
{
	const char *w;
	size_t len;
	int rc;

	rec->timestamp = NAN;
	rec->logger_timestamp = NAN;
	if (!next_word(t, &w, &len))
		return 0;
	t->p = w;
	if ((rc = finite_number(t, &rec->timestamp, "the timestamp")) < 0)
		return rc;
	if (!next_word(t, &w, &len))
		return 0;           /* the hostname */
	if (!next_word(t, &w, &len))
		return 0;
	t->p = w;
	if ((rc = finite_number(t, &rec->logger_timestamp, "the logger timestamp")) < 0)
		return rc;
	if (next_word(t, &w, &len))
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: unexpected field \"%.*s\"",
				    t->r->path, t->r->lines.lineno, t->what,
				    (int)(len > 20 ? 20 : len), w);
	return 0;
}

static int new_scan(lm_carmen_reader *r, size_t n, double start, double step,
		    double maxr)
{
	double *cs;
	int rc;

	if (r->scan && n == r->n && start == r->start && step == r->step && maxr == r->maxr)
		return 0; /* every ray is read again */
	lm_scan_free(r->scan);
	r->scan = NULL;
	r->n = 0;
	if ((rc = lm_scan_new(&r->scan, n, start, step, maxr)) < 0)
		return rc;
	cs = realloc(r->cs, 2 * n * sizeof(*cs));
	if (!cs) {
		lm_scan_free(r->scan);
		r->scan = NULL;
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	r->cs = cs;
	lm__scan_bearings(cs, r->scan);
	r->n = n;
	r->start = start;
	r->step = step;
	r->maxr = maxr;
	return 0;
}

/* A range reading that lm__decimal_small() did not take, from t->p
 * (blanks first): lm__decimal_fast()'s short decimals when they end the
 * word, else number() (which tries lm__decimal_word() first); then the
 * checks every reading gets (i: its index, for the message). */
static int other_reading(tok *t, double *v, size_t i)
{
	const char *e;
	int rc;

	while (*t->p == ' ' || *t->p == '\t')
		t->p++;
	if (lm__decimal_fast(t->p, &e, v) && (*e == ' ' || *e == '\t' || *e == '\0'))
		t->p = e;
	else if ((rc = number(t, v, "a range reading")) < 0)
		return rc;
	if (isnan(*v) || *v < 0)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: reading %zu is %s",
				    t->r->path, t->r->lines.lineno, t->what, i + 1,
				    isnan(*v) ? "not a number (nan)" : "negative");
	return 0;
}

/* Reading i from *p, which it moves past it. Nearly every one is a
 * small decimal after one blank, taken where it stands: never negative
 * nor NaN, so it needs no check. *p and *v stay the caller's locals
 * (their addresses go no further); the rest go through the tokenizer. */
static inline __attribute__((always_inline)) int
reading(tok *t, const char **p, double *v, size_t i)
{
	double w;
	int rc;

	/* One blank, tested by a branch (not added): the next word's
	 * address then waits for no load. */
	if (**p == ' ' && lm__decimal_small(*p + 1, p, v))
		return 0;
	t->p = *p;
	if ((rc = other_reading(t, &w, i)) < 0)
		return rc;
	*p = t->p;
	*v = w;
	return 0;
}

/* The readings into the scan s, or for a survey only the largest that
 * the scan would hold as valid (lm__ray_put()'s test), the same checks.
 * Two loops, so that neither asks which it is at every reading. */
static int readings(tok *t, lm_scan *s, size_t n)
{
	const double *cs = t->r->cs;
	double *largest = t->r->largest, v;
	const char *p = t->p;
	size_t i;
	int rc;

	if (largest) {
		/* Valid readings are above 0: mx above 0 is one of them. A
		 * maximum, not a branch on each reading's value (which waits
		 * for its division, and mispredicts whenever mx rises). */
		double mx = 0.0, maxr = s->max_range;

		for (i = 0; i < n; i++) {
			double c;

			if ((rc = reading(t, &p, &v, i)) < 0)
				return rc;
			c = v < maxr ? v : 0.0;
			mx = c > mx ? c : mx;
		}
		*largest = mx > 0.0 ? mx : -1.0;
	} else {
		double *range = s->range, maxr = s->max_range;
		unsigned char *status = s->status;
		lm_point *point = s->point;

		for (i = 0; i < n; i++) {
			if ((rc = reading(t, &p, &v, i)) < 0)
				return rc;
			lm__ray_put(range, status, point, maxr, i, v, cs);
		}
	}
	t->p = p;
	return 0;
}

static int old_laser(lm_carmen_reader *r, tok *t, lm_carmen_record *rec)
{
	size_t n;
	double step;
	int rc;

	if ((rc = count(t, &n, LM_SCAN_MAX_RAYS, "the number of readings")) < 0)
		return rc;
	if (n < 2)
		return lm_error_set(LM_EFORMAT, "%s:%zu: %s: %zu readings are too few",
				    r->path, r->lines.lineno, t->what, n);
	step = (n % 2) ? M_PI / (double)(n - 1) : M_PI / (double)n;
	if ((rc = new_scan(r, n, -M_PI / 2, step, r->o.max_range_m)) < 0)
		return rc;
	if ((rc = readings(t, r->scan, n)) < 0 ||
	    (rc = pose3(t, &rec->pose, "the laser pose")) < 0 ||
	    (rc = pose3(t, &rec->odom, "the odometry pose")) < 0)
		return rc;
	return trailer(t, rec);
}

static int robotlaser(lm_carmen_reader *r, tok *t, lm_carmen_record *rec)
{
	double type, start, fov, res, maxr, acc, mode, v;
	size_t n, nrem, i;
	int rc;

	if ((rc = finite_number(t, &type, "the laser type")) < 0 ||
	    (rc = finite_number(t, &start, "the start angle")) < 0 ||
	    (rc = finite_number(t, &fov, "the field of view")) < 0 ||
	    (rc = finite_number(t, &res, "the angular resolution")) < 0 ||
	    (rc = finite_number(t, &maxr, "the maximum range")) < 0 ||
	    (rc = finite_number(t, &acc, "the accuracy")) < 0 ||
	    (rc = finite_number(t, &mode, "the remission mode")) < 0 ||
	    (rc = count(t, &n, LM_SCAN_MAX_RAYS, "the number of readings")) < 0)
		return rc;
	(void)type; (void)acc; (void)mode; (void)fov;
	if (n < 1 || !(res > 0.0) || !(maxr > 0.0))
		return lm_error_set(LM_EFORMAT,
				    "%s:%zu: %s: needs readings, a positive resolution and range",
				    r->path, r->lines.lineno, t->what);
	if ((rc = new_scan(r, n, start, res, maxr)) < 0 ||
	    (rc = readings(t, r->scan, n)) < 0 ||
	    (rc = count(t, &nrem, 1u << 20, "the number of remissions")) < 0)
		return rc;
	for (i = 0; i < nrem; i++)
		if ((rc = number(t, &v, "a remission")) < 0)
			return rc;
	if ((rc = pose3(t, &rec->pose, "the laser pose")) < 0 ||
	    (rc = pose3(t, &rec->odom, "the robot pose")) < 0 ||
	    (rc = finite_number(t, &rec->tv, "the translational velocity")) < 0 ||
	    (rc = finite_number(t, &rec->rv, "the rotational velocity")) < 0 ||
	    (rc = finite_number(t, &v, "the forward safety distance")) < 0 ||
	    (rc = finite_number(t, &v, "the side safety distance")) < 0)
		return rc;
	{
		/* turn_axis is missing from some writers. What is left is
		 * [turn_axis] ipc_timestamp hostname logger_timestamp, or a
		 * shortened trailer: four words, or two numbers, mean it is there. */
		tok look = *t;
		const char *w[5], *e;
		size_t l[5], nw = 0;
		double d;

		while (nw < 5 && next_word(&look, &w[nw], &l[nw]))
			nw++;
		if (nw == 4 || (nw == 2 && lm__strtod(w[1], &e, &d) == 0 && e == w[1] + l[1]))
			if ((rc = finite_number(t, &v, "the turn axis")) < 0)
				return rc;
	}
	return trailer(t, rec);
}

static int odom(tok *t, lm_carmen_record *rec)
{
	double accel;
	int rc;

	if ((rc = pose3(t, &rec->pose, "the pose")) < 0 ||
	    (rc = finite_number(t, &rec->tv, "the translational velocity")) < 0 ||
	    (rc = finite_number(t, &rec->rv, "the rotational velocity")) < 0 ||
	    (rc = finite_number(t, &accel, "the acceleration")) < 0)
		return rc;
	rec->odom = rec->pose;
	return trailer(t, rec);
}

static int next_record(lm_carmen_reader *r, lm_carmen_record *out)
{
	char *line;
	int rc;

	while ((rc = lm__lines_next(&r->lines, &line)) > 0) {
		lm_carmen_record rec;
		tok t = { line, r, NULL };
		const char *w;
		size_t len;

		if (lm__line_is_blank(line) || !next_word(&t, &w, &len))
			continue;
		memset(&rec, 0, sizeof(rec));
		rec.line = r->lines.lineno;
		if (len == 6 && !strncmp(w, "FLASER", 6)) {
			rec.kind = LM_CARMEN_FLASER;
			t.what = "FLASER";
			rc = old_laser(r, &t, &rec);
		} else if (len == 6 && !strncmp(w, "RLASER", 6)) {
			rec.kind = LM_CARMEN_RLASER;
			t.what = "RLASER";
			rc = old_laser(r, &t, &rec);
		} else if (len == 11 && !strncmp(w, "ROBOTLASER1", 11)) {
			rec.kind = LM_CARMEN_ROBOTLASER1;
			t.what = "ROBOTLASER1";
			rc = robotlaser(r, &t, &rec);
		} else if (len == 4 && !strncmp(w, "ODOM", 4)) {
			rec.kind = LM_CARMEN_ODOM;
			t.what = "ODOM";
			rc = odom(&t, &rec);
		} else {
			continue; /* PARAM, SYNC, TRUEPOS, other sensors */
		}
		if (rc < 0)
			return rc;
		if (rec.kind != LM_CARMEN_ODOM && !r->largest) {
			lm_scan_set_pose(r->scan, &rec.pose);
			lm_scan_set_timestamp(r->scan, isnan(rec.timestamp) ? 0.0 : rec.timestamp);
			rec.scan = r->scan;
		}
		*out = rec;
		return 1;
	}
	return rc;
}

int lm_carmen_next(lm_carmen_reader *r, lm_carmen_record *out)
{
	if (!r || !out)
		return lm_error_set(LM_EINVAL, "no reader or record given");
	r->largest = NULL;
	return next_record(r, out);
}

int lm_carmen_survey(lm_carmen_reader *r, lm_carmen_record *out, double *largest)
{
	double mx = -1.0;
	int rc;

	if (!r || !out || !largest)
		return lm_error_set(LM_EINVAL, "no reader, record or reading given");
	r->largest = &mx;
	rc = next_record(r, out);
	r->largest = NULL;
	if (rc > 0)
		*largest = out->kind == LM_CARMEN_ODOM ? -1.0 : mx;
	return rc;
}

struct lm_carmen_writer {
	lm__wfile f;
	int bad;   /* errno of the first failed write, or 0 */
};

/* Keep the reason of the first failure: later calls may change errno. */
static void note(lm_carmen_writer *w, int failed)
{
	if (failed && !w->bad)
		w->bad = errno ? errno : EIO;
}

static int write_status(const lm_carmen_writer *w)
{
	return w->bad ? lm_error_set(LM_EIO, "%s: %s", w->f.path, strerror(w->bad)) : 0;
}

int lm_carmen_writer_open(lm_carmen_writer **out, const char *path,
			  const char *comment)
{
	lm_carmen_writer *w;
	int rc;

	if (!out || !path)
		return lm_error_set(LM_EINVAL, "no log file given");
	w = calloc(1, sizeof(*w));
	if (!w)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = lm__wfile_open(&w->f, path)) < 0) {
		free(w);
		return rc;
	}
	if (comment)
		note(w, fprintf(w->f.f, "# %s\n", comment) < 0);
	*out = w;
	return 0;
}

/* The trailer: "ipc_timestamp hostname logger_timestamp". */
static int put_trailer(FILE *f, double t)
{
	return lm__fprintf(f, " %.6f lasmap %.6f\n", t, t) < 0;
}

int lm_carmen_write_odom(lm_carmen_writer *w, double t, const lm_pose *p)
{
	if (!w || !p)
		return lm_error_set(LM_EINVAL, "no writer or pose given");
	note(w, lm__fprintf(w->f.f, "ODOM %.6f %.6f %.6f 0 0 0", p->x, p->y, p->theta) < 0);
	note(w, put_trailer(w->f.f, t));
	return write_status(w);
}

int lm_carmen_write_flaser(lm_carmen_writer *w, double t, const lm_scan *s,
			   const lm_pose *pose, const lm_pose *odom)
{
	size_t i;

	if (!w || !s || !pose || !odom)
		return lm_error_set(LM_EINVAL, "no writer, scan or pose given");
	note(w, lm__fprintf(w->f.f, "FLASER %zu", s->n) < 0);
	for (i = 0; i < s->n; i++)
		note(w, lm__fprintf(w->f.f, " %.3f", s->status[i] == LM_RAY_VALID
				    ? s->range[i] : LM_CARMEN_NO_ECHO_M) < 0);
	note(w, lm__fprintf(w->f.f, " %.6f %.6f %.6f %.6f %.6f %.6f", pose->x, pose->y,
			    pose->theta, odom->x, odom->y, odom->theta) < 0);
	note(w, put_trailer(w->f.f, t));
	return write_status(w);
}

int lm_carmen_writer_close(lm_carmen_writer *w)
{
	int rc;

	if (!w)
		return lm_error_set(LM_EINVAL, "no writer given");
	if (w->bad) {
		rc = write_status(w);
		lm__wfile_abort(&w->f);
	} else {
		rc = lm__wfile_commit(&w->f);
	}
	free(w);
	return rc;
}

void lm_carmen_writer_abort(lm_carmen_writer *w)
{
	if (!w)
		return;
	lm__wfile_abort(&w->f);
	free(w);
}
