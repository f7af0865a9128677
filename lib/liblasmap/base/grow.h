/* Growing an array by doubling. */
#ifndef LM_BASE_GROW_H
#define LM_BASE_GROW_H

#include <stdlib.h>

/* The array `items` (*cap items of item_size bytes) with room for one
 * more after its first n: itself when there is, else reallocated to
 * twice the capacity (`first` at first) and *cap updated. NULL when out
 * of memory; `items` is then kept as it was. */
static inline void *lm__grown(void *items, size_t *cap, size_t n, size_t item_size,
			      size_t first)
{
	size_t nc;
	void *p;

	if (n < *cap)
		return items;
	nc = *cap ? 2 * *cap : first;
	if (nc > (size_t)-1 / item_size || !(p = realloc(items, nc * item_size)))
		return NULL;
	*cap = nc;
	return p;
}

#endif
