// Injected faults, a moving formation and reorganisation in the simulation loop (faults.hpp,
// motion.hpp, reorganise.hpp).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "simulation_internal.hpp"
#include "swarmform/core/det_math.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"

namespace swarmform {

// ---- Injected faults (faults.hpp) --------------------------------------------------------

void Simulation::setup_faults(std::uint64_t seed) {
  Impl& m = *impl_;
  const FaultParams& f = params_.faults;
  const std::size_t n = state_.size();
  m.dropout = f.dropout_probability > 0.0;
  if (m.dropout) {
    m.dropout_seed = derive_seed(seed, seed_stream::kDropout, seed_stream::kDropoutSub);
    m.sense_tick.assign(n, 0);
  }
  m.robot_faults = f.changes_robots();
  if (!m.robot_faults) return;
  const FaultCounts counts = fault_counts(f, static_cast<int>(n));
  // A seeded permutation (Fisher-Yates on our own generator): removed, stopped, joining.
  std::vector<int> order(n);
  for (std::size_t r = 0; r < n; ++r) order[r] = static_cast<int>(r);
  Rng rng(derive_seed(seed, seed_stream::kFaultDraw, seed_stream::kFaultDrawSub));
  for (std::size_t k = n; k > 1; --k) std::swap(order[k - 1], order[rng.below(k)]);
  const int sizes[3] = {counts.removed, counts.stopped, counts.joining};
  std::size_t next = 0;
  for (int kind = 0; kind < 3; ++kind) {
    for (int k = 0; k < sizes[kind]; ++k) m.fault_ids[kind].push_back(order[next++]);
    std::sort(m.fault_ids[kind].begin(), m.fault_ids[kind].end());
    m.pending[kind] = sizes[kind] > 0;
  }
  // Removed and not-yet-joined robots stay in the spatial index at their last (start)
  // position, where active robots may now drive: a query can then return more ids than the
  // packing bound of the constructor, so its scratch gets room for every robot.
  for (StepChunk& c : m.chunk) c.query.reserve(n + 1);
  m.active.assign(n, 1);
  m.part.assign(n, 1);
  m.still.assign(n, 0);
  m.fixed.assign(n, 0);
  for (const int r : m.fault_ids[2]) {  // joining robots are absent until they join
    m.active[static_cast<std::size_t>(r)] = 0;
    m.part[static_cast<std::size_t>(r)] = 0;
    m.still[static_cast<std::size_t>(r)] = 1;
  }
  m.detector.set_participants(&m.part);
}

void Simulation::apply_due_faults() {
  Impl& m = *impl_;
  const FaultParams& f = params_.faults;
  const double due = time() + 1e-9 * dt_;
  if (m.pending[0] && !f.remove_at_convergence && f.remove_at_s <= due) apply_fault(0);
  if (m.pending[1] && f.stop_at_s <= due) apply_fault(1);
  if (m.pending[2] && f.join_at_s <= due) apply_fault(2);
}

void Simulation::apply_fault(int kind) {
  Impl& m = *impl_;
  m.pending[kind] = false;
  const double rad = params_.robot_radius_m;
  for (const int id : m.fault_ids[kind]) {
    const auto r = static_cast<std::size_t>(id);
    if (kind == 2) {
      // Enter at the initial position, or the nearest free point of a spiral around it.
      const double clear = 2.0 * rad + kContactMargin;
      const auto free_at = [&](Vec2 q) {
        for (std::size_t a = 0; a < state_.size(); ++a) {
          if (!m.active[a]) continue;
          const double dx = state_.x[a] - q.x, dy = state_.y[a] - q.y;
          if (dx * dx + dy * dy < clear * clear) return false;
        }
        return true;
      };
      const Vec2 start = state_.position(r);
      Vec2 at = start;
      for (int ring = 1; !free_at(at); ++ring) {
        bool found = false;
        const int steps = 6 * ring;
        for (int k = 0; k < steps && !found; ++k) {
          const SinCos a = det_sincos(2.0 * std::numbers::pi * k / steps);
          const Vec2 q{start.x + ring * clear * a.cos, start.y + ring * clear * a.sin};
          if (free_at(q)) {
            at = q;
            found = true;
          }
        }
      }
      state_.x[r] = at.x;
      state_.y[r] = at.y;
      m.active[r] = 1;
      m.part[r] = 1;
      m.still[r] = 0;
    } else {
      m.part[r] = 0;
      m.still[r] = 1;
      if (kind == 0) m.active[r] = 0;
      if (kind == 1) m.fixed[r] = 1;
    }
    state_.speed[r] = state_.turn_rate[r] = state_.vx[r] = state_.vy[r] = 0.0;
  }
  m.fault_time = time();
  rebuild_neighbour_lists();
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.robots_changed(ctx, out);
  m.detector.restart();
  m.detector.goals_changed(state_);
}

// ---- Moving formation (motion.hpp) ------------------------------------------------------

void Simulation::start_motion() {
  Impl& m = *impl_;
  m.motion_started = true;
  m.motion_start = time();
  m.motion_base = formation_.def();
  m.moving = m.motion_base;
  m.motion_length = params_.motion.duration(m.motion_base.origin);
}

void Simulation::advance_motion() {
  Impl& m = *impl_;
  if (m.motion_done) return;
  if (!m.motion_started) {
    if (params_.motion.start_at_convergence || params_.motion.start_s > time() + 1e-9 * dt_) return;
    start_motion();
  }
  const double tau = time() - m.motion_start;
  const FormationPose pose = formation_pose_at(m.motion_base, params_.motion, tau);
  m.moving.origin = pose.origin;
  m.moving.column_dir = pose.column_dir;
  formation_.assign(m.moving);  // as FormationSpace(formation_at(...)), without allocating
  for (std::size_t r = 0; r < state_.size(); ++r) {
    const Vec2 w = formation_.to_world(state_.goal(r));
    state_.goal_x[r] = w.x;
    state_.goal_y[r] = w.y;
  }
  if (tau >= m.motion_length - 1e-9 * dt_) {
    // At rest from here on: the detector judges the robots again, from this step.
    m.motion_done = true;
    m.detector.restart();
    m.detector.goals_changed(state_);
  }
}

void Simulation::apply_reorganise() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  m.reorganised = true;
  m.reorganise_time = time();
  m.reorganise_at.positions.resize(n);
  m.reorganise_at.headings = state_.heading;
  for (std::size_t r = 0; r < n; ++r) m.reorganise_at.positions[r] = state_.position(r);
  // Checked in the constructor: a bad change fails before the run, not in the middle of it.
  formation_ = FormationSpace(
      reorganised_formation(formation_.def(), params_.reorganise, static_cast<long>(n)));
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.formation_changed(ctx, out);
  // The policy's sensing radius may have changed with d: new reach, room and Verlet lists.
  m.reach = std::max(params_.orca_neighbour_distance_m, policy_.sensing_radius());
  m.senses = policy_.sensing_radius() > 0.0;
  m.verlet_radius = m.reach + params_.verlet_skin_m;
  const double rad = params_.robot_radius_m;
  const double reach = m.verlet_radius + rad;  // the constructor's packing bound
  const std::size_t bound = std::min<std::size_t>(
      n, static_cast<std::size_t>(std::ceil(reach * reach / (rad * rad))) + 1);
  m.verlet_ids.reserve(n * bound);
  m.move_ids.reserve(m.verlet_ids.capacity());
  m.previous_move_ids.reserve(m.verlet_ids.capacity());
  if (m.near.size() < bound) m.near.resize(bound);
  size_chunk_scratch();
  for (StepChunk& k : m.chunk) k.query.reserve(n + 1);
  if (m.pairs.size() < m.verlet_ids.capacity() + 1) m.pairs.resize(m.verlet_ids.capacity() + 1);
  rebuild_neighbour_lists();
  m.detector = ConvergenceDetector(params_.convergence, formation_.columns(), n);
  m.detector.goals_changed(state_);
}

