/* The fast decimal reader against strtod in the C locale: the same bits
 * and the same end on every string, generated or awkward. */
#include "config.h"

#include <locale.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lm-io.h"

#include "test-util.h"

static locale_t c_loc;

/* Whether s is what lm__decimal_small() must take: 1 to 3 digits, then
 * optionally a point and 1 to 4 digits, then a blank or the end. */
static int small_shape(const char *s)
{
	int i = 0, f = 0;

	while (i < 4 && s[i] >= '0' && s[i] <= '9')
		i++;
	if (i < 1 || i > 3)
		return 0;
	if (s[i] == '.') {
		while (f < 5 && s[i + 1 + f] >= '0' && s[i + 1 + f] <= '9')
			f++;
		if (f < 1 || f > 4)
			return 0;
		i += 1 + f;
	}
	return s[i] == ' ' || s[i] == '\t' || s[i] == '\0';
}

/* lm__decimal_small() on s0: it takes exactly the small shapes, and
 * gives strtod's bits (want) and end (len bytes in). */
static void small_as_strtod(const char *s0, double want, ptrdiff_t len)
{
	const char *end = NULL;
	double got = 0.0;
	int took = lm__decimal_small(s0, &end, &got);

	if (took != small_shape(s0))
		ck_abort_msg("\"%s\": small path %s", s0, took ? "taken" : "not taken");
	if (!took)
		return;
	if (memcmp(&want, &got, sizeof(got)) != 0)
		ck_abort_msg("\"%s\": small path %.17g, strtod %.17g", s0, got, want);
	if (end - s0 != len)
		ck_abort_msg("\"%s\": small path ends at %td, strtod at %td", s0, end - s0, len);
}

/* lm__decimal_word() on s0: when it takes s0, strtod's bits (want) and
 * end (len bytes in), and the word ends there. Returns whether it took it.
 * lm__decimal_small() is checked on s0 too. */
static int word_as_strtod(const char *s0, double want, ptrdiff_t len)
{
	const char *end = NULL;
	double got = 0.0;

	small_as_strtod(s0, want, len);
	if (!lm__decimal_word(s0, &end, &got))
		return 0;
	/* (Check's asserts cost a system call each: tested first.) */
	if (memcmp(&want, &got, sizeof(got)) != 0)
		ck_abort_msg("\"%s\": word path %.17g, strtod %.17g", s0, got, want);
	if (end - s0 != len)
		ck_abort_msg("\"%s\": word path ends at %td, strtod at %td", s0, end - s0, len);
	if (*end != ' ' && *end != '\t' && *end != '\0')
		ck_abort_msg("\"%s\": not a word", s0);
	return 1;
}

/* strtod's answer (C locale) and ours must be the same bits and end;
 * returns whether the fast path took it. */
static int same_as_strtod(const char *s)
{
	const char *s0 = s, *end = NULL, *fend = NULL;
	char *e;
	double want, got = 0.0, fast = 0.0;
	int rc, took;

	while (*s0 == ' ' || *s0 == '\t' || *s0 == '\r')
		s0++;
	want = strtod_l(s0, &e, c_loc);
	rc = lm__strtod(s, &end, &got);
	if (e == s0) {
		ck_assert_msg(rc == LM_EFORMAT, "\"%s\": not a number, yet read", s);
	} else if (rc == 0) {
		ck_assert_msg(memcmp(&want, &got, sizeof(got)) == 0,
			      "\"%s\": %.17g from strtod, %.17g read", s, want, got);
		ck_assert_msg(end == e, "\"%s\": strtod ends at %td, we at %td", s,
			      e - s, end - s);
	} else {
		ck_assert_msg(rc == LM_ERANGE && isinf(want), "\"%s\": rc %d", s, rc);
	}
	took = lm__decimal_fast(s0, &fend, &fast);
	if (took) {
		ck_assert_msg(memcmp(&want, &fast, sizeof(fast)) == 0,
			      "\"%s\": fast path %.17g, strtod %.17g", s, fast, want);
		ck_assert_msg(fend == e, "\"%s\": fast path ends wrong", s);
	}
	word_as_strtod(s0, want, e - s0);
	return took;
}

