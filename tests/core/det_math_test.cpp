// det_math (core/include/swarmform/core/det_math.hpp): accuracy against a long double reference
// over the whole domain, the C99 Annex F special values, span forms = scalar form bit for bit,
// SLEEF's cross-ISA promise for the cinz functions, and a golden hash of the outputs.
//
// Reference: glibc's x87 long double sinl/cosl/atan2l (64-bit significand, full-range argument
// reduction), 11 bits more precise than a double, so the measured error is the function's own
// to within 1/2048 ulp. Error unit: the ulp of the reference's binade (2^-1074 below DBL_MIN).
//
// Input count: >= 10^7 per function in a plain build (about 5 s each in Release); the
// sanitizer preset defines SWARMFORM_SANITIZE_BUILD and runs 1/20 of it.
#include <gtest/gtest.h>
#include <immintrin.h>
#include <sleef.h>

#include <algorithm>
#include <bit>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

#include "../../core/src/sleef_wide.hpp"
#include "swarmform/core/det_math.hpp"
#include "swarmform/core/hash.hpp"
#include "swarmform/core/rng.hpp"

namespace swarmform {
namespace {

#ifdef SWARMFORM_SANITIZE_BUILD
constexpr std::size_t kScale = 20;
#else
constexpr std::size_t kScale = 1;
#endif
constexpr std::size_t kPerClass = 2'500'000 / kScale;  // four input classes: 10^7 per function

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kPi = std::numbers::pi;

std::uint64_t bits(double d) { return std::bit_cast<std::uint64_t>(d); }

/// |got - ref| in ulps of ref's binade (2^-1074 for subnormal refs); 0 when both are NaN.
double ulp_error(double got, long double ref) {
  if (std::isnan(ref)) return std::isnan(got) ? 0.0 : kInf;
  if (std::isnan(got)) return kInf;
  // Binade of ref itself (not of its rounding, which may be the next power of two).
  const int e = ref == 0.0L ? -1022 : std::max(std::ilogb(ref), -1022);
  const long double ulp = std::ldexp(1.0L, e - 52);
  return static_cast<double>(std::fabs(static_cast<long double>(got) - ref) / ulp);
}

/// A finite double with uniformly random bits (every binade, both signs, subnormals).
double random_finite(Rng& rng) {
  while (true) {
    const double d = std::bit_cast<double>(rng.next_u64());
    if (std::isfinite(d)) return d;
  }
}

struct Worst {
  double ulp = 0.0;
  double arg = 0.0, arg2 = 0.0;
  void see(double e, double a, double b = 0.0) {
    if (e > ulp) {
      ulp = e;
      arg = a;
      arg2 = b;
    }
  }
};

// ---------------------------------------------------------------------------------------------
// sincos

/// Arguments for sincos: class 0 random bits over all finite doubles; 1 uniform in [-8 pi, 8 pi]
/// (the simulation's range and beyond); 2 uniform in [-1e6, 1e6]; 3 within 8 ulps of k pi/2,
/// k < 2^20 (the hardest cases for the argument reduction); plus the listed special points.
std::vector<double> sincos_args() {
  Rng rng(0xD37A);
  std::vector<double> a;
  a.reserve(4 * kPerClass + 64);
  for (std::size_t i = 0; i < kPerClass; ++i) a.push_back(random_finite(rng));
  for (std::size_t i = 0; i < kPerClass; ++i) a.push_back(rng.uniform(-8 * kPi, 8 * kPi));
  for (std::size_t i = 0; i < kPerClass; ++i) a.push_back(rng.uniform(-1e6, 1e6));
  for (std::size_t i = 0; i < kPerClass; ++i) {
    const long double k = static_cast<long double>(rng.below(1u << 20));
    double d = static_cast<double>(k * std::numbers::pi_v<long double> / 2.0L);
    const int off = static_cast<int>(rng.below(17)) - 8;
    for (int s = 0; s < std::abs(off); ++s) d = std::nextafter(d, off < 0 ? -kInf : kInf);
    a.push_back(rng.below(2) ? d : -d);
  }
  for (double d : {0.0,    -0.0,    DBL_MIN, -DBL_MIN, DBL_TRUE_MIN, -DBL_TRUE_MIN,
                   1e-300, 1e-8,    0x1p-27, 1.0,      kPi,          kPi / 2,
                   -kPi,   2 * kPi, 1e14,    1e15,     1e22,         1e100,
                   1e300,  -1e300,  DBL_MAX, -DBL_MAX, 0x1p1023,     6381956970095103.0 * 0x1p797})
    a.push_back(d);
  return a;
}

TEST(DetMath, SincosWithinOneUlpOverTheWholeDomain) {
  const std::vector<double> args = sincos_args();
  ASSERT_GE(args.size() * kScale, 10'000'000u);
  Worst ws, wc;
  for (double a : args) {
    const SinCos r = det_sincos(a);
    const long double la = a;
    ws.see(ulp_error(r.sin, std::sin(la)), a);
    wc.see(ulp_error(r.cos, std::cos(la)), a);
  }
  std::printf("det_sincos over %zu args: max error sin %.3f ulp (at %a), cos %.3f ulp (at %a)\n",
              args.size(), ws.ulp, ws.arg, wc.ulp, wc.arg);
  EXPECT_LE(ws.ulp, 1.0) << "sin at " << ws.arg;
  EXPECT_LE(wc.ulp, 1.0) << "cos at " << wc.arg;
}

TEST(DetMath, SincosSpecialValues) {
  for (double z : {0.0, -0.0}) {
    const SinCos r = det_sincos(z);
    EXPECT_EQ(bits(r.sin), bits(z));  // signed zero kept
    EXPECT_EQ(r.cos, 1.0);
  }
  for (double d : {kInf, -kInf, kNaN, -kNaN}) {
    const SinCos r = det_sincos(d);
    EXPECT_TRUE(std::isnan(r.sin)) << d;
    EXPECT_TRUE(std::isnan(r.cos)) << d;
  }
  for (double d : {DBL_TRUE_MIN, -DBL_TRUE_MIN, 0x1p-1050, DBL_MIN, 1e-200}) {
    const SinCos r = det_sincos(d);
    EXPECT_EQ(r.sin, d);  // sin x = x below 2^-26, exactly after rounding
    EXPECT_EQ(r.cos, 1.0);
  }
}

// ---------------------------------------------------------------------------------------------
// atan2

struct YX {
  double y, x;
};

/// Arguments for atan2: class 0 random bits for y and x independently (all quadrants, ratios
/// from 2^-2098 to 2^2098, so results from subnormal to pi); 1 uniform in the unit square (the
/// drive's heading errors); 2 x = -|y| (1 + u 2^-20): near +-3pi/4; 3 tiny y against x < 0:
/// near +-pi, where atan2 is largest; plus exact axis and diagonal points.
std::vector<YX> atan2_args() {
  Rng rng(0xA7A2);
  std::vector<YX> a;
  a.reserve(4 * kPerClass + 64);
  for (std::size_t i = 0; i < kPerClass; ++i) a.push_back({random_finite(rng), random_finite(rng)});
  for (std::size_t i = 0; i < kPerClass; ++i)
    a.push_back({rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)});
  for (std::size_t i = 0; i < kPerClass; ++i) {
    const double y = rng.uniform(-10.0, 10.0);
    a.push_back({y, -std::fabs(y) * (1.0 + rng.uniform(-1.0, 1.0) * 0x1p-20)});
  }
  for (std::size_t i = 0; i < kPerClass; ++i)
    a.push_back({rng.uniform(-1.0, 1.0) * 0x1p-30, -rng.uniform(0.5, 2.0)});
  for (double y : {1.0, -1.0, DBL_MAX, DBL_TRUE_MIN, -DBL_MIN})
    for (double x : {1.0, -1.0, DBL_MAX, -DBL_MAX, DBL_TRUE_MIN, -DBL_TRUE_MIN, 1e-300})
      a.push_back({y, x});
  return a;
}

TEST(DetMath, Atan2WithinItsBoundOverTheWholeDomain) {
  const std::vector<YX> args = atan2_args();
  ASSERT_GE(args.size() * kScale, 10'000'000u);
  Worst w;
  for (const YX& p : args)
    w.see(ulp_error(det_atan2(p.y, p.x),
                    std::atan2(static_cast<long double>(p.y), static_cast<long double>(p.x))),
          p.y, p.x);
  std::printf("det_atan2 over %zu args: max error %.3f ulp (at y = %a, x = %a)\n", args.size(),
              w.ulp, w.arg, w.arg2);
  EXPECT_LE(w.ulp, 3.5) << "at y = " << w.arg << ", x = " << w.arg2;
}

TEST(DetMath, Atan2AnnexFSpecialValues) {
  struct Case {
    double y, x, expected;
  };
  const double y_pos[] = {1.0, DBL_TRUE_MIN, DBL_MAX}, x_pos[] = {1.0, DBL_TRUE_MIN, DBL_MAX};
  std::vector<Case> cases = {
      {0.0, -0.0, kPi},      {-0.0, -0.0, -kPi},         {0.0, 0.0, 0.0},
      {-0.0, 0.0, -0.0},     {kInf, -kInf, 3 * kPi / 4}, {-kInf, -kInf, -3 * kPi / 4},
      {kInf, kInf, kPi / 4}, {-kInf, kInf, -kPi / 4},
  };
  for (double y : y_pos)
    for (double x : x_pos) {
      cases.push_back({0.0, -x, kPi});  // atan2(+-0, x < 0) = +-pi
      cases.push_back({-0.0, -x, -kPi});
      cases.push_back({0.0, x, 0.0});  // atan2(+-0, x > 0) = +-0
      cases.push_back({-0.0, x, -0.0});
      cases.push_back({y, 0.0, kPi / 2});  // atan2(y, +-0) = +-pi/2
      cases.push_back({y, -0.0, kPi / 2});
      cases.push_back({-y, 0.0, -kPi / 2});
      cases.push_back({-y, -0.0, -kPi / 2});
      cases.push_back({y, -kInf, kPi});  // atan2(+-y, -inf) = +-pi for finite y > 0
      cases.push_back({-y, -kInf, -kPi});
      cases.push_back({y, kInf, 0.0});  // atan2(+-y, +inf) = +-0
      cases.push_back({-y, kInf, -0.0});
      cases.push_back({kInf, x, kPi / 2});  // atan2(+-inf, finite x) = +-pi/2
      cases.push_back({kInf, -x, kPi / 2});
      cases.push_back({-kInf, x, -kPi / 2});
      cases.push_back({-kInf, -x, -kPi / 2});
    }
  for (const Case& c : cases)
    EXPECT_EQ(bits(det_atan2(c.y, c.x)), bits(c.expected))
        << "atan2(" << c.y << ", " << c.x << ") = " << det_atan2(c.y, c.x) << ", expected "
        << c.expected;
  for (double v : {0.0, 1.0, -kInf, kInf, kNaN}) {
    EXPECT_TRUE(std::isnan(det_atan2(kNaN, v)));
    EXPECT_TRUE(std::isnan(det_atan2(v, kNaN)));
  }
}

// ---------------------------------------------------------------------------------------------
// span forms, cross-ISA identity, golden hash

/// Mixed inputs: small, huge (Payne-Hanek path) and NaN neighbours in one SSE2 pair.
std::vector<double> mixed_args(std::size_t n) {
  Rng rng(0x3113);
  std::vector<double> a(n);
  for (double& d : a) {
    switch (rng.below(4)) {
      case 0:
        d = rng.uniform(-4.0, 4.0);
        break;
      case 1:
        d = rng.uniform(-1e300, 1e300);
        break;
      case 2:
        d = random_finite(rng);
        break;
      default:
        d = rng.below(8) == 0 ? kNaN : rng.uniform(-1e15, 1e15);
        break;
    }
  }
  return a;
}

TEST(DetMath, SpanFormsEqualTheScalarFormBitForBit) {
  // Lengths that end in every mix of the 8-, 4- and 2-lane blocks and the scalar tail.
  for (std::size_t n : {0u, 1u, 2u, 3u, 4u, 5u, 7u, 8u, 9u, 13u, 15u, 16u, 17u, 100'001u}) {
    const std::vector<double> a = mixed_args(n), b = mixed_args(n + 1);
    std::vector<double> s(n), c(n), t(n);
    det_sincos(a, s, c);
    det_atan2(a, std::span<const double>(b).subspan(1), t);
    for (std::size_t i = 0; i < n; ++i) {
      const SinCos r = det_sincos(a[i]);
      ASSERT_EQ(bits(s[i]), bits(r.sin)) << a[i];
      ASSERT_EQ(bits(c[i]), bits(r.cos)) << a[i];
      ASSERT_EQ(bits(t[i]), bits(det_atan2(a[i], b[i + 1]))) << a[i] << ", " << b[i + 1];
    }
  }
}

// The span forms' width: AVX-512 on AMD, else AVX, else SSE2, unless SWARMFORM_DET_MATH selects
// a width the CPU has (ctest runs the span test again at each: tests/CMakeLists.txt).
TEST(DetMath, WidthFollowsTheCpuUnlessSelected) {
  const bool avx = __builtin_cpu_supports("avx"), avx512 = __builtin_cpu_supports("avx512f");
  int want = avx512 && __builtin_cpu_is("amd") ? 8 : (avx ? 4 : 2);
  const char* env = std::getenv("SWARMFORM_DET_MATH");
  const std::string e = env ? env : "";
  if (e == "sse2") want = 2;
  if (e == "avx" && avx) want = 4;
  if (e == "avx512" && avx512) want = 8;
  EXPECT_EQ(det_math_lanes(), want) << "SWARMFORM_DET_MATH=" << e;
}

// SLEEF's other cinz entry points: det_math calls the SSE2 one; SLEEF's contract says every
// extension gives the same bits. Except NaN payloads: pure C returns cos(NaN) with another
// payload than the SIMD builds (seen with 3.5.1). IEEE 754 leaves payloads open, det_math uses
// one entry point only, and a NaN never enters a simulation (rejected at construction), so
// any NaN equals any NaN here.
bool same(double a, double b) { return bits(a) == bits(b) || (std::isnan(a) && std::isnan(b)); }

__attribute__((target("avx"))) void avx_sincos_atan2(const double* a, const double* b, double* s,
                                                     double* c, double* t) {
  const SleefM256d2 r = Sleef_cinz_sincosd4_u10avx(_mm256_loadu_pd(a));
  _mm256_storeu_pd(s, r.x);
  _mm256_storeu_pd(c, r.y);
  _mm256_storeu_pd(t, Sleef_cinz_atan2d4_u35avx(_mm256_loadu_pd(a), _mm256_loadu_pd(b)));
}

__attribute__((target("avx512f"))) void avx512_sincos_atan2(const double* a, const double* b,
                                                            double* s, double* c, double* t) {
  const SleefM512d2 r = Sleef_cinz_sincosd8_u10avx512fnofma(_mm512_loadu_pd(a));
  _mm512_storeu_pd(s, r.x);
  _mm512_storeu_pd(c, r.y);
  _mm512_storeu_pd(t, Sleef_cinz_atan2d8_u35avx512fnofma(_mm512_loadu_pd(a), _mm512_loadu_pd(b)));
}

TEST(DetMath, EverySleefCinzExtensionGivesTheSameBits) {
  const std::size_t n = 400'000 / kScale;  // a multiple of 8
  const std::vector<double> a = mixed_args(n), b = mixed_args(n + 3);
  std::vector<double> s(n), c(n), t(n);
  det_sincos(a, s, c);
  det_atan2(a, std::span<const double>(b).first(n), t);
  const bool sse4 = __builtin_cpu_supports("sse4.1"), avx = __builtin_cpu_supports("avx"),
             avx512 = __builtin_cpu_supports("avx512f");
  std::printf("comparing SSE2 with pure C%s%s%s\n", sse4 ? ", SSE4.1" : "", avx ? ", AVX" : "",
              avx512 ? ", AVX-512F (no FMA)" : "");
  double vs[8], vc[8], vt[8];
  for (std::size_t i = 0; i < n; i += 8) {
    for (std::size_t k = i; k < i + 8; ++k) {
      const Sleef_double_2 p = Sleef_cinz_sincosd1_u10purec(a[k]);
      ASSERT_TRUE(same(p.x, s[k])) << "pure C sin " << a[k];
      ASSERT_TRUE(same(p.y, c[k])) << "pure C cos " << a[k];
      ASSERT_TRUE(same(Sleef_cinz_atan2d1_u35purec(a[k], b[k]), t[k])) << "pure C atan2";
    }
    if (sse4)
      for (std::size_t k = i; k < i + 8; k += 2) {
        const Sleef___m128d_2 r = Sleef_cinz_sincosd2_u10sse4(_mm_loadu_pd(&a[k]));
        _mm_storeu_pd(vs, r.x);
        _mm_storeu_pd(vc, r.y);
        _mm_storeu_pd(vt, Sleef_cinz_atan2d2_u35sse4(_mm_loadu_pd(&a[k]), _mm_loadu_pd(&b[k])));
        for (std::size_t l = 0; l < 2; ++l) {
          ASSERT_TRUE(same(vs[l], s[k + l])) << "SSE4.1 sin " << a[k + l];
          ASSERT_TRUE(same(vc[l], c[k + l])) << "SSE4.1 cos " << a[k + l];
          ASSERT_TRUE(same(vt[l], t[k + l])) << "SSE4.1 atan2 " << a[k + l];
        }
      }
    if (avx)
      for (std::size_t k = i; k < i + 8; k += 4) {
        avx_sincos_atan2(&a[k], &b[k], vs, vc, vt);
        for (std::size_t l = 0; l < 4; ++l) {
          ASSERT_TRUE(same(vs[l], s[k + l])) << "AVX sin " << a[k + l];
          ASSERT_TRUE(same(vc[l], c[k + l])) << "AVX cos " << a[k + l];
          ASSERT_TRUE(same(vt[l], t[k + l])) << "AVX atan2 " << a[k + l];
        }
      }
    if (avx512) {
      avx512_sincos_atan2(&a[i], &b[i], vs, vc, vt);
      for (std::size_t l = 0; l < 8; ++l) {
        ASSERT_TRUE(same(vs[l], s[i + l])) << "AVX-512 sin " << a[i + l];
        ASSERT_TRUE(same(vc[l], c[i + l])) << "AVX-512 cos " << a[i + l];
        ASSERT_TRUE(same(vt[l], t[i + l])) << "AVX-512 atan2 " << a[i + l];
      }
    }
  }
}

/// The outputs' bits on a fixed input sequence, pinned: a SLEEF upgrade (or a change of the
/// entry points) that moves any bit changes every run record, and must fail here first.
TEST(DetMath, GoldenHashOfTheOutputs) {
  Rng rng(0x601D);
  std::uint64_t h = kFnv1aOffset;
  auto mix = [&h](double d) { h = fnv1a_step(h, bits(d)); };
  for (int i = 0; i < 200'000; ++i) {
    const double a = i % 2 ? rng.uniform(-4.0, 4.0) : random_finite(rng);
    const SinCos r = det_sincos(a);
    mix(r.sin);
    mix(r.cos);
    mix(det_atan2(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)));
  }
  EXPECT_EQ(h, 0x727e2e5e5c5d2546ull) << std::hex << "got 0x" << h;
}

TEST(DetMath, RoundEqualsStdRoundBitForBit) {
  // Every class of double: uniform bit patterns (all binades, both signs, NaNs, subnormals),
  // values near halves and integers where a tie is decided, and the special values.
  Rng rng(20261216);
  std::size_t checked = 0;
  auto check = [&](double x) {
    if (std::isnan(x)) {  // std::round quietens a signalling NaN; any NaN is right
      ASSERT_TRUE(std::isnan(det_round(x)));
      return;
    }
    ASSERT_EQ(std::bit_cast<std::uint64_t>(det_round(x)),
              std::bit_cast<std::uint64_t>(std::round(x)))
        << "x = " << x;
    ++checked;
  };
  for (std::size_t k = 0; k < 2'000'000 / kScale; ++k) {
    check(std::bit_cast<double>(rng.next_u64()));
    const double near =
        static_cast<double>(static_cast<std::int64_t>(rng.next_u64() % 4096) - 2048) * 0.5;
    check(near);
    check(std::nextafter(near, kInf));
    check(std::nextafter(near, -kInf));
    check(std::ldexp(static_cast<double>(rng.next_u64() >> 11),
                     -static_cast<int>(rng.next_u64() % 60)));
  }
  for (double x : {0.0,
                   -0.0,
                   0.5,
                   -0.5,
                   0.49999999999999994,
                   -0.49999999999999994,
                   1.5,
                   2.5,
                   -2.5,
                   4503599627370495.5,
                   -4503599627370495.5,
                   4503599627370496.0,
                   9007199254740991.0,
                   1e300,
                   -1e300,
                   DBL_MIN,
                   -DBL_MIN,
                   DBL_TRUE_MIN,
                   DBL_MAX,
                   kInf,
                   -kInf})
    check(x);
  EXPECT_TRUE(std::isnan(det_round(std::numeric_limits<double>::quiet_NaN())));
  EXPECT_GT(checked, 1000u);
}

}  // namespace
}  // namespace swarmform
