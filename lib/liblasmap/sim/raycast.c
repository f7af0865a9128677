/* The ray caster: its grid of jump codes, from a distance transform, and
 * the public calls (single rays, fans of rays over threads). The
 * traversal itself is in raycast-trace.c. */
#include "config.h"

#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "edt.h"
#include "lasmap/errors.h"
#include "parallel.h"
#include "raycast-private.h"
#include "world-private.h"

/* The gap between the closed square of each cell and the nearest square
 * that stops a jump (occupied, or the exit ring around the map, so that
 * jumps always land on the map) is the centre distance to the nearest
 * cell of that set grown by one cell in all eight directions: an offset
 * of (a, b) cells leaves gaps of |a| - 1 and |b| - 1 along the axes. */
static int dilated_edt(double *d2, const unsigned char *occ, size_t wp,
		       size_t hp)
{
	unsigned char *grown = calloc(wp * hp, 1);
	size_t x, y;
	int err;

	if (!grown)
		return lm_error_set(LM_ENOMEM, "ray caster: out of memory");
	for (y = 0; y < hp; y++)
		for (x = 0; x < wp; x++) {
			size_t y0 = y ? y - 1 : 0, y1 = y + 1 < hp ? y + 1 : y;
			size_t x0 = x ? x - 1 : 0, x1 = x + 1 < wp ? x + 1 : x;
			size_t i, j;

			if (!occ[y * wp + x] && x && y && x + 1 < wp && y + 1 < hp)
				continue;
			for (j = y0; j <= y1; j++)
				for (i = x0; i <= x1; i++)
					grown[j * wp + i] = 1;
		}
	err = lm__edt_squared(d2, grown, wp, hp);
	free(grown);
	return err;
}

/* The jump lengths of the codes: eighths of a cell up to 8 cells, then
 * 3 % longer at each code. */
static void jump_table(double *jump)
{
	int c;

	for (c = 0; c < LM__JUMP_CODES; c++)
		jump[c] = c <= 64 ? c / 8.0 : jump[c - 1] * 1.03;
}

/* The largest code whose jump does not exceed @p gap (cells). */
static uint8_t jump_code(const double *jump, double gap)
{
	int lo = 0, hi = LM__JUMP_CODES - 1;

	if (!(gap > 0.0))
		return 0;
	while (lo < hi) {
		int mid = (lo + hi + 1) / 2;

		if (jump[mid] <= gap)
			lo = mid;
		else
			hi = mid - 1;
	}
	return (uint8_t)lo;
}

int lm_raycaster_new(lm_raycaster **out, const lm_world *world,
		     const lm_raycast_options *opt)
{
	static const lm_raycast_options defaults = LM_RAYCAST_OPTIONS_INIT;
	lm_raycaster *rc;
	unsigned char *occ = NULL;
	double *d2 = NULL;
	size_t wp, hp, x, y;
	int err;

	if (!out || !world)
		return lm_error_set(LM_EINVAL, "ray caster: no world");
	if (!opt)
		opt = &defaults;
	wp = world->width + 2;
	hp = world->height + 2;
	rc = calloc(1, sizeof(*rc));
	if (!rc || !(rc->cell = malloc(wp * hp)) ||
	    !(occ = calloc(wp * hp, 1)) || !(d2 = malloc(wp * hp * sizeof(double)))) {
		free(occ);
		lm_raycaster_free(rc);
		return lm_error_set(LM_ENOMEM, "ray caster: out of memory for %zu x %zu cells",
				    world->width, world->height);
	}
	rc->wp = wp;
	rc->width = world->width;
	rc->height = world->height;
	rc->resolution = world->resolution;
	rc->origin = world->origin;
	rc->cos_o = world->cos_o;
	rc->sin_o = world->sin_o;
	rc->accelerate = opt->accelerate != 0;
	rc->threads = opt->threads ? opt->threads : lm__online_cpus();
	jump_table(rc->jump);
	rc->jump_min = 8; /* jump[8] = 1 cell */
	for (y = 0; y < world->height; y++)
		for (x = 0; x < world->width; x++)
			occ[(y + 1) * wp + x + 1] =
				world->cell[y * world->width + x] == LM_CELL_OCCUPIED;
	err = dilated_edt(d2, occ, wp, hp);
	if (err < 0) {
		free(occ);
		free(d2);
		lm_raycaster_free(rc);
		return err;
	}
	for (y = 0; y < hp; y++)
		for (x = 0; x < wp; x++) {
			size_t i = y * wp + x;

			if (occ[i])
				rc->cell[i] = LM__CELL_OCC;
			else if (x == 0 || y == 0 || x == wp - 1 || y == hp - 1)
				rc->cell[i] = LM__CELL_EXIT;
			else
				rc->cell[i] = jump_code(rc->jump,
							sqrt(d2[i]) - LM__JUMP_SLACK);
		}
	free(occ);
	free(d2);
	*out = rc;
	return 0;
}

