// Deterministic atan2 / sincos (see det_math.hpp for the contract and the accuracy bounds).
//
// The scalar functions call one fixed SLEEF `cinz` SSE2 entry point: SSE2 is part of the
// x86-64 baseline, and `cinz` code uses neither FMA nor flush-to-zero. The span forms (the
// movement step's, over all robots) call SLEEF's cinz AVX-512F (no FMA) or AVX entry point where
// choose_lanes() picks it, whole blocks and then one zero-padded block for the tail, else SSE2
// pairs. By SLEEF's cinz contract (the same operation sequence in every extension, its
// `hash_cinz.txt` list) every width gives the same bits; tests/core/det_math_test.cpp checks
// extension against extension and span against scalar at every width, and
// tests/cli/determinism_check.cmake checks whole run records with SWARMFORM_DET_MATH selecting
// each width. SLEEF's own dispatching names (no ISA suffix) are never used. Lanes are
// independent (SLEEF selects each lane's reduction from that lane's argument), so an argument
// gives the same bits in any lane of any width.
#include "swarmform/core/det_math.hpp"

#include <emmintrin.h>
#include <sleef.h>

#include <algorithm>
#include <cassert>
#include <cstddef>
#include <cstdlib>
#include <string_view>

#include "sleef_wide.hpp"

namespace swarmform {
namespace {

// The span forms' width: 8 (AVX-512F), 4 (AVX) or 2 (SSE2). Chosen once, from what the
// CPU and the OS support (__builtin_cpu_supports checks the OS's register state too). AVX-512 by
// default only on AMD CPUs: on Intel server cores up to Cascade Lake, 512-bit multiplies every
// step would hold the core at a lower clock for the whole run (glibc prefers no AVX-512 on Intel
// for the same reason); SWARMFORM_DET_MATH=avx512 asks for it anyway. The bits are the same at
// every width, so this is a speed choice only.
int choose_lanes() {
  __builtin_cpu_init();
  const bool avx = __builtin_cpu_supports("avx") != 0;
  const bool avx512 = __builtin_cpu_supports("avx512f") != 0;
  int lanes = avx512 && __builtin_cpu_is("amd") ? 8 : (avx ? 4 : 2);
  if (const char* force = std::getenv("SWARMFORM_DET_MATH")) {
    const std::string_view f(force);
    if (f == "sse2") lanes = 2;
    if (f == "avx" && avx) lanes = 4;
    if (f == "avx512" && avx512) lanes = 8;
  }
  return lanes;
}

// A NaN result of the wide entry points can carry another payload than the SSE2 one (AVX-512
// gave cos(NaN) = 0xffff'ffff'f800'0000 where SSE2 gives all ones); IEEE leaves payloads open,
// but the span forms promise the scalar call's bits, so the lanes of a block with a NaN are
// taken from the SSE2 entry point again. Never in a simulation (no NaN or infinite heading
// reaches it). The four block functions below differ only in their extension's types and
// intrinsics, which is why they are written out.
void sse2_nans(const double* a, std::size_t i, std::size_t lanes, double* s, double* c) {
  for (std::size_t k = i; k < i + lanes; ++k) {
    const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2(_mm_set_sd(a[k]));
    s[k] = _mm_cvtsd_f64(r.x);
    c[k] = _mm_cvtsd_f64(r.y);
  }
}

void sse2_nans(const double* y, const double* x, std::size_t i, std::size_t lanes, double* out) {
  for (std::size_t k = i; k < i + lanes; ++k)
    out[k] = _mm_cvtsd_f64(Sleef_cinz_atan2d2_u35sse2(_mm_set_sd(y[k]), _mm_set_sd(x[k])));
}

__attribute__((target("avx512f"))) std::size_t sincos8(const double* a, std::size_t n, double* s,
                                                       double* c) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const SleefM512d2 r = Sleef_cinz_sincosd8_u10avx512fnofma(_mm512_loadu_pd(a + i));
    _mm512_storeu_pd(s + i, r.x);
    _mm512_storeu_pd(c + i, r.y);
    if (_mm512_cmp_pd_mask(r.x, r.y, _CMP_UNORD_Q) != 0) sse2_nans(a, i, 8, s, c);
  }
  return i;
}

__attribute__((target("avx"))) std::size_t sincos4(const double* a, std::size_t n, double* s,
                                                   double* c) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const SleefM256d2 r = Sleef_cinz_sincosd4_u10avx(_mm256_loadu_pd(a + i));
    _mm256_storeu_pd(s + i, r.x);
    _mm256_storeu_pd(c + i, r.y);
    if (_mm256_movemask_pd(_mm256_cmp_pd(r.x, r.y, _CMP_UNORD_Q)) != 0) sse2_nans(a, i, 4, s, c);
  }
  return i;
}

