/* A connection's output queue. */
#include "config.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/uio.h>

#include "outq.h"

#define IOV_MAX_BATCH 32

lmd_frame *lmd_frame_new(size_t len)
{
	lmd_frame *f = malloc(sizeof(*f) + len);

	if (!f)
		return NULL;
	f->refs = 1;
	f->len = len;
	return f;
}

lmd_frame *lmd_frame_ref(lmd_frame *f)
{
	f->refs++;
	return f;
}

void lmd_frame_unref(lmd_frame *f)
{
	if (f && --f->refs == 0)
		free(f);
}

void lmd_outq_init(lmd_outq *q, size_t max_scans, size_t max_other)
{
	memset(q, 0, sizeof(*q));
	q->max_scans = max_scans ? max_scans : 1;
	q->max_other = max_other ? max_other : 1;
}

static lmd_outq_item *at(lmd_outq *q, size_t i)
{
	return &q->items[(q->head + i) % q->cap];
}

/* Remove item i (> 0, or 0 when nothing of it was written). */
static void remove_at(lmd_outq *q, size_t i)
{
	lmd_outq_item it = *at(q, i);
	size_t k;

	if (it.kind == LMD_KIND_SCAN)
		q->scans--;
	else if (it.kind == LMD_KIND_OTHER)
		q->others--;
	q->bytes -= it.f->len;
	lmd_frame_unref(it.f);
	for (k = i; k + 1 < q->len; k++)
		*at(q, k) = *at(q, k + 1);
	q->len--;
}

void lmd_outq_clear(lmd_outq *q)
{
	while (q->len) {
		lmd_frame_unref(at(q, 0)->f);
		q->head = (q->head + 1) % q->cap;
		q->len--;
	}
	free(q->items);
	q->items = NULL;
	q->cap = q->len = q->head = q->off = q->scans = q->others = q->bytes = 0;
}

static int grow(lmd_outq *q)
{
	size_t ncap = q->cap ? 2 * q->cap : 16, i;
	lmd_outq_item *n = malloc(ncap * sizeof(*n));

	if (!n)
		return -1;
	for (i = 0; i < q->len; i++)
		n[i] = *at(q, i);
	free(q->items);
	q->items = n;
	q->cap = ncap;
	q->head = 0;
	return 0;
}

int lmd_outq_push(lmd_outq *q, lmd_frame *f, lmd_kind kind)
{
	size_t i;

	if (kind == LMD_KIND_SCAN && q->scans >= q->max_scans) {
		/* Drop the oldest scan not being written. */
		for (i = 0; i < q->len; i++)
			if (at(q, i)->kind == LMD_KIND_SCAN && !(i == 0 && q->off > 0))
				break;
		if (i < q->len) {
			remove_at(q, i);
			q->dropped++;
		}
	} else if (kind == LMD_KIND_STATE) {
		for (i = 0; i < q->len; i++)
			if (at(q, i)->kind == LMD_KIND_STATE && !(i == 0 && q->off > 0)) {
				remove_at(q, i);
				break;
			}
	} else if (kind == LMD_KIND_OTHER && q->others >= q->max_other) {
		return -1;
	}
	if (q->len == q->cap && grow(q) < 0)
		return -1;
	at(q, q->len)->f = lmd_frame_ref(f);
	at(q, q->len)->kind = kind;
	q->len++;
	q->bytes += f->len;
	if (kind == LMD_KIND_SCAN)
		q->scans++;
	else if (kind == LMD_KIND_OTHER)
		q->others++;
	return 0;
}

int lmd_outq_flush(lmd_outq *q, int fd)
{
	while (q->len) {
		struct iovec iov[IOV_MAX_BATCH];
		struct msghdr mh;
		size_t n = q->len < IOV_MAX_BATCH ? q->len : IOV_MAX_BATCH, i;
		ssize_t w;

		for (i = 0; i < n; i++) {
			lmd_frame *f = at(q, i)->f;

			iov[i].iov_base = f->data + (i == 0 ? q->off : 0);
			iov[i].iov_len = f->len - (i == 0 ? q->off : 0);
		}
		memset(&mh, 0, sizeof(mh));
		mh.msg_iov = iov;
		mh.msg_iovlen = n;
		w = sendmsg(fd, &mh, MSG_NOSIGNAL | MSG_DONTWAIT);
		if (w < 0) {
			if (errno == EINTR)
				continue;
			if (errno == EAGAIN || errno == EWOULDBLOCK)
				return 0;
			return -1;
		}
		/* Retire what went out. */
		while (w > 0 && q->len) {
			lmd_frame *f = at(q, 0)->f;
			size_t left = f->len - q->off;

			if ((size_t)w < left) {
				q->off += (size_t)w;
				break;
			}
			w -= (ssize_t)left;
			q->off = 0;
			remove_at(q, 0);
		}
		if (q->len && q->off > 0)
			return 0; /* the socket is full */
	}
	return 0;
}
