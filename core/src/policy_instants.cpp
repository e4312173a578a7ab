// The policy's instants of a physics step (Simulation::run_policy_instants): the due sensing and
// update instants in (instant, kind, robot) order, run one by one through GoalPolicy::sense()
// and update(), or, when the policy takes them concurrently, level by level on the step's
// threads (run_concurrent_instants).
#include <algorithm>
#include <cmath>
#include <cstdint>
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
  const bool concurrent =
      m.chunks > 1 && m.events.size() >= kConcurrentMinInstants && run_concurrent_instants(changed);
  if (concurrent)
    any_update = std::any_of(m.jobs.begin(), m.jobs.end(),
                             [](const Impl::InstantJob& j) { return j.update; });
  for (const PolicyEvent& e :
       concurrent ? std::span<const PolicyEvent>{} : std::span<const PolicyEvent>(m.events)) {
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
  // Why levels: under the concurrency contract (GoalPolicy::begin_concurrent_instants) a
  // sensing instant of robot a and an update instant of robot b != a touch the same state only
  // when a and b are within the sensing radius of each other (a reads b's publication); two
  // sensing instants, or two updates of different robots, never do; and a robot's own instants
  // always do. Jobs (a robot's instants that follow each other in the one-by-one order) get
  // levels: one more than the highest level of an earlier job they may conflict with. Jobs of
  // one level conflict with none of their level, so they run in any order, on any thread;
  // levels run in order. Each instant then reads exactly what it reads one by one. Positions
  // do not change during the instants. "May conflict" is decided on a grid of cells at least
  // the sensing radius wide: robots within that radius lie in the same or adjacent cells, so a
  // job looks at the earlier jobs of the other kind in its 3 x 3 cells and takes those within
  // the radius (a robot's own jobs at distance 0 among them). The radius is taken a millionth
  // larger than the policy's: a superset of the real conflicts, whose extra orderings cost only
  // parallelism, never bits. A cell whose highest level is no more than what the job already
  // has is skipped: it cannot raise the level.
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
                      state_.goal_j[r], -1, -1});
    if (fused) ++k;
  }
  // Levels, in the one-by-one order.
  if (++m.level_stamp == 0) {  // after 2^32 concurrent steps: start the stamps again
    std::fill(m.level_cells.begin(), m.level_cells.end(), Impl::LevelCell{});
    m.level_stamp = 1;
  }
  const std::size_t mask = m.level_cells.size() - 1;
  const double inv_side = 1.0 / std::max(m.reach * (1.0 + 1e-9), 1e-3);
  const auto cell_of = [inv_side](double v) {
    // Clamped far beyond any swarm: the cast stays defined, and clamped robots share cells.
    return static_cast<std::int64_t>(std::floor(std::clamp(v * inv_side, -1e12, 1e12)));
  };
  const auto slot = [mask](std::int64_t cx, std::int64_t cy) {
    const auto h = static_cast<std::uint64_t>(cx) * 0x9E3779B97F4A7C15ULL ^
                   static_cast<std::uint64_t>(cy) * 0xC2B2AE3D27D4EB4FULL;
    return static_cast<std::size_t>((h ^ (h >> 29)) & mask);
  };
  const double reach_sq = m.reach * m.reach * (1.0 + 1e-6);
  const double* const xs = state_.x.data();
  const double* const ys = state_.y.data();
  // The highest level among the jobs of the chain from `head` within the radius of (x, y).
  const auto chain_max = [&](std::int32_t head, std::int32_t Impl::InstantJob::*next, double x,
                             double y, std::uint32_t level, std::uint32_t cap) {
    for (std::int32_t i = head; i >= 0 && level < cap;
         i = m.jobs[static_cast<std::size_t>(i)].*next) {
      const Impl::InstantJob& o = m.jobs[static_cast<std::size_t>(i)];
      if (o.level <= level) continue;
      const auto q = static_cast<std::size_t>(o.robot);
      const double dx = xs[q] - x, dy = ys[q] - y;
      if (dx * dx + dy * dy <= reach_sq) level = o.level;
    }
    return level;
  };
  std::uint32_t top = 0;
  for (std::size_t k = 0; k < m.jobs.size(); ++k) {
    Impl::InstantJob& j = m.jobs[k];
    const auto r = static_cast<std::size_t>(j.robot);
    const double x = xs[r], y = ys[r];
    const std::int64_t cx = cell_of(x), cy = cell_of(y);
    std::uint32_t level = 0;
    for (std::int64_t dx = -1; dx <= 1; ++dx) {
      for (std::int64_t dy = -1; dy <= 1; ++dy) {
        const Impl::LevelCell& c = m.level_cells[slot(cx + dx, cy + dy)];
        if (c.stamp != m.level_stamp) continue;
        if (j.sense && c.wrote > level)  // publications it reads
          level = chain_max(c.wrote_head, &Impl::InstantJob::next_wrote, x, y, level, c.wrote);
        if (j.update && c.read > level)  // readers of its old publication
          level = chain_max(c.read_head, &Impl::InstantJob::next_read, x, y, level, c.read);
      }
    }
    ++level;
    Impl::LevelCell& own = m.level_cells[slot(cx, cy)];
    if (own.stamp != m.level_stamp) own = {m.level_stamp, 0, 0, -1, -1};
    const auto self = static_cast<std::int32_t>(k);
    if (j.sense) {
      own.read = std::max(own.read, level);
      j.next_read = own.read_head;
      own.read_head = self;
    }
    if (j.update) {
      own.wrote = std::max(own.wrote, level);
      j.next_wrote = own.wrote_head;
      own.wrote_head = self;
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
    // Parts of at least 8 jobs: a joined robot's instants take 1-3 us, and a part is one task.
    // A 10,000-robot step of the text's schedule has about 830 jobs in 5-6 levels.
    m.for_parts(end - begin, 8, [&](std::size_t p, std::size_t b, std::size_t e) {
      PolicyWriter out(state_, formation_);
      for (std::size_t q = begin + b; q < begin + e; ++q) {
        const Impl::InstantJob& j = m.jobs[m.by_level[q]];
        const auto r = static_cast<std::size_t>(j.robot);
        if (j.sense) {  // what the one-by-one loop does at a sensing instant
          if (m.dropout) ++m.sense_tick[r];
          if (m.senses) {
            m.sensing_due_at[r] = step_count_;
            // A segment beyond the rank sort's bound sorts through scratch: the part's own,
            // now (neighbours_within() would use the run's one). Shorter ones sort on the stack
            // at the policy's first query, as one by one.
            if (m.verlet_start[r + 1] - m.verlet_start[r] > kRankSortMax)
              sort_sensing_list(r, m.chunk[p].near.data());
          }
        }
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
