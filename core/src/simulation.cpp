// The simulation loop (see simulation.hpp for the step order and the Verlet-list contract):
// parameters, construction, threads, the step, the run and its result. The neighbour lists are
// in neighbour_lists.cpp, the policy's instants in policy_instants.cpp, the movement step in
// movement_step.cpp, what run events may do in
// run_event.cpp (the events: fault_event.cpp, moving_formation_event.cpp,
// reorganise_event.cpp); simulation_internal.hpp holds what they share.
#include "swarmform/core/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>

#include "simulation_internal.hpp"
#include "swarmform/core/det_math.hpp"
#include "swarmform/core/hash.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"
#include "validate.hpp"

namespace swarmform {

void SimulationParams::validate() const {
  using detail::require_positive;
  using detail::require_range;
  require_range("sim.physics_rate_hz", physics_rate_hz, 10.0, 10000.0, false);
  require_range("sim.update_period_s (1/f_update)", update_period_s, 0.0, 3600.0, true);
  require_range("sim.sensing_period_s (1/f_sensing)", sensing_period_s, 0.0, 3600.0, true);
  require_range("sim.robot_radius_m (r)", robot_radius_m, 0.0, 100.0, true);
  require_range("sim.time_limit_s", time_limit_s, 0.0, 1e7, true);
  require_range("sim.orca_neighbour_distance_m", orca_neighbour_distance_m, 0.0, 1e6, true);
  if (orca_max_neighbours < 1 || orca_max_neighbours > 1000)
    detail::reject("sim.orca_max_neighbours", "integers [1, 1000]", orca_max_neighbours);
  require_range("sim.verlet_skin_m", verlet_skin_m, 0.0, 100.0, true);
  orca.validate();
  drive.validate(orca.max_speed_mps);
  physics.validate();
  convergence.validate();
  faults.validate();
  motion.validate(orca.max_speed_mps);
  reorganise.validate();
  if (reorganise.any() && (motion.any() || faults.changes_robots()))
    throw std::invalid_argument(
        "sim.reorganise with a motion or with faults that change the robots: allowed one of "
        "them");
  if (motion.any() && faults.changes_robots())
    throw std::invalid_argument(
        "sim.motion with faults that change the robots (remove, stop, join): allowed one or "
        "the other");
}

// ---- PolicyContext ---------------------------------------------------------------------

double PolicyContext::time() const { return sim_.time(); }
const FormationSpace& PolicyContext::formation() const { return sim_.formation(); }
const SwarmState& PolicyContext::state() const { return sim_.state(); }
void PolicyContext::neighbours_within(int r, double radius_m, std::vector<int>& out) const {
  sim_.neighbours_within(r, radius_m, out);
}
bool PolicyContext::takes_part(int r) const { return sim_.takes_part(r); }
bool PolicyContext::is_obstacle(int r) const { return sim_.is_obstacle(r); }
const SimulationParams& PolicyContext::params() const { return sim_.params(); }

void GoalPolicy::formation_changed(const PolicyContext& ctx, PolicyWriter& out) {
  (void)ctx;
  for (int r = 0; r < out.robots(); ++r) out.set_goal(r, out.goal(r));
}

void FixedGoalPolicy::initialise(const PolicyContext& ctx, PolicyWriter& out) {
  (void)ctx;
  if (goals_.size() != static_cast<std::size_t>(out.robots()))
    throw std::invalid_argument("FixedGoalPolicy: " + std::to_string(goals_.size()) +
                                " goals for " + std::to_string(out.robots()) + " robots");
  for (std::size_t r = 0; r < goals_.size(); ++r) out.set_goal(static_cast<int>(r), goals_[r]);
}

Simulation::Simulation(const FormationSpace& formation, const SimulationParams& params,
                       const InitialConfiguration& initial, GoalPolicy& policy, std::uint64_t seed,
                       std::vector<std::unique_ptr<RunEvent>> events)
    : formation_(formation), params_(params), policy_(policy) {
  params_.orca.time_step_s = 1.0 / params_.physics_rate_hz;
  params_.validate();
  dt_ = 1.0 / params_.physics_rate_hz;
  const std::size_t n = initial.positions.size();
  if (!initial.headings.empty() && initial.headings.size() != n)
    throw std::invalid_argument(
        "initial configuration: " + std::to_string(initial.headings.size()) + " headings for " +
        std::to_string(n) + " robots");
  state_.resize(n);
  for (std::size_t r = 0; r < n; ++r) {
    const Vec2 p = initial.positions[r];
    if (!std::isfinite(p.x) || !std::isfinite(p.y))
      throw std::invalid_argument("initial configuration: robot " + std::to_string(r) +
                                  " has a non-finite position");
    state_.x[r] = p.x;
    state_.y[r] = p.y;
    state_.heading[r] = wrap_angle(initial.headings.empty() ? 0.0 : initial.headings[r]);
    if (!std::isfinite(state_.heading[r]))
      throw std::invalid_argument("initial configuration: robot " + std::to_string(r) +
                                  " has a non-finite heading");
    const SinCos h = det_sincos(state_.heading[r]);
    state_.heading_cos[r] = h.cos;
    state_.heading_sin[r] = h.sin;
    state_.radius[r] = params_.robot_radius_m;
  }
  impl_ = std::make_unique<Impl>(params_, n);
  impl_->detector = ConvergenceDetector(params_.convergence, formation_.columns(), n);
  Impl& m = *impl_;
  for (double rad : state_.radius) m.max_radius = std::max(m.max_radius, rad);
  m.uniform_radius = n > 0 && std::all_of(state_.radius.begin(), state_.radius.end(),
                                          [&](double rad) { return rad == state_.radius[0]; });
  const double sensing = policy_.sensing_radius();
  if (!(sensing >= 0.0) || !std::isfinite(sensing))
    throw std::invalid_argument("policy sensing radius must be finite and >= 0");
  m.reach = std::max(params_.orca_neighbour_distance_m, sensing);
  m.senses = sensing > 0.0;
  m.sensing_sq = sensing * sensing;
  m.verlet_radius = m.reach + params_.verlet_skin_m;
  // Per-robot schedule phases: the thesis's run-to-run noise came from the timing of each
  // robot's update; here it is a seeded, per-robot uniform phase in [0, period).
  m.next_sense_s.resize(n);
  std::vector<double> phases(n);
  for (std::size_t r = 0; r < n; ++r) {
    // Engine: robot 0's draw for every robot, one phase per run (the frame timing of the
    // engine's shared timer start, which the run seed stands for).
    const bool shared = params_.update_phase == RuleChoice::Engine;
    Rng rng(derive_seed(seed, shared ? 0 : r, seed_stream::kSchedulePhase));
    const double phase = rng.uniform01();
    phases[r] = phase;
    state_.next_update_s[r] = phase * params_.update_period_s;
    m.next_sense_s[r] = phase * params_.sensing_period_s;
  }
  // Robots in order of (phase, id): every robot's instants advance by the same period and
  // rounding is monotonic, so visiting them in this order emits a step's instants already in
  // time order (except when the step straddles the end of a period); run_policy_instants()
  // then sorts only when they are not.
  m.phase_order.resize(n);
  for (std::size_t r = 0; r < n; ++r) m.phase_order[r] = static_cast<int>(r);
  std::sort(m.phase_order.begin(), m.phase_order.end(), [&](int a, int b) {
    const double pa = phases[static_cast<std::size_t>(a)], pb = phases[static_cast<std::size_t>(b)];
    return pa < pb || (pa == pb && a < b);
  });
  // Size every scratch once.
  m.next_speed.resize(n);
  m.next_turn.resize(n);
  if (params_.orca.velocities == RuleChoice::Engine)
    for (std::vector<double>* column : {&m.hol_x, &m.hol_y, &m.next_hol_x, &m.next_hol_y})
      column->assign(n, 0.0);
  for (std::vector<double>* column :
       {&m.err_speed, &m.err_along, &m.err_across, &m.theta, &m.end_heading, &m.end_sin, &m.end_cos,
        &m.pref_x, &m.pref_y, &m.chord_heading, &m.chord_sin, &m.chord_cos, &m.chord_x, &m.chord_y})
    column->resize(n);
  m.chord_ids.resize(n);
  if (params_.contact_response == RuleChoice::Engine) {
    for (std::vector<double>* column : {&m.sweep_x0, &m.sweep_y0, &m.sweep_px, &m.sweep_py})
      column->resize(n);
    m.sweep.start.resize(n + 1);
    m.sweep.fill.resize(n);
  }
  m.try_certificate.assign(n, 1);
  m.anchor_x.resize(n);
  m.anchor_y.resize(n);
  m.verlet_start.resize(n + 1);
  m.move_start.resize(n + 1);
  m.previous_move_start.resize(n + 1);
  m.sensing_sorted_at.assign(n, -1);
  m.sensing_due_at.assign(n, -1);
  m.events.reserve(2 * n);
  // Non-overlapping discs of radius r: at most (R + r)^2 / r^2 centres lie within R of a robot,
  // so these capacities are never exceeded while the physics keeps overlaps small; reserving
  // them now keeps the step loop free of heap allocation from the first step on.
  const double rad = params_.robot_radius_m;
  const auto per_robot = [&](double reach) {
    return std::min<std::size_t>(
        n, static_cast<std::size_t>(std::ceil((reach + rad) * (reach + rad) / (rad * rad))) + 1);
  };
  m.verlet_ids.reserve(n * per_robot(m.verlet_radius));
  m.move_ids.reserve(m.verlet_ids.capacity());
  m.previous_move_ids.reserve(m.verlet_ids.capacity());
  m.near.resize(per_robot(m.verlet_radius));
  m.chunk.resize(1);
  size_chunk_scratch();
  m.pairs.resize(m.verlet_ids.capacity() + 1);
  // Both directions of every contact candidate (sweep_and_slide); grows only with the pairs.
  if (params_.contact_response == RuleChoice::Engine) m.sweep.ids.resize(2 * m.pairs.size());
  m.touching.reserve(n * per_robot(2.0 * rad + 0.05));
  m.touching_prev.reserve(n * per_robot(2.0 * rad + 0.05));
  m.seed = seed;
  // Lost observations (faults.hpp): a filter of neighbours_within(), not an event.
  m.dropout = params_.faults.dropout_probability > 0.0;
  if (m.dropout) {
    m.dropout_seed = derive_seed(seed, seed_stream::kDropout, seed_stream::kDropoutSub);
    m.sense_tick.assign(n, 0);
  }
  // The run's events: the parameters' (in this order), then the caller's.
  if (params_.faults.changes_robots()) m.run_events.push_back(make_fault_event(params_.faults));
  if (params_.motion.any()) m.run_events.push_back(make_moving_formation_event(params_.motion));
  if (params_.reorganise.any()) m.run_events.push_back(make_reorganise_event(params_.reorganise));
  for (std::unique_ptr<RunEvent>& e : events) {
    if (!e) throw std::invalid_argument("Simulation: a run event is null");
    m.run_events.push_back(std::move(e));
  }
  RunEventActions actions(*this);
  for (const auto& e : m.run_events) e->attach(actions);
  rebuild_neighbour_lists();
  PolicyContext ctx(*this);
  PolicyWriter out(state_, formation_);
  policy_.initialise(ctx, out);
  m.detector.goals_changed(state_);
  capture_frame();
  for (const auto& e : m.run_events) e->start(actions);
}

Simulation::~Simulation() = default;

void Simulation::set_threads(int threads, std::size_t min_robots, int chunks_per_thread) {
  if (threads < 1 || threads > 1024)
    throw std::invalid_argument("Simulation::set_threads: threads = " + std::to_string(threads) +
                                " is out of range: allowed [1, 1024]");
  if (chunks_per_thread < 1 || chunks_per_thread > 64)
    throw std::invalid_argument(
        "Simulation::set_threads: chunks_per_thread = " + std::to_string(chunks_per_thread) +
        " is out of range: allowed [1, 64]");
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  const std::size_t wanted = threads == 1 ? 1
                                          : static_cast<std::size_t>(threads) *
                                                static_cast<std::size_t>(chunks_per_thread);
  const std::size_t chunks = n >= min_robots ? std::max<std::size_t>(1, std::min(wanted, n)) : 1;
  const int arena_threads = static_cast<int>(std::min<std::size_t>(threads, chunks));
  if (chunks == m.chunks && (chunks == 1 || m.arena->max_concurrency() == arena_threads)) return;
  m.arena.reset();
  m.chunks = chunks;
  m.chunk.resize(chunks);
  if (chunks > 1) m.arena = std::make_unique<tbb::task_arena>(arena_threads);
  size_chunk_scratch();
}

std::size_t Simulation::step_chunks() const { return impl_->chunks; }

long Simulation::concurrent_instant_steps() const { return impl_->concurrent_steps; }

void Simulation::set_packed_min_robots(std::size_t min_robots) {
  impl_->packed_min_robots = min_robots;
}

void Simulation::size_chunk_scratch() {
  Impl& m = *impl_;
  const std::size_t n = state_.size();
  // The constructor's packing bound on a Verlet segment's length (see there).
  const double rad = params_.robot_radius_m;
  const double reach = m.verlet_radius + rad;
  const std::size_t bound = std::min<std::size_t>(
      n, static_cast<std::size_t>(std::ceil(reach * reach / (rad * rad))) + 1);
  const std::size_t longest = std::max(bound, m.near.size());
  for (std::size_t c = 0; c < m.chunks; ++c) {
    StepChunk& k = m.chunk[c];
    k.orca.reserve(static_cast<std::size_t>(params_.orca_max_neighbours) +
                   (params_.orca.velocity_set == RuleChoice::Engine ? kVelocitySetEdges : 0));
    if (k.near.size() < longest) k.near.resize(longest);
    if (k.select_d2.size() < longest) k.select_d2.resize(longest);
    // Absent robots (faults) stay in the index: a query may then return any robot.
    k.query.reserve(m.robot_faults ? n + 1 : bound + 1);
    if (m.chunks > 1) {
      const std::size_t robots = m.chunk_begin(c + 1, n) - m.chunk_begin(c, n);
      k.verlet.reserve(robots * bound);
      k.moves.reserve(robots * bound);
      k.events.reserve(2 * robots);  // at most a sensing and an update instant per robot
    }
  }
  if (m.chunks > 1 && m.level_cells.empty()) {  // concurrent instants (policy_instants.cpp)
    m.jobs.reserve(2 * n);
    m.by_level.reserve(2 * n);
    m.level_start.reserve(2 * n + 2);
    // About two slots per robot updating in a step of the thesis's schedule (n / 12), from
    // 1,024 to 65,536: few collisions, and a table that stays in the cache.
    std::size_t slots = 1024;
    while (slots < n / 6 && slots < 65536) slots *= 2;
    m.level_cells.assign(slots, {});
  }
  m.lane_other.assign(m.chunks, 0);
}

void Simulation::record_trajectory(double period_s) {
  impl_->record_period = period_s;
  impl_->next_record = time() + period_s;
}

void Simulation::record_at(std::vector<double> times_s) {
  std::sort(times_s.begin(), times_s.end());
  impl_->record_times = std::move(times_s);
  impl_->next_record_time = 0;
  while (impl_->next_record_time < impl_->record_times.size() &&
         impl_->record_times[impl_->next_record_time] <= time())
    ++impl_->next_record_time;
}

void Simulation::observe(long every_steps, std::function<void(const Simulation&)> observer) {
  if (every_steps < 1)
    throw std::invalid_argument("Simulation::observe: every_steps must be >= 1, got " +
                                std::to_string(every_steps));
  impl_->observer = std::move(observer);
  impl_->observe_every = every_steps;
  impl_->last_observed = step_count_;
  impl_->observer(*this);
}

void Simulation::capture_frame() {
  TrajectoryFrame f;
  f.time_s = time();
  const std::size_t n = state_.size();
  f.positions.resize(n);
  f.goals.resize(n);
  f.headings = state_.heading;
  for (std::size_t r = 0; r < n; ++r) {
    f.positions[r] = state_.position(r);
    f.goals[r] = state_.goal(r);
  }
  impl_->frames.push_back(std::move(f));
}

void Simulation::step() {
  Impl& m = *impl_;
  if (m.finished) return;
  if (!m.run_events.empty()) {  // the events act at the start of the step (run_event.hpp)
    RunEventActions actions(*this);
    for (const auto& e : m.run_events) e->before_step(actions);
  }
  // From here to the integration in move_robots() no position or velocity changes (the policy
  // writes goals only): the sensing sorts and the movement pass read the packed copy.
  if (state_.size() >= m.packed_min_robots) m.pack(state_);
  run_policy_instants();
  move_robots();
  // Physics: separate overlapping discs among Verlet pairs near contact.
  const std::size_t n = state_.size();
  // Physics: separate overlapping discs among the contact candidates of move_robots().
  const std::span<const CandidatePair> contact_pairs(m.pairs.data(), m.pair_count);
  // Contacts: pairs touching now that did not touch in the previous step. The touching pairs
  // come from the resolution's final measurement, which visits the same pairs anyway.
  const OverlapStats stats = resolve_overlaps(
      state_.x, state_.y, state_.radius, contact_pairs, params_.physics,
      m.robot_faults ? std::span<const std::uint8_t>(m.fixed) : std::span<const std::uint8_t>(),
      &m.touching);
  m.deepest = std::max(m.deepest, stats.deepest_before_m);
  m.residual = std::max(m.residual, stats.deepest_after_m);
  // Sorted pair keys: a merge walk with the previous step's list counts the new ones.
  std::sort(m.touching.begin(), m.touching.end());
  std::size_t a = 0;
  for (std::uint64_t key : m.touching) {
    while (a < m.touching_prev.size() && m.touching_prev[a] < key) ++a;
    if (a == m.touching_prev.size() || m.touching_prev[a] != key) ++m.contacts;
  }
  std::swap(m.touching, m.touching_prev);
  ++step_count_;
  // Verlet lists stay exact while every robot has moved at most skin/2 since the last build.
  const double half_skin2 = 0.25 * params_.verlet_skin_m * params_.verlet_skin_m;
  for (std::size_t r = 0; r < n; ++r) {
    const double dx = state_.x[r] - m.anchor_x[r], dy = state_.y[r] - m.anchor_y[r];
    if (dx * dx + dy * dy > half_skin2) {
      rebuild_neighbour_lists();
      break;
    }
  }
  const double t = time();
  if (!m.run_events.empty()) {
    RunEventActions actions(*this);
    for (const auto& e : m.run_events) e->after_step(actions);
  }
  end_of_step_convergence(t);
  if (m.observe_every > 0 && step_count_ % m.observe_every == 0) {
    m.last_observed = step_count_;
    m.observer(*this);
  }
  if (m.record_period > 0.0 && t >= m.next_record - 1e-9 * dt_) {
    capture_frame();
    m.next_record += m.record_period;
  }
  while (m.next_record_time < m.record_times.size() &&
         m.record_times[m.next_record_time] <= t + 0.5 * dt_) {
    capture_frame();
    ++m.next_record_time;
  }
}

void Simulation::end_of_step_convergence(double t) {
  Impl& m = *impl_;
  // While an event holds the end (a pending timed event, a formation still moving) the
  // detector is not consulted: its verdict would be about a run that is about to change.
  for (const auto& e : m.run_events)
    if (e->holds_end()) return;
  if (!m.detector.observe(state_, t, policy_.settled())) return;
  bool goes_on = false;  // an event "at convergence" acts, and the run goes on
  if (m.detector.outcome().converged()) {
    const double t_c = m.detector.outcome().convergence_time_s;
    RunEventActions actions(*this);
    for (const auto& e : m.run_events)
      if (e->waits_for_convergence()) {
        e->at_convergence(actions, t_c);
        goes_on = true;
      }
  }
  if (!goes_on) m.finished = true;
}

SimulationResult Simulation::run(const std::function<void(double)>& progress) {
  Impl& m = *impl_;
  const auto max_steps = static_cast<long>(std::ceil(params_.time_limit_s / dt_ - 1e-9));
  if (progress) {
    const long per_second = std::max(1L, std::lround(1.0 / dt_));
    while (!m.finished && step_count_ < max_steps) {
      step();
      if (step_count_ % per_second == 0) progress(time());
    }
  }
  while (!m.finished && step_count_ < max_steps) step();
  if (!m.finished) {
    m.detector.finish_at_limit(time());
    m.finished = true;
  }
  if (m.record_period > 0.0 || !m.record_times.empty()) capture_frame();
  if (m.observe_every > 0 && m.last_observed != step_count_) {
    m.last_observed = step_count_;
    m.observer(*this);
  }
  return result();
}

bool Simulation::is_obstacle(int r) const {
  const Impl& m = *impl_;
  return m.robot_faults && m.fixed[static_cast<std::size_t>(r)] != 0;
}

bool Simulation::takes_part(int r) const {
  const Impl& m = *impl_;
  return !m.robot_faults || m.part[static_cast<std::size_t>(r)];
}

SimulationResult Simulation::result() const {
  const Impl& m = *impl_;
  SimulationResult res;
  res.outcome = m.detector.outcome();
  res.end_time_s = time();
  res.steps = step_count_;
  res.contacts = m.contacts;
  res.deepest_penetration_m = m.deepest;
  res.residual_penetration_m = m.residual;
  res.goal_changes = m.goal_changes;
  for (double len : state_.path_length) res.longest_path_m = std::max(res.longest_path_m, len);
  res.trajectory = m.frames;
  for (const auto& e : m.run_events) e->report(*this, res.events);
  return res;
}

std::span<const int> Simulation::movement_candidates(int r) const {
  const Impl& m = *impl_;
  const auto rr = static_cast<std::size_t>(r);
  if (r < 0 || rr >= state_.size())
    throw std::out_of_range("movement_candidates: robot " + std::to_string(r) + " of " +
                            std::to_string(state_.size()));
  return {m.move_ids.data() + m.move_start[rr], m.move_start[rr + 1] - m.move_start[rr]};
}

std::size_t Simulation::scratch_capacity_bytes() const {
  const Impl& m = *impl_;
  std::size_t chunks = 0;
  for (const StepChunk& k : m.chunk)
    chunks += k.query.capacity() * 4 + k.select_d2.capacity() * 8 +
              k.near.capacity() * sizeof(Near) + k.orca.lines.capacity() * sizeof(OrcaLine) +
              k.orca.projected.capacity() * sizeof(OrcaLine) + k.verlet.capacity() * 4 +
              k.moves.capacity() * 4 + k.events.capacity() * sizeof(PolicyEvent);
  return chunks + m.verlet_start.capacity() * 4 + m.verlet_ids.capacity() * 4 +
         m.move_start.capacity() * 4 + m.move_ids.capacity() * 4 +
         m.previous_move_start.capacity() * 4 + m.previous_move_ids.capacity() * 4 +
         m.near.capacity() * sizeof(Near) + m.pairs.capacity() * sizeof(CandidatePair) +
         m.touching.capacity() * 8 + m.touching_prev.capacity() * 8 +
         m.events.capacity() * sizeof(PolicyEvent) + m.kin.capacity() * sizeof(Kinematics);
}

std::uint64_t Simulation::state_hash() const {
  std::uint64_t h = kFnv1aOffset;
  auto mix = [&](const void* data, std::size_t bytes) { h = fnv1a_bytes(data, bytes, h); };
  for (const auto* c : {&state_.x, &state_.y, &state_.heading, &state_.heading_cos,
                        &state_.heading_sin, &state_.speed, &state_.turn_rate, &state_.vx,
                        &state_.vy, &state_.goal_x, &state_.goal_y, &state_.path_length})
    mix(c->data(), c->size() * sizeof(double));
  mix(state_.goal_i.data(), state_.goal_i.size() * sizeof(int));
  mix(state_.goal_j.data(), state_.goal_j.size() * sizeof(int));
  mix(&step_count_, sizeof step_count_);
  return h;
}

}  // namespace swarmform
