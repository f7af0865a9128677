/* libFuzzer target: map_server YAML worlds. The input is the YAML,
 * optionally followed by FUZZ_SEP and the image, which stands for the
 * file the YAML names (so nothing outside the input is read). */
#include "config.h"

#include "lasmap/world.h"
#include "world-private.h"
#include "fuzz.h"

#define MAX_CELLS (1u << 20)

FUZZ_ENTRY(world_yaml)
{
	const uint8_t *img;
	size_t n, nimg;
	char path[32], ipath[32];
	lm__map_yaml m;
	int fd, ifd;

	n = fuzz_split(data, size, &img, &nimg);
	if ((fd = fuzz_file(path, data, n)) < 0)
		return 0;
	if (lm__map_yaml_read(&m, path, path) == 0) {
		if (img && (ifd = fuzz_file(ipath, img, nimg)) >= 0) {
			lm_world *w;

			if (lm__world_load_pgm(&w, ipath, ipath, &m.rule, MAX_CELLS,
					       m.resolution, &m.origin) == 0) {
				lm_world_bbox(w);
				lm_world_free(w);
			}
			fuzz_file_close(ifd);
		}
		lm__map_yaml_clear(&m);
	}
	fuzz_file_close(fd);
	return 0;
}
