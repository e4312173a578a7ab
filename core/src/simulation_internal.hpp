#pragma once
// The private parts of a Simulation shared by its source files (simulation.cpp: construction,
// the step and the run; neighbour_lists.cpp: Verlet and movement lists, neighbours_within;
// movement_step.cpp: the movement step; run_event.cpp: what run events may do; the events'
// own files): Simulation::Impl, the per-chunk scratch of the threaded step and the
// constants of the contact and sorting passes.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include "swarmform/core/simulation.hpp"

namespace swarmform {

namespace step_detail {
/// Pairs closer than r_i + r_j + this after a move are handed to the overlap resolution, so
/// pairs that the pushes bring into contact are resolved in the same step [m].
constexpr double kContactMargin = 0.05;
struct Near {
  std::uint64_t d2_bits;  // bit pattern of the squared distance [m^2] (finite, >= +0)
  int id;
};
/// One robot's position and velocity side by side, the movement step's packed copy of the
/// columns x, y, vx, vy (Impl::kin): a neighbour read by id then touches one cache line, not
/// four. The same values as the columns, so the same bits.
struct alignas(32) Kinematics {
  double x, y;    // position [m]
  double vx, vy;  // velocity [m/s]
};
/// Robots ahead whose neighbours the packed movement pass prefetches.
constexpr std::size_t kPrefetchAhead = 2;
/// (distance, id) order: the nearer first, ties by the smaller id.
inline bool nearer(const Near& a, const Near& b) {
  return a.d2_bits < b.d2_bits || (a.d2_bits == b.d2_bits && a.id < b.id);
}
/// Longest list sorted by rank (rank_by_distance); longer ones, rare (dense crowds, faults),
/// by insertion. 64 entries keep the rank pass's scratch on the stack (1 KiB).
constexpr std::size_t kRankSortMax = 64;
/// Answers of neighbours_within off a sensing instant up to this length: sorted by insertion
/// (order_by_distance).
constexpr std::size_t kInsertionMax = 16;

struct PolicyEvent {
  double instant;
  int kind;  // 0 = sense, 1 = update (sense first at equal instants)
  int robot;
};

/// Scratch of one chunk of robots (a contiguous id range) of the threaded step: what the
/// chunk's per-robot work writes that is not a per-robot column. Chunk c is worked by one task
/// at a time, whichever thread runs it, so the chunk's results do not depend on the thread.
struct StepChunk {
  OrcaScratch orca;               // ORCA's half-planes of the current robot
  std::vector<Near> near;         // one robot's movement list with distances (longest list)
  std::vector<double> select_d2;  // one Verlet segment's squared anchor distances
  std::vector<int> query;         // one index query's answer
  // Threaded rebuild only: the chunk's Verlet and movement segments, CSR with offsets
  // relative to the chunk, before they are copied into the shared arrays.
  std::vector<int> verlet, moves;
  // Threaded step only: the policy instants due in the chunk's share of Impl::phase_order, in
  // that order, before they are concatenated in chunk order (run_policy_instants()).
  std::vector<PolicyEvent> events;
  std::size_t pair_begin = 0;  // the chunk writes its contact candidates from pairs[pair_begin]
  std::size_t pair_count = 0;  // ... this many
  std::size_t longest = 0;     // longest Verlet segment of the chunk's robots
  std::size_t offset = 0;      // the chunk's first entry in the shared array being assembled
};
}  // namespace step_detail

using namespace step_detail;

struct Simulation::Impl {
  Impl(const SimulationParams& p, std::size_t n)
      : index(make_neighbour_index(p.neighbour_backend)), detector(p.convergence, 0, n) {}

