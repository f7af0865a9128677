/* Command-line plumbing shared by the tools. */
#include "config.h"

#include <ctype.h>
#include <errno.h>
#include <limits.h>
#include <locale.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <time.h>
#include <math.h>
#include <unistd.h>

#include <lasmap.h>

#include "cli.h"

static const char *program = "lasmap";

/* Interrupted: remove the library's temporary files, then die of the
 * same signal so that the caller sees why. */
static void on_fatal_signal(int sig)
{
	lm_output_remove_temporaries();
	signal(sig, SIG_DFL);
	raise(sig);
}

void cli_cleanup_on_signals(void)
{
	static const int sigs[] = { SIGINT, SIGTERM, SIGHUP };
	size_t i;

	for (i = 0; i < sizeof(sigs) / sizeof(sigs[0]); i++) {
		struct sigaction sa, old;

		/* A signal ignored by whoever started us stays ignored. */
		if (sigaction(sigs[i], NULL, &old) == 0 && old.sa_handler == SIG_IGN)
			continue;
		memset(&sa, 0, sizeof(sa));
		sa.sa_handler = on_fatal_signal;
		sigemptyset(&sa.sa_mask);
		sigaction(sigs[i], &sa, NULL);
	}
}

void cli_init(const char *name)
{
	program = name;
	opterr = 0; /* cli_bad_option() says it, once */
	cli_cleanup_on_signals();
	/* cli_fail() exits in the middle of writes: leave nothing behind. */
	atexit(lm_output_remove_temporaries);
	setlocale(LC_ALL, "");
#if ENABLE_NLS
	{
		/* LASMAP_LOCALEDIR: a catalogue not installed yet (the tests'). */
		const char *dir = getenv("LASMAP_LOCALEDIR");

		bindtextdomain(GETTEXT_PACKAGE, dir && *dir ? dir : LOCALEDIR);
	}
	bind_textdomain_codeset(GETTEXT_PACKAGE, "UTF-8");
	textdomain(GETTEXT_PACKAGE);
#endif
}

const char *cli_program(void)
{
	return program;
}

void cli_usage_error(const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, "%s: ", program);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
	fprintf(stderr, _("Try '%s --help' for more information.\n"), program);
	exit(CLI_EXIT_USAGE);
}

void cli_bad_option(char **argv)
{
	const char *arg = argv[optind - 1];

	if (arg[0] == '-' && arg[1] == '-') {
		size_t n = strcspn(arg, "=");

		if (optopt)
			cli_usage_error(_("option '%.*s' needs an argument"), (int)n, arg);
		cli_usage_error(_("unknown or ambiguous option '%.*s'"), (int)n, arg);
	}
	cli_usage_error(_("unknown option '-%c', or it lacks its argument"), optopt);
}

void cli_fail(int rc, const char *fmt, ...)
{
	const char *detail = lm_error_detail();
	char msg[1024];
	va_list ap;

	va_start(ap, fmt);
	vsnprintf(msg, sizeof(msg), fmt, ap);
	va_end(ap);
	if (!detail || !*detail)
		detail = lm_strerror(rc);
	/* Said once: no "out of memory: out of memory". */
	if (strcmp(msg, detail) == 0)
		fprintf(stderr, "%s: %s\n", program, msg);
	else
		fprintf(stderr, "%s: %s: %s\n", program, msg, detail);
	exit(CLI_EXIT_FAILURE);
}

void cli_warn(const char *fmt, ...)
{
	va_list ap;

	fprintf(stderr, _("%s: warning: "), program);
	va_start(ap, fmt);
	vfprintf(stderr, fmt, ap);
	va_end(ap);
	fputc('\n', stderr);
}

static locale_t c_locale(void)
{
	static locale_t c_loc;

	if (!c_loc)
		c_loc = newlocale(LC_ALL_MASK, "C", (locale_t)0);
	return c_loc;
}

int cli_printf_c(const char *fmt, ...)
{
	locale_t old = uselocale(c_locale());
	va_list ap;
	int rc;

	va_start(ap, fmt);
	rc = vprintf(fmt, ap);
	va_end(ap);
	uselocale(old);
	return rc;
}

int cli_snprintf_c(char *buf, size_t size, const char *fmt, ...)
{
	locale_t old = uselocale(c_locale());
	va_list ap;
	int rc;

	va_start(ap, fmt);
	rc = vsnprintf(buf, size, fmt, ap);
	va_end(ap);
	uselocale(old);
	return rc;
}

int cli_parse_double(const char *s, double *out)
{
	char *end;
	double v;

	if (!s || !*s)
		return -1;
	errno = 0;
	v = strtod_l(s, &end, c_locale());
	if (end == s || *end != '\0') {
		/* Not a C-locale number: try the user's own decimal separator. */
		errno = 0;
		v = strtod(s, &end);
		if (end == s || *end != '\0')
			return -1;
	}
	if (errno == ERANGE)
		return -1;
	*out = v;
	return 0;
}

int cli_parse_long(const char *s, long lo, long hi, long *out)
{
	char *end;
	long v;

	if (!s || !*s)
		return -1;
	errno = 0;
	v = strtol(s, &end, 10);
	if (*end != '\0' || errno == ERANGE || v < lo || v > hi)
		return -1;
	*out = v;
	return 0;
}

