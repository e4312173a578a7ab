#pragma once
// SLEEF's cinz AVX and AVX-512F (no FMA) entry points. sleef.h declares them only when the whole
// file is compiled for that extension; det_math.cpp and its test are not, and call them only
// from functions compiled for it (`__attribute__((target(...)))`) after checking the CPU. The
// pair structs have the layout of sleef.h's Sleef___m256d_2 / Sleef___m512d_2.
#include <immintrin.h>

struct SleefM256d2 {
  __m256d x, y;
};
struct SleefM512d2 {
  __m512d x, y;
};
// Declared with their extension as a target attribute: the vector arguments are passed in
// that extension's registers, and clang rejects the call otherwise ("changes the ABI").
extern "C" {
__attribute__((target("avx"))) SleefM256d2 Sleef_cinz_sincosd4_u10avx(__m256d);
__attribute__((target("avx"))) __m256d Sleef_cinz_atan2d4_u35avx(__m256d, __m256d);
__attribute__((target("avx512f"))) SleefM512d2 Sleef_cinz_sincosd8_u10avx512fnofma(__m512d);
__attribute__((target("avx512f"))) __m512d Sleef_cinz_atan2d8_u35avx512fnofma(__m512d, __m512d);
}
