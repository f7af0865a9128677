/* Exact Euclidean distance transform of a binary grid. Not installed. */
#ifndef LM_EDT_H
#define LM_EDT_H

#include <stddef.h>

/* For every cell of a width × height grid (row-major), the squared
 * distance in cells between its centre and the centre of the nearest cell
 * whose `occupied` byte is non-zero; INFINITY when there is none.
 * Returns 0 or LM_ENOMEM. */
int lm__edt_squared(double *out, const unsigned char *occupied, size_t width,
		    size_t height);

#endif
