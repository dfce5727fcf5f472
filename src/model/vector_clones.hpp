#pragma once
// The model's vector loops (the history build's blocks, the Moon's runs) are compiled for
// AVX2 and for the baseline and chosen when the program loads (GCC's function
// multiversioning); -ffp-contract=off keeps every path free of fused multiply-adds, so
// all give the same bits.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(STPLACE_SIMD)
#define STPLACE_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define STPLACE_AVX2_CLONES
#endif
