/* Locale-independent text I/O and gzip-aware line reading (the atomic
 * writes are in wfile.c). */
#include "config.h"


#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <math.h>
#include <pthread.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include "lasmap/errors.h"
#include "lm-io.h"

static locale_t c_locale;
static pthread_once_t c_locale_once = PTHREAD_ONCE_INIT;

static void c_locale_init(void)
{
	c_locale = newlocale(LC_ALL_MASK, "C", (locale_t)0);
}

static locale_t get_c_locale(void)
{
	pthread_once(&c_locale_once, c_locale_init);
	return c_locale;
}

int lm__strtod(const char *s, const char **end, double *out)
{
	char *e;
	double v;

	while (*s == ' ' || *s == '\t' || *s == '\r')
		s++;
	if (lm__decimal_fast(s, end, out))
		return 0;
	errno = 0;
	v = strtod_l(s, &e, get_c_locale());
	if (e == s)
		return LM_EFORMAT;
	/* Underflow to a denormal or zero is harmless; overflow is not. */
	if (errno == ERANGE && (v == HUGE_VAL || v == -HUGE_VAL))
		return LM_ERANGE;
	*out = v;
	*end = e;
	return 0;
}

int lm__parse_doubles(const char *line, double *out, size_t max,
		      size_t *count, const char **bad)
{
	const char *p = line;
	size_t n = 0;

	for (;;) {
		const char *e;
		double v;
		int rc;

		while (*p == ' ' || *p == '\t' || *p == '\r')
			p++;
		if (*p == '\0' || *p == '#')
			break;
		rc = lm__strtod(p, &e, &v);
		if (rc == 0 && *e != '\0' && *e != ' ' && *e != '\t' &&
		    *e != '\r' && *e != '#')
			rc = LM_EFORMAT; /* "1.5abc" */
		if (rc < 0) {
			if (bad)
				*bad = p;
			return rc;
		}
		if (n == max) {
			if (bad)
				*bad = p;
			return LM_ERANGE;
		}
		out[n++] = v;
		p = e;
	}
	*count = n;
	return 0;
}

static int vfprintf_c(FILE *f, const char *fmt, va_list ap)
{
	locale_t old = uselocale(get_c_locale());
	int rc = vfprintf(f, fmt, ap);

	uselocale(old);
	return rc;
}

int lm__fprintf(FILE *f, const char *fmt, ...)
{
	va_list ap;
	int rc;

	va_start(ap, fmt);
	rc = vfprintf_c(f, fmt, ap);
	va_end(ap);
	return rc;
}

int lm__snprintf(char *buf, size_t size, const char *fmt, ...)
{
	va_list ap;
	locale_t old = uselocale(get_c_locale());
	int rc;

	va_start(ap, fmt);
	rc = vsnprintf(buf, size, fmt, ap);
	va_end(ap);
	uselocale(old);
	return rc;
}

int lm__fprint_double(FILE *f, const char *sep, double v)
{
	char buf[40];
	int prec;

	if (isnan(v))
		return lm__fprintf(f, "%snan", sep);
	for (prec = 15; prec < 17; prec++) {
		const char *end;
		double back;

		lm__snprintf(buf, sizeof(buf), "%.*g", prec, v);
		if (lm__strtod(buf, &end, &back) == 0 && back == v)
			break;
	}
	if (prec == 17)
		lm__snprintf(buf, sizeof(buf), "%.17g", v);
	return lm__fprintf(f, "%s%s", sep, buf);
}

int lm__lines_open(lm__lines *r, const char *path)
{
	return lm__lines_open_as(r, path, path);
}

int lm__lines_open_as(lm__lines *r, const char *file, const char *path)
{
	memset(r, 0, sizeof(*r));
	r->path = path;
	r->end = ULLONG_MAX;
	r->gz = gzopen(file, "rb");
	if (!r->gz)
		return lm_error_set(LM_EIO, "%s: %s", path,
				    errno ? strerror(errno) : "cannot open");
	return 0;
}

/* Read a block at a time: a character at a time costs some twenty
 * instructions a byte, more than the numbers' parsing. */
#define LINES_BLOCK 65536

/* Room for len + 2 bytes of line in r->buf. */
static int line_room(lm__lines *r, size_t len)
{
	size_t cap;
	char *nb;

	if (len + 2 <= r->cap)
		return 0;
	cap = r->cap ? r->cap : 4096;
	while (cap < len + 2)
		cap *= 2;
	if (cap > (size_t)64 << 20)
		return lm_error_set(LM_EFORMAT, "%s:%zu: line longer than 64 MiB", r->path,
				    r->lineno + 1);
	nb = realloc(r->buf, cap);
	if (!nb)
		return lm_error_set(LM_ENOMEM, "%s: out of memory", r->path);
	r->buf = nb;
	r->cap = cap;
	return 0;
}

