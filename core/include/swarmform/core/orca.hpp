#pragma once
/// \file orca.hpp
/// Optimal Reciprocal Collision Avoidance for discs (thesis Eq. 2.12-2.13; J. van den Berg,
/// S. J. Guy, M. Lin, D. Manocha, "Reciprocal n-body collision avoidance", ISRR 2009 /
/// STAR 70, 2011). For one robot: one half-plane per neighbour (half the responsibility),
/// the velocity closest to v_pref inside all of them and inside the v_max disc, found with the
/// paper's randomized-free incremental 2-D linear program; when the half-planes have no
/// common point, the velocity that minimises the largest violation (a 3-D LP projected to 2-D).
/// The semantics match the RVO2 reference library to float rounding (oracle test).
#include <cstddef>
#include <span>
#include <vector>

#include "swarmform/core/rule_choice.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// ORCA parameters (Table 2.1 and the RVO2 conventions).
struct OrcaParams {
  double time_horizon_s = 1.0;     ///< tau: horizon of agent-agent constraints [s], > 0
  double max_speed_mps = 1.1;      ///< v_max: radius of the allowed velocity disc [m/s], > 0
  double time_step_s = 1.0 / 120;  ///< Delta t: used only for pairs that already overlap [s], > 0
  /// When the half-planes have no common point. Text: RVO2's least-violation velocity (the
  /// ORCA paper's 3-D LP), so jammed robots creep. Engine (houskan/swarm
  /// `GetCollisionFreeVelocity`): zero velocity, the robot waits.
  RuleChoice infeasible = RuleChoice::Text;
  /// The set of allowed velocities P. Text (thesis Eq. 2.13, RVO2): the disc |v| <= v_max.
  /// Engine (houskan/swarm `PrecomputePAHV`, `CalculateAllowedVelocities`): the convex nonagon
  /// whose vertices lie on that circle at the agent's heading + 20, 60, ..., 180, ..., -20
  /// degrees (an edge across straight ahead, a vertex straight behind; inscribed radius
  /// v_max cos 20 deg = 1.034 m/s at v_max 1.1), turned with the agent's heading. The LP is
  /// then solved over its nine edges as hard constraints (RVO2's obstacle lines); the engine
  /// clips the nonagon by the half-planes and takes the point nearest v_pref, the same set and
  /// the same objective.
  RuleChoice velocity_set = RuleChoice::Text;
  /// Which velocities the half-planes are built from (read by the movement step, not by
  /// orca_velocity(), which takes them as given). Text (thesis Eq. 2.12: v_A, v_B are the
  /// robots' velocities): the velocities the robots drive, speed x heading, zero while a robot
  /// turns in place. Engine (houskan/swarm `GetCollisionFreeVelocity`): every robot's ORCA
  /// output of the previous step (`HolonomicVelocity`), its own and its neighbours'.
  RuleChoice velocities = RuleChoice::Text;
  /// Throws std::invalid_argument naming the field and range when invalid (or NaN).
  void validate() const;
};

/// What a robot sees of one neighbour.
struct OrcaNeighbour {
  Vec2 position;    ///< p_B [m]
  Vec2 velocity;    ///< v_B, its current velocity [m/s]
  double radius_m;  ///< r_B [m]
};

/// A half-plane: the allowed side is to the LEFT of `direction` through `point` (velocity space).
struct OrcaLine {
  Vec2 point;      ///< a velocity on the boundary [m/s]
  Vec2 direction;  ///< unit direction of the boundary
};

/// Reusable scratch for orca_velocity(); reserve once, then no allocation per call.
struct OrcaScratch {
  /// The constraints of the current call: with velocity_set = Engine the nonagon's nine edges
  /// first (kVelocitySetEdges), then the agent half-planes in neighbour order.
  std::vector<OrcaLine> lines;
  std::vector<OrcaLine> projected;  ///< fallback's projected lines
  /// Reserves room for `max_neighbours` constraints (add kVelocitySetEdges for the engine's
  /// velocity set).
  void reserve(std::size_t max_neighbours);
};

/// Edges of the engine's velocity set (OrcaParams::velocity_set = Engine): a nonagon.
inline constexpr std::size_t kVelocitySetEdges = 9;

/// The new velocity of an agent at `position` with `velocity`, `radius_m` and preferred velocity
/// `preferred` [m/s], given its neighbours. Cost O(k) expected for k neighbours (O(k^2) in the
/// fallback); about 0.1 us for k = 10 (tests/bench/bench_orca.cpp). Allocates nothing when
/// `scratch` has room for all constraints. Expects params.validate() to have passed and finite
/// inputs (not re-checked: hot path, no exceptions); `neighbours` must not contain the agent
/// itself. `heading` is the agent's unit heading, read only by velocity_set = Engine (the
/// nonagon turns with it). The result lies in the allowed set P (up to rounding); after the
/// call scratch.lines holds the constraints (OrcaScratch::lines).
Vec2 orca_velocity(Vec2 position, Vec2 velocity, double radius_m, Vec2 preferred,
                   std::span<const OrcaNeighbour> neighbours, const OrcaParams& params,
                   OrcaScratch& scratch, Vec2 heading = {1.0, 0.0});

/// The neighbours' columns of a structure-of-arrays swarm [m, m/s, m]: neighbour id k is at
/// (x[k], y[k]) with velocity (vx[k], vy[k]) and radius radius[k].
struct OrcaColumns {
  const double* x;       ///< (robots) position x [m]
  const double* y;       ///< (robots) position y [m]
  const double* vx;      ///< (robots) current velocity x [m/s]
  const double* vy;      ///< (robots) current velocity y [m/s]
  const double* radius;  ///< (robots) disc radius [m]
};

/// orca_velocity() with the neighbours given as ids into `columns`, in that order: the
/// movement step's form, which reads each neighbour where it is instead of copying it into an
/// OrcaNeighbour first. The same operations in the same order, so the same bits as the span
/// form on the same neighbours (tests/core/orca_test.cpp).
Vec2 orca_velocity(Vec2 position, Vec2 velocity, double radius_m, Vec2 preferred,
                   std::span<const int> neighbour_ids, const OrcaColumns& columns,
                   const OrcaParams& params, OrcaScratch& scratch, Vec2 heading = {1.0, 0.0});

}  // namespace swarmform
