/* Small AVX2 helpers the lane code shares (x86-64 GCC builds only; the
 * includer has checked and included <immintrin.h>). Not installed. */
#ifndef LM_LANES_AVX2_H
#define LM_LANES_AVX2_H

/* Four vectors of four lanes each turned into four vectors of one lane
 * each: r[k] = (v0[k], v1[k], v2[k], v3[k]). */
__attribute__((target("avx2"), always_inline))
static inline void lm__transpose4(__m256d r[4], __m256d v0, __m256d v1, __m256d v2, __m256d v3)
{
	__m256d t0 = _mm256_unpacklo_pd(v0, v1), t1 = _mm256_unpackhi_pd(v0, v1);
	__m256d t2 = _mm256_unpacklo_pd(v2, v3), t3 = _mm256_unpackhi_pd(v2, v3);

	r[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
	r[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
	r[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
	r[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

#endif
