/* The tracker's scan likelihood and its local search (track-model.h). */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "edt.h"
#include "lasmap/errors.h"
#include "track-model.h"

static int cmp_double(const void *a, const void *b)
{
	double x = *(const double *)a, y = *(const double *)b;

	return x < y ? -1 : x > y;
}

/* The radius obstacles seem drawn with (cells): the median depth of the
 * ridge cells (obstacle cells at least as deep as their 4 neighbours),
 * the depth of a disc's centre or a wall's middle. din: squared
 * distance to the nearest non-obstacle cell, `not_occ` marks those. */
static double drawn_radius(const double *din, const unsigned char *not_occ,
			   size_t width, size_t height)
{
	size_t x, y, n = 0, cap = 1 << 20;
	double *v = malloc(cap * sizeof(*v)), r = 0.5;

	if (!v)
		return r;
	for (y = 1; y + 1 < height && n < cap; y++)
		for (x = 1; x + 1 < width && n < cap; x++) {
			size_t i = y * width + x;

			if (not_occ[i] || !isfinite(din[i]) || din[i] < din[i - 1] ||
			    din[i] < din[i + 1] || din[i] < din[i - width] || din[i] < din[i + width])
				continue;
			v[n++] = sqrt(din[i]) - 0.5;
		}
	if (n) {
		qsort(v, n, sizeof(*v), cmp_double);
		r = v[n / 2];
	}
	free(v);
	return r;
}

int lm__track_model_init(lm__track_model *m, const lm_world *w,
			 const lm__track_params *p)
{
	lm_raycast_options ro = LM_RAYCAST_OPTIONS_INIT;
	size_t width, height, i, n;
	unsigned char *occ;
	double *d2, *din = NULL, res;
	lm_world *core = NULL;
	int rc;

	memset(m, 0, sizeof(*m));
	if (!w || !p || !(p->sigma_m > 0.0) || !isfinite(p->sigma_m) ||
	    !(p->floor > 0.0 && p->floor <= 1.0) || !(p->through_m >= 0.0) ||
	    !isfinite(p->through_m) ||
	    !(p->through_likelihood > 0.0 && p->through_likelihood <= 1.0))
		return lm_error_set(LM_EINVAL, "track model: bad parameters");
	width = lm_world_width(w);
	height = lm_world_height(w);
	res = lm_world_resolution(w);
	n = width * height;
	occ = malloc(n);
	d2 = malloc(n * sizeof(*d2));
	din = malloc(n * sizeof(*din));
	m->dist_m = malloc(n * sizeof(*m->dist_m));
	if (!occ || !d2 || !din || !m->dist_m) {
		rc = lm_error_set(LM_ENOMEM, "out of memory");
		goto done;
	}
	for (i = 0; i < n; i++)
		occ[i] = lm_world_cell(w, (long)(i % width), (long)(i / width)) ==
			 LM_CELL_OCCUPIED;
	if ((rc = lm__edt_squared(d2, occ, width, height)) < 0)
		goto done;
	for (i = 0; i < n; i++)
		occ[i] = !occ[i];
	if ((rc = lm__edt_squared(din, occ, width, height)) < 0)
		goto done;
	/* d2 outside the obstacles, din inside (squared, cells); occ now
	 * marks the cells that are not obstacles. */
	m->radius_m = drawn_radius(din, occ, width, height) * res;
	/* Beyond 4 sigma every beam scores the floor: the cap keeps the
	 * table small and the interpolation flat there. */
	m->cap_m = 4.0 * p->sigma_m;
	for (i = 0; i < n; i++) {
		/* The distance to the nearest drawn point's centre, taking
		 * every obstacle as points drawn as discs of the radius
		 * found: radius + the distance to the obstacle outside, radius
		 * - the depth inside. A map drawn from scans has thick walls,
		 * inside which the plain distance (0) would be flat. */
		double d = occ[i] ? m->radius_m + (sqrt(d2[i]) - 0.5) * res
				  : m->radius_m - (sqrt(din[i]) - 0.5) * res;

		if (d < 0.0)
			d = 0.0;
		m->dist_m[i] = (float)(d < m->cap_m ? d : m->cap_m);
	}
	/* The rays are checked against the obstacles' cores (the cells
	 * within a cell of the drawn radius's depth): a ray that grazes a
	 * thick wall on its way to a point of that wall enters the wall's
	 * rim well before its end, but meets the core only there. */
	if ((rc = lm_world_new(&core, width, height, res, &(lm_pose){ 0.0, 0.0, 0.0 })) < 0)
		goto done;
	for (i = 0; i < n; i++)
		if (!occ[i] && (sqrt(din[i]) - 0.5) * res >= m->radius_m - res)
			lm_world_set_cell(core, (long)(i % width), (long)(i / width),
					  LM_CELL_OCCUPIED);
	ro.threads = 1;
	if ((rc = lm_raycaster_new(&m->rc, core, &ro)) < 0)
		goto done;
	m->width = width;
	m->height = height;
	m->resolution = res;
	m->origin = lm_world_origin(w);
	m->to_grid = lm_pose_inverse(&m->origin);
	m->p = *p;
	m->norm = log(1.0 + p->floor);
	m->through_ll = log(p->through_likelihood) - m->norm;
	for (i = 0; i <= LM__TRACK_TABLE; i++) {
		double d = m->cap_m * (double)i / LM__TRACK_TABLE;

		m->table[i] = (float)(log(exp(-0.5 * d * d / (p->sigma_m * p->sigma_m)) +
					  p->floor) - m->norm);
	}
done:
	lm_world_free(core);
	free(occ);
	free(d2);
	free(din);
	if (rc < 0)
		lm__track_model_free(m);
	return rc;
}

