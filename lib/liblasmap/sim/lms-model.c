/* The simulated SICK LMS: geometry, range limit, quantisation, and
 * Gaussian noise from one reproducible stream per scan. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "lasmap/lms-model.h"
#include "parallel.h"
#include "lms-private.h"
#include "raycast-private.h"

int lm_lms_model_check(const lm_lms_model *m)
{
	if (!m)
		return lm_error_set(LM_EINVAL, "LMS model: none given");
	if (m->fov_deg == 180.0) {
		if (m->beams != 181 && m->beams != 361)
			return lm_error_set(LM_EINVAL,
					    "LMS model: a 180 degree scan has 181 or 361 beams, not %zu",
					    m->beams);
	} else if (m->fov_deg == 100.0) {
		if (m->beams != 101 && m->beams != 201 && m->beams != 401)
			return lm_error_set(LM_EINVAL,
					    "LMS model: a 100 degree scan has 101, 201 or 401 beams, not %zu",
					    m->beams);
	} else {
		return lm_error_set(LM_EINVAL,
				    "LMS model: the field of view is 180 or 100 degrees, not %g",
				    m->fov_deg);
	}
	if (m->units != LM_LMS_MM && m->units != LM_LMS_CM)
		return lm_error_set(LM_EINVAL, "LMS model: units must be mm or cm");
	if (!(m->max_range_m >= 0.0) ||
	    m->max_range_m > (m->units == LM_LMS_MM ? LM_LMS_MAX_RANGE_MM
						    : LM_LMS_MAX_RANGE_CM))
		return lm_error_set(LM_EINVAL,
				    "LMS model: in %s mode the range is at most %g m, not %g",
				    m->units == LM_LMS_MM ? "mm" : "cm",
				    m->units == LM_LMS_MM ? LM_LMS_MAX_RANGE_MM
							  : LM_LMS_MAX_RANGE_CM,
				    m->max_range_m);
	if (!(m->noise_m >= 0.0) || !isfinite(m->noise_m))
		return lm_error_set(LM_EINVAL,
				    "LMS model: the noise must be a finite sigma >= 0 (m)");
	return 0;
}

static double max_range(const lm_lms_model *m)
{
	if (m->max_range_m > 0.0)
		return m->max_range_m;
	return m->units == LM_LMS_MM ? LM_LMS_MAX_RANGE_MM : LM_LMS_MAX_RANGE_CM;
}

int lm_lms_model_geometry(lm_scanset_info *out, const lm_lms_model *m)
{
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "LMS model: no output");
	if ((rc = lm_lms_model_check(m)) < 0)
		return rc;
	out->rays = m->beams;
	out->count = 0;
	out->start_angle = LM_DEG2RAD(-m->fov_deg / 2.0);
	out->step = LM_DEG2RAD(m->fov_deg / (double)(m->beams - 1));
	out->max_range = max_range(m);
	return 0;
}

/* ------------------------------------------------------------ noise */

/* SplitMix64: a fast generator whose every seed gives a good stream, so
 * one stream per scan costs nothing to set up. */
static uint64_t next_u64(uint64_t *s)
{
	uint64_t z = (*s += 0x9E3779B97F4A7C15ULL);

	z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
	z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
	return z ^ (z >> 31);
}

/* (-1, 1), never 0 or 1 exactly. */
static double next_pm1(uint64_t *s)
{
	return ((double)(next_u64(s) >> 11) + 0.5) * 0x1.0p-52 - 1.0;
}

typedef struct gauss {
	uint64_t state;
	double spare;
	int has_spare;
} gauss;

static void gauss_init(gauss *g, uint64_t seed, uint64_t index)
{
	uint64_t s = seed ^ 0x5DEECE66DULL;

	/* Mix the seed and the index through the generator itself so that
	 * neighbouring indices give unrelated streams. */
	g->state = next_u64(&s) ^ index;
	g->state = next_u64(&g->state);
	g->has_spare = 0;
}

