/* The per-point loops of a surface's build (align-surface.c), built apart
 * with the flags that let them vectorize (lanes.mk). Not installed. */
#ifndef LM_ALIGN_SURFACE_LANES_H
#define LM_ALIGN_SURFACE_LANES_H

#include <stddef.h>

/* How many of the ranges r[0..n-1] lie on a whole multiple of q: u = r/q
 * within 1e-3 of floor(u + 0.5) (lm__range_quantum()'s test, the same
 * doubles). */
size_t lm__quantum_count(const double *r, size_t n, double q);

#endif
