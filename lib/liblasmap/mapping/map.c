/* The global map: scans with the global poses of their sensors. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "lasmap/map.h"
#include "lasmap/pose.h"
#include "scan-private.h"

struct lm_map {
	lm_scan **scan;     /* in slab, in the order added */
	lm_pose *pose;
	size_t n;
	size_t cap;
	/* One block after another, not a malloc() each: a long run's scans
	 * are most of its memory, and on huge pages they cost a page fault
	 * per 2 MiB rather than per 4 KiB (docs/BENCHMARKS.md). */
	lm__slab slab;
};

static int pose_is_finite(const lm_pose *p)
{
	return isfinite(p->x) && isfinite(p->y) && isfinite(p->theta);
}

int lm_map_new(lm_map **out)
{
	lm_map *m;

	if (!out)
		return lm_error_set(LM_EINVAL, "no map output given");
	m = calloc(1, sizeof(*m));
	if (!m)
		return lm_error_set(LM_ENOMEM, "out of memory");
	*out = m;
	return 0;
}

void lm_map_free(lm_map *m)
{
	if (!m)
		return;
	lm_map_clear(m);
	free(m->scan);
	free(m->pose);
	free(m);
}

static int reserve(lm_map *m)
{
	size_t cap;
	lm_scan **s;
	lm_pose *p;

	if (m->n < m->cap)
		return 0;
	cap = m->cap ? m->cap * 2 : 64;
	s = realloc(m->scan, cap * sizeof(*s));
	if (!s)
		return lm_error_set(LM_ENOMEM, "out of memory");
	m->scan = s;
	p = realloc(m->pose, cap * sizeof(*p));
	if (!p)
		return lm_error_set(LM_ENOMEM, "out of memory");
	m->pose = p;
	m->cap = cap;
	return 0;
}

int lm_map_add(lm_map *m, const lm_scan *s, const lm_pose *global_pose)
{
	lm_scan *copy;
	int rc;

	if (!m || !s || !global_pose)
		return lm_error_set(LM_EINVAL, "no map, scan or pose given");
	if (!pose_is_finite(global_pose))
		return lm_error_set(LM_EINVAL, "the global pose of scan %zu is not finite",
				    m->n);
	if ((rc = reserve(m)) < 0)
		return rc;
	if (!(copy = lm__scan_copy_in(&m->slab, s)))
		return lm_error_set(LM_ENOMEM, "out of memory");
	/* The map keeps sensor-frame points whatever the caller moved; a
	 * scan as read needs nothing done. */
	if (lm__scan_unplaced(copy))
		lm_scan_reset_points(copy);
	m->scan[m->n] = copy;
	m->pose[m->n] = *global_pose;
	m->n++;
	return 0;
}

int lm_map_remove_last(lm_map *m)
{
	if (!m || m->n == 0)
		return lm_error_set(LM_EEMPTY, "the map has no scan to remove");
	m->n--;
	lm__slab_unwind(&m->slab, m->scan[m->n]);
	m->scan[m->n] = NULL;
	return 0;
}

void lm_map_clear(lm_map *m)
{
	if (!m)
		return;
	while (m->n > 0)
		m->scan[--m->n] = NULL;
	lm__slab_free(&m->slab);
}

size_t lm_map_count(const lm_map *m)
{
	return m ? m->n : 0;
}

const lm_scan *lm_map_scan(const lm_map *m, size_t i)
{
	return m && i < m->n ? m->scan[i] : NULL;
}

lm_pose lm_map_pose(const lm_map *m, size_t i)
{
	lm_pose none = { NAN, NAN, NAN };

	return m && i < m->n ? m->pose[i] : none;
}

int lm_map_set_pose(lm_map *m, size_t i, const lm_pose *p)
{
	if (!m || i >= m->n || !p)
		return lm_error_set(LM_EINVAL, "the map has no scan %zu", i);
	if (!pose_is_finite(p))
		return lm_error_set(LM_EINVAL, "the pose of scan %zu is not finite", i);
	m->pose[i] = *p;
	return 0;
}

size_t lm_map_point_count(const lm_map *m)
{
	size_t i, n = 0;

	for (i = 0; m && i < m->n; i++)
		n += lm_scan_valid_count(m->scan[i]);
	return n;
}

int lm_map_points(lm_point *out, size_t max, size_t *n, const lm_map *m)
{
	size_t i, j, k = 0, total;

	if (!out || !n || !m)
		return lm_error_set(LM_EINVAL, "no map or output given");
	total = lm_map_point_count(m);
	if (max < total)
		return lm_error_set(LM_ERANGE, "the map has %zu points, room for %zu",
				    total, max);
	for (i = 0; i < m->n; i++) {
		const lm_scan *s = m->scan[i];

		for (j = 0; j < s->n; j++)
			if (s->status[j] == LM_RAY_VALID)
				out[k++] = lm_pose_apply(&m->pose[i], s->point[j]);
	}
	*n = k;
	return 0;
}

int lm_map_bbox(lm_bbox *out, const lm_map *m)
{
	lm_bbox b = { INFINITY, INFINITY, -INFINITY, -INFINITY };
	size_t i, j, n = 0;

	if (!out || !m)
		return lm_error_set(LM_EINVAL, "no map or output given");
	for (i = 0; i < m->n; i++) {
		const lm_scan *s = m->scan[i];

		for (j = 0; j < s->n; j++) {
			lm_point p;

			if (s->status[j] != LM_RAY_VALID)
				continue;
			p = lm_pose_apply(&m->pose[i], s->point[j]);
			n++;
			b.xmin = fmin(b.xmin, p.x);
			b.xmax = fmax(b.xmax, p.x);
			b.ymin = fmin(b.ymin, p.y);
			b.ymax = fmax(b.ymax, p.y);
		}
	}
	if (n == 0)
		return lm_error_set(LM_EEMPTY, "the map has no valid point");
	*out = b;
	return 0;
}
