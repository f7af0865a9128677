/* The laser: the LMS driver (drivers/sick) on a reader thread of its own,
 * so that the scanner's initialisation, a stall or a reconnection never
 * holds up the clients. Scans and changes of state go to the event loop
 * through a small queue and an eventfd. */
#ifndef LMD_LASER_H
#define LMD_LASER_H

#include <stdint.h>

#include <lasmap.h>

#include "lm-sick.h"

typedef enum lmd_laser_state {
	LMD_LASER_OK = 0,        /* scans flowing */
	LMD_LASER_STALLED = 1,   /* no scan for longer than the stall time */
	LMD_LASER_UNPLUGGED = 2, /* the device went away; reconnecting */
	LMD_LASER_FAILED = 3     /* initialisation failed; retrying */
} lmd_laser_state;

typedef struct lmd_laser lmd_laser;

/* A snapshot of what the reader thread knows. */
typedef struct lmd_laser_status {
	lmd_laser_state state;
	char detail[256];          /* why, when not OK */
	lm_sick_stats stats;       /* the driver's counters */
	lm_sick_info info;         /* what initialisation found */
	uint64_t queue_overruns;   /* scans the event loop did not take in time */
	unsigned changes;          /* bumped at every change of state */
	uint64_t config_done;      /* ticket of the last reconfiguration carried out */
	int config_rc;             /* its status */
	char config_detail[256];   /* why it failed */
} lmd_laser_status;

/* Open and initialise the scanner on @p device (blocking: the driver finds
 * the rate and sets it up), then start the reader thread. @p event_fd is
 * an eventfd written at every scan and change of state. Returns 0 or the
 * driver's status (lm_error_detail() says why). */
int lmd_laser_start(lmd_laser **out, const char *device, const lm_sick_options *o,
		    int event_fd);

/* Ask the reader thread to set the scanner up again with @p o (variant,
 * units): it closes the driver and opens it anew, and on failure goes
 * back to the settings it had. The result comes as a change of
 * lmd_laser_status.config_done; @p ticket identifies the request there.
 * Returns 0, or LM_EBUSY while another request is being carried out. */
int lmd_laser_reconfigure(lmd_laser *l, const lm_sick_options *o, uint64_t ticket);

/* The options the driver runs with. */
lm_sick_options lmd_laser_options(lmd_laser *l);

/* Stop the thread, close the scanner; NULL is ignored. */
void lmd_laser_free(lmd_laser *l);

/* The oldest scan waiting (the caller frees it). Returns 0 or LM_EEMPTY. */
int lmd_laser_take(lmd_laser *l, lm_scan **out);

void lmd_laser_status_get(lmd_laser *l, lmd_laser_status *out);

const char *lmd_laser_state_name(lmd_laser_state s);

#endif
