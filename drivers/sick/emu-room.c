/* The emulator's default world: an analytic rectangular room. */
#include "config.h"

#include <math.h>

#include "lm-sick-emu.h"

/* Distance along (c, s) from (x, y) to the wall pair lo/hi of one axis. */
static double to_walls(double p, double d, double lo, double hi)
{
	if (d > 0.0)
		return (hi - p) / d;
	if (d < 0.0)
		return (lo - p) / d;
	return INFINITY;
}

int lm_sick_emu_room_source(void *payload, const lm_pose *pose, lm_scan *scan)
{
	static const lm_sick_emu_room def = LM_SICK_EMU_ROOM_INIT;
	const lm_sick_emu_room *room = payload ? payload : &def;
	size_t i, n = lm_scan_size(scan);

	if (!(pose->x > room->xmin && pose->x < room->xmax &&
	      pose->y > room->ymin && pose->y < room->ymax))
		return 0; /* outside: every ray stays "no echo" */
	for (i = 0; i < n; i++) {
		double a = pose->theta + lm_scan_angle(scan, i);
		double c = cos(a), s = sin(a);
		double tx = to_walls(pose->x, c, room->xmin, room->xmax);
		double ty = to_walls(pose->y, s, room->ymin, room->ymax);

		lm_scan_set_range(scan, i, tx < ty ? tx : ty);
	}
	return 0;
}
