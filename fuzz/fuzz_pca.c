/* libFuzzer target: PCA files (lm_pca_load) and a localization with the
 * loaded file, which walks all its arrays. Each input is tried as it is
 * and with its header and section checksums made right, so that mutated
 * sizes and values get past the CRCs to the checks behind them. */
#include "config.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <zlib.h>

#include "lasmap/pca.h"
#include "lm-le.h"
#include "fuzz.h"

/* The layout of docs/formats.md: a 64-byte header whose last 4 bytes are
 * the CRC of the rest, then sections of a 16-byte name, a uint64 length,
 * the payload and its CRC. */
static void fix_checksums(uint8_t *d, size_t size)
{
	size_t pos = 64;

	if (size < 64)
		return;
	lm__put_u32(d + 60, (uint32_t)crc32(0L, d, 60));
	while (pos + 28 <= size) {
		uint64_t len = lm__get_u64(d + pos + 16);

		if (len > size - pos - 28)
			return;
		lm__put_u32(d + pos + 24 + len,
			    (uint32_t)crc32(0L, d + pos + 24, (uInt)len));
		pos += 28 + (size_t)len;
	}
}

static void try_load(const uint8_t *data, size_t size)
{
	lm_pca *p;
	char path[32];
	int fd = fuzz_file(path, data, size);

	if (fd < 0)
		return;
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
}

FUZZ_ENTRY(pca)
{
	uint8_t *fixed;

	try_load(data, size);
	if (size >= 64 && (fixed = malloc(size)) != NULL) {
		memcpy(fixed, data, size);
		fix_checksums(fixed, size);
		if (memcmp(fixed, data, size) != 0)
			try_load(fixed, size);
		free(fixed);
	}
	return 0;
}
