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
#include "slab.h"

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

START_TEST(test_huge_pages)
{
	unsigned char *p = lm__huge_pages(3 * LM__HUGE_PAGE + 1), *one = lm__huge_pages(0);

	ck_assert_ptr_nonnull(p);
	ck_assert_ptr_nonnull(one);
	ck_assert_uint_eq((uintptr_t)p % LM__HUGE_PAGE, 0);
	ck_assert_uint_eq((uintptr_t)one % LM__HUGE_PAGE, 0);
	/* Rounded up to whole pages: the fourth is there to write. */
	p[4 * LM__HUGE_PAGE - 1] = 7;
	one[LM__HUGE_PAGE - 1] = 7;
	ck_assert_ptr_null(lm__huge_pages(SIZE_MAX - 5));
	free(p);
	free(one);
}
END_TEST

/* Pieces in order, over chunks that grow to huge pages: aligned, apart,
 * kept; unwound to a piece, the next allocation starts there again. */
START_TEST(test_slab)
{
	lm__slab s = LM__SLAB_INIT;
	unsigned char *piece[3000], *again, *big;
	size_t i, j;

	for (i = 0; i < 3000; i++) {
		size_t n = 1000 + i % 7 * 1000;

		piece[i] = lm__slab_alloc(&s, n);
		ck_assert_ptr_nonnull(piece[i]);
		ck_assert_uint_eq((uintptr_t)piece[i] % 16, 0);
		memset(piece[i], (int)(i % 251), n);
	}
	/* 12 MB in all: chunks of 2 MiB and more among them, on huge pages. */
	for (i = 0; i < 3000; i++)
		for (j = 0; j < 1000 + i % 7 * 1000; j += 499)
			ck_assert_uint_eq(piece[i][j], i % 251);
	lm__slab_unwind(&s, piece[1234]);
	again = lm__slab_alloc(&s, 1000 + 1234 % 7 * 1000);
	ck_assert_ptr_eq(again, piece[1234]);
	for (i = 0; i < 1234; i++)
		ck_assert_uint_eq(piece[i][0], i % 251);
	/* A piece larger than any chunk gets a chunk of its own size. */
	big = lm__slab_alloc(&s, (size_t)20 << 20);
	ck_assert_ptr_nonnull(big);
	big[((size_t)20 << 20) - 1] = 1;
	ck_assert_ptr_null(lm__slab_alloc(&s, SIZE_MAX - 8));
	lm__slab_unwind(&s, piece[0]);
	ck_assert_ptr_eq(lm__slab_alloc(&s, 16), piece[0]);
	lm__slab_free(&s);
	ck_assert_ptr_null(s.top);
	ck_assert_ptr_nonnull(lm__slab_alloc(&s, 0));
	lm__slab_free(&s);
	lm__slab_free(&s); /* freed twice: nothing to do */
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
	tcase_add_test(tc, test_huge_pages);
	tcase_add_test(tc, test_slab);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(io_suite());
}
