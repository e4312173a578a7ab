#pragma once
/// \file det_math.hpp
/// Deterministic transcendental functions: the only atan2, sin and cos the simulation and the
/// run generators may call.
///
/// Why: glibc's libm picks its `atan2`/`sin`/`cos` implementation at load time from the CPU's
/// features (an FMA path, an AVX path, a plain SSE2 path). The paths disagree in the last bit
/// on about 0.05 % of inputs, so the same binary gave different `Simulation::state_hash()`
/// values and different run records on a CPU without FMA (reproduced on any CPU with
/// `GLIBC_TUNABLES=glibc.cpu.hwcaps=-AVX2,-FMA`). A run must be a pure function of
/// (scenario, parameters, seed) on every x86-64 CPU, so nothing here depends on the CPU.
///
/// How: SLEEF 3.5 (Shibata and Petrogalli, "SLEEF: A Portable Vectorized Library of C
/// Standard Mathematical Functions", IEEE TPDS 31(6), 2020), its *deterministic* `cinz`
/// variants (SLEEF PR #204; `finz` is the FMA family): no FMA, the same operation sequence in
/// every build, so bitwise-identical results across all vector extensions and the scalar
/// build (SLEEF's `hash_cinz.txt` test list). The scalar calls use one fixed variant, the SSE2
/// one (every x86-64 CPU has SSE2), never SLEEF's run-time dispatcher. The span forms, which
/// the movement step calls over all robots, use a wider cinz variant where the CPU has it
/// (`det_math_lanes()`: AVX-512F without FMA, 8 lanes, by default on AMD CPUs; AVX, 4 lanes;
/// else SSE2, 2), a zero-padded last block for the tail: -8 % on `swarmform reproduce` against
/// SSE2 alone (core/README.md). That relies on the cinz promise, so it is tested three ways:
/// `tests/core/det_math_test.cpp` compares the extensions with each other (SSE2 = SSE4.1 = AVX =
/// AVX-512-no-FMA = pure C, bit for bit) and the span forms with the scalar SSE2 calls at every
/// width, and pins a golden hash of the outputs, so a SLEEF upgrade that moved one bit fails a
/// test instead of silently changing records; the CLI test `cli.determinism.cpu_paths` runs
/// `reproduce --quick` and a formation-1000 state hash at every width the CPU has
/// (`SWARMFORM_DET_MATH`) and requires the same records, byte for byte.
///
/// Accuracy, measured against a `long double` reference on 10^7 inputs per function over the
/// whole domain by tests/core/det_math_test.cpp (SLEEF's documented bound in brackets):
///   det_sincos: max 0.887 ulp (sin), 0.875 ulp (cos) [SLEEF u10: 1.0 ulp] for every finite
///               argument incl. 1e300 and DBL_MAX (SLEEF reduces huge arguments exactly,
///               Payne-Hanek style; small ones by Cody-Waite).
///   det_atan2:  max 2.03 ulp [SLEEF u35: 3.5 ulp]; exact C99 Annex F special cases (signed
///               zeros, infinities, all four quadrants). u35, not u10: the u10 variant costs
///               about 3x as much (double-double arithmetic without FMA) and the drive only
///               needs the heading error to ~1e-15 rad.
/// Cost (callgrind, one scalar call incl. the wrapper): det_atan2 ~137 instructions, det_sincos
/// ~148 for sin and cos together (glibc's FMA path: atan2 ~122, sincos ~115); throughput on
/// the AMD EPYC dev machine ~13 ns per det_atan2 (glibc ~22 ns). The span forms run 2, 4 or 8
/// lanes per SLEEF call (above).
/// Thread-safe, no allocation, no errno; the only global state is the width, chosen once.
#include <cmath>
#include <span>

namespace swarmform {

/// std::round(x) (nearest integer, halves away from zero), bit for bit for every non-NaN double incl.
/// +-0 and +-inf (NaN in, NaN out), inlined: baseline x86-64 has no rounding instruction, so std::round is a
/// libm call of ~20 instructions, and closest_place() runs two per sensed neighbour (13 % of the
/// local policy's instructions). For |x| < 2^52 the fraction x - trunc(x) is exact, so comparing
/// it with +-0.5 decides the tie exactly; larger |x| are integers (or inf/NaN) already.
/// The tie steps are added as 0 or 1 rather than chosen by a branch: the fraction is random
/// in the local method's calls, and the two branches mispredicted about once per call (perf:
/// most of closest_place()'s samples at N = 10,000). t + 0 = t exactly, and a -0 that t + 0
/// turns into +0 gets its sign back from copysign.
inline double det_round(double x) {
  if (!(std::fabs(x) < 4503599627370496.0)) return x;               // 2^52: integral, inf or NaN
  const double t = static_cast<double>(static_cast<long long>(x));  // trunc(x), exact
  const double frac = x - t;                                        // exact
  const double r = t + static_cast<double>(frac >= 0.5) - static_cast<double>(frac <= -0.5);
  return std::copysign(r, x);  // round(-0.3) = -0, like std::round
}

/// sin and cos of one angle.
struct SinCos {
  double sin;  ///< sin(a), in [-1, 1]
  double cos;  ///< cos(a), in [-1, 1]
};

/// sin(a) and cos(a) [a in rad], <= 1 ulp for every finite a (also |a| = 1e300); NaN for
/// +-inf and NaN; sin(-0) = -0. Deterministic on every x86-64 CPU. ~150 instructions.
SinCos det_sincos(double a);

/// atan2(y, x) [rad], in [-pi, pi], <= 3.5 ulp; C99 Annex F special values (atan2(+-0, -0) =
/// +-pi, atan2(+-0, +0) = +-0, atan2(+-inf, -inf) = +-3pi/4, ...); NaN if y or x is NaN.
/// Deterministic on every x86-64 CPU. ~140 instructions.
double det_atan2(double y, double x);

/// Element-wise det_sincos over a column: sin_out[i], cos_out[i] = det_sincos(a[i]), bit-
/// identical to the scalar call. All three spans have the same size; `a` may alias neither
/// output. Up to `det_math_lanes()` lanes per SLEEF call.
void det_sincos(std::span<const double> a, std::span<double> sin_out, std::span<double> cos_out);

/// Element-wise det_atan2 over columns: out[i] = det_atan2(y[i], x[i]), bit-identical to the
/// scalar call. All spans have the same size. Up to `det_math_lanes()` lanes per SLEEF call.
void det_atan2(std::span<const double> y, std::span<const double> x, std::span<double> out);

/// The span forms' SLEEF width on this CPU: 8 (AVX-512F; by default on AMD only, as Intel
/// server cores up to Cascade Lake lower their clock under 512-bit multiplies), 4 (AVX) or 2
/// (SSE2), chosen at the first call. The environment variable SWARMFORM_DET_MATH = `sse2`,
/// `avx` or `avx512` selects a width the CPU has (for the determinism test, or to try AVX-512 on
/// Intel); the results are the same bits at every width. The movement core's other wide
/// passes, the rank sort of the neighbour lists (core/src/simulation.cpp) and Eq. 2.10's
/// preferred_velocities (core/src/drive.cpp), take eight lanes when this is 8 and two (SSE2)
/// otherwise: the same results at every width.
int det_math_lanes();

}  // namespace swarmform
