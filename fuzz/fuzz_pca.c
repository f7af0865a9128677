/* libFuzzer target: PCA files (lm_pca_load) and a localization with the
 * loaded file, which walks all its arrays. */
#include "config.h"

#include <math.h>
#include <stdlib.h>

#include "lasmap/pca.h"
#include "fuzz.h"

FUZZ_ENTRY(pca)
{
	lm_pca *p;
	char path[32];
	int fd = fuzz_file(path, data, size);

	if (fd < 0)
		return 0;
	if (lm_pca_load(&p, path) == 0) {
		size_t n = lm_pca_dim(p), i;
		float *r = malloc(n * sizeof(*r));
		lm_pca_candidate c[3];
		const char *world;
		uint32_t crc;

		lm_pca_variance_held(p);
		lm_pca_world(p, &world, &crc);
		for (i = 0; r && i < n; i++)
			r[i] = i % 7 ? 2.0f + (float)(i % 5) : INFINITY;
		if (r)
			lm_pca_localize(c, 3, p, r);
		free(r);
		lm_pca_free(p);
	}
	fuzz_file_close(fd);
	return 0;
}