__attribute__((target("avx512f"))) std::size_t atan2_8(const double* y, const double* x,
                                                       std::size_t n, double* out) {
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    const __m512d r =
        Sleef_cinz_atan2d8_u35avx512fnofma(_mm512_loadu_pd(y + i), _mm512_loadu_pd(x + i));
    _mm512_storeu_pd(out + i, r);
    if (_mm512_cmp_pd_mask(r, r, _CMP_UNORD_Q) != 0) sse2_nans(y, x, i, 8, out);
  }
  return i;
}

__attribute__((target("avx"))) std::size_t atan2_4(const double* y, const double* x, std::size_t n,
                                                   double* out) {
  std::size_t i = 0;
  for (; i + 4 <= n; i += 4) {
    const __m256d r = Sleef_cinz_atan2d4_u35avx(_mm256_loadu_pd(y + i), _mm256_loadu_pd(x + i));
    _mm256_storeu_pd(out + i, r);
    if (_mm256_movemask_pd(_mm256_cmp_pd(r, r, _CMP_UNORD_Q)) != 0) sse2_nans(y, x, i, 4, out);
  }
  return i;
}

}  // namespace

int det_math_lanes() {
  static const int lanes = choose_lanes();
  return lanes;
}

SinCos det_sincos(double a) {
  const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2(_mm_set_sd(a));
  return {_mm_cvtsd_f64(r.x), _mm_cvtsd_f64(r.y)};
}

double det_atan2(double y, double x) {
  return _mm_cvtsd_f64(Sleef_cinz_atan2d2_u35sse2(_mm_set_sd(y), _mm_set_sd(x)));
}

// The span forms at 4 or 8 lanes: whole blocks, then the last n mod lanes elements in one more
// wide call on a zero-padded copy. Lanes are independent, so every element gets the bits it
// gets in a full block; the narrower entry points cost far more per element (sincos: SSE2 14.5
// ns, AVX 5.2 ns, AVX-512 1.9 ns per element on the dev machine), and without the padding the
// tail of a 150-robot span took as long as the rest.
void det_sincos(std::span<const double> a, std::span<double> sin_out, std::span<double> cos_out) {
  assert(sin_out.size() == a.size() && cos_out.size() == a.size());
  const std::size_t n = a.size();
  const int lanes = det_math_lanes();
  if (lanes >= 4) {
    const auto wide = lanes >= 8 ? sincos8 : sincos4;
    const std::size_t i = wide(a.data(), n, sin_out.data(), cos_out.data());
    if (i < n) {
      double in[8] = {}, s[8], c[8];
      std::copy(a.begin() + static_cast<std::ptrdiff_t>(i), a.end(), in);
      wide(in, static_cast<std::size_t>(lanes), s, c);
      std::copy_n(s, n - i, sin_out.begin() + static_cast<std::ptrdiff_t>(i));
      std::copy_n(c, n - i, cos_out.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return;
  }
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2) {
    const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2(_mm_loadu_pd(a.data() + i));
    _mm_storeu_pd(sin_out.data() + i, r.x);
    _mm_storeu_pd(cos_out.data() + i, r.y);
  }
  if (i < n) {
    const SinCos r = det_sincos(a[i]);
    sin_out[i] = r.sin;
    cos_out[i] = r.cos;
  }
}

void det_atan2(std::span<const double> y, std::span<const double> x, std::span<double> out) {
  assert(x.size() == y.size() && out.size() == y.size());
  const std::size_t n = y.size();
  const int lanes = det_math_lanes();
  if (lanes >= 4) {
    const auto wide = lanes >= 8 ? atan2_8 : atan2_4;
    const std::size_t i = wide(y.data(), x.data(), n, out.data());
    if (i < n) {
      double in_y[8] = {}, in_x[8] = {}, t[8];
      std::copy(y.begin() + static_cast<std::ptrdiff_t>(i), y.end(), in_y);
      std::copy(x.begin() + static_cast<std::ptrdiff_t>(i), x.end(), in_x);
      wide(in_y, in_x, static_cast<std::size_t>(lanes), t);
      std::copy_n(t, n - i, out.begin() + static_cast<std::ptrdiff_t>(i));
    }
    return;
  }
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2)
    _mm_storeu_pd(out.data() + i, Sleef_cinz_atan2d2_u35sse2(_mm_loadu_pd(y.data() + i),
                                                             _mm_loadu_pd(x.data() + i)));
  if (i < n) out[i] = det_atan2(y[i], x[i]);
}

}  // namespace swarmform
