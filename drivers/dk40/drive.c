/* The drive object: commands to the MD22 under one lock, the deadman
 * monitor thread, and the stop-on-error latch. */
#include "config.h"

#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "lasmap/errors.h"
#include "lm-drive.h"

/* How often the monitor thread retries a stop that did not go through. */
enum { STOP_RETRY_MS = 100 };

struct lm_drive {
	lm_md22 *md22;
	lm_drive_options opt;
	pthread_mutex_t lock;
	pthread_cond_t wake;       /* on CLOCK_MONOTONIC */
	pthread_t thread;
	int quit;
	int armed;                 /* the deadman is counting */
	int64_t deadline_ns;
	int stop_pending;          /* a stop failed: the thread retries it */
	lm_drive_status st;
};

static int64_t now_ns(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (int64_t)ts.tv_sec * 1000000000 + ts.tv_nsec;
}

static struct timespec to_timespec(int64_t ns)
{
	struct timespec ts = { (time_t)(ns / 1000000000), (long)(ns % 1000000000) };

	return ts;
}

static void set_zero(lm_drive *d)
{
	d->st.left = d->st.right = 0.0;
	d->st.level_left = d->st.level_right = 0;
	d->st.v_mps = d->st.w_radps = 0.0;
	d->st.moving = 0;
	d->armed = 0;
}

/* Write both sides' levels to the channels they are wired to. */
static int write_levels(lm_drive *d, int left, int right)
{
	return d->opt.left_channel == 1 ? lm_md22_set_speeds(d->md22, left, right)
					: lm_md22_set_speeds(d->md22, right, left);
}

/* Stop, with the lock held; a stop that fails is left to the thread. */
static int stop_locked(lm_drive *d)
{
	int rc = lm_md22_stop(d->md22);

	if (rc < 0) {
		d->stop_pending = 1;
		pthread_cond_signal(&d->wake);
		return rc;
	}
	d->stop_pending = 0;
	set_zero(d);
	return 0;
}

/* A transfer failed: latch the fault, command stop, keep the first
 * failure's detail for the caller. */
static int halt_locked(lm_drive *d, int rc)
{
	snprintf(d->st.fault_detail, sizeof(d->st.fault_detail), "%s", lm_error_detail());
	d->st.fault = rc;
	stop_locked(d);
	d->armed = 0;
	return lm_error_set(rc, "%s", d->st.fault_detail);
}

static int refuse_if_faulted(const lm_drive *d)
{
	if (!d->st.fault)
		return 0;
	return lm_error_set(d->st.fault, "drive halted by a bus error (%s); lm_drive_reset() "
			    "re-initialises it", d->st.fault_detail);
}

static int apply_locked(lm_drive *d, double l, double r, int clamped)
{
	double big = fmax(fabs(l), fabs(r));
	int ll, lr, rc;

	if ((rc = refuse_if_faulted(d)) < 0)
		return rc;
	if (big > d->opt.speed_limit) {
		l *= d->opt.speed_limit / big;
		r *= d->opt.speed_limit / big;
		clamped = 1;
	}
	ll = lm_drive_level(d->opt.invert_left ? -l : l);
	lr = lm_drive_level(d->opt.invert_right ? -r : r);
	if ((rc = write_levels(d, ll, lr)) < 0)
		return halt_locked(d, rc);
	d->stop_pending = 0;
	d->st.left = l;
	d->st.right = r;
	d->st.level_left = ll;
	d->st.level_right = lr;
	d->st.clamped = clamped;
	lm_drive_wheels_velocity(&d->opt, l, r, &d->st.v_mps, &d->st.w_radps);
	d->st.moving = ll != 0 || lr != 0;
	d->armed = d->st.moving;
	d->deadline_ns = now_ns() + (int64_t)d->opt.deadman_ms * 1000000;
	pthread_cond_signal(&d->wake);
	return 0;
}

static void *monitor(void *arg)
{
	lm_drive *d = arg;
	struct timespec ts;

	pthread_mutex_lock(&d->lock);
	while (!d->quit) {
		int64_t now = now_ns();

		if (d->stop_pending) {
			if (lm_md22_stop(d->md22) == 0) {
				d->stop_pending = 0;
				set_zero(d);
				continue;
			}
			ts = to_timespec(now + (int64_t)STOP_RETRY_MS * 1000000);
			pthread_cond_timedwait(&d->wake, &d->lock, &ts);
			continue;
		}
		if (d->armed && now >= d->deadline_ns) {
			int rc = lm_md22_stop(d->md22);

			d->st.deadman_stops++;
			if (rc == 0) {
				set_zero(d);
				continue;
			}
			/* The motors may still run: keep the state, retry the stop. */
			d->stop_pending = 1;
			d->armed = 0;
			if (!d->st.fault) {
				snprintf(d->st.fault_detail, sizeof(d->st.fault_detail),
					 "%s", lm_error_detail());
				d->st.fault = rc;
			}
			continue;
		}
		if (d->armed) {
			ts = to_timespec(d->deadline_ns);
			pthread_cond_timedwait(&d->wake, &d->lock, &ts);
		} else {
			pthread_cond_wait(&d->wake, &d->lock);
		}
	}
	pthread_mutex_unlock(&d->lock);
	return NULL;
}

