/* libFuzzer target: CARMEN logs (FLASER, RLASER, ROBOTLASER1, ODOM;
 * plain or gzip), every record read and its scan looked at, whole and
 * in byte runs. */
#include "config.h"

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
	/* The same file in byte runs (lasmap-map's survey), a gzip one refused. */
	for (parts = 2; parts <= 3; parts++)
		for (part = 0; part < parts; part++)
			if (lm_carmen_open_part(&r, path, NULL, part, parts) == 0)
				read_all(r);
	fuzz_file_close(fd);
	return 0;
}
