/* Replays the fuzz corpora through the fuzz targets, so that make check
 * (normal and sanitizer builds) catches a regression on any input a
 * fuzzer once kept. It links every target of targets.h.
 *   replay                  every target on its corpus fuzz/corpus/NAME
 *   replay NAME [PATH...]   one target, on the files and directories
 *                           given (default its corpus)
 * An empty or missing corpus is an error: a replay that reads nothing
 * proves nothing. Each input is named on standard output before it runs,
 * so that the test log shows which one a sanitizer report is about. */
#include "config.h"

#include <dirent.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "fuzz.h"

typedef int (*entry)(const uint8_t *data, size_t size);

#ifdef FUZZ_ONE_TARGET
/* A target whose sources need more than the library (the protocol's, the
 * server's) gets a replay program of its own, built from this file with
 * FUZZ_ONE_TARGET (its name) and FUZZ_CORPUS (its corpus). */
static const struct target {
	const char *name;
	entry run;
} targets[] = { { FUZZ_ONE_TARGET, LLVMFuzzerTestOneInput } };
#else
static const struct target {
	const char *name;
	entry run;
} targets[] = {
#define FUZZ_TARGET(name) { #name, fuzz_entry_##name },
#include "targets.h"
#undef FUZZ_TARGET
};
#endif

/* libFuzzer's -max_len stays far below this; so do the seeds. */
#define REPLAY_MAX_BYTES (4u << 20)

static int replay_file(entry run, const char *path, uint8_t *buf)
{
	FILE *f = fopen(path, "rb");
	size_t n;

	if (!f) {
		perror(path);
		return -1;
	}
	n = fread(buf, 1, REPLAY_MAX_BYTES, f);
	fclose(f);
	printf("%s\n", path);
	fflush(stdout);
	run(buf, n);
	return 1;
}

static int replay(entry run, const char *path, uint8_t *buf)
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
		return replay_file(run, path, buf);
	if (!(dir = opendir(path)))
		return -1;
	while ((d = readdir(dir)) != NULL) {
		char sub[4096];

		if (d->d_name[0] == '.')
			continue;
		snprintf(sub, sizeof(sub), "%s/%s", path, d->d_name);
		if (replay_file(run, sub, buf) < 0) {
			closedir(dir);
			return -1;
		}
		n++;
	}
	closedir(dir);
	return n;
}

/* One target on the paths given, or on its corpus: inputs replayed, or -1. */
static int replay_target(const struct target *t, char **paths, int npaths,
			 uint8_t *buf)
{
	char corpus[4096];
	int i, n, total = 0;

	if (npaths == 0) {
#ifdef FUZZ_CORPUS
		snprintf(corpus, sizeof(corpus), "%s", FUZZ_CORPUS);
#else
		snprintf(corpus, sizeof(corpus), "%s/fuzz/corpus/%s", TOP_SRCDIR, t->name);
#endif
		n = replay(t->run, corpus, buf);
		if (n == 0)
			fprintf(stderr, "%s: no input\n", corpus);
		return n > 0 ? n : -1;
	}
	for (i = 0; i < npaths; i++) {
		if ((n = replay(t->run, paths[i], buf)) < 0)
			return -1;
		total += n;
	}
	return total;
}

int main(int argc, char **argv)
{
	const size_t nt = sizeof(targets) / sizeof(targets[0]);
	uint8_t *buf = malloc(REPLAY_MAX_BYTES);
	size_t i;
	int n, rc = 0;

	if (!buf)
		return 99;
	for (i = 0; i < nt; i++) {
		if (argc > 1 && strcmp(argv[1], targets[i].name) != 0)
			continue;
		n = replay_target(&targets[i], argv + 2, argc > 2 ? argc - 2 : 0, buf);
		if (n < 0)
			rc = 99;
		else
			printf("fuzz_%s: %d inputs replayed, no crash\n", targets[i].name, n);
		if (argc > 1)
			break;
	}
	free(buf);
	if (argc > 1 && i == nt) {
		fprintf(stderr, "replay: no fuzz target %s\n", argv[1]);
		return 99;
	}
	return rc;
}
