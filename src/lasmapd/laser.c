/* The laser's reader thread. */
#include "config.h"

#include <errno.h>
#include <poll.h>
#include <pthread.h>
#include <stdatomic.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "clock.h"
#include "laser.h"
#include "log.h"

#define QUEUE_CAP 8          /* scans: ~0.1 s at 75 Hz */
#define READ_TIMEOUT_MS 200  /* also how often the thread checks for stop */
#define STALL_S 0.5          /* no scan for this long: stalled (a scan is 13-27 ms) */
#define RECONNECT_MS 1000

struct lmd_laser {
	lm_sick *sick;
	int event_fd;
	pthread_t thread;
	pthread_mutex_t lock;
	atomic_int stop;
	lm_sick_options opt;
	char *device;
	atomic_int have_request;   /* a reconfiguration waits */
	lm_sick_options request;
	uint64_t ticket;
	lm_scan *q[QUEUE_CAP];
	size_t qhead, qlen;
	lmd_laser_status st;
};

const char *lmd_laser_state_name(lmd_laser_state s)
{
	switch (s) {
	case LMD_LASER_OK: return "ok";
	case LMD_LASER_STALLED: return "stalled";
	case LMD_LASER_UNPLUGGED: return "unplugged";
	case LMD_LASER_FAILED: return "failed";
	}
	return "?";
}

static void wake(lmd_laser *l)
{
	uint64_t one = 1;

	if (write(l->event_fd, &one, sizeof(one)) < 0 && errno != EAGAIN)
		lmd_warn("laser: cannot wake the event loop: %s", strerror(errno));
}

static void set_state(lmd_laser *l, lmd_laser_state s, const char *detail)
{
	int changed;

	pthread_mutex_lock(&l->lock);
	changed = l->st.state != s;
	if (changed) {
		l->st.state = s;
		snprintf(l->st.detail, sizeof(l->st.detail), "%s", detail ? detail : "");
		l->st.changes++;
	}
	pthread_mutex_unlock(&l->lock);
	if (changed) {
		if (s == LMD_LASER_OK)
			lmd_info("laser: scans flowing again");
		else
			lmd_warn("laser: %s: %s", lmd_laser_state_name(s), detail ? detail : "");
		wake(l);
	}
}

static void push(lmd_laser *l, lm_scan *scan)
{
	pthread_mutex_lock(&l->lock);
	if (l->qlen == QUEUE_CAP) { /* the loop is behind: lose the oldest */
		lm_scan_free(l->q[l->qhead]);
		l->qhead = (l->qhead + 1) % QUEUE_CAP;
		l->qlen--;
		l->st.queue_overruns++;
	}
	l->q[(l->qhead + l->qlen) % QUEUE_CAP] = scan;
	l->qlen++;
	l->st.stats = lm_sick_stats_get(l->sick);
	pthread_mutex_unlock(&l->lock);
	wake(l);
}

/* A reconfiguration: the driver anew with the new options, or back to
 * the old ones. */
static void reconfigure(lmd_laser *l)
{
	lm_sick_options o;
	uint64_t ticket;
	lm_sick *fresh = NULL;
	int rc;

	pthread_mutex_lock(&l->lock);
	o = l->request;
	ticket = l->ticket;
	pthread_mutex_unlock(&l->lock);
	lm_sick_close(l->sick);
	l->sick = NULL;
	rc = lm_sick_open(&fresh, l->device, &o);
	pthread_mutex_lock(&l->lock);
	l->st.config_rc = rc;
	snprintf(l->st.config_detail, sizeof(l->st.config_detail), "%s",
		 rc < 0 ? lm_error_detail() : "");
	pthread_mutex_unlock(&l->lock);
	if (rc < 0) {
		lmd_warn("laser: the new settings failed (%s); back to the old ones",
			 l->st.config_detail);
		while (!l->stop && lm_sick_open(&fresh, l->device, &l->opt) < 0)
			poll(NULL, 0, 200);
	} else {
		l->opt = o;
		lmd_info("laser: set up again: %d deg at %d/100 deg, %s", o.fov_deg, o.res_cdeg,
			 o.units == LM_SICK_UNITS_MM_8M ? "mm" : "cm");
	}
	pthread_mutex_lock(&l->lock);
	l->sick = fresh;
	if (fresh)
		l->st.info = *lm_sick_info_get(fresh);
	l->have_request = 0;
	l->st.config_done = ticket;
	pthread_mutex_unlock(&l->lock);
	wake(l);
}

