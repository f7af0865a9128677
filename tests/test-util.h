/* Helpers shared by the Check suites. */
#ifndef LM_TEST_UTIL_H
#define LM_TEST_UTIL_H

#include <check.h>
#include <locale.h>
#include <stdio.h>

/* Path of a fixture under tests/data (static buffer). */
const char *tu_data(const char *name);

/* A fresh temporary directory for this process, and a path inside it
 * (static buffer, overwritten by the next call). */
const char *tu_tmp(const char *name);

/* Write text to a file; fails the test on error. */
void tu_write(const char *path, const char *text);

/* Read a whole file into a malloc'd NUL-terminated buffer (*len bytes). */
char *tu_read(const char *path, size_t *len);

/* Run one suite; returns the process exit status. Honours CK_FORK etc.
 * Temporaries are removed afterwards unless LASMAP_KEEP_TMP is set. */
int tu_run(Suite *s);

/* Record that the running test skipped (the rest of) its checks, and
 * why; tu_run() then prints "PROG: skipped N check(s): WHY" (counted by
 * bootstrap.sh as skipped, not passed). */
void tu_skip(const char *why);

/* Switch the whole process to a locale, or skip the rest of the test
 * (it returns, passing) when that locale is not installed. */
#define TU_SETLOCALE_OR_SKIP(name)                                          \
	do {                                                                \
		if (!setlocale(LC_ALL, name)) {                             \
			tu_skip("the " name " locale is not installed "     \
				"(make it: see README, Building by hand)"); \
			return;                                             \
		}                                                           \
	} while (0)

/* Uniform and Gaussian numbers from a seeded generator (xorshift64*),
 * so that every random test is reproducible. */
void tu_seed(unsigned long long seed);
double tu_uniform(double lo, double hi);
double tu_gauss(double sigma);
/* A random unsigned decimal written at w[n]: 1 to 5 digits, then
 * nothing or a point and 0 to 6 digits. Returns the new length (no NUL
 * written). */
int tu_random_decimal(char *w, int n);

#endif
