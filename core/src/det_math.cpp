// Deterministic atan2 / sincos (see det_math.hpp for the contract and the accuracy bounds).
//
// Every function here calls one fixed SLEEF `cinz` SSE2 entry point: SSE2 is part of the
// x86-64 baseline, so the same machine code runs on every CPU, and `cinz` code uses neither
// FMA nor flush-to-zero. SLEEF's dispatching names (no ISA suffix) would choose SSE4.1 where
// present; also deterministic by SLEEF's contract, but a fixed choice leaves nothing to trust.
// Lanes are independent (SLEEF selects each lane's reduction from that lane's argument), so a
// scalar call in lane 0 gives the same bits as the same argument in either lane of a pair.
#include "swarmform/core/det_math.hpp"

#include <emmintrin.h>
#include <sleef.h>

#include <cassert>
#include <cstddef>

namespace swarmform {

SinCos det_sincos(double a) {
  const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse2(_mm_set_sd(a));
  return {_mm_cvtsd_f64(r.x), _mm_cvtsd_f64(r.y)};
}

double det_atan2(double y, double x) {
  return _mm_cvtsd_f64(Sleef_cinz_atan2d2_u35sse2(_mm_set_sd(y), _mm_set_sd(x)));
}

void det_sincos(std::span<const double> a, std::span<double> sin_out, std::span<double> cos_out) {
  assert(sin_out.size() == a.size() && cos_out.size() == a.size());
  const std::size_t n = a.size();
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
  std::size_t i = 0;
  for (; i + 2 <= n; i += 2)
    _mm_storeu_pd(out.data() + i, Sleef_cinz_atan2d2_u35sse2(_mm_loadu_pd(y.data() + i),
                                                             _mm_loadu_pd(x.data() + i)));
  if (i < n) out[i] = det_atan2(y[i], x[i]);
}

}  // namespace swarmform
