/* Memory handed out in order and given back all at once or from the
 * newest piece on (a map's scans), in chunks that grow to some
 * megabytes, those on transparent huge pages. Not installed. */
#ifndef LM_SLAB_H
#define LM_SLAB_H

#include <stddef.h>

typedef struct lm__slab_chunk lm__slab_chunk;

typedef struct lm__slab {
	lm__slab_chunk *top; /* the newest chunk, NULL for none */
	size_t next;         /* the size of the chunk to come (bytes) */
} lm__slab;

#define LM__SLAB_INIT { NULL, 0 }

/* bytes of memory aligned to 16, the slab's until unwound or freed; NULL
 * when out of memory. */
void *lm__slab_alloc(lm__slab *s, size_t bytes);

/* Give back p (from lm__slab_alloc() of s) and all handed out after it. */
void lm__slab_unwind(lm__slab *s, void *p);

/* Give back everything; s is empty again. */
void lm__slab_free(lm__slab *s);

#endif
