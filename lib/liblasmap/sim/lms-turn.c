/* A full turn of the simulated scanner on one spot: the scans of a turn
 * share their rays when headings and beams fall on a common angular
 * lattice, which the LMS's 1 deg / 0.5 deg / 0.25 deg steps always do. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "lasmap/pose.h"
#include "lms-private.h"
#include "parallel.h"

/* Most distinct bearings worth sharing (a 0.0055 deg lattice). */
#define MAX_BEARINGS 65536

static long long gcd_ll(long long a, long long b)
{
	if (a < 0)
		a = -a;
	if (b < 0)
		b = -b;
	while (b) {
		long long t = a % b;

		a = b;
		b = t;
	}
	return a;
}

/* An angle (deg) as a whole number of microdegrees, if it is one. */
static int micro(double deg, long long *out)
{
	double v = deg * 1e6;
	long long r = llround(v);

	if (fabs(v - (double)r) > 1e-6)
		return 0;
	*out = r;
	return 1;
}

typedef struct turn {
	const lm__lms_sim *s;
	const double *exact; /* the distance along each lattice bearing */
	long long n, unit;   /* lattice: n bearings, unit microdegrees apart */
	long long head, start, step; /* microdegrees */
	float *ranges;
} turn;

static void turn_range(void *ctx, size_t begin, size_t end)
{
	const turn *t = ctx;
	size_t k, i, rays = t->s->fan.rays;
	double ex[LM__FAN_MAX];

	for (k = begin; k < end; k++) {
		for (i = 0; i < rays; i++) {
			long long a = (long long)k * t->head + t->start +
				      (long long)i * t->step;
			long long j = (a / t->unit) % t->n;

			ex[i] = t->exact[j < 0 ? j + t->n : j];
		}
		lm__lms_readings(t->s, ex, t->s->first + k, t->ranges + k * rays);
	}
}

int lm_lms_simulate_turn(const lm_lms_model *m, const lm_raycaster *rc,
			 double x, double y, size_t headings,
			 uint64_t first_index, lm_pose *poses, float *ranges)
{
	lm_scanset_info g;
	lm__lms_sim s;
	lm_pose *p = poses;
	long long unit;
	double *bearing = NULL, *exact = NULL;
	size_t k;
	turn t;
	int err, shared;

	if (!ranges || headings < 1 || !isfinite(x) || !isfinite(y))
		return lm_error_set(LM_EINVAL,
				    "LMS turn: need a finite spot, headings >= 1 and an output");
	if ((err = lm__lms_sim_init(&s, m, rc)) < 0)
		return err;
	lm_lms_model_geometry(&g, m);
	if (!p && !(p = malloc(headings * sizeof(*p)))) {
		lm__fan_free(&s.fan);
		return lm_error_set(LM_ENOMEM, "LMS turn: out of memory");
	}
	for (k = 0; k < headings; k++) {
		p[k].x = x;
		p[k].y = y;
		p[k].theta = lm_angle_wrap(2.0 * M_PI * (double)k / (double)headings);
	}
	shared = micro(-m->fov_deg / 2.0, &t.start) &&
		 micro(m->fov_deg / (double)(m->beams - 1), &t.step) &&
		 micro(360.0 / (double)headings, &t.head) &&
		 t.head * (long long)headings == 360000000LL;
	if (shared) {
		unit = gcd_ll(gcd_ll(t.start, t.step), gcd_ll(t.head, 360000000LL));
		shared = 360000000LL / unit <= MAX_BEARINGS;
	}
	if (!shared) {
		/* No small lattice: every scan casts its own rays. */
		lm__fan_free(&s.fan);
		err = lm_lms_simulate(m, rc, p, headings, first_index, ranges);
		if (p != poses)
			free(p);
		return err;
	}
	t.unit = unit;
	t.n = 360000000LL / unit;
	bearing = malloc((size_t)t.n * sizeof(double));
	exact = malloc((size_t)t.n * sizeof(double));
	if (!bearing || !exact) {
		err = lm_error_set(LM_ENOMEM, "LMS turn: out of memory");
		goto out;
	}
	for (k = 0; k < (size_t)t.n; k++)
		bearing[k] = LM_DEG2RAD((double)k * (double)unit * 1e-6);
	lm__raycast_bearings(rc, x, y, bearing, (size_t)t.n, g.max_range, exact);
	t.s = &s;
	t.exact = exact;
	t.ranges = ranges;
	s.first = first_index;
	lm__parallel_for(headings, 8, lm_raycaster_threads(rc), turn_range, &t);
	err = 0;
out:
	free(bearing);
	free(exact);
	lm__fan_free(&s.fan);
	if (p != poses)
		free(p);
	return err;
}
