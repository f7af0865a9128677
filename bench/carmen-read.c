/*
 * bench/carmen-read: the CARMEN reader alone, PASSES times over a log:
 * `survey` reads it as lasmap-map's survey does (lm_carmen_survey(): the
 * records and each laser's largest valid reading, no scan built), `read`
 * as its mapping pass does (lm_carmen_next(): every scan built). Prints
 * the records, the scans and a checksum (the largest readings, or each
 * scan's first and last), so that two builds can be timed against each
 * other (bench/paired.sh) and be seen to read the same.
 *
 *   bench/carmen-read LOG survey|read [PASSES]
 */
#include "config.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <lasmap.h>

int main(int argc, char **argv)
{
	lm_carmen_reader *r;
	lm_carmen_record rec;
	double sum = 0.0, largest;
	size_t records = 0, scans = 0, n;
	long passes = argc > 3 ? strtol(argv[3], NULL, 10) : 1;
	int survey, rc = 0;

	if (argc < 3 || (strcmp(argv[2], "survey") && strcmp(argv[2], "read")) ||
	    passes < 1) {
		fprintf(stderr, "usage: bench/carmen-read LOG survey|read [PASSES]\n");
		return 2;
	}
	survey = !strcmp(argv[2], "survey");
	for (; passes > 0; passes--) {
		if (lm_carmen_open(&r, argv[1], NULL) < 0)
			break;
		while ((rc = survey ? lm_carmen_survey(r, &rec, &largest)
				    : lm_carmen_next(r, &rec)) > 0) {
			records++;
			if (survey && rec.kind != LM_CARMEN_ODOM) {
				scans++;
				sum += largest;
			}
			/* A scan's ends only: a sum over every ray would time
			 * the sum as much as the reader. */
			if (rec.scan) {
				n = lm_scan_size(rec.scan);
				sum += lm_scan_range(rec.scan, 0) + lm_scan_range(rec.scan, n - 1);
				scans++;
			}
		}
		lm_carmen_close(r);
		if (rc < 0)
			break;
	}
	if (passes > 0) {
		fprintf(stderr, "bench/carmen-read: %s\n", lm_error_detail());
		return 1;
	}
	printf("%zu records, %zu scans, checksum %.17g\n", records, scans, sum);
	return 0;
}
