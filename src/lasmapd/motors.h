/* The motors: an MD22 on an I2C bus (real or simulated) behind the
 * drive commands of drivers/dk40 (speed limit, pad commands, the 500 ms
 * deadman, stop on a bus error). Adds what the server needs on top: a
 * retried recovery after a bus error, and the commanded speeds' dead
 * reckoning for a robot without encoders. */
#ifndef LMD_MOTORS_H
#define LMD_MOTORS_H

#include <lasmap.h>

#include "lm-drive.h"
#include "lm-i2c.h"

typedef struct lmd_motors lmd_motors;

/* Probe the MD22 at @p address on @p bus (borrowed) and start the drive.
 * Returns 0 or the driver's status (lm_error_detail() says why). */
int lmd_motors_open(lmd_motors **out, lm_i2c_bus *bus, unsigned address,
		    const lm_drive_options *o);

/* Stop the motors and free; NULL is ignored. */
void lmd_motors_free(lmd_motors *m);

int lmd_motors_velocity(lmd_motors *m, double v_mps, double w_radps);
int lmd_motors_pad(lmd_motors *m, lm_drive_pad_cmd cmd, double speed_percent);
int lmd_motors_wheels(lmd_motors *m, double left, double right);
int lmd_motors_stop(lmd_motors *m);
int lmd_motors_refresh(lmd_motors *m);

/* Called by the event loop now and then (at least every 100 ms): after a
 * bus error, try to re-initialise the MD22 once a second; integrate the
 * commanded speeds into the dead-reckoned pose. Returns 1 when the fault
 * state changed (a fault appeared or was cleared), else 0. */
int lmd_motors_tick(lmd_motors *m, double now_s);

void lmd_motors_status(lmd_motors *m, lm_drive_status *out);
const lm_drive_options *lmd_motors_options(const lmd_motors *m);

/* The pose integrated from the commanded speeds (m, m, rad from 0,0,0). */
lm_pose lmd_motors_dead_reckoning(const lmd_motors *m);

#endif