void Simulation::sample_formation_error() {
  Impl& m = *impl_;
  if (m.errors.size() == m.errors.capacity()) return;  // bounded: the time limit's samples
  const std::size_t n = state_.size();
  double sum = 0.0, mx = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    const double dx = state_.x[r] - state_.goal_x[r], dy = state_.y[r] - state_.goal_y[r];
    const double e = std::sqrt(dx * dx + dy * dy);
    sum += e;
    mx = std::max(mx, e);
  }
  m.errors.push_back({time(), n > 0 ? sum / static_cast<double>(n) : 0.0, mx});
}

bool Simulation::formation_reachable() const {
  const Impl& m = *impl_;
  if (!m.robot_faults || m.fault_ids[1].empty()) return true;
  long count = 0;  // robots that end in the formation (pending joiners included)
  for (std::size_t r = 0; r < state_.size(); ++r) count += m.part[r] ? 1 : 0;
  if (m.pending[2]) count += static_cast<long>(m.fault_ids[2].size());
  if (m.pending[1]) return true;  // nobody has stopped (yet)
  const long nc = formation_.columns();
  const long rows = (count + nc - 1) / nc;
  const double block = 2.0 * params_.robot_radius_m;
  long free_last = 0;
  for (long i = 0; i < rows; ++i)
    for (long j = 0; j < nc; ++j) {
      const Vec2 w = formation_.to_world(Place{static_cast<int>(i), static_cast<int>(j)});
      bool blocked = false;
      for (const int s : m.fault_ids[1]) {
        const double dx = state_.x[static_cast<std::size_t>(s)] - w.x;
        const double dy = state_.y[static_cast<std::size_t>(s)] - w.y;
        blocked = blocked || dx * dx + dy * dy < block * block;
      }
      if (i + 1 < rows && blocked) return false;
      if (i + 1 == rows && !blocked) ++free_last;
    }
  return free_last >= count - (rows - 1) * nc;
}

}  // namespace swarmform
