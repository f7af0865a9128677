/* lasmapd's log on stderr. */
#include "config.h"

#include <pthread.h>
#include <stdarg.h>
#include <stdio.h>

#include "log.h"

static int log_level = LMD_LOG_INFO;
static pthread_mutex_t log_lock = PTHREAD_MUTEX_INITIALIZER;

void lmd_log_set_level(int level)
{
	log_level = level;
}

int lmd_log_level(void)
{
	return log_level;
}

void lmd_log(int level, const char *fmt, ...)
{
	static const char *const names[] = { "error", "warning", "info", "debug" };
	char line[1024];
	va_list ap;

	if (level > log_level)
		return;
	va_start(ap, fmt);
	vsnprintf(line, sizeof(line), fmt, ap);
	va_end(ap);
	/* One write per line, so lines of several threads never mix. */
	pthread_mutex_lock(&log_lock);
	fprintf(stderr, "lasmapd: %s: %s\n", names[level < 0 ? 0 : level > 3 ? 3 : level], line);
	fflush(stderr);
	pthread_mutex_unlock(&log_lock);
}
