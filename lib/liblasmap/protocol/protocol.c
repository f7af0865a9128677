/* The robot protocol's frames: a 4-byte little-endian length, then one
 * protobuf-encoded Envelope (lasmap.proto, compiled by protoc-c). */
#include "config.h"

#include <stdlib.h>
#include <string.h>

#include "lasmap/errors.h"
#include "lasmap/protocol.h"
#include "lasmap.pb-c.h"
#include "lm-le.h"

/* protobuf-c's unpacked structures are bigger than their wire form (an
 * empty submessage is 2 bytes on the wire and a hundred in memory, a
 * 1-byte varint becomes 4): the decoder gets an allocator with a budget
 * proportional to the frame, so no frame makes it allocate without bound. */
#define DECODE_BUDGET_FACTOR 16
#define DECODE_BUDGET_BASE (64u << 10)

typedef struct budget {
	size_t left;
	int out_of_memory;
} budget;

static void *budget_alloc(void *data, size_t size)
{
	budget *b = data;
	void *p;

	if (size > b->left)
		return NULL;
	p = malloc(size);
	if (!p) {
		b->out_of_memory = 1;
		return NULL;
	}
	b->left -= size;
	return p;
}

static void budget_free(void *data, void *p)
{
	(void)data;
	free(p);
}

/* protobuf-c keeps as unknown a field numbered 0 when its tag is written
 * in more bytes than needed (it refuses the short form), and would then
 * write it in the short form that nobody can read back. Field numbers
 * start at 1: such a message is malformed, at any depth. */
static int tags_valid(const ProtobufCMessage *m, int depth)
{
	const ProtobufCMessageDescriptor *d = m->descriptor;
	unsigned i;

	if (depth > 8)
		return 0;
	for (i = 0; i < m->n_unknown_fields; i++)
		if (m->unknown_fields[i].tag == 0)
			return 0;
	for (i = 0; i < d->n_fields; i++) {
		const ProtobufCFieldDescriptor *f = &d->fields[i];
		const ProtobufCMessage *sub;

		if (f->type != PROTOBUF_C_TYPE_MESSAGE || f->label == PROTOBUF_C_LABEL_REPEATED)
			continue; /* the schema has no repeated messages */
		if ((f->flags & PROTOBUF_C_FIELD_FLAG_ONEOF) &&
		    *(const uint32_t *)((const char *)m + f->quantifier_offset) != f->id)
			continue;
		sub = *(ProtobufCMessage *const *)((const char *)m + f->offset);
		if (sub && !tags_valid(sub, depth + 1))
			return 0;
	}
	return 1;
}

int lm_proto_decode(struct Lm__Lasmap__Envelope **out, const uint8_t *payload,
		    size_t len)
{
	budget b = { DECODE_BUDGET_BASE, 0 };
	ProtobufCAllocator alloc = { budget_alloc, budget_free, &b };
	Lm__Lasmap__Envelope *env;

	if (!out || (!payload && len))
		return lm_error_set(LM_EINVAL, "no frame to decode");
	if (len > LM_PROTO_MAX_FRAME_LIMIT)
		return lm_error_set(LM_ERANGE, "frame of %zu bytes over the %u-byte limit",
				    len, LM_PROTO_MAX_FRAME_LIMIT);
	b.left += len * DECODE_BUDGET_FACTOR;
	env = lm__lasmap__envelope__unpack(&alloc, len, len ? payload : (const uint8_t *)"");
	if (!env) {
		if (b.out_of_memory)
			return lm_error_set(LM_ENOMEM, "out of memory decoding a %zu-byte frame",
					    len);
		return lm_error_set(LM_EFORMAT, "malformed %zu-byte frame", len);
	}
	if (!tags_valid(&env->base, 0)) {
		lm_proto_envelope_free(env);
		return lm_error_set(LM_EFORMAT, "%zu-byte frame with a field numbered 0",
				    len);
	}
	*out = env;
	return 0;
}

void lm_proto_envelope_free(struct Lm__Lasmap__Envelope *env)
{
	/* Our allocator's blocks come from malloc: the default free fits. */
	if (env)
		lm__lasmap__envelope__free_unpacked(env, NULL);
}

size_t lm_proto_frame_size(const struct Lm__Lasmap__Envelope *env)
{
	return LM_PROTO_HEADER_BYTES + lm__lasmap__envelope__get_packed_size(env);
}

int lm_proto_frame_pack(size_t *out_len, uint8_t *buf, size_t cap,
			const struct Lm__Lasmap__Envelope *env)
{
	size_t n;

	if (!out_len || !buf || !env)
		return lm_error_set(LM_EINVAL, "nothing to encode");
	n = lm__lasmap__envelope__get_packed_size(env);
	if (n > LM_PROTO_MAX_FRAME_LIMIT)
		return lm_error_set(LM_ERANGE, "message of %zu bytes over the %u-byte limit",
				    n, LM_PROTO_MAX_FRAME_LIMIT);
	if (cap < LM_PROTO_HEADER_BYTES || n > cap - LM_PROTO_HEADER_BYTES)
		return lm_error_set(LM_ERANGE, "frame of %zu bytes does not fit in %zu",
				    n + LM_PROTO_HEADER_BYTES, cap);
	lm__put_u32(buf, (uint32_t)n);
	lm__lasmap__envelope__pack(env, buf + LM_PROTO_HEADER_BYTES);
	*out_len = n + LM_PROTO_HEADER_BYTES;
	return 0;
}

int lm_proto_frame_encode(uint8_t **out, size_t *out_len,
			  const struct Lm__Lasmap__Envelope *env, size_t max_frame)
{
	size_t n, len;
	uint8_t *buf;
	int rc;

	if (!out || !out_len || !env)
		return lm_error_set(LM_EINVAL, "nothing to encode");
	if (max_frame == 0 || max_frame > LM_PROTO_MAX_FRAME_LIMIT)
		max_frame = LM_PROTO_MAX_FRAME_LIMIT;
	n = lm__lasmap__envelope__get_packed_size(env);
	if (n > max_frame)
		return lm_error_set(LM_ERANGE, "message of %zu bytes over the peer's %zu-byte limit",
				    n, max_frame);
	buf = malloc(n + LM_PROTO_HEADER_BYTES);
	if (!buf)
		return lm_error_set(LM_ENOMEM, "no memory for a %zu-byte frame", n);
	rc = lm_proto_frame_pack(&len, buf, n + LM_PROTO_HEADER_BYTES, env);
	if (rc < 0) {
		free(buf);
		return rc;
	}
	*out = buf;
	*out_len = len;
	return 0;
}
