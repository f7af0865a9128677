/* The simulated robot. */
#include "config.h"

#include <errno.h>
#include <math.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "clock.h"
#include "sim-robot.h"

#define STEP_S 0.005 /* 200 Hz */

struct lmd_sim {
	lmd_sim_options opt;
	lm_world *world;
	lm_raycaster *caster;
	lm_sick_emu *emu;
	lm_md22_sim *md22;
	lm_i2c_bus *bus;
	char dir[64], link[96];
	pthread_t thread;
	int running;
	atomic_int stop;
	pthread_mutex_t lock;
	lmd_sim_state st;
	uint64_t rng;
};

/* xorshift64*, seeded: a run is the same on every machine. */
static double uniform(uint64_t *s)
{
	*s ^= *s >> 12;
	*s ^= *s << 25;
	*s ^= *s >> 27;
	return (double)((*s * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

static double gauss(uint64_t *s)
{
	double u = uniform(s), v = uniform(s);

	if (u < 1e-300)
		u = 1e-300;
	return sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

static double wrap(double a)
{
	return atan2(sin(a), cos(a));
}

/* Move @p p by wheel distances dl, dr (m) on a base b: an arc. */
static void arc(lm_pose *p, double dl, double dr, double b)
{
	double d = 0.5 * (dl + dr), dth = (dr - dl) / b;
	double mid = p->theta + 0.5 * dth;
	/* The chord of the arc: d * sinc(dth / 2). */
	double chord = fabs(dth) > 1e-9 ? d * sin(0.5 * dth) / (0.5 * dth) : d;

	p->x += chord * cos(mid);
	p->y += chord * sin(mid);
	p->theta = wrap(p->theta + dth);
}

static int free_at(const lmd_sim *s, double x, double y)
{
	long ix, iy;

	if (lm_world_locate(s->world, x, y, &ix, &iy) < 0 ||
	    lm_world_cell(s->world, ix, iy) != LM_CELL_FREE)
		return 0;
	return lm_world_clearance(s->world, x, y, s->opt.radius_m + 0.05) >= s->opt.radius_m;
}

static void step(lmd_sim *s, double dt)
{
	const lm_drive_options *d = &s->opt.drive;
	double c1, c2, fl, fr, dl, dr;
	lm_pose next;
	int blocked = 0;

	lm_md22_sim_output(s->md22, &c1, &c2);
	fl = d->left_channel == 2 ? c2 : c1;
	fr = d->left_channel == 2 ? c1 : c2;
	if (d->invert_left)
		fl = -fl;
	if (d->invert_right)
		fr = -fr;
	/* Wheel turning over the step (m of tread). */
	dl = fl * d->max_wheel_speed_mps * dt;
	dr = fr * d->max_wheel_speed_mps * dt;

	pthread_mutex_lock(&s->lock);
	next = s->st.truth;
	if (dl != 0.0 || dr != 0.0) {
		arc(&next, dl * (1.0 - s->opt.slip), dr * (1.0 - s->opt.slip), d->wheel_base_m);
		if (!free_at(s, next.x, next.y) &&
		    /* Moving away from an obstacle one is already too close to
		     * is allowed, or a robot started near a wall would be stuck. */
		    lm_world_clearance(s->world, next.x, next.y, s->opt.radius_m + 0.05) <=
			    lm_world_clearance(s->world, s->st.truth.x, s->st.truth.y,
					       s->opt.radius_m + 0.05))
			blocked = 1;
	}
	if (blocked) {
		if (!s->st.blocked)
			s->st.collisions++;
		s->st.v_mps = s->st.w_radps = 0.0;
	} else {
		double nl = s->opt.noise * sqrt(fabs(dl)) * gauss(&s->rng);
		double nr = s->opt.noise * sqrt(fabs(dr)) * gauss(&s->rng);

		s->st.distance_m += hypot(next.x - s->st.truth.x, next.y - s->st.truth.y);
		s->st.v_mps = 0.5 * (dl + dr) * (1.0 - s->opt.slip) / dt;
		s->st.w_radps = (dr - dl) * (1.0 - s->opt.slip) / d->wheel_base_m / dt;
		s->st.truth = next;
		if (dl != 0.0 || dr != 0.0)
			arc(&s->st.odom, dl + nl, dr + nr, d->wheel_base_m);
	}
	s->st.blocked = blocked;
	next = s->st.truth;
	pthread_mutex_unlock(&s->lock);
	lm_sick_emu_set_pose(s->emu, &next);
}

static void *motion(void *arg)
{
	lmd_sim *s = arg;
	struct timespec next;
	double last = lmd_mono();

	clock_gettime(CLOCK_MONOTONIC, &next);
	while (!s->stop) {
		double now;

		next.tv_nsec += (long)(STEP_S * 1e9);
		if (next.tv_nsec >= 1000000000L) {
			next.tv_nsec -= 1000000000L;
			next.tv_sec++;
		}
		while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &next, NULL) == EINTR)
			;
		now = lmd_mono();
		/* After a long pause (a loaded machine), integrate in steps so
		 * that collisions are still seen. */
		while (now - last > 1e-6) {
			double dt = now - last > 2 * STEP_S ? STEP_S : now - last;

			step(s, dt);
			last += dt;
			if (now - last > 1.0) /* never catch up more than a second */
				last = now - 1.0;
		}
	}
	return NULL;
}

/* A free place near the world's centre, for a start without --start. */
static int default_start(lmd_sim *s, lm_pose *out)
{
	lm_bbox b = lm_world_bbox(s->world);
	double cx = 0.5 * (b.xmin + b.xmax), cy = 0.5 * (b.ymin + b.ymax);
	double r, a;

	for (r = 0.0; r < 0.5 * hypot(b.xmax - b.xmin, b.ymax - b.ymin); r += 0.1)
		for (a = 0.0; a < 2 * M_PI; a += r > 0 ? 0.1 / r : 7.0) {
			double x = cx + r * cos(a), y = cy + r * sin(a);

			if (free_at(s, x, y) &&
			    lm_world_clearance(s->world, x, y, s->opt.radius_m + 0.6) >=
				    s->opt.radius_m + 0.5) {
				out->x = x;
				out->y = y;
				out->theta = 0.0;
				return 0;
			}
		}
	return lm_error_set(LM_ENOTFOUND, "%s: no free place for the robot", s->opt.world);
}

void lmd_sim_free(lmd_sim *s)
{
	if (!s)
		return;
	if (s->running) {
		s->stop = 1;
		pthread_join(s->thread, NULL);
	}
	lm_sick_emu_free(s->emu);
	lm_i2c_free(s->bus);
	lm_md22_sim_free(s->md22);
	lm_raycaster_free(s->caster);
	lm_world_free(s->world);
	if (s->dir[0])
		rmdir(s->dir);
	pthread_mutex_destroy(&s->lock);
	free(s);
}

int lmd_sim_start(lmd_sim **out, const lmd_sim_options *o)
{
	lm_sick_emu_options eo = LM_SICK_EMU_OPTIONS_INIT;
	lm_raycast_options ro = LM_RAYCAST_OPTIONS_INIT;
	const char *tmp = getenv("TMPDIR");
	lmd_sim *s = calloc(1, sizeof(*s));
	int rc;

	if (!s)
		return lm_error_set(LM_ENOMEM, "out of memory");
	s->opt = *o;
	s->rng = o->seed * 0x9E3779B97F4A7C15ULL + 1;
	pthread_mutex_init(&s->lock, NULL);
	ro.threads = 1;
	if ((rc = lm_world_load(&s->world, o->world, NULL)) < 0 ||
	    (rc = lm_raycaster_new(&s->caster, s->world, &ro)) < 0)
		goto fail;
	if (o->have_start) {
		s->st.truth = o->start;
		if (!free_at(s, o->start.x, o->start.y)) {
			rc = lm_error_set(LM_EINVAL, "the start (%.2f, %.2f) is not free in %s",
					  o->start.x, o->start.y, o->world);
			goto fail;
		}
	} else if ((rc = default_start(s, &s->st.truth)) < 0) {
		goto fail;
	}
	s->st.odom = s->st.truth;
	/* The pty's own name changes when it is unplugged and plugged back;
	 * the driver re-opens a link that follows it. */
	snprintf(s->dir, sizeof(s->dir), "%s/lasmapd-XXXXXX", tmp && *tmp && strlen(tmp) < 32 ? tmp : "/tmp");
	if (!mkdtemp(s->dir)) {
		s->dir[0] = '\0';
		rc = lm_error_set(LM_EIO, "cannot make a directory for the LMS link: %s",
				  strerror(errno));
		goto fail;
	}
	snprintf(s->link, sizeof(s->link), "%s/lms", s->dir);
	eo.link_path = s->link;
	eo.source = lm_sick_emu_raycast_source;
	eo.source_payload = s->caster;
	eo.pose = s->st.truth;
	eo.boot_s = 0.5;
	if ((rc = lm_sick_emu_start(&s->emu, &eo)) < 0)
		goto fail;
	if ((rc = lm_md22_sim_new(&s->md22, NULL)) < 0 ||
	    (rc = lm_i2c_open_sim(&s->bus, "sim")) < 0 ||
	    (rc = lm_i2c_sim_attach(s->bus, o->md22_address, s->md22)) < 0)
		goto fail;
	if (pthread_create(&s->thread, NULL, motion, s) != 0) {
		rc = lm_error_set(LM_ERROR, "cannot start the simulation's thread");
		goto fail;
	}
	s->running = 1;
	*out = s;
	return 0;
fail:
	lmd_sim_free(s);
	return rc;
}

const char *lmd_sim_lms_path(const lmd_sim *s)
{
	return s->link;
}

lm_i2c_bus *lmd_sim_bus(lmd_sim *s)
{
	return s->bus;
}

lm_sick_emu *lmd_sim_emu(lmd_sim *s)
{
	return s->emu;
}

lm_md22_sim *lmd_sim_md22(lmd_sim *s)
{
	return s->md22;
}

void lmd_sim_state_get(lmd_sim *s, lmd_sim_state *out)
{
	pthread_mutex_lock(&s->lock);
	*out = s->st;
	pthread_mutex_unlock(&s->lock);
}

void lmd_sim_teleport(lmd_sim *s, const lm_pose *pose)
{
	pthread_mutex_lock(&s->lock);
	s->st.truth = *pose;
	s->st.odom = *pose;
	pthread_mutex_unlock(&s->lock);
	lm_sick_emu_set_pose(s->emu, pose);
}
