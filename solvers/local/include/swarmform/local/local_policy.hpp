#pragma once
/// \file local_policy.hpp
/// The local method (thesis section 2.3.1) as a GoalPolicy of the simulation core.
///
/// Design note: information exchange is modelled explicitly. Each robot has private working
/// variables (RobotVars) and a separate published state (Published); nobody ever reads
/// another robot's working variables. At its update instant robot r runs Algorithm 3 on its
/// own variables and on the copy of its neighbours' published states it captured at its
/// sensing instant, then publishes its new state in one piece. When the publication becomes
/// visible is the `Visibility` choice:
///  - AfterUpdate (default): to every sensing instant after r's update instant, also later in
///    the same physics step (the core orders instants within a step). This is the thesis
///    engine's behaviour: UE timers fired one after another and a robot updating later in a
///    frame saw the earlier one's new state.
///  - EndOfStep: into a back buffer, copied to the front at end_of_updates(); robots due in
///    the same physics step see each other's previous state. Kept to show why it is not the
///    default: two middle-column robots side by side dominate each other (Eq. 2.5) and, when
///    due in the same step, mirror each other's choice forever (README "Information exchange").
/// Either way a run depends on update order and phase only through the core's seeded schedule.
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

/// When a robot's publication becomes visible to its neighbours (see the design note).
enum class Visibility : std::uint8_t {
  AfterUpdate,  ///< to every later sensing instant (thesis engine; default)
  EndOfStep,    ///< at the end of the physics step (double-buffered per step)
};

/// GoalPolicy running Algorithm 3 per robot at its update instant.
class LocalPolicy final : public GoalPolicy {
 public:
  /// `spacing_m` is the formation spacing d [m] the policy will run on; validates `params`.
  LocalPolicy(const LocalParams& params, double spacing_m,
              Visibility visibility = Visibility::AfterUpdate);

  /// V_l [m].
  double sensing_radius() const override;
  /// Sizes all per-robot storage; every robot starts with p_des = p_clos (Algorithm 3).
  void initialise(const PolicyContext& ctx, SwarmState& state) override;
  /// Captures the neighbours inside V_l and their front-buffer published state.
  void sense(int r, const PolicyContext& ctx) override;
  /// Algorithm 3 for robot r on what it sensed; publishes into the back buffer.
  void update(int r, const PolicyContext& ctx, SwarmState& state) override;
  /// EndOfStep: makes this step's publications visible (back -> front); else nothing.
  void end_of_updates(const PolicyContext& ctx) override;
  /// Every robot's visible status is C or FULL (the engine's end test). O(1): a counter kept
  /// up to date at every publication.
  bool settled() const override { return settled_count_ == front_.size(); }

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
  Visibility visibility_;
  Geometry geometry_;
  std::vector<RobotVars> vars_;                 // (robots) own variables
  std::vector<Published> front_;                // (robots) visible published state
  std::vector<Published> back_;                 // (robots) published this step (EndOfStep)
  std::vector<int> dirty_;                      // robots that published this step (EndOfStep)
  std::vector<std::vector<Neighbour>> sensed_;  // (robots) capture of the last sensing instant
  std::vector<int> ids_;                        // neighbour query scratch
  Workspace ws_;                                // Algorithm 3 scratch
  DecisionCounts counts_;
  std::size_t settled_count_ = 0;  // robots whose front_ status is C or FULL

  void make_visible(std::size_t r, const Published& pub);  // front_[r] = pub, keeps the count
};

}  // namespace swarmform::local
