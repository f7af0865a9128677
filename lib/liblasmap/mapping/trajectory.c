/* Trajectory and relation files, and the relation metric. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lasmap/trajectory.h"
#include "lm-io.h"

int lm_trajectory_save(const lm_stamped_pose *p, size_t n, const char *path)
{
	lm__wfile w;
	size_t i;
	int rc;

	if ((!p && n) || !path)
		return lm_error_set(LM_EINVAL, "no trajectory or file given");
	if ((rc = lm__wfile_open(&w, path)) < 0)
		return rc;
	for (i = 0; i < n; i++)
		if (lm__fprintf(w.f, "%.6f %.6f %.6f %.6f\n", p[i].t, p[i].pose.x,
				p[i].pose.y, p[i].pose.theta) < 0) {
			int e = errno ? errno : EIO;

			lm__wfile_abort(&w);
			return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
		}
	return lm__wfile_commit(&w);
}

int lm_relations_save(const lm_relation *r, size_t n, const char *path)
{
	lm__wfile w;
	size_t i;
	int rc;

	if ((!r && n) || !path)
		return lm_error_set(LM_EINVAL, "no relations or file given");
	if ((rc = lm__wfile_open(&w, path)) < 0)
		return rc;
	for (i = 0; i < n; i++)
		if (lm__fprintf(w.f, "%.6f %.6f %.6f %.6f 0 0 0 %.6f\n", r[i].t1, r[i].t2,
				r[i].delta.x, r[i].delta.y, r[i].delta.theta) < 0) {
			int e = errno ? errno : EIO;

			lm__wfile_abort(&w);
			return lm_error_set(LM_EIO, "%s: %s", path, strerror(e));
		}
	return lm__wfile_commit(&w);
}

/* Read lines of exactly `want` finite numbers into a growing array of
 * records of `size` bytes; `store` places the numbers in a record. */
static int read_table(void **out, size_t *count, const char *path, size_t want,
		      size_t size, void (*store)(void *rec, const double *v))
{
	lm__lines r;
	char *line, *arr = NULL;
	size_t n = 0, cap = 0;
	int rc;

	if (!out || !count || !path)
		return lm_error_set(LM_EINVAL, "no file given");
	if ((rc = lm__lines_open(&r, path)) < 0)
		return rc;
	while ((rc = lm__lines_next(&r, &line)) > 0) {
		double v[8];
		size_t got, i;
		const char *bad = NULL;

		if (lm__line_is_blank(line))
			continue;
		rc = lm__parse_doubles(line, v, want, &got, &bad);
		if (rc == LM_ERANGE || (rc == 0 && got != want)) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: expected %zu numbers",
					  path, r.lineno, want);
			break;
		}
		if (rc < 0) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: not a number: \"%.20s\"",
					  path, r.lineno, bad);
			break;
		}
		for (i = 0; i < want; i++)
			if (!isfinite(v[i]))
				break;
		if (i < want) {
			rc = lm_error_set(LM_EFORMAT, "%s:%zu: numbers must be finite",
					  path, r.lineno);
			break;
		}
		if (n == cap) {
			size_t nc = cap ? cap * 2 : 1024;
			char *na = realloc(arr, nc * size);

			if (!na) {
				rc = lm_error_set(LM_ENOMEM, "%s: out of memory", path);
				break;
			}
			arr = na;
			cap = nc;
		}
		store(arr + n * size, v);
		n++;
	}
	lm__lines_close(&r);
	if (rc < 0) {
		free(arr);
		return rc;
	}
	*out = arr;
	*count = n;
	return 0;
}

static void store_pose(void *rec, const double *v)
{
	lm_stamped_pose *p = rec;

	p->t = v[0];
	p->pose.x = v[1];
	p->pose.y = v[2];
	p->pose.theta = v[3];
}

static void store_relation(void *rec, const double *v)
{
	lm_relation *r = rec;

	r->t1 = v[0];
	r->t2 = v[1];
	r->delta.x = v[2];
	r->delta.y = v[3];
	r->delta.theta = v[7];
}

int lm_trajectory_load(lm_stamped_pose **out, size_t *n, const char *path)
{
	return read_table((void **)out, n, path, 4, sizeof(**out), store_pose);
}

int lm_relations_load(lm_relation **out, size_t *n, const char *path)
{
	return read_table((void **)out, n, path, 8, sizeof(**out), store_relation);
}

static int cmp_time(const void *a, const void *b)
{
	double x = ((const lm_stamped_pose *)a)->t, y = ((const lm_stamped_pose *)b)->t;

	return (x > y) - (x < y);
}

/* The pose nearest in time to t within tol, or NULL. */
static const lm_stamped_pose *at_time(const lm_stamped_pose *p, size_t n,
				      double t, double tol)
{
	size_t lo = 0, hi = n;
	const lm_stamped_pose *best = NULL;

	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;

		if (p[mid].t < t)
			lo = mid + 1;
		else
			hi = mid;
	}
	if (lo < n && fabs(p[lo].t - t) <= tol)
		best = &p[lo];
	if (lo > 0 && fabs(p[lo - 1].t - t) <= tol &&
	    (!best || fabs(p[lo - 1].t - t) < fabs(best->t - t)))
		best = &p[lo - 1];
	return best;
}

