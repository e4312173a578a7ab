#pragma once
/// \file local_policy.hpp
/// The local method (thesis section 2.3.1) as a GoalPolicy of the simulation core.
///
/// Design note: information exchange is modelled explicitly with a double-buffered published
/// state. At its update instant robot r runs Algorithm 3 on its own variables and on what it
/// captured at its sensing instant, then writes its new published state to the back buffer;
/// end_of_updates() copies the back buffer of the robots that updated to the front buffer.
/// A sensing robot reads the front buffer: what its neighbours published in earlier physics
/// steps. So the outcome depends on update order and phase exactly as far as the core's
/// seeded schedule says, and never on anything else.
///
/// A robot joins the method once it is within V_s of its closest place p_clos (the thesis
/// engine's rule); before that it publishes no p_des, status MOVING and false indicators, and
/// drives to p_clos (README "Joining the formation").
#include <cstdint>
#include <vector>

#include "swarmform/core/simulation.hpp"
#include "swarmform/local/local_params.hpp"
#include "swarmform/local/rules.hpp"

namespace swarmform::local {

/// Counts of the branches of Algorithm 3 taken over a run (diagnostics).
struct DecisionCounts {
  long improve_vertical = 0;    ///< p_des <- p_top
  long improve_horizontal = 0;  ///< p_des <- p_left / p_right
  long keep = 0;                ///< p_des kept
  long closest = 0;             ///< p_des <- p_clos
  long backup = 0;              ///< p_des <- p_back (Eq. 2.9)
  long outside = 0;             ///< updates of robots not yet within V_s of p_clos
};

/// GoalPolicy running Algorithm 3 per robot at its update instant.
class LocalPolicy final : public GoalPolicy {
 public:
  /// `spacing_m` is the formation spacing d [m] the policy will run on; validates `params`.
  LocalPolicy(const LocalParams& params, double spacing_m);

  /// V_l [m].
  double sensing_radius() const override;
  /// Sizes all per-robot storage; every robot starts with p_des = p_clos (Algorithm 3).
  void initialise(const PolicyContext& ctx, SwarmState& state) override;
  /// Captures the neighbours inside V_l and their front-buffer published state.
  void sense(int r, const PolicyContext& ctx) override;
  /// Algorithm 3 for robot r on what it sensed; publishes into the back buffer.
  void update(int r, const PolicyContext& ctx, SwarmState& state) override;
  /// Makes this step's publications visible (back -> front).
  void end_of_updates(const PolicyContext& ctx) override;

  /// Robot r's own variables (tests, diagnostics).
  const RobotVars& vars(int r) const { return vars_[static_cast<std::size_t>(r)]; }
  /// Robot r's state as its neighbours currently see it.
  const Published& published(int r) const { return front_[static_cast<std::size_t>(r)]; }
  /// Branch counts so far.
  const DecisionCounts& decisions() const { return counts_; }
  /// The parameters.
  const LocalParams& params() const { return params_; }

 private:
  LocalParams params_;
  double spacing_m_;
  Geometry geometry_;
  std::vector<RobotVars> vars_;               // (robots) own variables
  std::vector<Published> front_;              // (robots) visible published state
  std::vector<Published> back_;               // (robots) published this step
  std::vector<int> dirty_;                    // robots that published this step
  std::vector<std::vector<Neighbour>> sensed_;// (robots) capture of the last sensing instant
  std::vector<int> ids_;                      // neighbour query scratch
  Workspace ws_;                              // Algorithm 3 scratch
  DecisionCounts counts_;
};

}  // namespace swarmform::local
