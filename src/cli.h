/*
 * Shared plumbing of the command-line tools: locale and gettext set-up,
 * number parsing, messages, exit codes and a progress bar. The library
 * never prints; the tools do, through these.
 */
#ifndef LM_CLI_H
#define LM_CLI_H

#include <stddef.h>
#include <getopt.h>
#include <stdio.h>

#include "config.h"

#if ENABLE_NLS
#include <libintl.h>
#define _(s) gettext(s)
#else
#define _(s) (s)
#endif
#define N_(s) (s)

/* Exit codes shared by every tool. */
enum { CLI_EXIT_OK = 0, CLI_EXIT_FAILURE = 1, CLI_EXIT_USAGE = 2 };

/* Set the locale from the environment and bind the message catalogue;
 * install cli_cleanup_on_signals() and remove the library's temporary
 * files at exit. */
void cli_init(const char *program_name);
/* On SIGINT, SIGTERM and SIGHUP remove the library's temporary files
 * and die of the signal (a tool with handlers of its own calls
 * lm_output_remove_temporaries() from them instead). */
void cli_cleanup_on_signals(void);
const char *cli_program(void);

/* Print "prog: message" and "Try 'prog --help'." and exit 2. */
void cli_usage_error(const char *fmt, ...) __attribute__((format(printf, 1, 2), noreturn));

/* After getopt returned '?': say which option is unknown or lacks its
 * argument, as cli_usage_error() (getopt itself prints nothing). */
void cli_bad_option(char **argv) __attribute__((noreturn));

/* Print "prog: message: <lm_error_detail() or lm_strerror(rc)>" and
 * exit 1. */
void cli_fail(int rc, const char *fmt, ...) __attribute__((format(printf, 2, 3), noreturn));

/* Print "prog: warning: message". */
void cli_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* A number typed by a user: '.' always works, and so does the decimal
 * separator of the user's locale ("0,5" under es_ES). The whole string
 * must be the number. Returns 0 or -1. */
int cli_parse_double(const char *s, double *out);
/* A whole number in [lo, hi]. Returns 0 or -1. */
int cli_parse_long(const char *s, long lo, long hi, long *out);

/* A pose option's value, in either form the tools accept: one word
 * "X,Y,DEG" ('.' decimals), or three words "X Y DEG" (the option's
 * argument and the next two, which are consumed: *optind advances). Every
 * value must be finite. Exits with a usage error naming @p opt. */
void cli_parse_pose(const char *opt, const char *arg, int argc, char **argv,
		    int *optind, double v[3]);

/* The raster writers make a binary PGM: refuse a name that says another
 * image format (map.png would be a PGM that viewers reject as PNG). */
void cli_check_pgm_name(const char *opt, const char *path);

/* getopt_long() for tools whose operands can be negative numbers: with
 * @p shortopts starting with '-', operands come back in order as 1 (in
 * optarg), and a word such as "-0.2" or "-5" is such an operand, not an
 * option. After -1, the words from optind on are operands too ("--"). */
int cli_getopt(int argc, char **argv, const char *shortopts,
	       const struct option *longopts);

/* printf to stdout with '.' decimals: what tools print is data. */
int cli_printf_c(const char *fmt, ...) __attribute__((format(printf, 1, 2)));
int cli_snprintf_c(char *buf, size_t size, const char *fmt, ...)
	__attribute__((format(printf, 3, 4)));

/* A progress bar on stderr, shown only when stderr is a terminal or
 * when asked (cli_progress_force(1), the tools' --progress). With a
 * total of 0 (unknown), a count of what is done. */
typedef struct cli_progress {
	int enabled;
	size_t total;
	size_t last_shown;
	size_t done;
	double start_s;
	const char *label;
} cli_progress;

void cli_progress_start(cli_progress *p, const char *label, size_t total);
void cli_progress_update(cli_progress *p, size_t done);
void cli_progress_end(cli_progress *p);
void cli_progress_force(int on);
/* "label..." on stderr, on its own line, when progress is shown: for a
 * long step before a bar can start. */
void cli_progress_note(const char *label);

/* Monotonic clock (s). */
double cli_now(void);

#endif
