#include "config.h"

#include <errno.h>
#include <ftw.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "test-util.h"

const char *tu_data(const char *name)
{
	static char buf[4096];

	snprintf(buf, sizeof(buf), "%s/tests/data/%s", TOP_SRCDIR, name);
	return buf;
}

const char *tu_tmp(const char *name)
{
	static char dir[256];
	static char buf[4096];

	if (!dir[0]) {
		const char *base = getenv("TMPDIR");

		snprintf(dir, sizeof(dir), "%s/lasmap-test-XXXXXX",
			 base && *base ? base : "/tmp");
		if (!mkdtemp(dir)) {
			perror("mkdtemp");
			abort();
		}
	}
	snprintf(buf, sizeof(buf), "%s/%s", dir, name);
	return buf;
}

void tu_write(const char *path, const char *text)
{
	FILE *f = fopen(path, "wb");

	ck_assert_msg(f != NULL, "cannot write %s: %s", path, strerror(errno));
	ck_assert_int_eq(fwrite(text, 1, strlen(text), f), strlen(text));
	ck_assert_int_eq(fclose(f), 0);
}

char *tu_read(const char *path, size_t *len)
{
	FILE *f = fopen(path, "rb");
	char *buf = NULL;
	size_t cap = 0, n = 0, got;

	ck_assert_msg(f != NULL, "cannot read %s: %s", path, strerror(errno));
	do {
		if (n + 4096 + 1 > cap) {
			cap = (n + 4096 + 1) * 2;
			buf = realloc(buf, cap);
			ck_assert(buf != NULL);
		}
		got = fread(buf + n, 1, 4096, f);
		n += got;
	} while (got > 0);
	fclose(f);
	buf[n] = '\0';
	if (len)
		*len = n;
	return buf;
}

static int remove_entry(const char *path, const struct stat *st, int flag,
			struct FTW *ftw)
{
	(void)st;
	(void)flag;
	(void)ftw;
	return remove(path);
}

/* Each forked test makes its own tu_tmp directory; they all go under one
 * directory per suite so that the run leaves nothing behind in /tmp. */
/* Skips are noted in a file of the suite's directory: forked tests
 * cannot tell the parent otherwise. */
static char skip_file[300];

void tu_skip(const char *why)
{
	const char *f = skip_file[0] ? skip_file : getenv("LASMAP_TU_SKIPS");
	FILE *out = f ? fopen(f, "a") : NULL;

	if (out) {
		fprintf(out, "%s\n", why);
		fclose(out);
	}
}

/* Print the skips of the run: "PROG: skipped N check(s): WHY". */
static void report_skips(void)
{
	FILE *in = skip_file[0] ? fopen(skip_file, "r") : NULL;
	char line[512], why[512] = "";
	int n = 0;

	if (!in)
		return;
	while (fgets(line, sizeof(line), in)) {
		n++;
		snprintf(why, sizeof(why), "%s", line);
	}
	fclose(in);
	why[strcspn(why, "\n")] = '\0';
	if (n > 0)
		printf("%s: skipped %d check%s: %s\n", program_invocation_short_name, n,
		       n == 1 ? "" : "s", why);
}

int tu_run(Suite *s)
{
	const char *base = getenv("TMPDIR");
	char root[256];
	int have_root;
	SRunner *sr;
	int failed;

	snprintf(root, sizeof(root), "%s/lasmap-suite-XXXXXX",
		 base && *base ? base : "/tmp");
	have_root = mkdtemp(root) != NULL;
	if (have_root) {
		setenv("TMPDIR", root, 1);
		snprintf(skip_file, sizeof(skip_file), "%s/skipped", root);
		setenv("LASMAP_TU_SKIPS", skip_file, 1);
	}
	sr = srunner_create(s);
	srunner_run_all(sr, CK_NORMAL);
	failed = srunner_ntests_failed(sr);
	srunner_free(sr);
	report_skips();
	if (have_root && !getenv("LASMAP_KEEP_TMP"))
		nftw(root, remove_entry, 16, FTW_DEPTH | FTW_PHYS);
	return failed == 0 ? EXIT_SUCCESS : EXIT_FAILURE;
}

static unsigned long long rng_state = 88172645463325252ULL;

void tu_seed(unsigned long long seed)
{
	rng_state = seed ? seed : 88172645463325252ULL;
}

static double next01(void)
{
	rng_state ^= rng_state >> 12;
	rng_state ^= rng_state << 25;
	rng_state ^= rng_state >> 27;
	return (double)((rng_state * 2685821657736338717ULL) >> 11) * 0x1.0p-53;
}

double tu_uniform(double lo, double hi)
{
	return lo + (hi - lo) * next01();
}

double tu_gauss(double sigma)
{
	double u = next01(), v = next01();

	if (u < 1e-300)
		u = 1e-300;
	return sigma * sqrt(-2.0 * log(u)) * cos(2.0 * M_PI * v);
}

int tu_random_decimal(char *w, int n)
{
	int k = 1 + (int)tu_uniform(0, 5), i;

	for (i = 0; i < k; i++)
		w[n++] = (char)('0' + (int)tu_uniform(0, 10));
	k = (int)tu_uniform(-1, 7);
	if (k >= 0)
		w[n++] = '.';
	for (i = 0; i < k; i++)
		w[n++] = (char)('0' + (int)tu_uniform(0, 10));
	return n;
}
