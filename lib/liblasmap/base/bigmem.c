/* Large arrays on transparent huge pages (base/bigmem.h). */
#include "config.h"

#include <stdint.h>
#include <stdlib.h>
#include <sys/mman.h>

#include "bigmem.h"

#define HUGE_PAGE ((size_t)2 << 20)
#define HUGE_FROM ((size_t)8 << 20) /* below it, the rounding is not worth it */

void *lm__big_array(size_t n, size_t m, size_t size)
{
	size_t bytes;
	void *p = NULL;

	if (size == 0 || (m != 0 && n > SIZE_MAX / m / size))
		return NULL;
	bytes = n * m * size;
	if (bytes < HUGE_FROM || bytes > SIZE_MAX - HUGE_PAGE)
		return malloc(bytes + (bytes == 0));
	bytes = (bytes + HUGE_PAGE - 1) / HUGE_PAGE * HUGE_PAGE;
	if (posix_memalign(&p, HUGE_PAGE, bytes) != 0)
		return NULL;
#ifdef MADV_HUGEPAGE
	/* Advice only: without huge pages the memory is as good. */
	(void)madvise(p, bytes, MADV_HUGEPAGE);
#endif
	return p;
}
