// The policy's instants of a physics step (Simulation::run_policy_instants): the due sensing and
// update instants in (instant, kind, robot) order, run one by one through GoalPolicy::sense()
// and update().
#include <algorithm>
#include <vector>

#include "simulation_internal.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform {

void Simulation::run_policy_instants() {
  Impl& m = *impl_;
  const double t = time();
  const double due = t + 1e-9 * dt_;
  m.events.clear();
  // Robots that do not take part (faults) keep their schedule's phase but get no instants.
  const std::uint8_t* const part = m.robot_faults ? m.part.data() : nullptr;
  // The due instants in phase order. Threaded, chunk c walks its share of phase_order (a
  // permutation: each robot's schedule is written by one chunk) into its own list, and the
  // lists are concatenated in chunk order: the same events in the same order as one walk. (The
  // walk reads two columns in phase order, i.e. at random ids: 6 % of a 10,000-robot step's
  // samples when it was sequential, perf; docs/notes/2026-12-25-scale.md.)
  const std::size_t n = m.phase_order.size();
  m.for_chunks([this, &m, n, due, part](std::size_t chunk) {
    std::vector<PolicyEvent>& events = m.chunks > 1 ? m.chunk[chunk].events : m.events;
    if (m.chunks > 1) events.clear();
    const double sensing_period = params_.sensing_period_s;
    const double update_period = params_.update_period_s;
    double* const next_sense = m.next_sense_s.data();
    double* const next_update = state_.next_update_s.data();
    const int* const order = m.phase_order.data();
    for (std::size_t k = m.chunk_begin(chunk, n), e = m.chunk_begin(chunk + 1, n); k < e; ++k) {
      const auto r = static_cast<std::size_t>(order[k]);
      if (next_sense[r] <= due) {
        if (!part || part[r]) events.push_back({next_sense[r], 0, static_cast<int>(r)});
        next_sense[r] += sensing_period;
      }
      if (next_update[r] <= due) {
        if (!part || part[r]) events.push_back({next_update[r], 1, static_cast<int>(r)});
        next_update[r] += update_period;
      }
    }
  });
  if (m.chunks > 1)
    for (const StepChunk& k : m.chunk)
      m.events.insert(m.events.end(), k.events.begin(), k.events.end());
  if (m.events.empty()) return;
  const auto earlier = [](const PolicyEvent& a, const PolicyEvent& b) {
    if (a.instant != b.instant) return a.instant < b.instant;
    if (a.kind != b.kind) return a.kind < b.kind;
    return a.robot < b.robot;
  };
  if (!std::is_sorted(m.events.begin(), m.events.end(), earlier))
    std::sort(m.events.begin(), m.events.end(), earlier);
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  bool changed = false;
  bool any_update = false;
  for (const PolicyEvent& e : m.events) {
    if (e.kind == 0) {
      if (m.dropout) ++m.sense_tick[static_cast<std::size_t>(e.robot)];
      if (m.senses) m.sensing_due_at[static_cast<std::size_t>(e.robot)] = step_count_;
      policy_.sense(e.robot, ctx);
    } else {
      any_update = true;
      const auto r = static_cast<std::size_t>(e.robot);
      const int gi = state_.goal_i[r], gj = state_.goal_j[r];
      out.set_updating(e.robot);
      policy_.update(e.robot, ctx, out);
      if (state_.goal_i[r] != gi || state_.goal_j[r] != gj) {
        changed = true;
        ++m.goal_changes;
      }
    }
  }
  if (any_update) {
    out.set_updating(-1);
    policy_.end_of_updates(ctx, out);
  }
  // A pairwise agreement (policy.hpp) may change another robot's place in an update.
  if (out.other_goal_changes() > 0) {
    changed = true;
    m.goal_changes += out.other_goal_changes();
  }
  if (changed) m.detector.goals_changed(state_);
}

}  // namespace swarmform
