/* A connection's output queue: encoded frames waiting for the socket.
 * A scan's frame is encoded once and shared by every subscriber (counted
 * references); the queue bounds the scans it holds and drops the oldest
 * waiting one when a new one comes (the frame being written is never cut),
 * keeps at most one position state (a newer replaces a waiting older), and
 * bounds everything else, so a peer that reads nothing costs a fixed
 * amount of memory. */
#ifndef LMD_OUTQ_H
#define LMD_OUTQ_H

#include <stddef.h>
#include <stdint.h>

/* An encoded frame (length prefix included), shared. */
typedef struct lmd_frame {
	unsigned refs;
	size_t len;
	uint8_t data[];
} lmd_frame;

/* A frame of @p len bytes with one reference, or NULL. */
lmd_frame *lmd_frame_new(size_t len);
lmd_frame *lmd_frame_ref(lmd_frame *f);
void lmd_frame_unref(lmd_frame *f);

typedef enum lmd_kind {
	LMD_KIND_OTHER = 0, /* replies, errors, notices: never dropped */
	LMD_KIND_SCAN = 1,  /* dropped oldest first past the scan bound */
	LMD_KIND_STATE = 2  /* replaced by a newer one while it waits */
} lmd_kind;

typedef struct lmd_outq_item {
	lmd_frame *f;
	lmd_kind kind;
} lmd_outq_item;

typedef struct lmd_outq {
	lmd_outq_item *items;
	size_t cap, head, len;
	size_t off;           /* bytes of the head frame already written */
	size_t scans;         /* scans waiting */
	size_t max_scans;
	size_t max_other;     /* other frames waiting before the peer is cut off */
	size_t others;
	uint64_t dropped;     /* scans dropped so far */
	size_t bytes;         /* bytes waiting */
} lmd_outq;

void lmd_outq_init(lmd_outq *q, size_t max_scans, size_t max_other);
void lmd_outq_clear(lmd_outq *q);

/* Queue @p f (takes a reference of its own). Returns 0, or -1 when the
 * queue of other frames is full (the peer reads nothing: close it) or on
 * a lack of memory. */
int lmd_outq_push(lmd_outq *q, lmd_frame *f, lmd_kind kind);

/* Write what the socket takes. Returns 0 (the queue may still hold
 * frames: wait for EPOLLOUT), or -1 with errno set (connection broken). */
int lmd_outq_flush(lmd_outq *q, int fd);

static inline int lmd_outq_empty(const lmd_outq *q)
{
	return q->len == 0;
}

#endif