void lm__track_model_free(lm__track_model *m)
{
	free(m->dist_m);
	m->dist_m = NULL;
	lm_raycaster_free(m->rc);
	m->rc = NULL;
}

void lm__track_beams_pick(lm__track_beams *b, const float *ranges,
			  const lm_scanset_info *g, size_t want,
			  double max_range_m)
{
	size_t valid[LM_SCAN_MAX_RAYS], nv = 0, i, rays = g->rays;

	if (rays > LM_SCAN_MAX_RAYS)
		rays = LM_SCAN_MAX_RAYS;
	for (i = 0; i < rays; i++)
		if (ranges[i] > 0.0f && ranges[i] < max_range_m)
			valid[nv++] = i;
	b->n = 0;
	if (want == 0 || nv == 0)
		return;
	for (i = 0; i < (want < nv ? want : nv); i++) {
		/* Evenly over the valid rays, the first and the last included. */
		size_t k = want >= nv ? i : (size_t)((double)i * (double)(nv - 1) /
						     (double)(want - 1 ? want - 1 : 1) + 0.5);
		size_t j = valid[k < nv ? k : nv - 1];
		double a = g->start_angle + (double)j * g->step;

		b->r[b->n] = ranges[j];
		b->a[b->n] = (float)a;
		b->c[b->n] = (float)cos(a);
		b->s[b->n] = (float)sin(a);
		b->n++;
	}
}

/* The distance to the nearest obstacle at grid-frame point (x, y) in
 * cells, bilinear between cell centres; the cap off the grid. */
static inline double distance_at(const lm__track_model *m, double x, double y)
{
	double u = x - 0.5, v = y - 0.5, fu, fv;
	long iu, iv;
	const float *row;

	if (!(u >= 0.0 && v >= 0.0 && u < (double)(m->width - 1) &&
	      v < (double)(m->height - 1)))
		return m->cap_m;
	iu = (long)u;
	iv = (long)v;
	fu = u - (double)iu;
	fv = v - (double)iv;
	row = m->dist_m + (size_t)iv * m->width + (size_t)iu;
	return (1.0 - fv) * ((1.0 - fu) * row[0] + fu * row[1]) +
	       fv * ((1.0 - fu) * row[m->width] + fu * row[m->width + 1]);
}

static inline double table_ll(const lm__track_model *m, double d)
{
	double t = d * (LM__TRACK_TABLE / m->cap_m);

	return t >= LM__TRACK_TABLE ? m->table[LM__TRACK_TABLE] : m->table[(size_t)(t + 0.5)];
}

double lm__track_field(const lm__track_model *m, const lm__track_beams *b,
		       const lm_pose *pose)
{
	lm_pose at = lm_pose_compose(&m->to_grid, pose);
	double cell = 1.0 / m->resolution, ct = cos(at.theta), st = sin(at.theta);
	double x0 = at.x * cell, y0 = at.y * cell, sum = 0.0;
	size_t i;

	if (b->n == 0)
		return 0.0;
	for (i = 0; i < b->n; i++) {
		double r = b->r[i] * cell;
		double x = x0 + r * (ct * b->c[i] - st * b->s[i]);
		double y = y0 + r * (st * b->c[i] + ct * b->s[i]);

		sum += table_ll(m, distance_at(m, x, y));
	}
	return sum / (double)b->n;
}

