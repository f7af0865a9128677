/* Replays the fuzz corpus (fuzz/corpus, and any files or directories
 * given) through the libFuzzer target, so that make check catches a
 * regression on an input the fuzzer once found interesting. */
#include "config.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);

/* Other fuzz targets reuse this replay with their own corpus. */
#ifndef FUZZ_CORPUS
#define FUZZ_CORPUS TOP_SRCDIR "/fuzz/corpus"
#define FUZZ_NAME "check_sick_fuzz"
#endif

static int replay_file(const char *path)
{
	FILE *f = fopen(path, "rb");
	static uint8_t buf[1 << 20];
	size_t n;

	if (!f) {
		perror(path);
		return -1;
	}
	n = fread(buf, 1, sizeof(buf), f);
	fclose(f);
	LLVMFuzzerTestOneInput(buf, n);
	return 1;
}

static int replay(const char *path)
{
	struct stat st;
	struct dirent *d;
	DIR *dir;
	int n = 0;

	if (stat(path, &st) < 0) {
		perror(path);
		return -1;
	}
	if (!S_ISDIR(st.st_mode))
		return replay_file(path);
	if (!(dir = opendir(path)))
		return -1;
	while ((d = readdir(dir)) != NULL) {
		char sub[4096];

		if (d->d_name[0] == '.')
			continue;
		snprintf(sub, sizeof(sub), "%s/%s", path, d->d_name);
		if (replay_file(sub) < 0) {
			closedir(dir);
			return -1;
		}
		n++;
	}
	closedir(dir);
	return n;
}

int main(int argc, char **argv)
{
	int i, n, total = 0;

	if (argc == 1) {
		n = replay(FUZZ_CORPUS);
		if (n < 0)
			return 99;
		total = n;
	}
	for (i = 1; i < argc; i++) {
		if ((n = replay(argv[i])) < 0)
			return 99;
		total += n;
	}
	printf("%s: %d inputs, no crash\n", FUZZ_NAME, total);
	return total > 0 ? 0 : 99;
}
