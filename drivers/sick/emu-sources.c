/* Emulator scan sources over liblasmap: a ray-cast world map, and the
 * replay of a scan set. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/errors.h"
#include "lasmap/raycast.h"
#include "lasmap/scanset.h"
#include "lm-sick-emu.h"

int lm_sick_emu_raycast_source(void *payload, const lm_pose *pose, lm_scan *scan)
{
	const lm_raycaster *rc = payload;
	double maxr = lm_scan_max_range(scan);
	size_t i, n = lm_scan_size(scan);

	if (!rc)
		return lm_error_set(LM_EINVAL, "no ray caster given");
	for (i = 0; i < n; i++)
		/* Nothing within the range (+inf) reads as out of range. */
		lm_scan_set_range(scan, i, lm_raycast(rc, pose->x, pose->y,
						      pose->theta + lm_scan_angle(scan, i),
						      maxr));
	return 0;
}

struct lm_sick_emu_replay {
	lm_scanset_reader *r;
	lm_scanset_info info;
	float *ranges;
	uint64_t served;
};

int lm_sick_emu_replay_open(lm_sick_emu_replay **out, const char *path)
{
	lm_sick_emu_replay *p = calloc(1, sizeof(*p));
	int rc;

	if (!p)
		return lm_error_set(LM_ENOMEM, "out of memory");
	if ((rc = lm_scanset_reader_open(&p->r, path)) < 0) {
		free(p);
		return rc;
	}
	p->info = *lm_scanset_reader_info(p->r);
	if (p->info.count == 0 || !(p->ranges = malloc(p->info.rays * sizeof(float)))) {
		rc = p->info.count == 0 ? lm_error_set(LM_EEMPTY, "%s: no scans to replay", path)
					: lm_error_set(LM_ENOMEM, "out of memory");
		lm_scanset_reader_close(p->r);
		free(p);
		return rc;
	}
	/* Read it through once: a bad scan found while streaming could only
	 * be sent as an empty one, again at every round. */
	{
		lm_pose pose;

		while ((rc = lm_scanset_reader_next(p->r, &pose, p->ranges)) > 0)
			;
		if (rc < 0 || (rc = lm_scanset_reader_rewind(p->r)) < 0) {
			lm_sick_emu_replay_free(p);
			return rc;
		}
	}
	*out = p;
	return 0;
}

void lm_sick_emu_replay_free(lm_sick_emu_replay *p)
{
	if (!p)
		return;
	lm_scanset_reader_close(p->r);
	free(p->ranges);
	free(p);
}

uint64_t lm_sick_emu_replay_served(const lm_sick_emu_replay *p)
{
	return p->served;
}

int lm_sick_emu_replay_source(void *payload, const lm_pose *pose, lm_scan *scan)
{
	lm_sick_emu_replay *p = payload;
	double half = 0.5 * lm_scan_step(scan) + 1e-9;
	size_t i, n = lm_scan_size(scan);
	lm_pose recorded;
	int rc;

	(void)pose; /* a recording was taken where it was taken */
	rc = lm_scanset_reader_next(p->r, &recorded, p->ranges);
	if (rc == 0 && (rc = lm_scanset_reader_rewind(p->r)) == 0)
		rc = lm_scanset_reader_next(p->r, &recorded, p->ranges);
	if (rc <= 0)
		return rc < 0 ? rc : lm_error_set(LM_EEMPTY, "the scan set is empty");
	for (i = 0; i < n; i++) {
		double a = lm_scan_angle(scan, i);
		double j = floor((a - p->info.start_angle) / p->info.step + 0.5);

		/* The recorded ray nearest in bearing, if it is close enough. */
		if (j < 0.0 || j >= (double)p->info.rays ||
		    fabs(p->info.start_angle + j * p->info.step - a) > half)
			continue;
		lm_scan_set_range(scan, i, p->ranges[(size_t)j]);
	}
	p->served++;
	return 0;
}
