/* Differential-drive arithmetic: pad commands and velocities to wheel
 * fractions, fractions to MD22 levels, and back. No I/O. */
#include "config.h"

#include <math.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-drive.h"

int lm_drive_options_check(const lm_drive_options *o)
{
	if (!o)
		return lm_error_set(LM_EINVAL, "drive: no options");
	if (!(o->wheel_base_m > 0.0) || !isfinite(o->wheel_base_m))
		return lm_error_set(LM_EINVAL, "drive: wheel_base_m must be > 0 (m), not %g", o->wheel_base_m);
	if (!(o->max_wheel_speed_mps > 0.0) || !isfinite(o->max_wheel_speed_mps))
		return lm_error_set(LM_EINVAL, "drive: max_wheel_speed_mps must be > 0 (m/s), not %g",
				    o->max_wheel_speed_mps);
	if (!(o->speed_limit > 0.0 && o->speed_limit <= 1.0))
		return lm_error_set(LM_EINVAL, "drive: speed_limit must be in (0, 1], not %g", o->speed_limit);
	if (!(o->curve_percent >= 0.0 && o->curve_percent <= 1.0))
		return lm_error_set(LM_EINVAL, "drive: curve_percent must be in [0, 1], not %g",
				    o->curve_percent);
	if (o->accel > 255)
		return lm_error_set(LM_EINVAL, "drive: accel must be 0..255, not %u", o->accel);
	if (o->deadman_ms < 20 || o->deadman_ms > 60000)
		return lm_error_set(LM_EINVAL, "drive: deadman_ms must be 20..60000, not %u", o->deadman_ms);
	if (o->mode != LM_MD22_MODE_UNSIGNED && o->mode != LM_MD22_MODE_SIGNED)
		return lm_error_set(LM_EINVAL, "drive: mode must be 0 or 1 (the drive mixes the "
				    "channels itself), not %d", (int)o->mode);
	if (o->left_channel != 1 && o->left_channel != 2)
		return lm_error_set(LM_EINVAL, "drive: left_channel must be 1 or 2, not %d", o->left_channel);
	return 0;
}

int lm_drive_pad_wheels(lm_drive_pad_cmd cmd, double pct, double curve,
			double *left, double *right)
{
	double p, c = curve, l, r;

	if (isnan(pct) || !(curve >= 0.0 && curve <= 1.0))
		return lm_error_set(LM_EINVAL, "drive: speed %g %% or curve %g is not a number in range",
				    pct, curve);
	p = pct < 0.0 ? 0.0 : pct > 100.0 ? 1.0 : pct / 100.0;
	switch (cmd) {
	case LM_DRIVE_PAD_STOP: l = 0.0; r = 0.0; break;
	case LM_DRIVE_PAD_FORWARD: l = p; r = p; break;
	case LM_DRIVE_PAD_BACK: l = -p; r = -p; break;
	case LM_DRIVE_PAD_FORWARD_LEFT: l = c * p; r = p; break;
	case LM_DRIVE_PAD_FORWARD_RIGHT: l = p; r = c * p; break;
	case LM_DRIVE_PAD_BACK_LEFT: l = -c * p; r = -p; break;
	case LM_DRIVE_PAD_BACK_RIGHT: l = -p; r = -c * p; break;
	case LM_DRIVE_PAD_SPIN_LEFT: l = -p; r = p; break;
	case LM_DRIVE_PAD_SPIN_RIGHT: l = p; r = -p; break;
	default:
		return lm_error_set(LM_EINVAL, "drive: %d is not a pad command", (int)cmd);
	}
	*left = l;
	*right = r;
	return 0;
}

int lm_drive_velocity_wheels(const lm_drive_options *o, double v, double w,
			     double *left, double *right, int *clamped)
{
	double l, r, big, k;

	if (!isfinite(v) || !isfinite(w))
		return lm_error_set(LM_EINVAL, "drive: velocity (%g m/s, %g rad/s) is not finite", v, w);
	/* Work on v/k and w/k so that huge finite inputs (1e308) cannot
	 * overflow to inf and then give inf * 0 = NaN. */
	k = fmax(1.0, fmax(fabs(v), fabs(w)));
	l = (v / k - w / k * o->wheel_base_m / 2.0) / o->max_wheel_speed_mps;
	r = (v / k + w / k * o->wheel_base_m / 2.0) / o->max_wheel_speed_mps;
	big = fmax(fabs(l), fabs(r)); /* the true largest is big * k */
	if (clamped)
		*clamped = big > o->speed_limit / k;
	if (big > o->speed_limit / k) {
		/* Scale both: the curvature v/w stays, the pace drops. */
		l *= o->speed_limit / big;
		r *= o->speed_limit / big;
	} else {
		l *= k;
		r *= k;
	}
	*left = l;
	*right = r;
	return 0;
}

void lm_drive_wheels_velocity(const lm_drive_options *o, double left,
			      double right, double *v, double *w)
{
	*v = (left + right) / 2.0 * o->max_wheel_speed_mps;
	*w = (right - left) / o->wheel_base_m * o->max_wheel_speed_mps;
}

int lm_drive_level(double f)
{
	double v;

	if (isnan(f))
		return 0;
	v = round(f * LM_DRIVE_MAX_LEVEL);
	return v < -128.0 ? -128 : v > 127.0 ? 127 : (int)v;
}

static const struct {
	const char *name, *original;
} pad_names[LM_DRIVE_PAD_COUNT] = {
	{ "stop", "quieto_parao" },
	{ "forward", "palante" },
	{ "back", "patras" },
	{ "forward-left", "turn_up_left" },
	{ "forward-right", "turn_up_right" },
	{ "back-left", "turn_down_left" },
	{ "back-right", "turn_down_right" },
	{ "spin-left", "turnover_left" },
	{ "spin-right", "turnover_right" },
};

const char *lm_drive_pad_name(lm_drive_pad_cmd cmd)
{
	return (unsigned)cmd < LM_DRIVE_PAD_COUNT ? pad_names[cmd].name : "unknown";
}

int lm_drive_pad_parse(const char *name, lm_drive_pad_cmd *out)
{
	int i;

	for (i = 0; name && i < LM_DRIVE_PAD_COUNT; i++)
		if (strcmp(name, pad_names[i].name) == 0 ||
		    strcmp(name, pad_names[i].original) == 0) {
			*out = (lm_drive_pad_cmd)i;
			return 0;
		}
	return lm_error_set(LM_EINVAL, "drive: '%s' is not a pad command (stop, forward, back, "
			    "forward-left, forward-right, back-left, back-right, spin-left, spin-right)",
			    name ? name : "");
}
