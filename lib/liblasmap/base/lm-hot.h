/* Hot loops written so that they vectorize. GCC's -O2 cost model keeps
 * loops whose trip count is not a multiple of the vector width scalar;
 * the few loops that stream whole scan sets ask for -O3 instead. Not
 * installed. */
#ifndef LM_HOT_H
#define LM_HOT_H

#if defined(__GNUC__) && !defined(__clang__)
#define LM_VECTORIZED __attribute__((optimize("O3")))
#else
#define LM_VECTORIZED
#endif

/* A loop that streams many points, built twice, for AVX2 and for the
 * baseline, the one the processor runs chosen at load time (ifunc, so
 * GCC on x86-64 Linux only; plain elsewhere). */
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && \
	defined(__linux__)
#define LM_LANES __attribute__((target_clones("avx2", "default"), optimize("O3")))
#else
#define LM_LANES
#endif

#endif
