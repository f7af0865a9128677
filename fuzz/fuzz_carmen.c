/* libFuzzer target: CARMEN logs (FLASER, RLASER, ROBOTLASER1, ODOM;
 * plain or gzip), every record read and its scan looked at. */
#include "config.h"

#include "lasmap/carmen.h"
#include "lasmap/scan.h"
#include "fuzz.h"

FUZZ_ENTRY(carmen)
{
	lm_carmen_reader *r;
	lm_carmen_record rec;
	char path[32];
	int fd = fuzz_file(path, data, size), i;

	if (fd < 0)
		return 0;
	if (lm_carmen_open(&r, path, NULL) == 0) {
		for (i = 0; i < 100000 && lm_carmen_next(r, &rec) > 0; i++) {
			lm_bbox b;

			if (rec.scan)
				lm_scan_bbox(&b, rec.scan);
		}
		lm_carmen_close(r);
	}
	fuzz_file_close(fd);
	return 0;
}
