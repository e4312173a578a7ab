#pragma once
/// \file swarm_state.hpp
/// The mutable state of one run as structure-of-arrays columns indexed by robot id
/// (0 .. n-1). Each column is contiguous; no per-robot heap objects. One SwarmState belongs
/// to one simulation; definitions (formation, parameters) are separate and shared.
#include <cstddef>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Columns of the swarm. Shape of every column: (robots). Writer in brackets.
struct SwarmState {
  std::vector<double> x;              ///< position x [m] (physics step)
  std::vector<double> y;              ///< position y [m] (physics step)
  std::vector<double> heading;        ///< heading angle from +x towards +y [rad] (physics step)
  std::vector<double> heading_cos;    ///< cos(heading), kept with heading (physics step)
  std::vector<double> heading_sin;    ///< sin(heading) (physics step)
  std::vector<double> speed;          ///< linear speed along the heading [m/s] (drive)
  std::vector<double> turn_rate;      ///< angular speed [rad/s] (drive)
  std::vector<double> vx;             ///< actual velocity x = speed cos(heading) [m/s] (physics)
  std::vector<double> vy;             ///< actual velocity y [m/s] (physics)
  std::vector<double> radius;         ///< disc radius [m] (set-up)
  std::vector<int> goal_i;            ///< desired place row i (goal policy)
  std::vector<int> goal_j;            ///< desired place column j (goal policy)
  std::vector<double> goal_x;         ///< desired place in world coordinates x [m] (set_goal)
  std::vector<double> goal_y;         ///< desired place in world coordinates y [m] (set_goal)
  std::vector<double> next_update_s;  ///< next goal-update instant of the robot [s] (scheduler)
  std::vector<double> path_length;    ///< distance travelled so far [m] (physics step)

  /// Number of robots.
  std::size_t size() const { return x.size(); }
  /// Resizes every column to n robots (values of new robots zeroed).
  void resize(std::size_t n);
  /// Position of robot r [m].
  Vec2 position(std::size_t r) const { return {x[r], y[r]}; }
  /// Actual velocity of robot r [m/s].
  Vec2 velocity(std::size_t r) const { return {vx[r], vy[r]}; }
  /// Desired place of robot r.
  Place goal(std::size_t r) const { return {goal_i[r], goal_j[r]}; }
  /// Sets robot r's desired place and its world position through `space`.
  void set_goal(std::size_t r, Place p, const FormationSpace& space) {
    goal_i[r] = p.i;
    goal_j[r] = p.j;
    const Vec2 w = space.to_world(p);
    goal_x[r] = w.x;
    goal_y[r] = w.y;
  }
};

/// Initial configuration of a run: positions [m] and headings [rad]; radius is uniform.
struct InitialConfiguration {
  std::vector<Vec2> positions;
  std::vector<double> headings;  ///< empty means all 0
};

}  // namespace swarmform
