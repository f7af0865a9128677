/* Large arrays on transparent huge pages (base/bigmem.h). */
#include "config.h"

#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#include "bigmem.h"

#define HUGE_FROM ((size_t)8 << 20) /* below it, the rounding is not worth it */

void *lm__huge_pages(size_t bytes)
{
	void *p = NULL;

	if (bytes > SIZE_MAX - LM__HUGE_PAGE)
		return NULL;
	/* Whole pages; nothing asked for is one page. */
	bytes = bytes ? (bytes + LM__HUGE_PAGE - 1) / LM__HUGE_PAGE * LM__HUGE_PAGE
		      : LM__HUGE_PAGE;
	if (posix_memalign(&p, LM__HUGE_PAGE, bytes) != 0)
		return NULL;
#ifdef MADV_HUGEPAGE
	/* Advice only: without huge pages the memory is as good. */
	(void)madvise(p, bytes, MADV_HUGEPAGE);
#endif
	return p;
}

void *lm__big_array(size_t n, size_t m, size_t size)
{
	size_t bytes;

	if (size == 0 || (m != 0 && n > SIZE_MAX / m / size))
		return NULL;
	bytes = n * m * size;
	if (bytes < HUGE_FROM)
		return malloc(bytes + (bytes == 0));
	return lm__huge_pages(bytes);
}