/* Standard normal, Marsaglia's polar method (no trigonometry). */
static double gauss_next(gauss *g)
{
	double u, v, r2, f;

	if (g->has_spare) {
		g->has_spare = 0;
		return g->spare;
	}
	do {
		u = next_pm1(&g->state);
		v = next_pm1(&g->state);
		r2 = u * u + v * v;
	} while (r2 >= 1.0 || r2 == 0.0);
	f = sqrt(-2.0 * log(r2) / r2);
	g->spare = v * f;
	g->has_spare = 1;
	return u * f;
}

/* ------------------------------------------------------------ scans */

/* Readings from exact distances: noise from the scan's own stream, one
 * draw for every beam, echo or not, so that beam i always gets the same
 * draw; then the unit, the range limit, and no echo beyond it. */
void lm__lms_readings(const lm__lms_sim *s, const double *exact, uint64_t index,
		      float *out)
{
	const double maxr = s->fan.max_range, q = s->quantum;
	size_t i, n = s->fan.rays;
	gauss g;

	gauss_init(&g, s->m->seed, index);
	for (i = 0; i < n; i++) {
		double r = exact[i], e = s->m->noise_m > 0.0 ? gauss_next(&g) : 0.0;

		if (isinf(r)) {
			out[i] = INFINITY;
			continue;
		}
		r = floor((r + s->m->noise_m * e) / q + 0.5) * q;
		out[i] = r >= maxr ? INFINITY : (float)(r > 0.0 ? r : 0.0);
	}
}

static void simulate_one(const lm__lms_sim *s, const lm_pose *pose,
			 uint64_t index, float *out)
{
	double exact[LM__FAN_MAX];

	lm__raycast_fan(s->rc, &s->fan, pose, exact);
	lm__lms_readings(s, exact, index, out);
}

static void simulate_range(void *ctx, size_t begin, size_t end)
{
	const lm__lms_sim *s = ctx;
	size_t k;

	for (k = begin; k < end; k++)
		simulate_one(s, &s->poses[k], s->first + k,
			     s->ranges + k * s->fan.rays);
}

int lm__lms_sim_init(lm__lms_sim *s, const lm_lms_model *m,
		     const lm_raycaster *rc)
{
	lm_scanset_info g;
	int err;

	if (!rc)
		return lm_error_set(LM_EINVAL, "LMS model: no ray caster");
	if ((err = lm_lms_model_geometry(&g, m)) < 0)
		return err;
	s->m = m;
	s->rc = rc;
	s->quantum = m->units == LM_LMS_MM ? 0.001 : 0.01;
	return lm__fan_init(&s->fan, g.rays, g.start_angle, g.step, g.max_range);
}

int lm_lms_simulate(const lm_lms_model *m, const lm_raycaster *rc,
		    const lm_pose *poses, size_t n, uint64_t first_index,
		    float *ranges)
{
	lm__lms_sim s;
	int err;

	if (n > 0 && (!poses || !ranges))
		return lm_error_set(LM_EINVAL, "LMS model: no poses or output");
	if ((err = lm__lms_sim_init(&s, m, rc)) < 0)
		return err;
	s.poses = poses;
	s.first = first_index;
	s.ranges = ranges;
	lm__parallel_for(n, 8, lm_raycaster_threads(rc), simulate_range, &s);
	lm__fan_free(&s.fan);
	return 0;
}

int lm_lms_simulate_scan(lm_scan **out, const lm_lms_model *m,
			 const lm_raycaster *rc, const lm_pose *pose,
			 uint64_t index)
{
	float r[LM__FAN_MAX];
	lm_scanset_info g;
	lm_scan *scan;
	size_t i;
	lm__lms_sim s;
	int err;

	if (!out || !pose)
		return lm_error_set(LM_EINVAL, "LMS model: no output or pose");
	if ((err = lm__lms_sim_init(&s, m, rc)) < 0)
		return err;
	simulate_one(&s, pose, index, r);
	lm__fan_free(&s.fan);
	lm_lms_model_geometry(&g, m);
	if ((err = lm_scan_new(&scan, g.rays, g.start_angle, g.step,
			       g.max_range)) < 0)
		return err;
	for (i = 0; i < g.rays; i++)
		lm_scan_set_range(scan, i, r[i]);
	lm_scan_set_pose(scan, pose);
	*out = scan;
	return 0;
}