  // Threads inside the step (set_threads()). The robots are split into `chunks` contiguous id
  // ranges of equal size (chunk_begin()); every parallel pass hands chunk c its own range and
  // its own StepChunk, reads the current columns and writes only its robots' entries of the
  // next-step columns; whatever is gathered across chunks (contact candidates, Verlet and
  // movement lists) is concatenated in chunk order, which is robot order. The bits therefore
  // do not depend on the number of chunks (core/README.md, "Determinism").
  std::size_t chunks = 1;
  std::vector<StepChunk> chunk;            // (chunks) scratch
  std::unique_ptr<tbb::task_arena> arena;  // chunks > 1 only
  std::size_t chunk_begin(std::size_t c, std::size_t n) const { return n * c / chunks; }
  /// Runs f(c) for every chunk: in this thread with one chunk, else one task per chunk in the
  /// run's arena. Each chunk is its own task (simple partitioner, grain 1), so an idle thread
  /// takes the next chunk whoever was meant to: work stealing decides only who runs a chunk,
  /// never what it computes.
  template <class F>
  void for_chunks(F&& f) {
    if (chunks == 1) {
      f(std::size_t{0});
      return;
    }
    arena->execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, chunks, 1),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t c = range.begin(); c != range.end(); ++c) f(c);
          },
          tbb::simple_partitioner());
    });
  }
  /// Concatenates the chunks' staged segments (StepChunk::*staged, offsets relative to the
  /// chunk in start[r]) into `ids` in chunk order and makes start[0 .. n] absolute.
  void gather_segments(std::vector<int>& ids, std::vector<std::uint32_t>& start,
                       std::vector<int> StepChunk::*staged, std::size_t n) {
    std::size_t total = 0;
    for (StepChunk& k : chunk) {
      k.offset = total;
      total += (k.*staged).size();
    }
    ids.resize(total);  // within the reserved capacity unless beyond the packing bound
    for_chunks([&](std::size_t c) {
      const StepChunk& k = chunk[c];
      const std::vector<int>& from = k.*staged;
      std::copy(from.begin(), from.end(), ids.begin() + static_cast<std::ptrdiff_t>(k.offset));
      const auto shift = static_cast<std::uint32_t>(k.offset);
      for (std::size_t r = chunk_begin(c, n), end = chunk_begin(c + 1, n); r < end; ++r)
        start[r] += shift;
    });
    start[n] = static_cast<std::uint32_t>(total);
  }

  std::unique_ptr<NeighbourIndex> index;
  // Verlet lists in CSR form: robot r's candidates are ids[start[r] .. start[r+1]), in the
  // index's order after a rebuild and by (distance, id) after each of r's sensing instants
  // (sort_sensing_list()).
  std::vector<std::uint32_t> verlet_start;
  std::vector<int> verlet_ids;
  // Movement lists, also CSR: robot r's movement candidates are move_ids[move_start[r] ..
  // move_start[r + 1]), the entries of its Verlet segment that can be among its ORCA neighbours
  // or contact candidates before the next rebuild (build_movement_lists() says why), in the
  // Verlet segment's order after a rebuild and by (distance, id) after every movement step.
  std::vector<std::uint32_t> move_start, previous_move_start;
  std::vector<int> move_ids, previous_move_ids;  // previous_*: the lists of the last rebuild
  bool have_move_lists = false;
  bool senses = false;  // the policy senses (sensing radius > 0): keep the Verlet order for it
  // (robots) step count at which r's Verlet segment was last sorted (-1: not since a rebuild)
  std::vector<long> sensing_sorted_at;
  // (robots) step count of r's latest sensing instant (-1: none since a rebuild). The sort of
  // that instant (sort_sensing_list) waits for the policy's first neighbours_within(r): a
  // policy that senses nothing for r then (the local method for a robot outside the formation)
  // costs no sort. Bits: the Verlet segment's order reaches nothing but neighbours_within,
  // whose answers are in (distance, id) order either way, and the next rebuild starts from the
  // index's order again.
  std::vector<long> sensing_due_at;
  std::vector<double> anchor_x, anchor_y;  // positions at the last rebuild
  double verlet_radius = 0.0;              // query radius used (reach + skin)
  double reach = 0.0;                      // largest exact query radius allowed
  double sensing_sq = 0.0;                 // the policy's sensing radius squared [m^2]

  // Movement scratch (reused every step).
  double max_radius = 0.0;      // largest robot radius [m]
  bool uniform_radius = false;  // every robot has radius[0] (radii are set once, at construction)
  std::size_t pair_count = 0;   // contact candidates in pairs[0 .. pair_count)
  std::vector<Near> near;       // sort_sensing_list's: one robot's Verlet candidates (longest list)
  // (robots) the movement step's packed copy of x, y, vx, vy, written at the start of every
  // move_robots() when the swarm has at least packed_min_robots robots (empty otherwise). Why:
  // movement lists name neighbours in no memory order, and beyond the L2 cache every
  // neighbour read from four columns was four cache misses (a 50,000-robot run spent ~75 % of
  // the movement pass's samples on those loads, perf; docs/notes/2026-12-25-scale.md).
  std::vector<Kinematics> kin;
  std::size_t packed_min_robots = kPackedMinRobots;
  bool kin_current = false;  // kin holds the current columns (from pack() to the integration)
  /// Copies x, y and ORCA's velocity columns (vx, vy, or hol_x, hol_y) into kin, chunk by
  /// chunk; kin is then complete before anyone reads it.
  void pack(const SwarmState& s) {
    const std::size_t n = s.size();
    kin.resize(n);  // once: the size never changes
    const double* const vx = hol_x.empty() ? s.vx.data() : hol_x.data();
    const double* const vy = hol_y.empty() ? s.vy.data() : hol_y.data();
    for_chunks([this, &s, n, vx, vy](std::size_t c) {
      Kinematics* const out = kin.data();
      for (std::size_t r = chunk_begin(c, n), e = chunk_begin(c + 1, n); r < e; ++r)
        out[r] = {s.x[r], s.y[r], vx[r], vy[r]};
    });
    kin_current = true;
  }
  std::vector<double> next_speed, next_turn;
  // (robots) ORCA's velocities with OrcaParams::velocities = Engine: every robot's ORCA output
  // of the previous step [m/s] (the engine's HolonomicVelocity; zero at the start), read by the
  // movement step; next_hol_* written by it and swapped in after its compute pass. Empty with
  // the text reading (ORCA then reads the state's vx, vy).
  std::vector<double> hol_x, hol_y, next_hol_x, next_hol_y;
  // The drive and the arc as passes over the robots (issue 14): per robot the products of
  // Eq. 2.11 (|v_cf|, dot and det with the heading), then every heading error in one det_atan2
  // pass, the controls and end headings, every end direction in one det_sincos pass.
  // Columns (robots), all written by move_robots() and read in the same step:
  // err_speed, err_along, err_across [m/s]; theta, end_heading [rad]; end_sin, end_cos [-].
  std::vector<double> err_speed, err_along, err_across, theta, end_heading, end_sin, end_cos;
  // The robots whose turn this step is below 1e-9 rad but not zero move along the chord, whose
  // direction is the sincos of the mid heading (integrate_unicycle_directed): robots settling on
  // their places, every step. Their ids and mid headings are gathered, their sincos taken in one
  // det_sincos pass (as scalar calls, 2.7 % of `reproduce`), and scattered to chord_cos/sin.
  std::vector<int> chord_ids;
  std::vector<double> chord_heading, chord_sin, chord_cos;  // (robots; the first `chords` used)
  std::vector<double> chord_x, chord_y;  // (robots) the chord direction, chord robots only
  std::vector<double> pref_x, pref_y;    // (robots) v_pref of Eq. 2.10 [m/s], written per step
  // (robots) 1: try ORCA's feasibility certificate first (ORCA returned v_pref last time).
  std::vector<std::uint8_t> try_certificate;
  std::vector<CandidatePair> pairs;
  // Engine contact response (SimulationParams::contact_response): positions before the move
  // and planned ends (robots; allocated only when on) and the sweep's candidate lists.
  std::vector<double> sweep_x0, sweep_y0, sweep_px, sweep_py;
  SweepScratch sweep;
  std::vector<std::uint64_t> touching, touching_prev;

  // Schedules.
  std::vector<double> next_sense_s;
  std::vector<int> phase_order;  // (robots) ids by (schedule phase, id)
  std::vector<PolicyEvent> events;

  // Concurrent instants (policy_instants.cpp, GoalPolicy::begin_concurrent_instants); sized by
  // size_chunk_scratch() when the step is threaded, empty otherwise.
  struct InstantJob {
    int robot;
    bool sense, update;   // r's sensing instant, then its update instant
    std::uint32_t level;  // runs after every job of a lower level, beside those of its own
    int goal_i, goal_j;   // r's desired place before the step's instants (update jobs)
    // The levels' pass: the earlier job with a sensing (an update) part in the same slot of
    // the spatial table, -1 for none.
    std::int32_t next_read, next_wrote;
  };
  std::vector<InstantJob> jobs;            // this step's, in the one-by-one order
  std::vector<std::uint32_t> by_level;     // job indices by (level, one-by-one order)
  std::vector<std::uint32_t> level_start;  // by_level[level_start[l] ..) are level l + 1's
  // The levels' spatial table: for cells of side >= the sensing radius (hashed into
  // level_cells.size() slots, a power of two), the highest level of a job with a sensing part
  // (`read`) and with an update part (`wrote`) in the slot so far, and the latest such job
  // (the head of a chain through InstantJob::next_read / next_wrote); valid when stamp is this
  // step's level_stamp. A hash collision only lengthens a chain: conflicts are decided by
  // distance.
  struct LevelCell {
    std::uint32_t stamp = 0;
    std::uint32_t read = 0, wrote = 0;
    std::int32_t read_head = -1, wrote_head = -1;
  };
  std::vector<LevelCell> level_cells;
  std::uint32_t level_stamp = 0;
  std::vector<long> lane_other;  // (chunks) other robots' goals a lane's writer set
  long concurrent_steps = 0;     // steps whose instants ran concurrently
  /// Runs f(part, begin, end) for `count` items split into min(chunks, count / min_part)
  /// contiguous parts (at least one), part p on [count p / parts, count (p + 1) / parts): in
  /// this thread for one part, else one task per part in the run's arena. Part p always gets
  /// the same items, whichever thread runs it.
  template <class F>
  void for_parts(std::size_t count, std::size_t min_part, F&& f) {
    const std::size_t parts =
        std::max<std::size_t>(1, std::min(chunks, min_part > 0 ? count / min_part : count));
    if (parts == 1) {
      f(std::size_t{0}, std::size_t{0}, count);
      return;
    }
    arena->execute([&] {
      tbb::parallel_for(
          tbb::blocked_range<std::size_t>(0, parts, 1),
          [&](const tbb::blocked_range<std::size_t>& range) {
            for (std::size_t p = range.begin(); p != range.end(); ++p)
              f(p, count * p / parts, count * (p + 1) / parts);
          },
          tbb::simple_partitioner());
    });
  }

  ConvergenceDetector detector;
  bool finished = false;

  // Metrics.
  long contacts = 0;
  long goal_changes = 0;
  double deepest = 0.0;
  double residual = 0.0;

  // Robot presence (run_event.hpp Presence; RunEventActions::enable_presence()), used by the
  // robot faults; all empty / off without it. The name says where it came from.
  bool robot_faults = false;         // presence is on
  std::vector<std::uint8_t> active;  // (robots) in the world: not Absent [robot_faults]
  std::vector<std::uint8_t> part;    // (robots) takes part in policy and formation: Present
  std::vector<std::uint8_t> still;   // (robots) does not move: Absent or Stopped
  std::vector<std::uint8_t> fixed;   // (robots) Stopped: a static obstacle for the physics
  // Lost observations (faults.hpp dropout; not an event: a filter of neighbours_within()).
  bool dropout = false;                   // dropout_probability > 0
  std::uint64_t dropout_seed = 0;         // key of the counter-based dropout hash
  std::vector<std::uint64_t> sense_tick;  // (robots) sensing instants so far [dropout]

  // Run events (run_event.hpp): the parameters' (faults, moving formation, reorganisation),
  // then the caller's; empty without any.
  std::vector<std::unique_ptr<RunEvent>> run_events;
  std::uint64_t seed = 0;  // the constructor's seed (RunEventActions::seed())

  // Recorder.
  double record_period = 0.0;
  double next_record = 0.0;
  std::vector<double> record_times;
  std::size_t next_record_time = 0;
  std::vector<TrajectoryFrame> frames;

  // Observer (observe()).
  std::function<void(const Simulation&)> observer;
  long observe_every = 0;
  long last_observed = -1;  // step count of the last observer call
};

}  // namespace swarmform