void lm_raycaster_free(lm_raycaster *rc)
{
	if (!rc)
		return;
	free(rc->cell);
	free(rc);
}

unsigned lm_raycaster_threads(const lm_raycaster *rc)
{
	return rc->threads;
}

/* A direction in the grid frame, with the rounding of cos and sin taken
 * out where it decides the answer: a component that is zero but for it
 * (cos(pi/2) is 6e-17, sin(pi) 1.2e-16) becomes zero, and a diagonal's
 * two components are made equal in size. A ray at 90 or 180 degrees
 * then runs along its grid line and one at 45 degrees through the cell
 * corners, placed by the flooring and tie rules rather than by the sign
 * of a rounding error, so that one bearing computed two ways (heading
 * plus beam angle, or directly) gives one answer. */
static void snap_dir(double *dx, double *dy)
{
	if (fabs(*dx) < 1e-12)
		*dx = 0.0;
	if (fabs(*dy) < 1e-12)
		*dy = 0.0;
	if (fabs(fabs(*dx) - fabs(*dy)) < 1e-12)
		*dy = copysign(fabs(*dx), *dy);
}

static void unit_dir(double a, double *dx, double *dy)
{
	*dx = cos(a);
	*dy = sin(a);
	snap_dir(dx, dy);
}

/* Ray origin in padded-grid units, and direction in the grid frame. */
static void to_grid(const lm_raycaster *rc, double x, double y, double *gx,
		    double *gy)
{
	double dx = x - rc->origin.x, dy = y - rc->origin.y;

	*gx = (rc->cos_o * dx + rc->sin_o * dy) / rc->resolution + 1.0;
	*gy = (-rc->sin_o * dx + rc->cos_o * dy) / rc->resolution + 1.0;
}

static double cast(const lm_raycaster *rc, double x, double y, double angle,
		   double max_range, int jump)
{
	double gx, gy, a = angle - rc->origin.theta, dir[2], t;

	if (!isfinite(x) || !isfinite(y) || !isfinite(angle) || !(max_range > 0.0))
		return INFINITY;
	to_grid(rc, x, y, &gx, &gy);
	unit_dir(a, &dir[0], &dir[1]);
	lm__trace_rays(rc, gx, gy, dir, 1, max_range / rc->resolution, jump, &t);
	return t * rc->resolution;
}

double lm_raycast(const lm_raycaster *rc, double x, double y, double angle,
		  double max_range)
{
	return cast(rc, x, y, angle, max_range, rc->accelerate);
}

double lm_raycast_plain(const lm_raycaster *rc, double x, double y,
			double angle, double max_range)
{
	return cast(rc, x, y, angle, max_range, 0);
}

int lm__fan_init(lm__fan *fan, size_t rays, double start_angle, double step,
		 double max_range)
{
	size_t i;

	if (rays < 1 || !isfinite(start_angle) || !isfinite(step) ||
	    !isfinite(max_range) || !(max_range > 0.0))
		return lm_error_set(LM_EINVAL,
				    "ray fan: need rays >= 1, finite angles and a positive range");
	fan->rays = rays;
	fan->max_range = max_range;
	fan->cs = malloc(2 * rays * sizeof(double));
	if (!fan->cs)
		return lm_error_set(LM_ENOMEM, "ray fan: out of memory");
	for (i = 0; i < rays; i++) {
		double a = start_angle + (double)i * step;

		fan->cs[2 * i] = cos(a);
		fan->cs[2 * i + 1] = sin(a);
	}
	return 0;
}