static void *reader(void *arg)
{
	lmd_laser *l = arg;
	double last = lmd_mono();

	while (!l->stop) {
		lm_scan *scan = NULL;
		int rc;

		if (l->have_request) {
			reconfigure(l);
			last = lmd_mono();
			if (!l->sick)
				break; /* stopping */
		}
		rc = lm_sick_read_scan(&scan, l->sick, READ_TIMEOUT_MS);

		if (rc == 0) {
			last = lmd_mono();
			push(l, scan);
			set_state(l, LMD_LASER_OK, NULL);
		} else if (rc == LM_ETIMEOUT) {
			if (lmd_mono() - last > STALL_S)
				set_state(l, LMD_LASER_STALLED, "no scan for 0.5 s");
		} else {
			char detail[256];

			snprintf(detail, sizeof(detail), "%s", lm_error_detail());
			set_state(l, rc == LM_ENODEV ? LMD_LASER_UNPLUGGED : LMD_LASER_FAILED, detail);
			/* Re-open and re-initialise until it answers or we stop. */
			while (!l->stop && (rc = lm_sick_reconnect(l->sick, RECONNECT_MS)) < 0)
				;
			if (rc == 0) {
				lmd_info("laser: reconnected");
				last = lmd_mono();
			}
		}
	}
	return NULL;
}

int lmd_laser_start(lmd_laser **out, const char *device, const lm_sick_options *o, int event_fd)
{
	lmd_laser *l = calloc(1, sizeof(*l));
	int rc, attempt;

	if (!l || !(l->device = strdup(device))) {
		free(l);
		return lm_error_set(LM_ENOMEM, "out of memory");
	}
	l->event_fd = event_fd;
	l->opt = o ? *o : (lm_sick_options)LM_SICK_OPTIONS_INIT;
	pthread_mutex_init(&l->lock, NULL);
	/* A scanner still booting, or a loaded host, can miss a reply: a
	 * few attempts before giving up. */
	for (attempt = 0; (rc = lm_sick_open(&l->sick, device, o)) == LM_ETIMEOUT && attempt < 2;
	     attempt++)
		lmd_warn("laser: %s; trying again", lm_error_detail());
	if (rc < 0) {
		pthread_mutex_destroy(&l->lock);
		free(l->device);
		free(l);
		return rc;
	}
	l->st.info = *lm_sick_info_get(l->sick);
	l->st.stats = lm_sick_stats_get(l->sick);
	if (pthread_create(&l->thread, NULL, reader, l) != 0) {
		lm_sick_close(l->sick);
		pthread_mutex_destroy(&l->lock);
		free(l->device);
		free(l);
		return lm_error_set(LM_ERROR, "cannot start the laser's thread");
	}
	*out = l;
	return 0;
}

void lmd_laser_free(lmd_laser *l)
{
	if (!l)
		return;
	l->stop = 1;
	pthread_join(l->thread, NULL);
	lm_sick_close(l->sick);
	while (l->qlen) {
		lm_scan_free(l->q[l->qhead]);
		l->qhead = (l->qhead + 1) % QUEUE_CAP;
		l->qlen--;
	}
	pthread_mutex_destroy(&l->lock);
	free(l->device);
	free(l);
}

int lmd_laser_reconfigure(lmd_laser *l, const lm_sick_options *o, uint64_t ticket)
{
	int rc = 0;

	pthread_mutex_lock(&l->lock);
	if (l->have_request) {
		rc = LM_EBUSY;
	} else {
		l->request = *o;
		l->ticket = ticket;
		l->have_request = 1;
	}
	pthread_mutex_unlock(&l->lock);
	return rc;
}

lm_sick_options lmd_laser_options(lmd_laser *l)
{
	lm_sick_options o;

	pthread_mutex_lock(&l->lock);
	o = l->have_request ? l->request : l->opt;
	pthread_mutex_unlock(&l->lock);
	return o;
}

int lmd_laser_take(lmd_laser *l, lm_scan **out)
{
	int rc = LM_EEMPTY;

	pthread_mutex_lock(&l->lock);
	if (l->qlen) {
		*out = l->q[l->qhead];
		l->qhead = (l->qhead + 1) % QUEUE_CAP;
		l->qlen--;
		rc = 0;
	}
	pthread_mutex_unlock(&l->lock);
	return rc;
}

void lmd_laser_status_get(lmd_laser *l, lmd_laser_status *out)
{
	pthread_mutex_lock(&l->lock);
	*out = l->st;
	pthread_mutex_unlock(&l->lock);
}
