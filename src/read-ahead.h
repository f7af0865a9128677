/*
 * Reading a CARMEN log ahead of its user: a thread parses the wanted
 * scans into a small bounded queue while the caller (lasmap-map's
 * mapper) works on the ones before, so the parse is off the caller's
 * critical path. The scans come out in the log's order, each a copy the
 * caller owns; a reading failure comes out after the scans before it,
 * with the reader thread's detail (file:line) made the caller's.
 */
#ifndef LM_READ_AHEAD_H
#define LM_READ_AHEAD_H

#include <pthread.h>
#include <stddef.h>

#include <lasmap.h>

typedef struct read_ahead read_ahead;

/* Which records to queue; called on the reader thread, in order. */
typedef int (*read_ahead_want)(lm_carmen_kind kind, void *payload);

/* Start the reader thread on @p r (taken over: closed by
 * read_ahead_free()). It queues at most @p limit wanted scans, with the
 * rays at or beyond @p ceil_m made out of range when ceil_m > 0, and
 * with @p views each one's lm_mapper_view (made on the reader thread;
 * by @p ahead when given, with its step aligned there, but the oldest
 * queued scan's, which read_ahead_next() aligns on the caller's thread:
 * @p ahead taken over, freed by read_ahead_free() or here on failure); a
 * log with more stops there.
 * Returns 0 or a negative status. */
int read_ahead_start(read_ahead **out, lm_carmen_reader *r, read_ahead_want want,
		     void *payload, double ceil_m, size_t limit, int views,
		     lm_mapper_ahead *ahead);

/* While read_ahead_next() would wait for the reader, it calls idle(arg)
 * on the caller's thread, again while it returns 1 (it did some work)
 * and the next scan is still not ready; once it returns 0, it waits. */
void read_ahead_idle(read_ahead *ra, int (*idle)(void *), void *arg);

/* The next scan: 1 with *scan (the caller's, lm_scan_free() it), *odom
 * and *view (the caller's too; NULL without views or when it could not
 * be made); 0 after the last; or the reader's negative status, its
 * detail set on the calling thread (lm_error_detail()). */
int read_ahead_next(read_ahead *ra, lm_scan **scan, lm_pose *odom, lm_mapper_view **view);

/* Stop the thread (it may be mid-log), drop what is queued, close the
 * reader. NULL is ignored. */
void read_ahead_free(read_ahead *ra);

/* pthread_create() with every signal blocked on the new thread, so that
 * they reach the main thread's handlers (which remove temporaries):
 * pthread_create()'s status. */
int start_quiet_thread(pthread_t *thread, void *(*fn)(void *), void *arg);

/* The rays of @p s at or beyond @p ceil_m, out of range. */
void cut_at_ceiling(lm_scan *s, double ceil_m);

#endif
