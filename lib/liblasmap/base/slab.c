/* A bump allocator over chunks (base/slab.h). */
#include "config.h"

#include <stdint.h>
#include <stdlib.h>

#include "bigmem.h"
#include "slab.h"

/* The first chunk is small (a map of a few scans stays small); the
 * next is a huge page, and each after doubles, up to CHUNK_MAX, all on
 * huge pages (lm__huge_pages()): a run's scans then fill a few or some
 * hundred huge pages rather than thousands of 4 KiB ones, each a page
 * fault. */
#define CHUNK_FIRST ((size_t)64 << 10)
#define CHUNK_MAX ((size_t)8 << 20)
#define ALIGN 16

struct lm__slab_chunk {
	lm__slab_chunk *prev;
	size_t used, cap; /* of data */
	_Alignas(ALIGN) unsigned char data[];
};

static size_t round_up(size_t n)
{
	return (n + ALIGN - 1) / ALIGN * ALIGN;
}

static int new_chunk(lm__slab *s, size_t bytes)
{
	size_t size = s->next ? s->next : CHUNK_FIRST;
	lm__slab_chunk *c;

	s->next = size < LM__HUGE_PAGE ? LM__HUGE_PAGE : size < CHUNK_MAX ? 2 * size : CHUNK_MAX;
	/* A piece larger than a chunk: a chunk of its own. */
	if (size - sizeof(*c) < bytes) {
		if (bytes > SIZE_MAX - sizeof(*c))
			return -1;
		size = sizeof(*c) + bytes;
	}
	c = size >= LM__HUGE_PAGE ? lm__huge_pages(size) : malloc(size);
	if (!c)
		return -1;
	c->prev = s->top;
	c->used = 0;
	c->cap = size - sizeof(*c);
	s->top = c;
	return 0;
}

void *lm__slab_alloc(lm__slab *s, size_t bytes)
{
	void *p;

	if (bytes > SIZE_MAX - ALIGN)
		return NULL;
	bytes = round_up(bytes ? bytes : 1);
	if ((!s->top || s->top->cap - s->top->used < bytes) && new_chunk(s, bytes) < 0)
		return NULL;
	p = s->top->data + s->top->used;
	s->top->used += bytes;
	return p;
}

static int holds(const lm__slab_chunk *c, const void *p)
{
	uintptr_t q = (uintptr_t)p, d = (uintptr_t)c->data;

	return q >= d && q - d < c->cap;
}

void lm__slab_unwind(lm__slab *s, void *p)
{
	while (s->top && !holds(s->top, p)) {
		lm__slab_chunk *c = s->top;

		s->top = c->prev;
		free(c);
	}
	if (s->top)
		s->top->used = (size_t)((unsigned char *)p - s->top->data);
}

void lm__slab_free(lm__slab *s)
{
	while (s->top) {
		lm__slab_chunk *c = s->top;

		s->top = c->prev;
		free(c);
	}
	s->next = 0;
}
