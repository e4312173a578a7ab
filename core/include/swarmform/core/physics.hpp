#pragma once
/// \file physics.hpp
/// Rigid-disc physics of the robots: exact unicycle integration and overlap resolution.
///
/// The thesis's engine (Unreal Engine 4 / PhysX) kept the robot bodies from passing through
/// each other and separated touching bodies by pushing them apart. Here every physics step,
/// after integration, overlapping pairs are separated by moving both discs apart along the
/// line of centres, half the overlap each (equal masses), in Gauss-Seidel sweeps over the
/// pairs in (i, j) order until no pair overlaps more than `overlap_tolerance_m` or
/// `max_iterations` sweeps are done. Deterministic: fixed pair order.
#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "swarmform/core/det_math.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Physics parameters.
struct PhysicsParams {
  /// Stop resolving when no overlap exceeds this [m], (0, 0.01]. 1 mm: one step's motion makes
  /// mm-sized overlaps, and a finer tolerance only adds sweeps (core/README.md, "The contact
  /// tolerance").
  double overlap_tolerance_m = 1e-3;
  int max_iterations = 16;  ///< Gauss-Seidel sweeps per step, [1, 1000]
  /// Throws std::invalid_argument naming the field and range.
  void validate() const;
};

/// Pose after moving for `dt` with constant linear speed v and angular speed w from (p, h):
/// the exact arc x += v/w (sin(h + w dt) - sin h), y -= v/w (cos(h + w dt) - cos h); a straight
/// line when |w dt| < 1e-9 (with the second-order correction), and h += w dt.
struct Pose {
  Vec2 position;
  double heading;
};
Pose integrate_unicycle(Pose start, double linear_mps, double angular_rps, double dt_s);

/// Hot-loop form of integrate_unicycle: the heading also travels as its unit direction
/// (cos h, sin h), so one sincos per step suffices. Heading stays wrapped to (-pi, pi].
struct DirectedPose {
  Vec2 position;
  double heading;  ///< [rad], in (-pi, pi]
  Vec2 direction;  ///< (cos heading, sin heading)
};
DirectedPose integrate_unicycle_directed(const DirectedPose& start, double linear_mps,
                                         double angular_rps, double dt_s);

/// The two halves of integrate_unicycle_directed, for the hot loop that takes the sincos of
/// every robot's end heading in one pass (det_sincos over a column, two lanes per call):
/// `end_heading` is the heading after the step, wrapped to (-pi, pi]; the second form is the
/// rest, given (cos, sin) of that heading. Composed they equal integrate_unicycle_directed bit
/// for bit (it is this composition).
inline double end_heading(double heading, double angular_rps, double dt_s) {
  constexpr double pi = 3.14159265358979323846;
  double h1 = heading + angular_rps * dt_s;
  if (h1 > pi) h1 -= 2.0 * pi;
  if (h1 <= -pi) h1 += 2.0 * pi;
  return h1;
}
/// Below this heading change per step [rad] (and above zero) a robot moves along the chord of
/// its arc, in the direction of the mid heading: the arc formula would divide by ~0.
constexpr double kChordTurn = 1e-9;

/// Inline, and computed in locals rather than in the returned struct's fields: the fields
/// written one double at a time and read back as a pair stalled store-to-load forwarding
/// (perf: 30 % of this function's samples on one store, 6.5 % of `reproduce`).
/// `chord_direction` is (cos, sin) of heading + w dt / 2, read only on the chord branch
/// (0 < |w dt| < kChordTurn): the movement step takes those sincos in one det_sincos pass.
inline DirectedPose integrate_unicycle_directed(const DirectedPose& start, double linear_mps,
                                                double angular_rps, double dt_s,
                                                double end_heading_rad, Vec2 end_direction,
                                                Vec2 chord_direction) {
  const double v = linear_mps, w = angular_rps, dt = dt_s;
  const double dh = w * dt;
  double x = start.position.x, y = start.position.y;
  if (dh == 0.0) {
    x += v * dt * start.direction.x;
    y += v * dt * start.direction.y;
  } else if (std::fabs(dh) < kChordTurn) {
    x += v * dt * chord_direction.x;
    y += v * dt * chord_direction.y;
  } else {
    const double rho = v / w;
    x += rho * (end_direction.y - start.direction.y);
    y -= rho * (end_direction.x - start.direction.x);
  }
  return {{x, y}, end_heading_rad, end_direction};
}
/// The same with the chord direction computed here (det_sincos of the mid heading).
inline DirectedPose integrate_unicycle_directed(const DirectedPose& start, double linear_mps,
                                                double angular_rps, double dt_s,
                                                double end_heading_rad, Vec2 end_direction) {
  const double dh = angular_rps * dt_s;
  Vec2 chord{};
  if (dh != 0.0 && std::fabs(dh) < kChordTurn) {
    const SinCos m = det_sincos(start.heading + 0.5 * dh);
    chord = {m.cos, m.sin};
  }
  return integrate_unicycle_directed(start, linear_mps, angular_rps, dt_s, end_heading_rad,
                                     end_direction, chord);
}

