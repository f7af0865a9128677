/* Cross-correlation with known shifts. */
#include "config.h"

#include <math.h>
#include <string.h>

#include <lasmap.h>

#include "align-private.h"
#include "test-util.h"

static size_t argmax(const double *c, size_t n)
{
	size_t i, b = 0;

	for (i = 1; i < n; i++)
		if (c[i] > c[b])
			b = i;
	return b;
}

START_TEST(test_circular_known_shift)
{
	double a[90], b[90], c[61];
	int s, i;

	tu_seed(7);
	for (i = 0; i < 90; i++)
		a[i] = tu_uniform(0, 1) + (i == 5 ? 5.0 : 0.0) + (i == 20 ? 3.0 : 0.0);
	for (s = -30; s <= 30; s += 7) {
		for (i = 0; i < 90; i++)
			b[((i + s) % 90 + 90) % 90] = a[i];
		ck_assert_int_eq(lm_xcorr_circular(c, a, b, 90, -30, 30), 0);
		ck_assert_int_eq((int)argmax(c, 61) - 30, s);
	}
}
END_TEST

START_TEST(test_circular_wraps)
{
	double a[8] = { 0 }, b[8] = { 0 }, c[8];

	a[7] = 1.0;
	b[1] = 1.0;          /* a moved up by 2, across the end */
	lm_xcorr_circular(c, a, b, 8, 0, 7);
	ck_assert_double_eq(c[2], 1.0);
	ck_assert_double_eq(c[0] + c[1] + c[3], 0.0);
	lm_xcorr_circular(c, a, b, 8, -8, -1);
	ck_assert_double_eq(c[-6 + 8], 1.0); /* -6 == 2 mod 8 */
}
END_TEST

START_TEST(test_linear_known_shift)
{
	double a[100], b[120], c[41];
	int s, i;

	for (s = -20; s <= 20; s += 5) {
		memset(a, 0, sizeof(a));
		memset(b, 0, sizeof(b));
		a[30] = 4;
		a[31] = 2;
		a[70] = 3;
		for (i = 0; i < 100; i++)
			if (i + s >= 0 && i + s < 120)
				b[i + s] = a[i];
		ck_assert_int_eq(lm_xcorr_linear(c, a, 100, b, 120, -20, 20), 0);
		ck_assert_int_eq((int)argmax(c, 41) - 20, s);
		ck_assert_double_eq(c[s + 20], 16 + 4 + 9);
	}
}
END_TEST

START_TEST(test_linear_edges)
{
	double a[3] = { 1, 2, 3 }, b[3] = { 1, 1, 1 }, c[7];

	/* Shifts that push a entirely off b give 0. */
	lm_xcorr_linear(c, a, 3, b, 3, -3, 3);
	ck_assert_double_eq(c[0], 0.0);          /* j = -3 */
	ck_assert_double_eq(c[1], 3.0);          /* j = -2: a[2]*b[0] */
	ck_assert_double_eq(c[3], 6.0);          /* j = 0 */
	ck_assert_double_eq(c[5], 1.0);          /* j = 2: a[0]*b[2] */
	ck_assert_double_eq(c[6], 0.0);
	ck_assert_int_eq(lm_xcorr_linear(c, a, 3, b, 3, 2, 1), LM_EINVAL);
	ck_assert_int_eq(lm_xcorr_circular(c, a, b, 0, 0, 1), LM_EINVAL);
}
END_TEST

START_TEST(test_peak_offset)
{
	/* Samples of -(x - 0.3)^2 at x = -1, 0, 1. */
	double c[3] = { -1.69, -0.09, -0.49 };
	double flat[3] = { 1, 1, 1 };

	ck_assert_double_eq_tol(lm_xcorr_peak_offset(c, 3, 1), 0.3, 1e-12);
	ck_assert_double_eq(lm_xcorr_peak_offset(c, 3, 0), 0.0);
	ck_assert_double_eq(lm_xcorr_peak_offset(flat, 3, 1), 0.0);
}
END_TEST


/* The search's correlation from a's listed non-zero bins, passing over
 * b's empty blocks, gives lm_xcorr_linear()'s doubles bit for bit:
 * sparse histograms with runs of zeros of every length (some shorter
 * than a block, some long), blocks marked as lm__xcorr_linear_listed()
 * expects (a marked block may be all zero), lags that run off either
 * end, and a's bins taken in groups of two to eight in one pass. Fails
 * when a marked block is skipped, a slice misplaced, a group's rows added
 * in another order or the lags past an empty run that a group's later
 * bins reach left out. */
START_TEST(test_linear_listed_exact)
{
	enum { NA = 700, NB = 900 };
	static double a[NA], b[NB], want[2000], got[2000];
	static size_t ai[NA];
	static double av[NA];
	unsigned char blk[(NB + 7) / 8];
	unsigned int next[(NB + 7) / 8];
	int round;

	tu_seed(11);
	for (round = 0; round < 200; round++) {
		size_t i, na = 0, nbk = (NB + 7) / 8, k;
		/* Half the rounds with lags that keep most of a's bins inside
		 * b, where the listed bins are taken in groups. */
		int lo = round < 100 ? (int)tu_uniform(-1000, 800) : (int)tu_uniform(-150, 50);
		int hi = lo + (int)tu_uniform(0, round < 100 ? 400 : 250);
		double fill = tu_uniform(0.05, 0.9);

		for (i = 0; i < NA; i++)
			a[i] = tu_uniform(0, 1) < fill ? tu_uniform(0, 3) : 0.0;
		memset(b, 0, sizeof(b));
		for (i = 0; i < NB;) {
			size_t run = (size_t)tu_uniform(1, 60);

			if (tu_uniform(0, 1) < 0.5)
				for (k = i; k < i + run && k < NB; k++)
					b[k] = tu_uniform(0, 1) < 0.7 ? tu_uniform(0, 2) : 0.0;
			i += run + (size_t)tu_uniform(0, 80);
		}
		for (i = 0; i < NA; i++)
			if (a[i] != 0.0) {
				ai[na] = i;
				av[na++] = a[i];
			}
		for (k = 0; k < nbk; k++) {
			blk[k] = tu_uniform(0, 1) < 0.1; /* marked, maybe all zero */
			for (i = 8 * k; i < 8 * k + 8 && i < NB; i++)
				if (b[i] != 0.0)
					blk[k] = 1;
		}
		for (k = nbk; k-- > 0;)
			next[k] = (unsigned int)(k + 1 == nbk || blk[k + 1] != blk[k] ? k + 1
										 : next[k + 1]);
		ck_assert_int_eq(lm_xcorr_linear(want, a, NA, b, NB, lo, hi), 0);
		lm__xcorr_linear_listed(got, ai, av, na, b, NB, blk, next, lo, hi);
		ck_assert_mem_eq(got, want, (size_t)(hi - lo + 1) * sizeof(*got));
	}
}
END_TEST

static Suite *xcorr_suite(void)
{
	Suite *s = suite_create("xcorr");
	TCase *tc = tcase_create("core");

	tcase_add_test(tc, test_circular_known_shift);
	tcase_add_test(tc, test_circular_wraps);
	tcase_add_test(tc, test_linear_known_shift);
	tcase_add_test(tc, test_linear_edges);
	tcase_add_test(tc, test_peak_offset);
	tcase_add_test(tc, test_linear_listed_exact);
	suite_add_tcase(s, tc);
	return s;
}

int main(void)
{
	return tu_run(xcorr_suite());
}
