/* lasmapd's log: one line per event on stderr ("lasmapd: LEVEL: text"),
 * which journald stores with the unit when run by systemd. Thread-safe. */
#ifndef LMD_LOG_H
#define LMD_LOG_H

enum { LMD_LOG_ERROR = 0, LMD_LOG_WARN = 1, LMD_LOG_INFO = 2, LMD_LOG_DEBUG = 3 };

/* Messages above @p level are not printed (LMD_LOG_INFO by default). */
void lmd_log_set_level(int level);
int lmd_log_level(void);

void lmd_log(int level, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

#define lmd_error(...) lmd_log(LMD_LOG_ERROR, __VA_ARGS__)
#define lmd_warn(...) lmd_log(LMD_LOG_WARN, __VA_ARGS__)
#define lmd_info(...) lmd_log(LMD_LOG_INFO, __VA_ARGS__)
#define lmd_debug(...) lmd_log(LMD_LOG_DEBUG, __VA_ARGS__)

#endif
