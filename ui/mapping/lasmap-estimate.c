/* The estimate dialog's numbers and sign conventions. */
#include "config.h"

#include <math.h>

#include "src/cli.h"
#include "lasmap-estimate.h"

gboolean lasmap_estimate_parse(const char *text, double *out)
{
	g_autofree char *t = g_strstrip(g_strdup(text ? text : ""));
	double v;

	if (*t == '\0') {
		*out = 0.0;
		return TRUE;
	}
	if (cli_parse_double(t, &v) < 0 || !isfinite(v))
		return FALSE;
	*out = v;
	return TRUE;
}

lm_pose lasmap_estimate_to_pose(double x_right_m, double y_forward_m,
				double angle_cw_deg)
{
	lm_pose p;

	p.x = y_forward_m;
	p.y = -x_right_m;
	p.theta = -LM_DEG2RAD(angle_cw_deg);
	return p;
}

void lasmap_estimate_from_pose(const lm_pose *pose, double *x_right_m,
			       double *y_forward_m, double *angle_cw_deg)
{
	*x_right_m = -pose->y;
	*y_forward_m = pose->x;
	*angle_cw_deg = -LM_RAD2DEG(pose->theta);
}
