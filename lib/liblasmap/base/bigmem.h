/* Large arrays on transparent huge pages. Not installed. */
#ifndef LM_BIGMEM_H
#define LM_BIGMEM_H

#include <stddef.h>

/* n × m elements of `size` bytes, or NULL on overflow or no memory.
 * From a few megabytes on, the block is aligned to 2 MiB and marked for
 * huge pages: filling fresh memory otherwise costs a page fault every
 * 4 KiB, and a fault is dear on a virtual machine (docs/BENCHMARKS.md).
 * Free with free(). */
void *lm__big_array(size_t n, size_t m, size_t size);

/* bytes rounded up to a multiple of 2 MiB, aligned to 2 MiB and marked
 * for huge pages, or NULL when out of memory. Free with free(). */
void *lm__huge_pages(size_t bytes);

/* The size of a huge page, the unit of lm__huge_pages(). */
#define LM__HUGE_PAGE ((size_t)2 << 20)

#endif
