#pragma once
/// \file policies.hpp
/// The policy factory of the batch runner: (PolicyKind, scenario, run seed) -> GoalPolicy.
/// This is the single place where experiments/ meets solvers/: the local method
/// (solvers/local LocalPolicy with the scenario's LocalParams) and the optimal baseline
/// (solvers/assignment OptimalPolicy with the scenario's baseline and engine).
#include <cstdint>
#include <memory>
#include <string>

#include "swarmform/core/simulation.hpp"
#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments {

/// A new goal policy of `kind` for one run of `scenario` (the policy is per run state).
std::unique_ptr<GoalPolicy> make_policy(PolicyKind kind, const Scenario& scenario,
                                        std::uint64_t run_seed);

/// Which implementation make_policy() uses for `kind` (for logs), e.g. "solvers/local LocalPolicy".
std::string policy_backend(PolicyKind kind);

}  // namespace swarmform::experiments
