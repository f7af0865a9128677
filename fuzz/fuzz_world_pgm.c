/* libFuzzer target: PGM worlds (P2 and P5, maxval up to 65535) under
 * both conventions, and what is asked of the grid they give. */
#include "config.h"

#include "lasmap/world.h"
#include "world-private.h"
#include "fuzz.h"

/* Well below the default bound: the fuzzer need not fill memory to
 * prove the bound is checked. */
#define MAX_CELLS (1u << 20)

FUZZ_ENTRY(world_pgm)
{
	static const lm_pose origin = { -1.0, -2.0, 0.3 };
	lm__pgm_rule rule = { 0, 0.65, 0.196 };
	char path[32];
	int fd = fuzz_file(path, data, size), negate;

	if (fd < 0)
		return 0;
	/* The reader proper, not lm_world_load(), which would take a YAML
	 * input and read the image it names from outside the input. */
	for (negate = 0; negate < 2; negate++) {
		lm_world *w;

		rule.negate = negate;
		if (lm__world_load_pgm(&w, path, path, &rule, MAX_CELLS, 0.05, &origin) < 0)
			continue;
		lm_world_count(w, LM_CELL_OCCUPIED);
		lm_world_clearance(w, 0.0, 0.0, 1.0);
		lm_world_free(w);
	}
	fuzz_file_close(fd);
	return 0;
}