/// A pair of robots (i < j) that may touch, from the neighbour lists.
struct CandidatePair {
  int i;
  int j;
};

/// Result of one overlap resolution.
struct OverlapStats {
  double deepest_before_m = 0.0;  ///< largest overlap before resolution [m]
  double deepest_after_m = 0.0;   ///< largest overlap after resolution [m]
  int touching_pairs = 0;         ///< pairs overlapping before resolution
};

/// Two discs count as touching (a contact) when their centres are closer than r_i + r_j plus
/// this [m].
constexpr double kTouchMargin = 1e-6;

/// Separates overlapping discs among `pairs` in place (xs, ys, radii are robot columns).
/// Coincident centres are split along +x / -x (lower id to -x) so the result stays defined.
/// `fixed` (robots, optional): discs with a non-zero entry do not move (stopped robots,
/// faults.hpp); the other disc of the pair takes the whole correction. Empty: all move.
/// `touching` (optional): cleared, then given the key (i << 32) | j of every pair touching
/// after the resolution (kTouchMargin), in the order of `pairs`; the step counts new contacts
/// from it. Room for every pair should be reserved (it is pushed back).
OverlapStats resolve_overlaps(std::span<double> xs, std::span<double> ys,
                              std::span<const double> radii, std::span<const CandidatePair> pairs,
                              const PhysicsParams& params, std::span<const std::uint8_t> fixed = {},
                              std::vector<std::uint64_t>* touching = nullptr);

/// Scratch of sweep_and_slide(): every robot's contact candidates in both directions (CSR).
/// Sized on first use and when the candidate count grows, like the candidate list itself.
struct SweepScratch {
  std::vector<int> start;  ///< (robots + 1) offsets into `ids`
  std::vector<int> fill;   ///< (robots) write cursor while building
  std::vector<int> ids;    ///< the other robot of each candidate pair, per robot
};

/// The engine's contact response (houskan/swarm `URobotMovementComponent::TickComponent`:
/// `SafeMoveUpdatedComponent` with sweep, then `SlideAlongSurface` on a blocking hit), the
/// `[rules] contact_response = "engine"` choice. Robots move one after the other in id order
/// (the engine's robots tick one after the other in a frame). Robot r sweeps its disc along
/// the straight segment from (start_x, start_y)[r] to its planned end (xs, ys)[r] against
/// every candidate partner, at its final position if it moved already (lower id), else at its
/// start: it stops at the first contact (centre distance = r_r + r_j), then moves the rest of
/// the segment projected on the contact's tangent, swept again; a second contact ends the
/// move there (the engine's two-wall adjustment is not modelled). The partner is never moved.
/// A pair already touching or overlapping blocks only a move towards the partner (as the
/// engine's depenetrating sweep lets a body move out). On return (xs, ys) hold the final
/// positions. Returns the number of blocking contacts met. `fixed` discs (optional) do not
/// move. Cost: O(robots + candidate pairs); allocation only when `scratch` must grow.
long sweep_and_slide(std::span<double> xs, std::span<double> ys, std::span<const double> radii,
                     std::span<const double> start_x, std::span<const double> start_y,
                     std::span<const CandidatePair> pairs, SweepScratch& scratch,
                     std::span<const std::uint8_t> fixed = {});

}  // namespace swarmform
