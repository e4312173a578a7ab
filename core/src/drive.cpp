#include "swarmform/core/drive.hpp"

#include <emmintrin.h>
#include <immintrin.h>

#include <cmath>
#include <cstddef>
#include <numbers>

#include "swarmform/core/det_math.hpp"
#include "validate.hpp"

namespace swarmform {

namespace {

// GCC 12's avx512fintrin.h starts _mm512_sqrt_pd from _mm512_undefined_pd(), a self-initialised
// variable that -Wmaybe-uninitialized reports at every use.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
/// preferred_velocities' loop, eight robots per AVX-512F instruction, for robots [0, n8) (n8 a
/// multiple of 8): the SSE2 loop's operations lane by lane (sqrt and division are correctly
/// rounded at every width; the masks select as its and/or do, a cleared lane giving +0).
__attribute__((target("avx512f"))) void preferred_velocities_8(const double* x, const double* y,
                                                               const double* goal_x,
                                                               const double* goal_y, std::size_t n8,
                                                               const DriveParams& params,
                                                               double* vx, double* vy) {
  const __m512d K = _mm512_set1_pd(params.slowdown_distance_m);
  const __m512d V = _mm512_set1_pd(params.preferred_speed_mps);
  const __m512d one = _mm512_set1_pd(1.0);
  const __m512d zero = _mm512_setzero_pd();
  for (std::size_t r = 0; r < n8; r += 8) {
    const __m512d tx = _mm512_sub_pd(_mm512_loadu_pd(goal_x + r), _mm512_loadu_pd(x + r));
    const __m512d ty = _mm512_sub_pd(_mm512_loadu_pd(goal_y + r), _mm512_loadu_pd(y + r));
    const __m512d dist =
        _mm512_sqrt_pd(_mm512_add_pd(_mm512_mul_pd(tx, tx), _mm512_mul_pd(ty, ty)));
    const __mmask8 near = _mm512_cmp_pd_mask(dist, K, _CMP_LT_OS);  // false for NaN
    const __m512d scale = _mm512_mask_blend_pd(near, one, _mm512_div_pd(dist, K));
    const __m512d f = _mm512_div_pd(_mm512_mul_pd(V, scale), dist);
    const __mmask8 moving = _mm512_cmp_pd_mask(dist, zero, _CMP_NEQ_UQ);  // NaN moves on
    _mm512_storeu_pd(vx + r, _mm512_maskz_mov_pd(moving, _mm512_mul_pd(f, tx)));
    _mm512_storeu_pd(vy + r, _mm512_maskz_mov_pd(moving, _mm512_mul_pd(f, ty)));
  }
}
#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

}  // namespace

void preferred_velocities(const double* x, const double* y, const double* goal_x,
                          const double* goal_y, std::size_t n, const DriveParams& params,
                          double* vx, double* vy) {
  const __m128d K = _mm_set1_pd(params.slowdown_distance_m);
  const __m128d V = _mm_set1_pd(params.preferred_speed_mps);
  const __m128d one = _mm_set1_pd(1.0);
  const __m128d zero = _mm_setzero_pd();
  std::size_t r = 0;
  // Eight lanes with AVX-512F when the process's SIMD width says so (det_math_lanes()); the same
  // bits at every width.
  if (det_math_lanes() == 8) {
    r = n & ~std::size_t{7};
    preferred_velocities_8(x, y, goal_x, goal_y, r, params, vx, vy);
  }
  for (; r + 2 <= n; r += 2) {
    const __m128d tx = _mm_sub_pd(_mm_loadu_pd(goal_x + r), _mm_loadu_pd(x + r));
    const __m128d ty = _mm_sub_pd(_mm_loadu_pd(goal_y + r), _mm_loadu_pd(y + r));
    const __m128d dist = _mm_sqrt_pd(_mm_add_pd(_mm_mul_pd(tx, tx), _mm_mul_pd(ty, ty)));
    const __m128d near = _mm_cmplt_pd(dist, K);  // false for NaN, as the scalar test
    const __m128d scale =
        _mm_or_pd(_mm_and_pd(near, _mm_div_pd(dist, K)), _mm_andnot_pd(near, one));
    const __m128d f = _mm_div_pd(_mm_mul_pd(V, scale), dist);
    const __m128d moving = _mm_cmpneq_pd(dist, zero);  // dist == 0: (+0, +0); NaN moves on
    _mm_storeu_pd(vx + r, _mm_and_pd(moving, _mm_mul_pd(f, tx)));
    _mm_storeu_pd(vy + r, _mm_and_pd(moving, _mm_mul_pd(f, ty)));
  }
  for (; r < n; ++r) {
    const Vec2 v = preferred_velocity({x[r], y[r]}, {goal_x[r], goal_y[r]}, params);
    vx[r] = v.x;
    vy[r] = v.y;
  }
}

void DriveParams::validate(double max_speed_mps) const {
  detail::require_range("drive.preferred_speed_mps (V)", preferred_speed_mps, 0.0, max_speed_mps,
                        true);
  detail::require_positive("drive.slowdown_distance_m (K)", slowdown_distance_m);
  detail::require_positive("drive.orientation_time_s (T)", orientation_time_s);
  detail::require_positive("drive.max_angular_speed_rps (omega_max)", max_angular_speed_rps);
}

double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi;
  a = std::remainder(a, 2.0 * pi);  // in [-pi, pi]
  return a <= -pi ? a + 2.0 * pi : a;
}

DriveControls nonholonomic_controls(Vec2 v_holonomic, double heading_rad,
                                    const DriveParams& params) {
  const SinCos h = det_sincos(heading_rad);
  return nonholonomic_controls(v_holonomic, Vec2{h.cos, h.sin}, params);
}

DriveControls nonholonomic_controls(Vec2 v_holonomic, Vec2 heading_dir, const DriveParams& params) {
  const HeadingError e = heading_error_of(v_holonomic, heading_dir);
  if (e.speed == 0.0) return {0.0, 0.0};
  return controls_for_heading_error(e, det_atan2(e.across, e.along), params);
}

}  // namespace swarmform