START_TEST(test_awkward)
{
	static const char *const cases[] = {
		"0", "-0", "+0", "0.0", "-0.0", "00012", "1.", ".5", "-.5", "5.e3",
		".", "-", "+", "", "e5", ".e5", "1e", "1e+", "1e-", "1E5", "1e+05",
		"1e-05", "1e22", "1e23", "1e-22", "1e-23", "9007199254740992",
		"9007199254740993", "9007199254740991", "1234567890123456789",
		"12345678901234567890", "0.1234567890123456789", "0x10", "0X1p3",
		"inf", "-infinity", "nan", "NAN(1)", "1.5abc", "1.2.3", "2,5",
		"1e999", "-1e999", "1e-999", "4.9e-324", "2.2250738585072014e-308",
		"179769313486231570000000000000000000000", "0.000000000000000000001",
		"0e500", "0e-500", "3.14159265358979323846", "  7.25", "\t-1.5 x",
		"0.3", "0.1", "0.7", "123.456", "-0.0052", "81.91", "1e0", "1.5f",
		"100000000000000000000000", "1.7976931348623157e308",
		"0.00000000000000000000000000000000000001", "9.999999999999999e22",
	};
	size_t k;

	for (k = 0; k < sizeof(cases) / sizeof(cases[0]); k++)
		same_as_strtod(cases[k]);
	/* What a log holds goes the fast way (else nothing would be faster). */
	ck_assert(same_as_strtod("1.234"));
	ck_assert(same_as_strtod("-0.0052"));
	ck_assert(same_as_strtod("81.91"));
	ck_assert(same_as_strtod("1197146089.478658"));
	ck_assert(same_as_strtod("1e22"));
	ck_assert(!same_as_strtod("1e23"));
	ck_assert(!same_as_strtod("9007199254740993"));
	ck_assert(!same_as_strtod("0x10"));
}
END_TEST

/* Random decimals: 1 to 24 digits, the point anywhere or nowhere, leading
 * zeros, an exponent sometimes, a sign sometimes, a tail sometimes. */
static void random_decimal(char *buf, size_t size)
{
	size_t n = 0, nd = 1 + (size_t)tu_uniform(0, 24), point, k;

	if (tu_uniform(0, 1) < 0.3)
		buf[n++] = tu_uniform(0, 1) < 0.8 ? '-' : '+';
	point = tu_uniform(0, 1) < 0.2 ? (size_t)-1 : (size_t)tu_uniform(0, (double)nd + 1);
	for (k = 0; k < nd && n + 8 < size; k++) {
		if (k == point)
			buf[n++] = '.';
		buf[n++] = (char)('0' + (tu_uniform(0, 1) < 0.15 ? 0 : (int)tu_uniform(0, 10)));
	}
	if (point == nd)
		buf[n++] = '.';
	if (tu_uniform(0, 1) < 0.3)
		n += (size_t)snprintf(buf + n, size - n, "e%d", (int)tu_uniform(-40, 40));
	if (tu_uniform(0, 1) < 0.1)
		buf[n++] = " x.,e"[(int)tu_uniform(0, 5)];
	buf[n] = '\0';
}

static void random_run(unsigned long long seed, int count)
{
	static const char *const fmt[] = { "%.3f", "%.6f", "%.17g", "%.15g", "%g", "%.4e" };
	char buf[64];
	int k, fast = 0;

	tu_seed(seed);
	for (k = 0; k < count; k++) {
		random_decimal(buf, sizeof(buf));
		fast += same_as_strtod(buf);
	}
	/* Printed doubles, as writers make them. */
	for (k = 0; k < count; k++) {
		double v = tu_uniform(-1, 1) * pow(10.0, tu_uniform(-12, 12));

		snprintf(buf, sizeof(buf), fmt[k % 6], v);
		fast += same_as_strtod(buf);
	}
	ck_assert_int_gt(fast, count / 2);
}

START_TEST(test_random)
{
	random_run(13, 200000);
}
END_TEST

