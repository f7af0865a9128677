/* The motors. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "log.h"
#include "lm-md22.h"
#include "motors.h"

#define RESET_PERIOD_S 1.0

struct lmd_motors {
	lm_md22 *md22;
	lm_drive *drive;
	lm_drive_options opt;
	int fault;
	double last_reset_s, last_tick_s;
	lm_pose dr;
};

int lmd_motors_open(lmd_motors **out, lm_i2c_bus *bus, unsigned address, const lm_drive_options *o)
{
	lmd_motors *m = calloc(1, sizeof(*m));
	int rc;

	if (!m)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = lm_md22_new(&m->md22, bus, address)) < 0 ||
	    (rc = lm_drive_new(&m->drive, m->md22, o)) < 0) {
		lm_md22_free(m->md22);
		free(m);
		return rc;
	}
	lm_drive_get_options(m->drive, &m->opt);
	m->last_tick_s = -1.0;
	*out = m;
	return 0;
}

void lmd_motors_free(lmd_motors *m)
{
	if (!m)
		return;
	lm_drive_stop(m->drive);
	lm_drive_free(m->drive);
	lm_md22_free(m->md22);
	free(m);
}

int lmd_motors_velocity(lmd_motors *m, double v_mps, double w_radps)
{
	return lm_drive_velocity(m->drive, v_mps, w_radps);
}

int lmd_motors_pad(lmd_motors *m, lm_drive_pad_cmd cmd, double speed_percent)
{
	return lm_drive_pad(m->drive, cmd, speed_percent);
}

int lmd_motors_wheels(lmd_motors *m, double left, double right)
{
	return lm_drive_wheels(m->drive, left, right);
}

int lmd_motors_stop(lmd_motors *m)
{
	return lm_drive_stop(m->drive);
}

int lmd_motors_refresh(lmd_motors *m)
{
	return lm_drive_refresh(m->drive);
}

int lmd_motors_tick(lmd_motors *m, double now_s)
{
	lm_drive_status st;
	int changed = 0;

	lm_drive_get_status(m->drive, &st);
	if (m->last_tick_s >= 0.0 && st.moving && !st.fault) {
		double dt = now_s - m->last_tick_s;
		double mid = m->dr.theta + 0.5 * st.w_radps * dt;

		m->dr.x += st.v_mps * dt * cos(mid);
		m->dr.y += st.v_mps * dt * sin(mid);
		m->dr.theta = atan2(sin(m->dr.theta + st.w_radps * dt),
				    cos(m->dr.theta + st.w_radps * dt));
	}
	m->last_tick_s = now_s;
	if ((st.fault != 0) != (m->fault != 0)) {
		changed = 1;
		if (st.fault)
			lmd_warn("motors: stopped by a bus error: %s", st.fault_detail);
		m->fault = st.fault;
	}
	if (st.fault && now_s - m->last_reset_s >= RESET_PERIOD_S) {
		m->last_reset_s = now_s;
		if (lm_drive_reset(m->drive) == 0) {
			lmd_info("motors: the MD22 answers again; fault cleared");
			m->fault = 0;
			changed = 1;
		}
	}
	return changed;
}

void lmd_motors_status(lmd_motors *m, lm_drive_status *out)
{
	lm_drive_get_status(m->drive, out);
}

const lm_drive_options *lmd_motors_options(const lmd_motors *m)
{
	return &m->opt;
}

lm_pose lmd_motors_dead_reckoning(const lmd_motors *m)
{
	return m->dr;
}
