/* Scans to and from the protocol's Scan message. */
#include "config.h"

#include <math.h>

#include "lasmap/errors.h"
#include "lasmap/protocol.h"
#include "lasmap.pb-c.h"

int lm_proto_scan_to_lm(lm_scan **out, const struct Lm__Lasmap__Scan *m)
{
	lm_scan *s;
	size_t i, n;
	int rc;

	if (!out || !m)
		return lm_error_set(LM_EINVAL, "no scan message");
	n = m->n_ranges_m;
	if (n < 1 || n > LM_SCAN_MAX_RAYS)
		return lm_error_set(LM_EFORMAT, "scan of %zu rays (1..%d)", n,
				    LM_SCAN_MAX_RAYS);
	if (m->n_status != n)
		return lm_error_set(LM_EFORMAT, "scan of %zu ranges with %zu statuses",
				    n, m->n_status);
	if (!m->has_start_angle_rad || !isfinite(m->start_angle_rad) ||
	    fabs(m->start_angle_rad) > 8.0)
		return lm_error_set(LM_EFORMAT, "scan without a usable start angle");
	if (!m->has_step_rad || !isfinite(m->step_rad) || m->step_rad <= 0.0 ||
	    m->step_rad > 1.0)
		return lm_error_set(LM_EFORMAT, "scan without a usable angular step");
	if (!m->has_max_range_m || !isfinite(m->max_range_m) || m->max_range_m <= 0.0)
		return lm_error_set(LM_EFORMAT, "scan without a usable maximum range");
	if (m->has_timestamp_s && !isfinite(m->timestamp_s))
		return lm_error_set(LM_EFORMAT, "scan timestamp not finite");
	rc = lm_scan_new(&s, n, m->start_angle_rad, m->step_rad, m->max_range_m);
	if (rc < 0)
		return rc;
	for (i = 0; i < n; i++) {
		uint32_t st = m->status[i];

		/* The range classifies a ray marked valid; an invalid ray keeps
		 * its reason, and a reason from a newer peer reads as filtered. */
		lm_scan_set_range(s, i, m->ranges_m[i]);
		if (st != LM_RAY_VALID)
			lm_scan_invalidate(s, i, st <= LM_RAY_FILTERED ? (lm_ray_status)st
								 : LM_RAY_FILTERED);
	}
	if (m->has_timestamp_s)
		lm_scan_set_timestamp(s, m->timestamp_s);
	if (m->odometry) {
		lm_pose p = { m->odometry->x_m, m->odometry->y_m,
			      m->odometry->theta_rad };

		if (isfinite(p.x) && isfinite(p.y) && isfinite(p.theta))
			lm_scan_set_pose(s, &p);
	}
	*out = s;
	return 0;
}

int lm_proto_scan_from_lm(struct Lm__Lasmap__Scan *m, float *ranges,
			  uint32_t *status, const lm_scan *s)
{
	size_t i, n;

	if (!m || !ranges || !status || !s || !lm_scan_is_polar(s))
		return lm_error_set(LM_EINVAL, "a Scan message needs a polar scan");
	n = lm_scan_size(s);
	for (i = 0; i < n; i++) {
		ranges[i] = (float)lm_scan_range(s, i);
		status[i] = (uint32_t)lm_scan_status(s, i);
	}
	m->n_ranges_m = n;
	m->ranges_m = ranges;
	m->n_status = n;
	m->status = status;
	m->has_start_angle_rad = 1;
	m->start_angle_rad = lm_scan_start_angle(s);
	m->has_step_rad = 1;
	m->step_rad = lm_scan_step(s);
	m->has_max_range_m = 1;
	m->max_range_m = lm_scan_max_range(s);
	m->has_timestamp_s = 1;
	m->timestamp_s = lm_scan_timestamp(s);
	return 0;
}
