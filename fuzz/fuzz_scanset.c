/* libFuzzer target: scan sets in both formats (binary .lss and text,
 * plain or gzip): the header, every scan as ranges and as lm_scan, a
 * rewind and a block read, the world the set carries (read after a
 * scan, so that the reader must come back to the next one), and a PCA
 * built from a small set (the build reads binary records raw and checks
 * them itself). */
#include "config.h"

#include <stdlib.h>

#include "lasmap/pca.h"
#include "lasmap/scan.h"
#include "lasmap/scanset.h"
#include "lasmap/world.h"
#include "fuzz.h"

/* Enough to cover the loops; a long valid set is not more interesting. */
#define MAX_SCANS 2000
/* The PCA's eigenvectors cost the cube of the rays: small sets only. */
#define PCA_MAX_RAYS 64

FUZZ_ENTRY(scanset)
{
	lm_scanset_reader *r;
	const lm_scanset_info *info;
	char path[32];
	float *ranges;
	lm_pose poses[4];
	int fd = fuzz_file(path, data, size), i;

	if (fd < 0)
		return 0;
	if (lm_scanset_reader_open(&r, path) < 0) {
		fuzz_file_close(fd);
		return 0;
	}
	info = lm_scanset_reader_info(r);
	lm_scanset_reader_format(r);
	ranges = malloc(4 * info->rays * sizeof(*ranges));
	if (ranges) {
		size_t got;

		lm_world *w;

		if (lm_scanset_reader_next(r, poses, ranges) > 0 &&
		    lm_scanset_reader_world(&w, r) == 0) {
			lm_world_count(w, LM_CELL_OCCUPIED);
			lm_world_free(w);
		}
		for (i = 0; i < MAX_SCANS && lm_scanset_reader_next(r, poses, ranges) > 0; i++)
			;
		if (lm_scanset_reader_rewind(r) == 0) {
			lm_scan *s;

			for (i = 0; i < MAX_SCANS && lm_scanset_reader_next_scan(r, &s) > 0; i++)
				lm_scan_free(s);
		}
		if (lm_scanset_reader_rewind(r) == 0)
			for (i = 0; i < MAX_SCANS &&
			     lm_scanset_reader_read_block(r, poses, ranges, 4, &got) == 0 &&
			     got > 0; i++)
				;
		if (info->rays <= PCA_MAX_RAYS && info->count <= MAX_SCANS &&
		    lm_scanset_reader_rewind(r) == 0) {
			lm_pca_options o = LM_PCA_OPTIONS_INIT;
			lm_pca *p = NULL;

			o.block_scans = 3;
			if (lm_pca_build_reader(&p, r, &o) == 0)
				lm_pca_free(p);
		}
		free(ranges);
	}
	lm_scanset_reader_close(r);
	fuzz_file_close(fd);
	return 0;
}
