/* Helpers shared by the Check suites. */
#ifndef LM_TEST_UTIL_H
#define LM_TEST_UTIL_H

#include <check.h>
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

/* Uniform and Gaussian numbers from a seeded generator (xorshift64*),
 * so that every random test is reproducible. */
void tu_seed(unsigned long long seed);
double tu_uniform(double lo, double hi);
double tu_gauss(double sigma);

#endif
