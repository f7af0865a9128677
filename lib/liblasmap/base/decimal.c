/* A fast path for reading decimal numbers, the same doubles as strtod's.
 * A log is mostly short decimals ("1.234", "-0.0052"): an integer
 * mantissa below 2^53 is exact in a double, so is every power of ten up
 * to 10^22, and one IEEE multiply or divide of two exact values is
 * correctly rounded, which is what strtod returns (Clinger's fast path).
 * Anything else (more digits, larger exponents, hex, inf, nan, a word
 * that ends in a letter) is left to strtod. No locale is consulted. */
#include "config.h"

#include <stdint.h>

#include "lm-io.h"

const double lm__pow10_exact[23] = {
	1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,  1e8,  1e9,  1e10, 1e11,
	1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
};


static int is_digit(char c) { return c >= '0' && c <= '9'; }

static int is_alpha(char c)
{
	return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z');
}

/* Any decimal the fast path takes; see lm__decimal_short() (lm-io.h)
 * for the common ones. */
static int any_decimal(const char *s, const char **end, double *out)
{
	const char *p = s, *from, *sig_from;
	uint64_t m = 0;
	int neg = 0, digits, sig, frac = 0;
	long e10 = 0;
	double v;

	if (*p == '-' || *p == '+')
		neg = *p++ == '-';
	/* Leading zeros apart, every digit is significant: one loop each,
	 * no test of which kind a digit is (the count decides at the end;
	 * m may wrap before, harmlessly, as an unsigned). */
	from = p;
	while (*p == '0')
		p++;
	sig_from = p;
	for (; is_digit(*p); p++)
		m = 10 * m + (uint64_t)(*p - '0');
	sig = (int)(p - sig_from);
	digits = (int)(p - from);
	if (*p == '.') {
		const char *f = ++p;

		if (sig == 0)
			while (*p == '0')
				p++;
		sig_from = p;
		for (; is_digit(*p); p++)
			m = 10 * m + (uint64_t)(*p - '0');
		sig += (int)(p - sig_from);
		frac = (int)(p - f);
		digits += frac;
	}
	if (sig > LM__DECIMAL_MAX_DIGITS)
		return 0;
	if (digits == 0)
		return 0; /* "", ".", "-", "inf", "nan", ... */
	e10 = -(long)frac;
	if ((*p == 'e' || *p == 'E')) {
		const char *q = p + 1;
		int eneg = 0;
		long x = 0;

		if (*q == '-' || *q == '+')
			eneg = *q++ == '-';
		if (!is_digit(*q))
			return 0; /* "1e", "1e+": strtod stops before the 'e' */
		for (; is_digit(*q); q++) {
			if (x > 1000)
				return 0;
			x = 10 * x + (*q - '0');
		}
		e10 += eneg ? -x : x;
		p = q;
	}
	/* "0x1p3", "1.5f": strtod's business (hex, or an end it decides). */
	if (is_alpha(*p) || *p == '.')
		return 0;
	if (m >= LM__DECIMAL_MANTISSA_EXACT || e10 < -22 || e10 > 22)
		return 0;
	v = (double)m;
	if (m != 0)
		v = e10 < 0 ? v / lm__pow10_exact[-e10] : v * lm__pow10_exact[e10];
	*out = neg ? -v : v;
	*end = p;
	return 1;
}

int lm__decimal_fast(const char *s, const char **end, double *out)
{
	return lm__decimal_short(s, end, out, 0) || any_decimal(s, end, out);
}
