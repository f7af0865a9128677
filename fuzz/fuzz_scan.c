/* libFuzzer target: scan files (points and POLAR, plain or gzip) in each
 * format the reader can be told, and what is read of them. */
#include "config.h"

#include "lasmap/scan.h"
#include "fuzz.h"

FUZZ_ENTRY(scan)
{
	static const lm_scan_format formats[] = {
		LM_SCAN_FORMAT_AUTO, LM_SCAN_FORMAT_POINTS, LM_SCAN_FORMAT_POLAR
	};
	char path[32];
	int fd = fuzz_file(path, data, size);
	size_t i;

	if (fd < 0)
		return 0;
	for (i = 0; i < sizeof(formats) / sizeof(formats[0]); i++) {
		lm_scan *s = NULL;
		lm_bbox b;

		if (lm_scan_load(&s, path, formats[i]) < 0)
			continue;
		lm_scan_bbox(&b, s);
		lm_scan_valid_count(s);
		lm_scan_free(s);
	}
	fuzz_file_close(fd);
	return 0;
}
