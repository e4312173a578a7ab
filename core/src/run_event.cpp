// Run events' side of the simulation (run_event.hpp): what an event may do to a run
// (RunEventActions) and the outputs it reports (RunEventOutputs). The actions are the loop's
// own operations (the ones the faults, the moving formation and the reorganisation performed
// inside Simulation before they became events), in the same order, so the bits are unchanged.
#include "swarmform/core/run_event.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "simulation_internal.hpp"

namespace swarmform {

double RunEventOutputs::value(std::string_view key) const {
  for (const auto& [k, v] : values)
    if (k == key) return v;
  return std::numeric_limits<double>::quiet_NaN();
}

bool RunEventOutputs::has(std::string_view key) const {
  return std::any_of(values.begin(), values.end(), [&](const auto& kv) { return kv.first == key; });
}

std::span<const double> RunEventOutputs::series_of(std::string_view key) const {
  for (const auto& [k, v] : series)
    if (k == key) return v;
  return {};
}

double RunEventActions::time() const { return sim_.time(); }
long RunEventActions::steps() const { return sim_.step_count_; }
double RunEventActions::dt() const { return sim_.dt(); }
std::uint64_t RunEventActions::seed() const { return sim_.impl_->seed; }
const SwarmState& RunEventActions::state() const { return sim_.state_; }
const FormationSpace& RunEventActions::formation() const { return sim_.formation_; }
const SimulationParams& RunEventActions::params() const { return sim_.params_; }

void RunEventActions::enable_presence() {
  Simulation::Impl& m = *sim_.impl_;
  if (m.robot_faults) return;
  const std::size_t n = sim_.state_.size();
  m.robot_faults = true;
  // Absent robots stay in the spatial index at their last position, where present robots may
  // now drive: a query can then return more ids than the constructor's packing bound, so its
  // scratch gets room for every robot.
  for (StepChunk& c : m.chunk) c.query.reserve(n + 1);
  m.active.assign(n, 1);
  m.part.assign(n, 1);
  m.still.assign(n, 0);
  m.fixed.assign(n, 0);
  m.detector.set_participants(&m.part);
}

Presence RunEventActions::presence(int r) const {
  const Simulation::Impl& m = *sim_.impl_;
  const auto k = static_cast<std::size_t>(r);
  if (!m.robot_faults || m.part[k]) return Presence::Present;
  return m.fixed[k] ? Presence::Stopped : Presence::Absent;
}

void RunEventActions::set_presence(int r, Presence p) {
  Simulation::Impl& m = *sim_.impl_;
  if (!m.robot_faults)
    throw std::logic_error("RunEventActions::set_presence: call enable_presence() first");
  const auto k = static_cast<std::size_t>(r);
  m.active[k] = p != Presence::Absent;
  m.part[k] = p == Presence::Present;
  m.still[k] = p != Presence::Present;
  m.fixed[k] = p == Presence::Stopped;
  SwarmState& st = sim_.state_;
  st.speed[k] = st.turn_rate[k] = st.vx[k] = st.vy[k] = 0.0;
}

void RunEventActions::place(int r, Vec2 at) {
  const auto k = static_cast<std::size_t>(r);
  sim_.state_.x[k] = at.x;
  sim_.state_.y[k] = at.y;
}

void RunEventActions::robots_changed() {
  Simulation& s = sim_;
  Simulation::Impl& m = *s.impl_;
  s.rebuild_neighbour_lists();
  PolicyContext ctx(s);
  PolicyWriter out(s.state_, s.formation_);
  s.policy_.robots_changed(ctx, out);
  m.detector.restart();
  m.detector.goals_changed(s.state_);
}

void RunEventActions::move_formation(const FormationDef& def) {
  Simulation& s = sim_;
  s.formation_.assign(def);  // as FormationSpace(def), without allocating
  SwarmState& st = s.state_;
  for (std::size_t r = 0; r < st.size(); ++r) {
    const Vec2 w = s.formation_.to_world(st.goal(r));
    st.goal_x[r] = w.x;
    st.goal_y[r] = w.y;
  }
}

void RunEventActions::replace_formation(const FormationDef& def) {
  Simulation& s = sim_;
  Simulation::Impl& m = *s.impl_;
  const std::size_t n = s.state_.size();
  s.formation_ = FormationSpace(def);
  PolicyContext ctx(s);
  PolicyWriter out(s.state_, s.formation_);
  s.policy_.formation_changed(ctx, out);
  // The policy's sensing radius may have changed with d: new reach, room and Verlet lists.
  m.reach = std::max(s.params_.orca_neighbour_distance_m, s.policy_.sensing_radius());
  m.senses = s.policy_.sensing_radius() > 0.0;
  m.verlet_radius = m.reach + s.params_.verlet_skin_m;
  const double rad = s.params_.robot_radius_m;
  const double reach = m.verlet_radius + rad;  // the constructor's packing bound
  const std::size_t bound = std::min<std::size_t>(
      n, static_cast<std::size_t>(std::ceil(reach * reach / (rad * rad))) + 1);
  m.verlet_ids.reserve(n * bound);
  m.move_ids.reserve(m.verlet_ids.capacity());
  m.previous_move_ids.reserve(m.verlet_ids.capacity());
  if (m.near.size() < bound) m.near.resize(bound);
  s.size_chunk_scratch();
  for (StepChunk& k : m.chunk) k.query.reserve(n + 1);
  if (m.pairs.size() < m.verlet_ids.capacity() + 1) m.pairs.resize(m.verlet_ids.capacity() + 1);
  s.rebuild_neighbour_lists();
  m.detector = ConvergenceDetector(s.params_.convergence, s.formation_.columns(), n);
  if (m.robot_faults) m.detector.set_participants(&m.part);
  m.detector.goals_changed(s.state_);
}

void RunEventActions::restart_convergence() {
  Simulation::Impl& m = *sim_.impl_;
  m.detector.restart();
  m.detector.goals_changed(sim_.state_);
}

}  // namespace swarmform
