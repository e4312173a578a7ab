// OrcaWaits (orca_waits.hpp): the waits read off the drive's output, the empty ORCA sets
// recomputed from the state over a grid of its own. The two are kept independent on purpose: the
// recomputation shares only orca_velocity() with the movement step, not its neighbour lists,
// its certificate or its column form, so their agreement under the engine's wait checks both.
#include "swarmform/experiments/orca_waits.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "swarmform/core/drive.hpp"

namespace swarmform::experiments {

void OrcaWaits::observe(const Simulation& sim) {
  const SwarmState& s = sim.state();
  const SimulationParams& p = sim.params();
  const std::size_t n = s.size();
  const long k = std::lround(sim.time() / sim.dt());
  if (k <= steps_seen_) return;  // the end-of-run repeat of the last observation
  steps_seen_ = k;
  if (empty_prev_.empty()) {
    empty_prev_.assign(n, 0);
    runs_.assign(n, {});
    defined_ = p.orca.velocities != RuleChoice::Engine;
    scratch_.reserve(std::max<std::size_t>(n, 1) + kVelocitySetEdges);
  }
  wait_per_step_.resize(static_cast<std::size_t>(k) + 1, 0);
  empty_per_step_.resize(static_cast<std::size_t>(k) + 1, 0);
  mismatch_per_step_.resize(static_cast<std::size_t>(k) + 1, 0);

  OrcaParams engine = p.orca, text = p.orca;
  engine.infeasible = RuleChoice::Engine;
  text.infeasible = RuleChoice::Text;
  const double orca_d2 = p.orca_neighbour_distance_m * p.orca_neighbour_distance_m;
  const auto max_k = static_cast<std::size_t>(p.orca_max_neighbours);
  // A uniform grid of cells as wide as the ORCA distance over the robots that ORCA sees (taking
  // part, or a stopped robot's disc): every neighbour within the distance is in the 3 x 3
  // cells around a robot's own. The candidates are then sorted by (distance, id), so the
  // grid changes only the cost (O(n) per call instead of O(n^2)), not the answer.
  double min_x = 0, min_y = 0, max_x = 0, max_y = 0;
  bool first = true;
  for (std::size_t j = 0; j < n; ++j) {
    if (!sim.takes_part(static_cast<int>(j)) && !sim.is_obstacle(static_cast<int>(j))) continue;
    min_x = first ? s.x[j] : std::min(min_x, s.x[j]);
    max_x = first ? s.x[j] : std::max(max_x, s.x[j]);
    min_y = first ? s.y[j] : std::min(min_y, s.y[j]);
    max_y = first ? s.y[j] : std::max(max_y, s.y[j]);
    first = false;
  }
  cell_size_ = p.orca_neighbour_distance_m;
  const auto cell_of = [this](double v, double lo) {
    return static_cast<long>(std::floor((v - lo) / cell_size_));
  };
  // Cells at least as wide as the ORCA distance, wider when a far-off robot would make more
  // cells than 16 per robot (the 3 x 3 neighbourhood still holds every neighbour).
  for (;;) {
    grid_w_ = first ? 1 : cell_of(max_x, min_x) + 1;
    grid_h_ = first ? 1 : cell_of(max_y, min_y) + 1;
    if (static_cast<double>(grid_w_) * static_cast<double>(grid_h_) <=
        16.0 * static_cast<double>(n) + 1024.0)
      break;
    cell_size_ *= 2.0;
  }
  const auto cells = static_cast<std::size_t>(grid_w_ * grid_h_);
  cell_start_.assign(cells + 1, 0);
  cell_ids_.resize(n);
  for (int pass = 0; pass < 2; ++pass) {  // count, then place (a counting sort by cell)
    if (pass == 1) {
      for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
      cell_fill_.assign(cell_start_.begin(), cell_start_.end() - 1);
    }
    for (std::size_t j = 0; j < n; ++j) {
      if (!sim.takes_part(static_cast<int>(j)) && !sim.is_obstacle(static_cast<int>(j))) continue;
      const auto c =
          static_cast<std::size_t>(cell_of(s.y[j], min_y) * grid_w_ + cell_of(s.x[j], min_x));
      if (pass == 0)
        ++cell_start_[c + 1];
      else
        cell_ids_[cell_fill_[c]++] = static_cast<std::uint32_t>(j);
    }
  }
  long waits = 0, empties = 0, mismatches = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const int id = static_cast<int>(r);
    if (!sim.takes_part(id) || sim.is_obstacle(id)) continue;
    // The wait of step k: the drive's controls were (0, 0).
    const bool waited = k >= 1 && s.speed[r] == 0.0 && s.turn_rate[r] == 0.0;
    if (waited) {
      ++waits;
      std::vector<WaitRun>& runs = runs_[r];
      if (!runs.empty() && runs.back().last == k - 1)
        runs.back().last = k;
      else
        runs.push_back({k, k});
    }
    if (!defined_) continue;
    if (k >= 1 && waited != (empty_prev_[r] != 0)) ++mismatches;
    // The ORCA neighbourhood of the movement step: the nearest max_k within the ORCA distance,
    // ties by smaller id (movement_step.cpp), distances as it computes them.
    const Vec2 pos{s.x[r], s.y[r]};
    cand_.clear();
    const long cx = cell_of(pos.x, min_x), cy = cell_of(pos.y, min_y);
    for (long gy = std::max(cy - 1, 0L); gy <= std::min(cy + 1, grid_h_ - 1); ++gy)
      for (long gx = std::max(cx - 1, 0L); gx <= std::min(cx + 1, grid_w_ - 1); ++gx) {
        const auto cell = static_cast<std::size_t>(gy * grid_w_ + gx);
        for (std::uint32_t q = cell_start_[cell]; q < cell_start_[cell + 1]; ++q) {
          const std::size_t j = cell_ids_[q];
          if (j == r) continue;
          const double dx = s.x[j] - pos.x, dy = s.y[j] - pos.y;
          const double d2 = dx * dx + dy * dy;
          if (d2 <= orca_d2) cand_.emplace_back(d2, static_cast<int>(j));
        }
      }
    const std::size_t found = std::min(cand_.size(), max_k);
    std::partial_sort(cand_.begin(), cand_.begin() + static_cast<std::ptrdiff_t>(found),
                      cand_.end());
    near_.clear();
    for (std::size_t c = 0; c < found; ++c) {
      const auto j = static_cast<std::size_t>(cand_[c].second);
      near_.push_back({{s.x[j], s.y[j]}, {s.vx[j], s.vy[j]}, s.radius[j]});
    }
    const Vec2 velocity{s.vx[r], s.vy[r]};
    const Vec2 heading{s.heading_cos[r], s.heading_sin[r]};
    const Vec2 v_pref = preferred_velocity(pos, {s.goal_x[r], s.goal_y[r]}, p.drive);
    bool empty = false;
    const Vec2 v =
        orca_velocity(pos, velocity, s.radius[r], v_pref, near_, engine, scratch_, heading);
    if (v.x == 0.0 && v.y == 0.0) {
      const Vec2 w =
          orca_velocity(pos, velocity, s.radius[r], v_pref, near_, text, scratch_, heading);
      empty = !(w.x == 0.0 && w.y == 0.0);
    }
    empty_prev_[r] = empty ? 1 : 0;
    if (empty) ++empties;
  }
  wait_per_step_[static_cast<std::size_t>(k)] = waits;
  empty_per_step_[static_cast<std::size_t>(k)] = empties;
  mismatch_per_step_[static_cast<std::size_t>(k)] = mismatches;
}

