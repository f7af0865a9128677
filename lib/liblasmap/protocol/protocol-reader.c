/* The incremental frame reader: holds at most one partial frame, no
 * larger than its limit; a length over the limit is a sticky error since
 * a byte stream cannot be resynchronised. */
#include "config.h"

#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/protocol.h"
#include "lm-le.h"

struct lm_frame_reader {
	size_t limit;
	uint8_t hdr[LM_PROTO_HEADER_BYTES];
	size_t hdr_have;
	int in_payload;  /* the header is complete */
	size_t need;     /* announced payload length */
	size_t have;     /* payload bytes buffered */
	uint8_t *buf;
	size_t cap;
	int err;
	size_t bad_len;  /* for the sticky error's detail */
};

static int limit_ok(size_t max_frame)
{
	return max_frame >= 1 && max_frame <= LM_PROTO_MAX_FRAME_LIMIT;
}

int lm_frame_reader_new(lm_frame_reader **out, size_t max_frame)
{
	lm_frame_reader *r;

	if (!out || !limit_ok(max_frame))
		return lm_error_set(LM_EINVAL, "frame limit %zu not in 1..%u", max_frame,
				    LM_PROTO_MAX_FRAME_LIMIT);
	r = calloc(1, sizeof(*r));
	if (!r)
		return lm_error_set(LM_ENOMEM, "no memory for a frame reader");
	r->limit = max_frame;
	*out = r;
	return 0;
}

void lm_frame_reader_free(lm_frame_reader *r)
{
	if (!r)
		return;
	free(r->buf);
	free(r);
}

static int fail(lm_frame_reader *r)
{
	if (r->err == LM_ERANGE)
		return lm_error_set(LM_ERANGE, "frame of %zu bytes over the %zu-byte limit",
				    r->bad_len, r->limit);
	return lm_error_set(r->err, "the stream failed before: %s",
			    lm_strerror(r->err));
}

int lm_frame_reader_set_limit(lm_frame_reader *r, size_t max_frame)
{
	if (!r || !limit_ok(max_frame))
		return lm_error_set(LM_EINVAL, "frame limit %zu not in 1..%u", max_frame,
				    LM_PROTO_MAX_FRAME_LIMIT);
	r->limit = max_frame;
	if (r->in_payload && r->need > max_frame && !r->err) {
		r->err = LM_ERANGE;
		r->bad_len = r->need;
	}
	return 0;
}

size_t lm_frame_reader_limit(const lm_frame_reader *r)
{
	return r->limit;
}

size_t lm_frame_reader_pending(const lm_frame_reader *r)
{
	return r->in_payload ? LM_PROTO_HEADER_BYTES + r->have : r->hdr_have;
}

int lm_frame_reader_error(const lm_frame_reader *r)
{
	return r->err;
}

static void next_frame(lm_frame_reader *r)
{
	r->hdr_have = 0;
	r->in_payload = 0;
	r->need = r->have = 0;
}

int lm_frame_reader_next_raw(lm_frame_reader *r, const uint8_t **payload,
			     size_t *payload_len, const uint8_t **data,
			     size_t *len)
{
	size_t take;

	if (!r || !payload || !payload_len || !data || !len || (!*data && *len))
		return lm_error_set(LM_EINVAL, "frame reader: missing argument");
	if (r->err)
		return fail(r);
	if (!r->in_payload) {
		while (r->hdr_have < LM_PROTO_HEADER_BYTES && *len) {
			r->hdr[r->hdr_have++] = **data;
			(*data)++;
			(*len)--;
		}
		if (r->hdr_have < LM_PROTO_HEADER_BYTES)
			return 0;
		r->need = lm__get_u32(r->hdr);
		if (r->need > r->limit) {
			r->err = LM_ERANGE;
			r->bad_len = r->need;
			return fail(r);
		}
		r->in_payload = 1;
		r->have = 0;
		/* The whole payload is in the caller's buffer: no copy. */
		if (*len >= r->need) {
			*payload = *data;
			*payload_len = r->need;
			*data += r->need;
			*len -= r->need;
			next_frame(r);
			return 1;
		}
	}
	if (r->cap < r->need) {
		/* Grow to the frame only; bounded by the limit checked above. */
		uint8_t *nb = realloc(r->buf, r->need);

		if (!nb)
			return lm_error_set(LM_ENOMEM, "no memory for a %zu-byte frame",
					    r->need);
		r->buf = nb;
		r->cap = r->need;
	}
	take = r->need - r->have;
	if (take > *len)
		take = *len;
	if (take)
		memcpy(r->buf + r->have, *data, take);
	r->have += take;
	*data += take;
	*len -= take;
	if (r->have < r->need)
		return 0;
	*payload = r->buf;
	*payload_len = r->need;
	next_frame(r);
	return 1;
}

int lm_frame_reader_next(lm_frame_reader *r, struct Lm__Lasmap__Envelope **out,
			 const uint8_t **data, size_t *len)
{
	const uint8_t *p;
	size_t n;
	int rc;

	if (!out)
		return lm_error_set(LM_EINVAL, "frame reader: missing argument");
	rc = lm_frame_reader_next_raw(r, &p, &n, data, len);
	if (rc <= 0)
		return rc;
	rc = lm_proto_decode(out, p, n);
	if (rc == LM_EFORMAT)
		r->err = LM_EFORMAT;
	return rc < 0 ? rc : 1;
}