START_TEST(test_random_es_locale)
{
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	random_run(14, 50000);
	setlocale(LC_ALL, "C");
}
END_TEST

/* The shapes a log is made of, which the one-pass path takes: every
 * "i.fff" below 100 m in mm and cm, signs, leading zeros, the edges of
 * its digit count (19 and 20 digits) and of an exact mantissa (2^53),
 * and the characters that may follow a number or end the path. */
START_TEST(test_log_shapes)
{
	static const char *const cases[] = {
		"9007199254740991", "9007199254740991.", "900719925474099.1",
		"9007199254740992", "9007199254740993", "90071992547409.93",
		"1234567890123456789", "1234567890.123456789", "12345678901234567890",
		"1.234567890123456789", "0.0000000000000000001", "0.00000000000000000001",
		"0000000000000000000012.5", "-0.000", "-0", "0.", "-5.", "00.5", "1.5.",
		"1.5e", "1.5e3", "1.5E-3", "1.5\r", "1.5,2", "1.5-2", "1.5+", "1.5x",
		"1.5 ", "1.5\t", "-1.5", "+1.5", "--1", "-.5", "-", "5.072", "81.91",
		"1.5\xc3\xa9", "7\x01", "3.25_", "12.5/", "2.5:",
	};
	char buf[64];
	size_t k;
	int i, f;

	for (k = 0; k < sizeof(cases) / sizeof(cases[0]); k++)
		same_as_strtod(cases[k]);
	for (i = 0; i < 100; i++)
		for (f = 0; f < 1000; f++) {
			snprintf(buf, sizeof(buf), "%d.%03d", i, f);
			ck_assert(same_as_strtod(buf));
			snprintf(buf, sizeof(buf), "-%d.%02d ", i, f % 100);
			ck_assert(same_as_strtod(buf));
		}
	/* Every digit count and point position up to 21 digits. */
	for (i = 1; i <= 21; i++)
		for (f = 0; f <= i; f++) {
			int d, n = 0;

			for (d = 0; d < i; d++) {
				if (d == i - f && f > 0)
					buf[n++] = '.';
				buf[n++] = (char)('1' + (d * 7) % 9);
			}
			buf[n] = '\0';
			same_as_strtod(buf);
		}
}
END_TEST

/* One digit string d (n digits) with a point before digit p (p == n: at
 * the end; p > n: none), a sign and a byte after it, against strtod:
 * returns whether the word path took it. */
static int word_case(const char *d, int n, int p, int neg, char after)
{
	char buf[32];
	char *e;
	double want;
	int k = 0, i;

	if (neg)
		buf[k++] = '-';
	for (i = 0; i <= n; i++) {
		if (i == p)
			buf[k++] = '.';
		if (i < n)
			buf[k++] = d[i];
	}
	buf[k++] = after;
	buf[k] = '\0';
	want = strtod_l(buf, &e, c_loc);
	return word_as_strtod(buf, want, e - buf);
}

/* The word path against strtod on every shape it takes up to five
 * digits (each digit string, the point anywhere or nowhere, a sign or
 * none, each end), at random up to 22 digits (it must give up beyond
 * 19, and take any of 15). */