OrcaWaits::Totals OrcaWaits::totals(double end_s, double dt) const {
  Totals t;
  // Last step counted: k dt <= end_s (half a step of slack against rounding).
  const long last = static_cast<long>(std::floor(end_s / dt + 0.5));
  long waits = 0, late = 0, empties = 0, mismatches = 0;
  for (long k = 0; k < static_cast<long>(wait_per_step_.size()); ++k) {
    const auto i = static_cast<std::size_t>(k);
    if (k <= last) {
      waits += wait_per_step_[i];
      mismatches += mismatch_per_step_[i];
      if (static_cast<double>(k) * dt > 0.75 * end_s) late += wait_per_step_[i];
    }
    if (k + 1 <= last) empties += empty_per_step_[i];
  }
  t.wait_robot_s = static_cast<double>(waits) * dt;
  t.wait_last_quarter_robot_s = static_cast<double>(late) * dt;
  t.empty_set_robot_s = defined_ ? static_cast<double>(empties) * dt : std::nan("");
  t.mismatch_robot_steps = defined_ ? static_cast<double>(mismatches) : std::nan("");
  long last_wait = 0;
  for (const std::vector<WaitRun>& runs : runs_) {
    bool any = false;
    for (const WaitRun& w : runs) {
      if (w.first > last) break;
      any = true;
      const long end = std::min(w.last, last);
      t.longest_wait_s = std::max(t.longest_wait_s, static_cast<double>(end - w.first + 1) * dt);
      last_wait = std::max(last_wait, end);
    }
    if (any) ++t.waited_robots;
  }
  t.last_wait_s = static_cast<double>(last_wait) * dt;
  return t;
}

namespace {
class OrcaWaitsProbe : public RunProbe {
 public:
  bool wants_steps() const override { return true; }
  void step(const Simulation& sim) override { waits_.observe(sim); }
  void finish(const Simulation& sim, const SimulationResult& result, ProbeValues& out) override {
    waits_.observe(sim);  // the last step, when the run ended between calls
    const double end =
        result.outcome.converged() ? result.outcome.convergence_time_s : result.end_time_s;
    const OrcaWaits::Totals t = waits_.totals(end, sim.dt());
    const double values[] = {t.wait_robot_s,
                             t.empty_set_robot_s,
                             t.wait_last_quarter_robot_s,
                             static_cast<double>(t.waited_robots),
                             t.longest_wait_s,
                             t.last_wait_s,
                             t.mismatch_robot_steps};
    for (std::size_t i = 0; i < std::size(kOrcaWaitKeys); ++i)
      out.emplace_back(kOrcaWaitKeys[i], values[i]);
  }

 private:
  OrcaWaits waits_;
};
}  // namespace

ProbeFactory orca_waits_probe() {
  return {"orca-waits",
          std::vector<std::string>(std::begin(kOrcaWaitKeys), std::end(kOrcaWaitKeys)),
          [](const ProbeRun&) -> std::unique_ptr<RunProbe> {
            return std::make_unique<OrcaWaitsProbe>();
          }};
}

}  // namespace swarmform::experiments