void cli_parse_pose(const char *opt, const char *arg, int argc, char **argv,
		    int *optind, double v[3])
{
	const char *c1 = strchr(arg, ','), *c2 = c1 ? strchr(c1 + 1, ',') : NULL;
	int i, ok = 1;

	/* Two commas: the one-word form. (One number has at most one comma,
	 * its decimal separator in some locales.) */
	if (c2 && !strchr(c2 + 1, ',')) {
		char buf[3][128];
		size_t len[3] = { (size_t)(c1 - arg), (size_t)(c2 - c1 - 1), strlen(c2 + 1) };
		const char *from[3] = { arg, c1 + 1, c2 + 1 };

		for (i = 0; i < 3; i++) {
			if (len[i] >= sizeof(buf[i])) {
				ok = 0;
				break;
			}
			memcpy(buf[i], from[i], len[i]);
			buf[i][len[i]] = '\0';
			ok &= cli_parse_double(buf[i], &v[i]) == 0 && isfinite(v[i]);
		}
		if (!ok)
			cli_usage_error(_("%s: not a number: '%s' (give X,Y,DEG or X Y DEG, finite numbers)"),
					opt, arg);
		return;
	}
	if (*optind + 2 > argc)
		cli_usage_error(_("%s needs three numbers: X,Y,DEG or X Y DEG"), opt);
	for (i = 0; i < 3; i++) {
		const char *w = i == 0 ? arg : argv[*optind + i - 1];

		if (cli_parse_double(w, &v[i]) < 0 || !isfinite(v[i]))
			cli_usage_error(_("%s: not a number: '%s' (give X,Y,DEG or X Y DEG, finite numbers)"),
					opt, w);
	}
	*optind += 2;
}

void cli_check_pgm_name(const char *opt, const char *path)
{
	static const char *const other[] = { ".png", ".jpg", ".jpeg", ".gif", ".tif",
					     ".tiff", ".bmp", ".webp", ".ppm", ".pbm" };
	const char *dot = strrchr(path, '.');
	size_t i;

	if (!dot || strchr(dot, '/'))
		return;
	for (i = 0; i < sizeof(other) / sizeof(other[0]); i++)
		if (strcasecmp(dot, other[i]) == 0)
			cli_usage_error(_("%s %s: the image is written as a binary PGM (P5), not %s; "
					  "name it .pgm (then convert it, e.g. with pnmtopng)"),
					opt, path, dot + 1);
}

/* "-5", "-0.2", "-.5", "-1e3", "-0,5": a negative number, not options. */
static int negative_number(const char *s)
{
	double v;

	return s[0] == '-' && (isdigit((unsigned char)s[1]) ||
			       (s[1] == '.' && isdigit((unsigned char)s[2])) ||
			       (s[1] == ',' && isdigit((unsigned char)s[2]))) &&
	       cli_parse_double(s, &v) == 0;
}

int cli_getopt(int argc, char **argv, const char *shortopts,
	       const struct option *longopts)
{
	/* Only at the start of a word: getopt is not inside a cluster of
	 * short options then, and a number never starts one. */
	if (optind < argc && negative_number(argv[optind])) {
		optarg = argv[optind++];
		return 1;
	}
	return getopt_long(argc, argv, shortopts, longopts, NULL);
}

double cli_now(void)
{
	struct timespec ts;

	clock_gettime(CLOCK_MONOTONIC, &ts);
	return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static int progress_forced;

void cli_progress_force(int on)
{
	progress_forced = on;
}

static int progress_shown(void)
{
	return progress_forced || isatty(STDERR_FILENO);
}

void cli_progress_note(const char *label)
{
	if (progress_shown())
		fprintf(stderr, "%s...\n", label);
}

void cli_progress_start(cli_progress *p, const char *label, size_t total)
{
	p->enabled = progress_shown();
	p->total = total;
	p->last_shown = (size_t)-1;
	p->done = 0;
	p->start_s = cli_now();
	p->label = label;
}

void cli_progress_update(cli_progress *p, size_t done)
{
	enum { WIDTH = 30 };
	size_t permille, fill, i;
	double el;

	if (!p->enabled)
		return;
	p->done = done;
	if (p->total == 0) {
		/* Unknown total: the count, at most ten times a second. */
		size_t tenths;

		el = cli_now() - p->start_s;
		tenths = (size_t)(el * 10.0);
		if (p->last_shown != (size_t)-1 && tenths <= p->last_shown)
			return;
		p->last_shown = tenths;
		fputc('\r', stderr);
		fprintf(stderr, _("%s: %zu done (%.0f s)"), p->label, done, el);
		fputs("   ", stderr);
		fflush(stderr);
		return;
	}
	permille = done >= p->total ? 1000 : done * 1000 / p->total;
	if (permille == p->last_shown)
		return;
	p->last_shown = permille;
	fill = permille * WIDTH / 1000;
	el = cli_now() - p->start_s;
	fprintf(stderr, "\r%s [", p->label);
	for (i = 0; i < WIDTH; i++)
		fputc(i < fill ? '#' : '.', stderr);
	fprintf(stderr, "] %3zu%% %zu/%zu", permille / 10, done, p->total);
	if (done > 0 && done < p->total)
		fprintf(stderr, _(" (%.0f s left)"),
			el / (double)done * (double)(p->total - done));
	fputs("   ", stderr);
	fflush(stderr);
}

void cli_progress_end(cli_progress *p)
{
	if (!p->enabled)
		return;
	if (p->total == 0) {
		p->last_shown = (size_t)-1; /* show the final count */
		cli_progress_update(p, p->done);
	} else {
		cli_progress_update(p, p->total);
	}
	fputc('\n', stderr);
}