/* The next block into r->in: its size, 0 at the end, or a negative status. */
static int refill(lm__lines *r)
{
	int n, err;
	const char *msg;

	if (!r->in && !(r->in = malloc(LINES_BLOCK)))
		return lm_error_set(LM_ENOMEM, "%s: out of memory", r->path);
	r->at = r->got = 0;
	n = gzread((gzFile)r->gz, r->in, LINES_BLOCK);
	if (n > 0) {
		r->got = (size_t)n;
		return n;
	}
	msg = gzerror((gzFile)r->gz, &err);
	/* zlib says Z_BUF_ERROR for compressed data that stops before its
	 * end. */
	if (err == Z_BUF_ERROR)
		return lm_error_set(LM_EFORMAT, "%s:%zu: the gzip data is cut short", r->path,
				    r->lineno + 1);
	if (err != Z_OK)
		return lm_error_set(LM_EIO, "%s:%zu: %s", r->path, r->lineno + 1, msg);
	return 0;
}

/* Skip the lines that start before byte `from`, counting them (the
 * part before reads and checks them). */
static int lines_skip(lm__lines *r, unsigned long long from)
{
	unsigned long long pos = r->off; /* the next byte's offset */
	int rc;

	while (r->off < from) {
		const char *nl;

		if (r->at == r->got) {
			if ((rc = refill(r)) < 0)
				return rc;
			if (rc == 0)
				break;
		}
		nl = memchr(r->in + r->at, '\n', r->got - r->at);
		if (!nl) {
			pos += r->got - r->at;
			r->at = r->got;
			continue;
		}
		pos += (size_t)(nl - (r->in + r->at)) + 1;
		r->at = (size_t)(nl - r->in) + 1;
		r->lineno++;
		r->off = pos;
	}
	return 0;
}

int lm__lines_open_part(lm__lines *r, const char *path, unsigned part, unsigned parts)
{
	struct stat sb;
	unsigned long long size;
	int rc;

	if (parts == 0 || part >= parts)
		return lm_error_set(LM_EINVAL, "%s: no part %u of %u", path, part, parts);
	if (stat(path, &sb) != 0)
		return lm_error_set(LM_EIO, "%s: %s", path, strerror(errno));
	if ((rc = lm__lines_open(r, path)) < 0)
		return rc;
	/* Offsets are the file's only when zlib copies it as it is. */
	if (!gzdirect((gzFile)r->gz)) {
		lm__lines_close(r);
		return lm_error_set(LM_EUNSUPPORTED, "%s: a compressed file is read whole",
				    path);
	}
	size = (unsigned long long)sb.st_size;
	if (part + 1 < parts)
		r->end = size / parts * (part + 1) + size % parts * (part + 1) / parts;
	if (part > 0 &&
	    (rc = lines_skip(r, size / parts * part + size % parts * part / parts)) < 0) {
		lm__lines_close(r);
		return rc;
	}
	return 0;
}

int lm__lines_next(lm__lines *r, char **line)
{
	size_t len = 0;
	int rc;

	if (r->off >= r->end)
		return 0;
	for (;;) {
		const char *from, *nl;
		size_t take;

		if (r->at == r->got) {
			if ((rc = refill(r)) < 0)
				return rc;
			if (rc == 0) {
				if (len == 0)
					return 0;
				break;
			}
		}
		from = r->in + r->at;
		nl = memchr(from, '\n', r->got - r->at);
		take = nl ? (size_t)(nl - from) : r->got - r->at;
		if (memchr(from, '\0', take))
			return lm_error_set(LM_EFORMAT, "%s:%zu: NUL byte in text", r->path,
					    r->lineno + 1);
		if ((rc = line_room(r, len + take)) < 0)
			return rc;
		memcpy(r->buf + len, from, take);
		len += take;
		r->at += take + (nl != NULL);
		r->off += take + (nl != NULL);
		if (nl)
			break;
	}
	if (len > 0 && r->buf[len - 1] == '\r')
		len--;
	r->buf[len] = '\0';
	r->lineno++;
	*line = r->buf;
	return 1;
}

void lm__lines_close(lm__lines *r)
{
	if (r->gz)
		gzclose((gzFile)r->gz);
	free(r->buf);
	free(r->in);
	memset(r, 0, sizeof(*r));
}

int lm__line_is_blank(const char *line)
{
	while (*line == ' ' || *line == '\t' || *line == '\r')
		line++;
	return *line == '\0' || *line == '#';
}