double lm__track_score(const lm__track_model *m, const lm__track_beams *b,
		       const lm_pose *pose, double *fit)
{
	lm_pose at = lm_pose_compose(&m->to_grid, pose);
	double cell = 1.0 / m->resolution, ct = cos(at.theta), st = sin(at.theta);
	double x0 = at.x * cell, y0 = at.y * cell, sum = 0.0, near = 2.0 * m->p.sigma_m;
	size_t i, good = 0;

	if (b->n == 0) {
		if (fit)
			*fit = 0.0;
		return 0.0;
	}
	for (i = 0; i < b->n; i++) {
		double r = b->r[i] * cell;
		double x = x0 + r * (ct * b->c[i] - st * b->s[i]);
		double y = y0 + r * (st * b->c[i] + ct * b->s[i]);
		double d = distance_at(m, x, y), reach = b->r[i] - m->p.through_m;

		/* The free space the beam saw: an obstacle the ray meets
		 * before its end says the pose is wrong. */
		if (m->p.through_m > 0.0 && reach > 0.0 &&
		    isfinite(lm_raycast(m->rc, at.x, at.y, at.theta + b->a[i], reach))) {
			sum += m->through_ll;
			continue;
		}
		sum += table_ll(m, d);
		good += d <= near;
	}
	if (fit)
		*fit = (double)good / (double)b->n;
	return sum / (double)b->n;
}

double lm__track_prior_cost(const lm__track_prior *pr, const lm_pose *pose)
{
	lm_pose d = lm_pose_between(&pr->at, pose);
	double th = lm_angle_wrap(d.theta);

	return 0.5 * ((d.x * d.x + d.y * d.y) / (pr->sigma_m * pr->sigma_m) +
		      th * th / (pr->sigma_rad * pr->sigma_rad));
}

lm_pose lm__track_refine(const lm__track_model *m, const lm__track_beams *b,
			 const lm_pose *start, const lm__track_prior *pr,
			 double evidence, double step_m, double step_rad)
{
	lm_pose best = *start;
	double f = evidence * lm__track_field(m, b, &best) - lm__track_prior_cost(pr, &best);
	int level, iter;

	for (level = 0; level < 8 && step_m >= 0.005; level++) {
		for (iter = 0; iter < 12; iter++) {
			/* Steps along the robot's own axes: a corridor's
			 * ambiguity is along it, whatever its heading. */
			double c = cos(best.theta), s = sin(best.theta), bf = f;
			lm_pose cand[6], pick = best;
			int k;

			cand[0] = (lm_pose){ best.x + step_m * c, best.y + step_m * s, best.theta };
			cand[1] = (lm_pose){ best.x - step_m * c, best.y - step_m * s, best.theta };
			cand[2] = (lm_pose){ best.x - step_m * s, best.y + step_m * c, best.theta };
			cand[3] = (lm_pose){ best.x + step_m * s, best.y - step_m * c, best.theta };
			cand[4] = (lm_pose){ best.x, best.y, best.theta + step_rad };
			cand[5] = (lm_pose){ best.x, best.y, best.theta - step_rad };
			for (k = 0; k < 6; k++) {
				double v = evidence * lm__track_field(m, b, &cand[k]) -
					   lm__track_prior_cost(pr, &cand[k]);

				if (v > bf) {
					bf = v;
					pick = cand[k];
				}
			}
			if (!(bf > f))
				break;
			f = bf;
			best = pick;
		}
		step_m *= 0.5;
		step_rad *= 0.5;
	}
	best.theta = lm_angle_wrap(best.theta);
	return best;
}

lm_pose lm__track_align(const lm__track_model *m, const lm__track_beams *b,
			const lm__track_prior *pr, double evidence)
{
	/* Odometry's heading errors reach twice its deviation, where a
	 * hill climb from the prior alone falls into the wrong wall: the
	 * climb starts from the two best of five headings. */
	static const double k[5] = { 0.0, -1.0, 1.0, -2.0, 2.0 };
	lm_pose start[5], best = pr->at, p;
	double v[5], bv = -INFINITY;
	int i, a = 0, c = 1;

	for (i = 0; i < 5; i++) {
		start[i] = pr->at;
		start[i].theta += k[i] * pr->sigma_rad;
		v[i] = evidence * lm__track_field(m, b, &start[i]) -
		       lm__track_prior_cost(pr, &start[i]);
	}
	for (i = 1; i < 5; i++)
		if (v[i] > v[a])
			a = i;
	if (a == c)
		c = 0;
	for (i = 0; i < 5; i++)
		if (i != a && v[i] > v[c])
			c = i;
	for (i = 0; i < 2; i++) {
		double f;

		p = lm__track_refine(m, b, &start[i ? c : a], pr, evidence, pr->sigma_m,
				     0.5 * pr->sigma_rad);
		f = evidence * lm__track_field(m, b, &p) - lm__track_prior_cost(pr, &p);
		if (f > bv) {
			bv = f;
			best = p;
		}
	}
	return best;
}