void lm__fan_free(lm__fan *fan)
{
	free(fan->cs);
	fan->cs = NULL;
}

void lm__raycast_fan(const lm_raycaster *rc, const lm__fan *fan,
		     const lm_pose *pose, double *out)
{
	const double a = pose->theta - rc->origin.theta;
	const double c = cos(a), s = sin(a);
	double gx, gy, dir[2 * LM__FAN_MAX];
	size_t i;

	if (!isfinite(pose->x) || !isfinite(pose->y) || !isfinite(pose->theta)) {
		for (i = 0; i < fan->rays; i++)
			out[i] = INFINITY;
		return;
	}
	to_grid(rc, pose->x, pose->y, &gx, &gy);
	for (i = 0; i < fan->rays; i++) {
		double ci = fan->cs[2 * i], si = fan->cs[2 * i + 1];

		dir[2 * i] = c * ci - s * si;
		dir[2 * i + 1] = s * ci + c * si;
		snap_dir(&dir[2 * i], &dir[2 * i + 1]);
	}
	lm__trace_rays(rc, gx, gy, dir, fan->rays, fan->max_range / rc->resolution,
		       rc->accelerate, out);
	for (i = 0; i < fan->rays; i++)
		out[i] *= rc->resolution;
}

void lm__raycast_bearings(const lm_raycaster *rc, double x, double y,
			  const double *bearing, size_t n, double max_range,
			  double *out)
{
	enum { CHUNK = 512 };
	double gx, gy, dir[2 * CHUNK];
	size_t i, k;

	to_grid(rc, x, y, &gx, &gy);
	for (k = 0; k < n; k += CHUNK) {
		size_t m = n - k < CHUNK ? n - k : CHUNK;

		for (i = 0; i < m; i++)
			unit_dir(bearing[k + i] - rc->origin.theta, &dir[2 * i],
				 &dir[2 * i + 1]);
		lm__trace_rays(rc, gx, gy, dir, m, max_range / rc->resolution,
			       rc->accelerate, out + k);
		for (i = 0; i < m; i++)
			out[k + i] *= rc->resolution;
	}
}

typedef struct fans_job {
	const lm_raycaster *rc;
	const lm__fan *fan;
	const lm_pose *poses;
	float *ranges;
} fans_job;

static void fans_range(void *ctx, size_t begin, size_t end)
{
	const fans_job *j = ctx;
	double buf[LM__FAN_MAX];
	size_t k, i, n = j->fan->rays;

	for (k = begin; k < end; k++) {
		float *o = j->ranges + k * n;

		lm__raycast_fan(j->rc, j->fan, &j->poses[k], buf);
		for (i = 0; i < n; i++)
			o[i] = (float)buf[i];
	}
}

int lm_raycast_fans(const lm_raycaster *rc, const lm_pose *poses, size_t n,
		    size_t rays, double start_angle, double step,
		    double max_range, float *ranges)
{
	lm__fan fan;
	fans_job j;
	int err;

	if (!rc || (n > 0 && (!poses || !ranges)))
		return lm_error_set(LM_EINVAL, "ray fans: no caster, poses or output");
	if (rays > LM__FAN_MAX)
		return lm_error_set(LM_EINVAL, "ray fans: at most %d rays per pose",
				    LM__FAN_MAX);
	if ((err = lm__fan_init(&fan, rays, start_angle, step, max_range)) < 0)
		return err;
	j.rc = rc;
	j.fan = &fan;
	j.poses = poses;
	j.ranges = ranges;
	lm__parallel_for(n, 16, rc->threads, fans_range, &j);
	lm__fan_free(&fan);
	return 0;
}
