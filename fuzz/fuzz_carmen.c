/* libFuzzer target: CARMEN logs (FLASER, RLASER, ROBOTLASER1, ODOM;
 * plain or gzip), every record read and its scan looked at, whole and
 * in byte runs. */
#include "config.h"

#include <stdlib.h>

#include "lasmap/carmen.h"
#include "lasmap/scan.h"
#include "fuzz.h"

static void read_all(lm_carmen_reader *r)
{
	lm_carmen_record rec;
	int i;

	for (i = 0; i < 100000 && lm_carmen_next(r, &rec) > 0; i++) {
		lm_bbox b;

		if (rec.scan)
			lm_scan_bbox(&b, rec.scan);
	}
	lm_carmen_close(r);
}

/* lm_carmen_survey() reads what lm_carmen_next() reads, record by
 * record, each laser's largest valid reading and the same end. */
static void survey_all(const char *path)
{
	lm_carmen_reader *a, *b;
	lm_carmen_record ra, rb;
	int i, rca, rcb;

	if (lm_carmen_open(&a, path, NULL) != 0)
		return;
	if (lm_carmen_open(&b, path, NULL) != 0)
		abort();
	for (i = 0; i < 100000; i++) {
		double largest, mx = -1.0;
		size_t j;

		rca = lm_carmen_next(a, &ra);
		rcb = lm_carmen_survey(b, &rb, &largest);
		if (rca != rcb || (rca > 0 && (ra.kind != rb.kind || ra.line != rb.line)))
			abort();
		if (rca <= 0)
			break;
		for (j = 0; ra.scan && j < lm_scan_size(ra.scan); j++)
			if (lm_scan_status(ra.scan, j) == LM_RAY_VALID && lm_scan_range(ra.scan, j) > mx)
				mx = lm_scan_range(ra.scan, j);
		if (largest != mx)
			abort();
	}
	lm_carmen_close(a);
	lm_carmen_close(b);
}

FUZZ_ENTRY(carmen)
{
	lm_carmen_reader *r;
	char path[32];
	unsigned part, parts;
	int fd = fuzz_file(path, data, size);

	if (fd < 0)
		return 0;
	if (lm_carmen_open(&r, path, NULL) == 0)
		read_all(r);
	survey_all(path);
	/* The same file in byte runs (lasmap-map's survey), a gzip one refused. */
	for (parts = 2; parts <= 3; parts++)
		for (part = 0; part < parts; part++)
			if (lm_carmen_open_part(&r, path, NULL, part, parts) == 0)
				read_all(r);
	fuzz_file_close(fd);
	return 0;
}
