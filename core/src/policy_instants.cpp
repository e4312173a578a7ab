// The policy's instants of a physics step (Simulation::run_policy_instants): the due sensing and
// update instants in (instant, kind, robot) order, run one by one through GoalPolicy::sense()
// and update(), or, when the policy takes them concurrently, level by level on the step's
// threads (run_concurrent_instants).
#include <algorithm>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "simulation_internal.hpp"
#include "swarmform/core/simulation.hpp"

namespace swarmform {

void GoalPolicy::concurrent_instant(int r, bool sense, bool update, const PolicyContext& ctx,
                                    PolicyWriter& out, int lane) {
  (void)r, (void)sense, (void)update, (void)ctx, (void)out, (void)lane;
  throw std::logic_error(
      "GoalPolicy::concurrent_instant called on a policy that takes no concurrent instants");
}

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
  const bool concurrent = m.chunks > 1 && m.events.size() >= kConcurrentMinInstants &&
                          run_concurrent_instants(changed);
  if (concurrent)
    any_update = std::any_of(m.jobs.begin(), m.jobs.end(),
                             [](const Impl::InstantJob& j) { return j.update; });
  for (const PolicyEvent& e : concurrent ? std::span<const PolicyEvent>{}
                                         : std::span<const PolicyEvent>(m.events)) {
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

bool Simulation::run_concurrent_instants(bool& changed) {
  // Why levels: under the concurrency contract (GoalPolicy::begin_concurrent_instants) robot
  // r's sensing instant depends on the earlier update instants of the robots it senses (their
  // publications) and of r (its capture); r's update instant on r's sensing instant, on r's
  // earlier update, and on every earlier sensing instant that read r (it must still see r's
  // old publication). Jobs (a robot's instants that follow each other in the one-by-one order)
  // get levels: one more than the highest level of a job they depend on. Jobs of one level
  // touch disjoint state, so they run in any order and on any thread; levels run in order.
  // Each instant then reads exactly what it reads one by one. Positions do not change during
  // the instants, so "the robots r senses" is the in-radius prefix of r's sorted Verlet
  // segment (a superset of what faults let r see: a dependency too many costs only order).
  Impl& m = *impl_;
  const int lanes = static_cast<int>(m.chunks);
  PolicyContext ctx(*this);
  if (!policy_.begin_concurrent_instants(lanes, ctx)) return false;
  // Jobs: a sensing instant directly followed by the same robot's update instant is one job.
  m.jobs.clear();
  for (std::size_t k = 0; k < m.events.size(); ++k) {
    const PolicyEvent& e = m.events[k];
    const bool fused = e.kind == 0 && k + 1 < m.events.size() && m.events[k + 1].kind == 1 &&
                       m.events[k + 1].robot == e.robot;
    const auto r = static_cast<std::size_t>(e.robot);
    m.jobs.push_back({e.robot, e.kind == 0, e.kind == 1 || fused, 0, state_.goal_i[r],
                      state_.goal_j[r]});
    if (fused) ++k;
  }
  // Every sensing robot's sort of its instant, on the step's threads (each robot's segment is
  // its own; chunk p's scratch). neighbours_within() then finds the segments sorted.
  m.for_parts(m.jobs.size(), 64, [&](std::size_t p, std::size_t begin, std::size_t end) {
    Near* const scratch = m.chunk[p].near.data();
    for (std::size_t k = begin; k < end; ++k) {
      const Impl::InstantJob& j = m.jobs[k];
      if (!j.sense) continue;
      const auto r = static_cast<std::size_t>(j.robot);
      if (m.senses) {
        m.sensing_due_at[r] = step_count_;
        m.sensing_inside[r] = static_cast<std::uint32_t>(sort_sensing_list(r, scratch));
      } else {
        m.sensing_inside[r] = 0;
      }
    }
  });
  // Levels, in the one-by-one order. Until the first update job no publication has changed,
  // so the sensing jobs before it (every one of them at level 1) read nothing that was
  // written: instead of marking each robot they read, one floor says every later update
  // job comes after level 1.
  const auto hz = [&m, this](std::size_t r) -> Impl::Hazard& {
    Impl::Hazard& h = m.hazard[r];
    if (h.stamp != step_count_) h = {step_count_, 0, 0, 0};
    return h;
  };
  std::uint32_t top = 0, floor = 0;
  bool written = false;
  for (Impl::InstantJob& j : m.jobs) {
    const auto r = static_cast<std::size_t>(j.robot);
    const std::uint32_t seg = m.verlet_start[r];
    std::uint32_t level = 0;
    Impl::Hazard& self = hz(r);
    if (j.sense) {
      level = std::max({level, self.wrote, self.captured});
      if (written)
        for (std::uint32_t c = 0; c < m.sensing_inside[r]; ++c)
          level = std::max(level, hz(static_cast<std::size_t>(m.verlet_ids[seg + c])).wrote);
    }
    if (j.update) level = std::max({level, self.read, floor, self.wrote, j.sense ? 0u : self.captured});
    ++level;
    if (j.sense) {
      self.captured = level;
      if (written) {
        for (std::uint32_t c = 0; c < m.sensing_inside[r]; ++c) {
          Impl::Hazard& h = hz(static_cast<std::size_t>(m.verlet_ids[seg + c]));
          h.read = std::max(h.read, level);
        }
      } else {
        floor = std::max(floor, level);
      }
    }
    if (j.update) {
      self.wrote = level;
      written = true;
    }
    j.level = level;
    top = std::max(top, level);
  }
  // Jobs by (level, order): a counting sort.
  m.level_start.assign(static_cast<std::size_t>(top) + 1, 0);
  for (const Impl::InstantJob& j : m.jobs) ++m.level_start[j.level];
  std::uint32_t sum = 0;
  for (std::uint32_t& c : m.level_start) {
    const std::uint32_t here = c;
    c = sum;
    sum += here;
  }
  m.by_level.resize(m.jobs.size());
  for (std::size_t k = 0; k < m.jobs.size(); ++k)
    m.by_level[m.level_start[m.jobs[k].level]++] = static_cast<std::uint32_t>(k);
  // level_start[l] is now the end of level l: jobs of level l are [end(l - 1), end(l)).
  std::fill(m.lane_other.begin(), m.lane_other.end(), 0);
  std::uint32_t begin = 0;
  for (std::uint32_t l = 1; l <= top; ++l) {
    const std::uint32_t end = m.level_start[l];
    m.for_parts(end - begin, 32, [&](std::size_t p, std::size_t b, std::size_t e) {
      PolicyWriter out(state_, formation_);
      for (std::size_t q = begin + b; q < begin + e; ++q) {
        const Impl::InstantJob& j = m.jobs[m.by_level[q]];
        if (j.sense && m.dropout) ++m.sense_tick[static_cast<std::size_t>(j.robot)];
        out.set_updating(j.robot);
        policy_.concurrent_instant(j.robot, j.sense, j.update, ctx, out, static_cast<int>(p));
      }
      m.lane_other[p] += out.other_goal_changes();
    });
    begin = end;
  }
  for (std::size_t p = 0; p < m.lane_other.size(); ++p)
    if (m.lane_other[p] != 0)
      throw std::logic_error(
          "concurrent instants: a policy's update changed another robot's goal (" +
          std::to_string(m.lane_other[p]) +
          " times), which its begin_concurrent_instants() promised not to do");
  policy_.end_concurrent_instants(ctx);
  ++m.concurrent_steps;
  for (const Impl::InstantJob& j : m.jobs) {
    if (!j.update) continue;
    const auto r = static_cast<std::size_t>(j.robot);
    if (state_.goal_i[r] != j.goal_i || state_.goal_j[r] != j.goal_j) {
      changed = true;
      ++m.goal_changes;
    }
  }
  return true;
}

}  // namespace swarmform
