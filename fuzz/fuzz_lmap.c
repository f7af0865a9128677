/* libFuzzer target: .lmap map files, and the map they give. */
#include "config.h"

#include <stdlib.h>

#include "lasmap/map.h"
#include "fuzz.h"

FUZZ_ENTRY(lmap)
{
	lm_map *m;
	char path[32];
	int fd = fuzz_file(path, data, size);

	if (fd < 0)
		return 0;
	if (lm_map_load(&m, path) == 0) {
		size_t n = lm_map_point_count(m), got;
		lm_point *pts = malloc((n ? n : 1) * sizeof(*pts));
		lm_bbox b;

		lm_map_bbox(&b, m);
		if (pts)
			lm_map_points(pts, n, &got, m);
		free(pts);
		lm_map_free(m);
	}
	fuzz_file_close(fd);
	return 0;
}
