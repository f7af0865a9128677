/* Internal I/O helpers: C-locale numbers, line reading, atomic files. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <lasmap.h>
#include "bigmem.h"
#include "lm-io.h"

#include "test-util.h"

START_TEST(test_parse_doubles)
{
	double v[4];
	size_t n;
	const char *bad = NULL;

	ck_assert_int_eq(lm__parse_doubles(" 1.5 -2e3\t7 # c", v, 4, &n, &bad), 0);
	ck_assert_uint_eq(n, 3);
	ck_assert_double_eq(v[1], -2000.0);
	ck_assert_int_eq(lm__parse_doubles("1 2 3 4 5", v, 4, &n, &bad), LM_ERANGE);
	ck_assert_int_eq(lm__parse_doubles("1 2x", v, 4, &n, &bad), LM_EFORMAT);
	ck_assert_str_eq(bad, "2x");
	ck_assert_int_eq(lm__parse_doubles("1e999", v, 4, &n, &bad), LM_ERANGE);
	ck_assert_int_eq(lm__parse_doubles("", v, 4, &n, &bad), 0);
	ck_assert_uint_eq(n, 0);
}
END_TEST

START_TEST(test_c_locale)
{
	char buf[64];
	double v;
	const char *end;

	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	lm__snprintf(buf, sizeof(buf), "%.2f", 3.25);
	ck_assert_str_eq(buf, "3.25");
	ck_assert_int_eq(lm__strtod("2.5", &end, &v), 0);
	ck_assert_double_eq(v, 2.5);
	/* A comma is not a decimal separator in files. */
	ck_assert_int_eq(lm__strtod("2,5", &end, &v), 0);
	ck_assert_double_eq(v, 2.0);
	ck_assert_str_eq(end, ",5");
	snprintf(buf, sizeof(buf), "%.2f", 3.25);
	ck_assert_str_eq(buf, "3,25"); /* the process locale itself is untouched */
	setlocale(LC_ALL, "C");
}
END_TEST

START_TEST(test_lines)
{
	const char *path = tu_tmp("lines.txt");
	lm__lines r;
	char *line;

	tu_write(path, "a\r\n\nlast without newline");
	ck_assert_int_eq(lm__lines_open(&r, path), 0);
	ck_assert_int_eq(lm__lines_next(&r, &line), 1);
	ck_assert_str_eq(line, "a");
	ck_assert_int_eq(lm__lines_next(&r, &line), 1);
	ck_assert_str_eq(line, "");
	ck_assert(lm__line_is_blank(line));
	ck_assert_int_eq(lm__lines_next(&r, &line), 1);
	ck_assert_str_eq(line, "last without newline");
	ck_assert_uint_eq(r.lineno, 3);
	ck_assert_int_eq(lm__lines_next(&r, &line), 0);
	lm__lines_close(&r);
}
END_TEST

/* Lines longer than a read block and lines across its ends, and a NUL
 * far into the file: every byte where it was, the NUL on its line. */
START_TEST(test_lines_across_blocks)
{
	const char *path = tu_tmp("long-lines.txt");
	size_t lens[] = { 65535, 1, 200000, 65534, 3, 0, 70000 }, nl = 7, total = 0, i, j;
	char *text, *p, *line;
	lm__lines r;
	FILE *f;

	for (i = 0; i < nl; i++)
		total += lens[i] + 1;
	text = malloc(total + 1);
	ck_assert_ptr_nonnull(text);
	for (p = text, i = 0; i < nl; i++) {
		for (j = 0; j < lens[i]; j++)
			*p++ = (char)('a' + (i + j) % 26);
		*p++ = '\n';
	}
	f = fopen(path, "wb");
	ck_assert_ptr_nonnull(f);
	ck_assert_uint_eq(fwrite(text, 1, total, f), total);
	fclose(f);
	ck_assert_int_eq(lm__lines_open(&r, path), 0);
	for (p = text, i = 0; i < nl; i++) {
		ck_assert_int_eq(lm__lines_next(&r, &line), 1);
		ck_assert_uint_eq(strlen(line), lens[i]);
		ck_assert(memcmp(line, p, lens[i]) == 0);
		p += lens[i] + 1;
	}
	ck_assert_int_eq(lm__lines_next(&r, &line), 0);
	lm__lines_close(&r);

	/* A NUL on line 3, past the first block. */
	text[65535 + 1 + 2 + 100000] = '\0';
	f = fopen(path, "wb");
	ck_assert_uint_eq(fwrite(text, 1, total, f), total);
	fclose(f);
	ck_assert_int_eq(lm__lines_open(&r, path), 0);
	ck_assert_int_eq(lm__lines_next(&r, &line), 1);
	ck_assert_int_eq(lm__lines_next(&r, &line), 1);
	ck_assert_int_eq(lm__lines_next(&r, &line), LM_EFORMAT);
	ck_assert_ptr_nonnull(strstr(lm_error_detail(), ":3: NUL byte"));
	lm__lines_close(&r);
	free(text);
}
END_TEST

START_TEST(test_atomic_file)
{
	const char *p = tu_tmp("atomic.txt");
	char path[4096];
	lm__wfile w;
	char *t;
	struct stat st;

	umask(022);
	snprintf(path, sizeof(path), "%s", p);
	tu_write(path, "old\n");
	ck_assert_int_eq(lm__wfile_open(&w, path), 0);
	fputs("half written", w.f);
	lm__wfile_abort(&w);
	t = tu_read(path, NULL);
	ck_assert_str_eq(t, "old\n");
	free(t);
	ck_assert_int_eq(lm__wfile_open(&w, path), 0);
	fputs("new\n", w.f);
	/* Until the commit the old file is what readers see. */
	t = tu_read(path, NULL);
	ck_assert_str_eq(t, "old\n");
	free(t);
	ck_assert_int_eq(lm__wfile_commit(&w), 0);
	t = tu_read(path, NULL);
	ck_assert_str_eq(t, "new\n");
	free(t);
	ck_assert_int_eq(stat(path, &st), 0);
	ck_assert_int_ne(st.st_mode & 0044, 0); /* not left at mkstemp's 0600 */
	ck_assert_int_eq(lm__wfile_open(&w, "/nonexistent-dir/x"), LM_EIO);
}
END_TEST

/* Large arrays start on a huge page's boundary and hold what they say;
 * small ones are plain; an impossible size is refused. */
START_TEST(test_big_array)
{
	size_t m = (size_t)3 << 20, i;
	float *big = lm__big_array(m, 3, sizeof(float));
	double *small = lm__big_array(10, 1, sizeof(double));

	ck_assert_ptr_nonnull(big);
	ck_assert_uint_eq((uintptr_t)big % ((uintptr_t)2 << 20), 0);
	for (i = 0; i < 3 * m; i += 4096)
		big[i] = (float)i;
	big[3 * m - 1] = 1.0f;
	ck_assert_float_eq(big[4096 * 5], 4096.0f * 5);
	ck_assert_ptr_nonnull(small);
	small[9] = 2.0;
	ck_assert_ptr_null(lm__big_array(SIZE_MAX / 2, 3, sizeof(float)));
	ck_assert_ptr_null(lm__big_array(4, 4, 0));
	free(big);
	free(small);
}
END_TEST

static Suite *io_suite(void)
{
	Suite *s = suite_create("io");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_parse_doubles);
	tcase_add_test(tc, test_c_locale);
	tcase_add_test(tc, test_lines);
	tcase_add_test(tc, test_lines_across_blocks);
	tcase_add_test(tc, test_atomic_file);
	tcase_add_test(tc, test_big_array);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(io_suite());
}
