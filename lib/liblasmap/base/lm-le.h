/* Little-endian fields of binary files, assembled byte by byte so that
 * files are the same on any host. Not installed. */
#ifndef LM_LE_H
#define LM_LE_H

#include <stdint.h>
#include <string.h>

static inline void lm__put_u32(unsigned char *p, uint32_t v)
{
	p[0] = (unsigned char)v;
	p[1] = (unsigned char)(v >> 8);
	p[2] = (unsigned char)(v >> 16);
	p[3] = (unsigned char)(v >> 24);
}

static inline void lm__put_u64(unsigned char *p, uint64_t v)
{
	lm__put_u32(p, (uint32_t)v);
	lm__put_u32(p + 4, (uint32_t)(v >> 32));
}

static inline uint32_t lm__get_u32(const unsigned char *p)
{
	return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 |
	       (uint32_t)p[3] << 24;
}

static inline uint64_t lm__get_u64(const unsigned char *p)
{
	return (uint64_t)lm__get_u32(p) | (uint64_t)lm__get_u32(p + 4) << 32;
}

/* IEEE 754 bit patterns through memcpy (no aliasing tricks). */
static inline void lm__put_f64(unsigned char *p, double d)
{
	uint64_t v;

	memcpy(&v, &d, sizeof(v));
	lm__put_u64(p, v);
}

static inline double lm__get_f64(const unsigned char *p)
{
	uint64_t v = lm__get_u64(p);
	double d;

	memcpy(&d, &v, sizeof(d));
	return d;
}

/* float32 arrays: a plain copy on little-endian hosts. */
static inline void lm__put_f32s(unsigned char *dst, const float *src, size_t n)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
	memcpy(dst, src, n * 4);
#else
	size_t i;

	for (i = 0; i < n; i++) {
		uint32_t v;

		memcpy(&v, &src[i], 4);
		lm__put_u32(dst + 4 * i, v);
	}
#endif
}

static inline void lm__get_f32s(float *dst, const unsigned char *src, size_t n)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
	memcpy(dst, src, n * 4);
#else
	size_t i;

	for (i = 0; i < n; i++) {
		uint32_t v = lm__get_u32(src + 4 * i);

		memcpy(&dst[i], &v, 4);
	}
#endif
}

#endif
