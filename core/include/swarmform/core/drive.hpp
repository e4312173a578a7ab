#pragma once
/// \file drive.hpp
/// Preferred velocity (thesis Eq. 2.10) and the non-holonomic controls of a differential-drive
/// robot tracking a holonomic velocity (Eq. 2.11; J. Alonso-Mora, A. Breitenmoser, M. Rufli,
/// P. Beardsley, R. Siegwart, "Optimal reciprocal collision avoidance for multiple
/// non-holonomic robots", DARS 2010).
#include <cmath>
#include <cstddef>
#include "swarmform/core/rule_choice.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Drive parameters (Table 2.1), thesis values as defaults.
struct DriveParams {
  double preferred_speed_mps = 1.0;     ///< V: default preferred speed [m/s], (0, v_max]
  double slowdown_distance_m = 0.2;     ///< K: distance below which speed falls linearly [m], > 0
  double orientation_time_s = 0.2;      ///< T: time to achieve the orientation [s], > 0
  double max_angular_speed_rps = 3.96;  ///< omega_max [rad/s], > 0
  /// Turning in place, when |theta| / T > omega_max. Text ("rotating at maximum speed"):
  /// v = 0, omega = +-omega_max. Engine (houskan/swarm `GetNonHolonomicControls`): v = 0,
  /// omega = theta / T unclamped (omega_max only decides that v is zero); a reversal then
  /// takes about 0.28 s instead of 0.59 s.
  RuleChoice turn_in_place = RuleChoice::Text;
  /// Throws std::invalid_argument naming the field and range when invalid (or NaN).
  void validate(double max_speed_mps) const;
};

/// Eq. 2.10: V min(1, |g - p| / K) (g - p)/|g - p|; zero when p == g. Inline: it runs for
/// every robot every physics step.
inline Vec2 preferred_velocity(Vec2 position, Vec2 goal, const DriveParams& params) {
  const Vec2 to_goal = goal - position;
  const double dist = abs(to_goal);
  if (dist == 0.0) return {0.0, 0.0};
  const double scale = dist < params.slowdown_distance_m ? dist / params.slowdown_distance_m : 1.0;
  return (params.preferred_speed_mps * scale / dist) * to_goal;
}

/// preferred_velocity for robots 0 .. n-1 of the columns x, y (positions) and goal_x, goal_y,
/// into vx, vy: bit for bit the scalar call robot by robot (the same IEEE operations in the
/// same order, two robots per SSE2 instruction; a zero distance gives (+0, +0), NaN inputs give
/// the scalar call's NaN). The movement step's first pass: its sqrt and two divisions per
/// robot were 12 % of the step's samples in scalar form (perf on `reproduce`).
void preferred_velocities(const double* x, const double* y, const double* goal_x,
                          const double* goal_y, std::size_t n, const DriveParams& params,
                          double* vx, double* vy);

/// Linear speed along the heading [m/s] and angular speed [rad/s] of a differential drive.
struct DriveControls {
  double linear_mps = 0.0;
  double angular_rps = 0.0;
};

/// Eq. 2.11: controls tracking the holonomic velocity `v_holonomic` from `heading_rad`.
/// theta = signed heading error in (-pi, pi]; omega = sign(theta) min(|theta|/T, omega_max).
/// If |theta|/T > omega_max the error cannot be closed in T: turn in place (v = 0,
/// omega = +-omega_max, or theta / T with turn_in_place = Engine). Otherwise v = |v_H| theta sin(theta) / (2 (1 - cos theta)), whose
/// theta -> 0 limit |v_H| is used for |theta| < 1e-6 (series error < 1e-13 relative).
DriveControls nonholonomic_controls(Vec2 v_holonomic, double heading_rad,
                                    const DriveParams& params);

/// The same with the heading given as its unit direction (cos h, sin h): the hot-loop form,
/// one atan2 and no other transcendental call. theta = atan2(det(h, v), dot(h, v)), and
/// sin(theta), 1 - cos(theta) = sin^2(theta) / (1 + cos(theta)) come from the same products
/// (|theta| <= omega_max T < pi there, so 1 + cos(theta) > 0).
DriveControls nonholonomic_controls(Vec2 v_holonomic, Vec2 heading_dir, const DriveParams& params);

/// The inputs of Eq. 2.11 that the hot loop computes for every robot before the heading errors
/// of all robots are taken in one pass of det_atan2 (two lanes per call).
struct HeadingError {
  double speed;   ///< |v_H| [m/s]
  double along;   ///< dot(h, v_H) = |v_H| cos(theta)
  double across;  ///< det(h, v_H) = |v_H| sin(theta)
};
/// The products of the direction form above, without the atan2.
inline HeadingError heading_error_of(Vec2 v_holonomic, Vec2 heading_dir) {
  return {abs(v_holonomic), dot(heading_dir, v_holonomic), det(heading_dir, v_holonomic)};
}
/// The direction form's controls from its products and theta = det_atan2(e.across, e.along):
/// nonholonomic_controls(v, h, p) == controls_for_heading_error(heading_error_of(v, h), theta, p)
/// bit for bit (the direction form is exactly this composition).
/// Inline: the movement step calls it for every robot, and the divisions of neighbouring
/// robots then overlap.
inline DriveControls controls_for_heading_error(const HeadingError& e, double theta,
                                                const DriveParams& params) {
  const double speed = e.speed;
  if (speed == 0.0) return {0.0, 0.0};
  const double c = e.along;   // |v| cos(theta)
  const double s = e.across;  // |v| sin(theta)
  const double abs_theta = std::fabs(theta);
  if (abs_theta > params.max_angular_speed_rps * params.orientation_time_s) {
    // The heading error cannot be closed within T: turn in place, at full rate (Eq. 2.11
    // text) or at theta / T as the thesis's engine did.
    if (params.turn_in_place == RuleChoice::Engine) return {0.0, theta / params.orientation_time_s};
    return {0.0, theta < 0.0 ? -params.max_angular_speed_rps : params.max_angular_speed_rps};
  }
  const double omega = theta / params.orientation_time_s;
  // Eq. 2.11 factor theta sin(theta) / (2 (1 - cos theta)) -> 1 as theta -> 0.
  double factor;
  if (abs_theta < 1e-4) {
    const double t2 = theta * theta;
    factor = 1.0 - t2 / 12.0 - t2 * t2 / 720.0;  // series, error < 1e-20
  } else {
    const double sin_t = s / speed, cos_t = c / speed;
    const double one_minus_cos = sin_t * sin_t / (1.0 + cos_t);  // no cancellation near 0
    factor = theta * sin_t / (2.0 * one_minus_cos);
  }
  return {speed * factor, omega};
}

/// Wraps an angle to (-pi, pi].
double wrap_angle(double a);

}  // namespace swarmform
