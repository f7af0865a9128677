/* libFuzzer target: the aligner fed from parsed scans. The input is two
 * scan files (points or POLAR) joined by FUZZ_SEP, optionally followed by
 * a third part "X Y DEG", the estimate; or a CARMEN log, whose first two
 * laser scans are aligned with the motion their poses give. Both methods
 * run, then the overlap of the result. */
#include "config.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "lasmap/align.h"
#include "lasmap/carmen.h"
#include "lasmap/pose.h"
#include "lasmap/scan.h"
#include "fuzz.h"

static lm_scan *load(const uint8_t *data, size_t size)
{
	char path[32];
	lm_scan *s = NULL;
	int fd = fuzz_file(path, data, size);

	if (fd < 0)
		return NULL;
	if (lm_scan_load(&s, path, LM_SCAN_FORMAT_AUTO) < 0)
		s = NULL;
	fuzz_file_close(fd);
	return s;
}

/* The first two laser scans of a log, and the second's pose in the
 * first's frame. */
static int from_log(const uint8_t *data, size_t size, lm_scan **ref,
		    lm_scan **cur, lm_pose *est)
{
	lm_carmen_reader *r;
	lm_carmen_record rec;
	lm_pose p[2];
	char path[32];
	int fd = fuzz_file(path, data, size), n = 0, rc, i;

	if (fd < 0)
		return -1;
	if (lm_carmen_open(&r, path, NULL) < 0) {
		fuzz_file_close(fd);
		return -1;
	}
	for (i = 0; i < 1000 && n < 2 && (rc = lm_carmen_next(r, &rec)) > 0; i++) {
		if (!rec.scan || lm_scan_copy(n ? cur : ref, rec.scan) < 0)
			continue;
		p[n++] = rec.pose;
	}
	lm_carmen_close(r);
	fuzz_file_close(fd);
	if (n == 1)
		lm_scan_free(*ref);
	if (n < 2)
		return -1;
	p[0] = lm_pose_inverse(&p[0]);
	*est = lm_pose_compose(&p[0], &p[1]);
	return 0;
}

static void estimate(lm_pose *est, const uint8_t *data, size_t size)
{
	char text[128];
	double deg = 0.0;

	if (!data)
		return;
	if (size >= sizeof(text))
		size = sizeof(text) - 1;
	memcpy(text, data, size);
	text[size] = '\0';
	if (sscanf(text, "%lf %lf %lf", &est->x, &est->y, &deg) == 3)
		est->theta = deg * M_PI / 180.0;
}

FUZZ_ENTRY(align)
{
	static const lm_align_method methods[] = { LM_ALIGN_HISTOGRAM, LM_ALIGN_REFINED };
	const uint8_t *b, *c;
	size_t na, nb, nc, i;
	lm_scan *ref = NULL, *cur = NULL;
	lm_pose est = { 0.0, 0.0, 0.0 };

	na = fuzz_split(data, size, &b, &nb);
	if (b) {
		nb = fuzz_split(b, nb, &c, &nc);
		ref = load(data, na);
		cur = ref ? load(b, nb) : NULL;
		estimate(&est, c, nc);
	} else if (from_log(data, size, &ref, &cur, &est) < 0) {
		return 0;
	}
	for (i = 0; ref && cur && i < 2; i++) {
		lm_align_options o = LM_ALIGN_OPTIONS_INIT;
		lm_align_result res;
		double overlap;

		o.method = methods[i];
		o.projection_filter = (int)i && lm_scan_is_polar(ref) &&
				      lm_scan_is_polar(cur);
		if (lm_align(&res, ref, cur, &est, &o) == 0)
			lm_align_overlap(&overlap, ref, cur, &res.pose, o.match_distance_m);
	}
	lm_scan_free(ref);
	lm_scan_free(cur);
	return 0;
}
