#pragma once
/// \file policies.hpp
/// The policy factory of the batch runner: (PolicyKind, scenario, run seed) -> GoalPolicy.
/// This is the single place where experiments/ meets solvers/: the local method
/// (solvers/local) and the optimal baseline (solvers/assignment). Until a solver is available
/// to this build, `make_policy` returns the documented stand-in below and `policy_backend()`
/// says so (the records and tables must then not be read as thesis results).
#include <cstdint>
#include <memory>
#include <string>

#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {

/// A new goal policy of `kind` for one run of `scenario` (the policy is per run state).
std::unique_ptr<GoalPolicy> make_policy(PolicyKind kind, const Scenario& scenario, std::uint64_t run_seed);

/// Which implementation make_policy() uses for `kind`, e.g. "solvers/local LocalPolicy" or
/// "stand-in: static min-sum assignment".
std::string policy_backend(PolicyKind kind);

/// Stand-in optimal baseline: at t = 0 assigns the n robots to the first n row-major places
/// minimising the sum of squared distances (Eq. 2.2, exact Hungarian O(n^3)); never changes.
class StaticAssignmentPolicy final : public GoalPolicy {
 public:
  double sensing_radius() const override { return 0.0; }
  void initialise(const PolicyContext& ctx, SwarmState& state) override;
  void update(int, const PolicyContext&, SwarmState&) override {}
};

}  // namespace swarmform::experiments