int lm_relations_evaluate(lm_relation_stats *out, const lm_stamped_pose *poses,
			  size_t n, const lm_relation *rel, size_t nrel,
			  double max_dt)
{
	lm_stamped_pose *sorted;
	double st = 0, st2 = 0, sr = 0, sr2 = 0, tmax = 0, rmax = 0;
	size_t i, m = 0;

	if (!out || (n && !poses) || (nrel && !rel) || !(max_dt >= 0.0))
		return lm_error_set(LM_EINVAL, "bad evaluation arguments");
	sorted = malloc((n ? n : 1) * sizeof(*sorted));
	if (!sorted)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if (n > 0) {
		/* an empty trajectory may come as NULL, which memcpy refuses */
		memcpy(sorted, poses, n * sizeof(*sorted));
		qsort(sorted, n, sizeof(*sorted), cmp_time);
	}
	for (i = 0; i < nrel; i++) {
		const lm_stamped_pose *a = at_time(sorted, n, rel[i].t1, max_dt);
		const lm_stamped_pose *b = at_time(sorted, n, rel[i].t2, max_dt);
		lm_pose d;
		double et, er;

		if (!a || !b)
			continue;
		d = lm_pose_between(&a->pose, &b->pose);
		et = hypot(d.x - rel[i].delta.x, d.y - rel[i].delta.y);
		er = fabs(lm_angle_wrap(d.theta - rel[i].delta.theta));
		st += et;
		st2 += et * et;
		sr += er;
		sr2 += er * er;
		if (et > tmax) tmax = et;
		if (er > rmax) rmax = er;
		m++;
	}
	free(sorted);
	if (m == 0)
		return lm_error_set(LM_EEMPTY,
				    "no relation matches the trajectory's timestamps");
	out->total = nrel;
	out->matched = m;
	out->trans_mean = st / (double)m;
	out->trans_std = sqrt(fmax(0.0, st2 / (double)m - out->trans_mean * out->trans_mean));
	out->rot_mean = sr / (double)m;
	out->rot_std = sqrt(fmax(0.0, sr2 / (double)m - out->rot_mean * out->rot_mean));
	out->trans_max = tmax;
	out->rot_max = rmax;
	return 0;
}

int lm_trajectory_check(const lm_stamped_pose *p, size_t n)
{
	size_t i;

	if (!p && n)
		return lm_error_set(LM_EINVAL, "no trajectory given");
	if (n == 0)
		return lm_error_set(LM_EEMPTY, "the trajectory has no pose");
	for (i = 0; i < n; i++) {
		if (!isfinite(p[i].t) || !isfinite(p[i].pose.x) || !isfinite(p[i].pose.y) ||
		    !isfinite(p[i].pose.theta))
			return lm_error_set(LM_EFORMAT, "pose %zu: not finite", i + 1);
		if (i > 0 && !(p[i].t > p[i - 1].t))
			return lm_error_set(LM_EFORMAT,
					    "pose %zu: time %.6f is not after the previous pose's %.6f"
					    " (times must increase)", i + 1, p[i].t, p[i - 1].t);
	}
	return 0;
}

int lm_trajectory_pose_at(lm_pose *out, lm_trajectory_at_kind *kind,
			  const lm_stamped_pose *p, size_t n, double t,
			  const lm_trajectory_at_options *options)
{
	static const lm_trajectory_at_options defaults = LM_TRAJECTORY_AT_OPTIONS_INIT;
	const lm_trajectory_at_options *o = options ? options : &defaults;
	size_t lo = 0, hi = n;
	const lm_stamped_pose *a, *b;
	double f;

	if (!out || (!p && n) || !isfinite(t))
		return lm_error_set(LM_EINVAL, "no pose, no trajectory or no time given");
	if (o->version != LM_TRAJECTORY_AT_OPTIONS_VERSION || !(o->match_s >= 0.0) ||
	    !(o->max_gap_s >= 0.0) || !isfinite(o->match_s) || !isfinite(o->max_gap_s))
		return lm_error_set(LM_EINVAL, "bad trajectory lookup options");
	/* lo = the first pose later than t. */
	while (lo < hi) {
		size_t mid = lo + (hi - lo) / 2;

		if (p[mid].t <= t)
			lo = mid + 1;
		else
			hi = mid;
	}
	a = lo > 0 ? &p[lo - 1] : NULL;
	b = lo < n ? &p[lo] : NULL;
	if (a && b && b->t - t < t - a->t)
		a = NULL;
	if (a && t - a->t <= o->match_s) {
		*out = a->pose;
	} else if (b && b->t - t <= o->match_s) {
		*out = b->pose;
	} else {
		if (lo == 0 || lo == n || p[lo].t - p[lo - 1].t > o->max_gap_s)
			return lm_error_set(LM_ENOTFOUND, "no pose at %.6f s", t);
		a = &p[lo - 1];
		b = &p[lo];
		f = (t - a->t) / (b->t - a->t);
		out->x = a->pose.x + f * (b->pose.x - a->pose.x);
		out->y = a->pose.y + f * (b->pose.y - a->pose.y);
		out->theta = lm_angle_wrap(a->pose.theta +
					   f * lm_angle_wrap(b->pose.theta - a->pose.theta));
		if (kind)
			*kind = LM_TRAJECTORY_AT_INTERPOLATED;
		return 0;
	}
	if (kind)
		*kind = LM_TRAJECTORY_AT_MATCHED;
	return 0;
}