START_TEST(test_word_exhaustive)
{
	static const char ends[] = { '\0', ' ', '\t', 'x', ',', 'e', '\r', '-' };
	char d[32];
	long v, top = 1;
	int n, p, k, neg, took;

	for (n = 1; n <= 5; n++) {
		top *= 10;
		for (v = 0; v < top; v++) {
			long x = v;

			for (k = n - 1; k >= 0; k--, x /= 10)
				d[k] = (char)('0' + x % 10);
			for (p = 1; p <= n + 1; p++)
				for (neg = 0; neg < 2; neg++) {
					took = word_case(d, n, p, neg, ends[(v + p) % 3]);
					if (!took)
						ck_abort_msg("%.*s, point at %d: not taken", n, d, p);
				}
			/* A point first, or an end that is no blank: left alone. */
			if (word_case(d, n, 0, (int)(v & 1), ' ') ||
			    word_case(d, n, n + 1, 0, ends[3 + v % 5]))
				ck_abort_msg("%.*s: taken", n, d);
		}
	}
	tu_seed(15);
	for (k = 0; k < 300000; k++) {
		int i, fits;

		n = 1 + (int)tu_uniform(0, 22);
		for (i = 0; i < n; i++)
			d[i] = (char)('0' + (int)tu_uniform(0, 10));
		p = 1 + (int)tu_uniform(0, n + 1);
		neg = tu_uniform(0, 1) < 0.3;
		/* Below 2^53 up to 15 digits; maybe up to 19; never beyond. */
		fits = n <= 15 ? 1 : n <= 19 ? -1 : 0;
		took = word_case(d, n, p, neg, ends[k % 3]);
		if ((fits >= 0 && took != fits) || word_case(d, n, p, neg, ends[3 + k % 5]))
			ck_abort_msg("%.*s, point at %d: %s", n, d, p, took ? "taken" : "not taken");
	}
}
END_TEST

/* small_as_strtod() on buf, strtod's answer found first. */
static void small_case(const char *buf)
{
	char *e;
	double want = strtod_l(buf, &e, c_loc);

	small_as_strtod(buf, want, e - buf);
}

/* Every string of the small shapes, "d" to "ddd.dddd" (12.3 M, each end
 * in turn) or those of at most `digits` digits, against strtod, and the
 * shapes just beyond them (a fourth integer digit, a fifth fraction
 * digit, no fraction digit, a sign, a second point, an exponent, a
 * blank before) at random, which it must leave alone. */
static void small_run(unsigned long long seed, int digits, int beyond)
{
	static const char ends[] = { ' ', '\0', '\t' };
	static const char *const tails[] = { "5", "0", ".", ".5", "e1", "x", "\r", ",", "-" };
	char buf[32];
	int i, f, k;
	long v, top;

	for (i = 1; i <= 3; i++)
		for (f = 0; f <= 4 && i + f <= digits; f++) {
			top = 1;
			for (k = 0; k < i + f; k++)
				top *= 10;
			for (v = 0; v < top; v++) {
				long x = v;
				int n = i + f + (f > 0);

				for (k = n - 1; k >= 0; k--) {
					if (f > 0 && k == i) {
						buf[k] = '.';
						continue;
					}
					buf[k] = (char)('0' + x % 10);
					x /= 10;
				}
				buf[n] = ends[v % 3];
				buf[n + 1] = '\0';
				small_case(buf);
			}
		}
	tu_seed(seed);
	for (k = 0; k < beyond; k++) {
		int n = 0;

		if (tu_uniform(0, 1) < 0.1)
			buf[n++] = " -+"[(int)tu_uniform(0, 3)];
		n = tu_random_decimal(buf, n);
		if (tu_uniform(0, 1) < 0.3) {
			strcpy(buf + n, tails[(int)tu_uniform(0, 9)]);
			n += (int)strlen(buf + n);
		}
		buf[n++] = ends[k % 3];
		buf[n] = '\0';
		small_case(buf);
	}
}

START_TEST(test_small_exhaustive)
{
	small_run(16, 7, 500000);
}
END_TEST

/* The small path reads no locale: the same under a comma locale (up to
 * 5 digits: the exhaustive run already took every string once). */
START_TEST(test_small_es_locale)
{
	TU_SETLOCALE_OR_SKIP("es_ES.UTF-8");
	small_run(17, 5, 100000);
	setlocale(LC_ALL, "C");
}
END_TEST

static Suite *decimal_suite(void)
{
	Suite *s = suite_create("decimal");
	TCase *tc = tcase_create("core");

	tcase_set_timeout(tc, 60);
	tcase_add_test(tc, test_awkward);
	tcase_add_test(tc, test_random);
	tcase_add_test(tc, test_log_shapes);
	tcase_add_test(tc, test_word_exhaustive);
	tcase_add_test(tc, test_random_es_locale);
	tcase_add_test(tc, test_small_exhaustive);
	tcase_add_test(tc, test_small_es_locale);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	c_loc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
	return tu_run(decimal_suite());
}