/* Probe, mode, acceleration, stop. */
static int init_md22(lm_drive *d)
{
	int rc;

	if ((rc = lm_md22_probe(d->md22, NULL)) < 0 ||
	    (rc = lm_md22_set_mode(d->md22, d->opt.mode)) < 0 ||
	    (rc = lm_md22_set_accel(d->md22, d->opt.accel)) < 0 ||
	    (rc = lm_md22_stop(d->md22)) < 0)
		return rc;
	return 0;
}

int lm_drive_new(lm_drive **out, lm_md22 *md22, const lm_drive_options *opt)
{
	lm_drive_options o = LM_DRIVE_OPTIONS_INIT;
	pthread_condattr_t ca;
	lm_drive *d;
	int rc;

	if (!out || !md22)
		return lm_error_set(LM_EINVAL, "drive: no MD22");
	if (opt)
		o = *opt;
	if ((rc = lm_drive_options_check(&o)) < 0)
		return rc;
	d = calloc(1, sizeof(*d));
	if (!d)
		return lm_error_set(LM_ENOMEM, "out of memory");
	d->md22 = md22;
	d->opt = o;
	if ((rc = init_md22(d)) < 0) {
		free(d);
		return rc;
	}
	pthread_mutex_init(&d->lock, NULL);
	pthread_condattr_init(&ca);
	pthread_condattr_setclock(&ca, CLOCK_MONOTONIC);
	pthread_cond_init(&d->wake, &ca);
	pthread_condattr_destroy(&ca);
	if (pthread_create(&d->thread, NULL, monitor, d) != 0) {
		pthread_cond_destroy(&d->wake);
		pthread_mutex_destroy(&d->lock);
		free(d);
		return lm_error_set(LM_ERROR, "drive: cannot start the deadman thread");
	}
	*out = d;
	return 0;
}

void lm_drive_free(lm_drive *d)
{
	if (!d)
		return;
	pthread_mutex_lock(&d->lock);
	d->quit = 1;
	pthread_cond_signal(&d->wake);
	pthread_mutex_unlock(&d->lock);
	pthread_join(d->thread, NULL);
	/* Stop on close, even after a fault: it may go through now. */
	lm_md22_stop(d->md22);
	pthread_cond_destroy(&d->wake);
	pthread_mutex_destroy(&d->lock);
	free(d);
}

int lm_drive_wheels(lm_drive *d, double left, double right)
{
	int rc;

	if (!isfinite(left) || !isfinite(right))
		return lm_error_set(LM_EINVAL, "drive: wheel fractions %g, %g are not finite", left, right);
	pthread_mutex_lock(&d->lock);
	rc = apply_locked(d, left, right, 0);
	pthread_mutex_unlock(&d->lock);
	return rc;
}

int lm_drive_velocity(lm_drive *d, double v_mps, double w_radps)
{
	double l, r;
	int clamped, rc;

	if ((rc = lm_drive_velocity_wheels(&d->opt, v_mps, w_radps, &l, &r, &clamped)) < 0)
		return rc;
	pthread_mutex_lock(&d->lock);
	rc = apply_locked(d, l, r, clamped);
	pthread_mutex_unlock(&d->lock);
	return rc;
}

int lm_drive_pad(lm_drive *d, lm_drive_pad_cmd cmd, double speed_percent)
{
	double l, r;
	int rc;

	if (cmd == LM_DRIVE_PAD_STOP)
		return lm_drive_stop(d);
	if ((rc = lm_drive_pad_wheels(cmd, speed_percent, d->opt.curve_percent, &l, &r)) < 0)
		return rc;
	pthread_mutex_lock(&d->lock);
	rc = apply_locked(d, l, r, 0);
	pthread_mutex_unlock(&d->lock);
	return rc;
}

int lm_drive_stop(lm_drive *d)
{
	int rc;

	pthread_mutex_lock(&d->lock);
	rc = stop_locked(d);
	if (rc < 0 && !d->st.fault) {
		snprintf(d->st.fault_detail, sizeof(d->st.fault_detail), "%s", lm_error_detail());
		d->st.fault = rc;
	}
	pthread_mutex_unlock(&d->lock);
	return rc;
}

int lm_drive_refresh(lm_drive *d)
{
	int rc;

	pthread_mutex_lock(&d->lock);
	if (d->st.moving)
		rc = apply_locked(d, d->st.left, d->st.right, d->st.clamped);
	else if ((rc = refuse_if_faulted(d)) == 0)
		rc = stop_locked(d);
	pthread_mutex_unlock(&d->lock);
	return rc;
}

int lm_drive_reset(lm_drive *d)
{
	int rc;

	pthread_mutex_lock(&d->lock);
	if ((rc = init_md22(d)) == 0) {
		d->st.fault = 0;
		d->st.fault_detail[0] = '\0';
		d->stop_pending = 0;
		set_zero(d);
	}
	pthread_mutex_unlock(&d->lock);
	return rc;
}

void lm_drive_get_status(lm_drive *d, lm_drive_status *out)
{
	pthread_mutex_lock(&d->lock);
	*out = d->st;
	pthread_mutex_unlock(&d->lock);
}

void lm_drive_get_options(const lm_drive *d, lm_drive_options *out)
{
	*out = d->opt;
}
