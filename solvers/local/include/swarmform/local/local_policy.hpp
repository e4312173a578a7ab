#pragma once
/// \file local_policy.hpp
/// The local method (thesis section 2.3.1) as a GoalPolicy of the simulation core.
///
/// Design note: information exchange is modelled explicitly. Each robot has private working
/// variables (RobotVars) and a separate published state (Published); nobody ever reads
/// another robot's working variables. At its update instant robot r runs Algorithm 3 on its
/// own variables and on the copy of its neighbours' published states it captured at its
/// sensing instant, then publishes its new state in one piece. When the publication becomes
/// visible is the `Visibility` choice:
///  - AfterUpdate (default): to every sensing instant after r's update instant, also later in
///    the same physics step (the core orders instants within a step). This is the thesis
///    engine's behaviour: UE timers fired one after another and a robot updating later in a
///    frame saw the earlier one's new state.
///  - EndOfStep: into a back buffer, copied to the front at end_of_updates(); robots due in
///    the same physics step see each other's previous state. Kept to show why it is not the
///    default: two middle-column robots side by side dominate each other (Eq. 2.5) and, when
///    due in the same step, mirror each other's choice forever (README "Information exchange").
/// Either way a run depends on update order and phase only through the core's seeded schedule.
///
/// A robot joins the method once it is within V_s of its closest place p_clos (the thesis
/// engine's rule); before that it publishes no p_des, status MOVING and false indicators, and
/// drives to p_clos (README "Joining the formation").
///
/// Injected faults (core/faults.hpp): the policy sees only what PolicyContext lets it see
/// (removed and absent robots are not sensed; a stopped robot only as a disc that publishes
/// nothing, LocalParams::avoid_stopped_robots; dropout removes observations); the
/// engine end test (settled()) counts only the robots that take part; a robot that joins late
/// starts afresh as at t = 0 from its entry position; with `faults.stale_delay_s` = D > 0 a
/// neighbour's publication is seen as it was D seconds before the sensing instant (each
/// robot's publications are kept in a ring sized for D at initialise(): no allocation later).
#include <cstdint>
#include <span>
#include <vector>

#include "swarmform/core/simulation.hpp"
#include "swarmform/local/local_params.hpp"
#include "swarmform/local/rules.hpp"

namespace swarmform::local {

/// Counts of the branches of Algorithm 3 taken over a run (diagnostics).
struct DecisionCounts {
  long improve_vertical = 0;    ///< p_des <- p_top
  long improve_horizontal = 0;  ///< p_des <- p_left / p_right
  long keep = 0;                ///< p_des kept
  long closest = 0;             ///< p_des <- p_clos
  long backup = 0;              ///< p_des <- p_back (Eq. 2.9)
  long crowd_slide = 0;         ///< local-crowd: p_des <- p_clos one row down (rules.hpp)
  long outside = 0;             ///< updates of robots not yet within V_s of p_clos
  long pocket_exits = 0;        ///< stopped robots: ways out of a pocket taken (pocket_exit)
};

/// When a robot's publication becomes visible to its neighbours (see the design note).
enum class Visibility : std::uint8_t {
  AfterUpdate,  ///< to every later sensing instant (thesis engine; default)
  EndOfStep,    ///< at the end of the physics step (double-buffered per step)
};

/// GoalPolicy running Algorithm 3 per robot at its update instant.
class LocalPolicy final : public GoalPolicy {
 public:
  /// `spacing_m` is the formation spacing d [m] the policy will run on; validates `params`.
  LocalPolicy(const LocalParams& params, double spacing_m,
              Visibility visibility = Visibility::AfterUpdate);

  /// V_l [m].
  double sensing_radius() const override;
  /// Sizes all per-robot storage; every robot starts with p_des = p_clos (Algorithm 3).
  void initialise(const PolicyContext& ctx, PolicyWriter& out) override;
  /// Captures the neighbours inside V_l and their front-buffer published state. With the
  /// shared capture (sensing and updating on one schedule, no memory, no retain_captures) a
  /// robot outside the formation captures nothing: its update at this same instant only heads
  /// for p_clos and reads no capture, so the run's bits are the same either way.
  void sense(int r, const PolicyContext& ctx) override;
  /// Algorithm 3 for robot r on what it sensed; publishes into the back buffer.
  void update(int r, const PolicyContext& ctx, PolicyWriter& out) override;
  /// EndOfStep: makes this step's publications visible (back -> front); else nothing.
  void end_of_updates(const PolicyContext& ctx, PolicyWriter& out) override;
  /// Faults changed who takes part: joiners start afresh; settled() recounts.
  void robots_changed(const PolicyContext& ctx, PolicyWriter& out) override;
  /// A reorganisation (core/reorganise.hpp) changed n_c and/or d: every robot starts afresh
  /// from where it stands, as at t = 0 (its statuses were about the old places); the decision
  /// counts carry on. Validates the parameters for the new d (std::invalid_argument).
  void formation_changed(const PolicyContext& ctx, PolicyWriter& out) override;
  /// Concurrent instants (GoalPolicy::begin_concurrent_instants): taken at every threaded step
  /// of a run in which no robot has stopped (the pockets' scratch is the policy's own); each
  /// lane gets its own query, rules and capture scratch, counts and publication list, folded
  /// in end_concurrent_instants(). The contract holds: sense(r) reads the publications of the
  /// robots neighbours_within() returns, update(r) only r's variables and capture. Sized at the
  /// first call for `lanes` (allocates then, never later).
  bool begin_concurrent_instants(int lanes, const PolicyContext& ctx) override;
  /// sense() and/or update() of robot r on lane `lane`'s scratch. A robot's sensing and
  /// update instants in one call (the thesis's one schedule) share the lane's capture, as the
  /// one-by-one calls share `capture_`; apart, the capture goes through r's own buffer.
  void concurrent_instant(int r, bool sense, bool update, const PolicyContext& ctx,
                          PolicyWriter& out, int lane) override;
  /// Adds the lanes' decision counts, settled counts and (EndOfStep) publications.
  void end_concurrent_instants(const PolicyContext& ctx) override;
  /// Every robot's visible status is C or FULL (the engine's end test). O(1): a counter kept
  /// up to date at every publication.
  bool settled() const override { return settled_count_ == taking_part_; }
  /// Robot r's published status S (code 0-7 as the thesis numbers it, name to_string(S)) and
  /// links, as its neighbours currently see them (published(r)). Always true.
  bool annotate(int r, RobotAnnotation& out) const override;

  /// Robot r's own variables (tests, diagnostics).
  const RobotVars& vars(int r) const { return vars_[static_cast<std::size_t>(r)]; }
  /// Robot r's state as its neighbours currently see it.
  const Published& published(int r) const { return front_[static_cast<std::size_t>(r)]; }
  /// Robot k's publication as a neighbour sensing at time t sees it: published(k) without
  /// stale publications, else the newest one made at or before t - faults.stale_delay_s.
  const Published& published_as_seen(int k, double t) const {
    return seen(static_cast<std::size_t>(k), t);
  }
  /// What robot r captured at its last sensing instant (remembered neighbours included),
  /// sorted by (distance, id) (tests, diagnostics). Valid for every robot only after
  /// retain_captures(true) before initialise(); otherwise only until the next robot's sensing
  /// once r's update has used it (see `paired_` below), and empty for a robot outside the
  /// formation (see sense()).
  const std::vector<Neighbour>& sensed(int r) const;
  /// Keep every robot's last capture in its own buffer (tests, diagnostics; slower at large N:
  /// every capture is then written to memory of its own). Call before initialise().
  void retain_captures(bool keep) { retain_captures_ = keep; }
  /// The observation loss rate robot r has measured so far: of the neighbours certain to be
  /// inside V_l at its sensing instants, the fraction it did not observe (0 before any; always
  /// 0 unless `keep_neighbours_in_range` acts, i.e. under dropout).
  double measured_loss_rate(int r) const;
  /// Branch counts so far.
  const DecisionCounts& decisions() const { return counts_; }
  /// The parameters.
  const LocalParams& params() const { return params_; }

 private:
  LocalParams params_;
  double spacing_m_;
  Visibility visibility_;
  Geometry geometry_;
  std::vector<RobotVars> vars_;                 // (robots) own variables
  std::vector<Published> front_;                // (robots) visible published state
  std::vector<Published> back_;                 // (robots) published this step (EndOfStep)
  std::vector<int> dirty_;                      // robots that published this step (EndOfStep)
  std::vector<std::vector<Neighbour>> sensed_;  // (robots) capture of the last sensing instant
  // Why one shared capture: when sensing and updating share one schedule (the thesis's 10 Hz
  // for both, `paired_`), every update uses the capture made just before it and no capture is
  // read twice, so writing each robot's capture into its own buffer only moves memory (at
  // N = 10,000 those buffers span megabytes and every capture missed the cache: +27 % per
  // update, solvers/local/README.md "Performance"). Paired captures go to `capture_` and are
  // copied to sensed_[r] only when another robot senses before r's update has used it
  // (instants tied to the bit), so the rules see the same capture either way.
  bool retain_captures_ = false;
  bool paired_ = false;
  std::vector<Neighbour> capture_;  // the newest paired capture, of robot capture_robot_
  int capture_robot_ = -1;          // robot of capture_; -1: none
  bool capture_used_ = true;        // capture_robot_'s update has used capture_
  // Remembering (LocalParams::observation_memory_s, keep_neighbours_in_range): per robot, the
  // neighbours of its last capture and when each was last observed.
  struct Remembered {
    Neighbour nb;
    double observed_s;
    Vec2 at_w;  // where it was observed, in the world [m]
  };
  std::vector<std::vector<Remembered>> memory_;  // (robots)
  bool remembering_ = false;       // memory_ in use: observation_memory_s > 0, or keep in range
  double in_range_mps_ = 0.0;      // keep_neighbours_in_range: v_max [m/s]; 0: off
  std::vector<Remembered> fresh_;  // scratch of remember()
  // LocalParams::lost_sight_probability: per robot, how many times a neighbour certain to be
  // in V_l was observed, and was not, at its sensing instants (its measured loss rate).
  std::vector<double> sighted_;  // (robots)
  std::vector<double> missed_;   // (robots)
  // Sensing instants up to which robot r keeps an unobserved neighbour as likely there.
  long likely_there_instants(std::size_t r, double period_s) const;
  // Stopped robots (LocalParams::avoid_stopped_robots): their ids, refreshed whenever the
  // robots change, and the discs of one update (scratch sized for all of them).
  std::vector<int> stopped_;
  std::vector<SilentDisc> silent_;
  // Pockets between stopped robots (rules.hpp `pocket_exit`): per robot the way-out point R
  // drives to instead of p_des, and the p_des it was found for; sized with stopped_.
  std::vector<std::uint8_t> exiting_;  // (robots) driving to exit_: 1 a pair's end, 2 way_round
  PocketGrid pocket_grid_;             // way_round's scratch, sized with stopped_
  std::vector<Vec2> exit_;             // (robots) [m]
  std::vector<Place> exit_for_;        // (robots)
  std::vector<int> ids_;               // neighbour query scratch
  Workspace ws_;                       // Algorithm 3 scratch
  DecisionCounts counts_;
  std::size_t capture_bound_ = 0;  // neighbours a capture has room for (initialise())
  // Concurrent instants: one lane's own scratch and results (the members above are the
  // one-by-one calls' lane), folded into the policy's by end_concurrent_instants().
  struct Lane {
    std::vector<int> ids;
    Workspace ws;
    std::vector<Remembered> fresh;
    std::vector<Neighbour> capture;
    std::vector<int> dirty;  // EndOfStep publications of the lane
    DecisionCounts counts;
    long settled = 0;  // change of settled_count_
  };
  std::vector<Lane> lanes_;
  std::size_t settled_count_ = 0;   // robots taking part whose front_ status is C or FULL
  std::size_t taking_part_ = 0;     // robots taking part (all of them without faults)
  std::vector<std::uint8_t> part_;  // (robots) takes part (PolicyContext::takes_part)
  // Stale publications: per robot a ring of its last `ring_` publications and their times.
  double stale_s_ = 0.0;
  std::size_t ring_ = 0;
  std::vector<Published> hist_pub_;  // (robots x ring_)
  std::vector<double> hist_t_;       // (robots x ring_) [s]
  std::vector<std::size_t> hist_n_;  // (robots) publications recorded so far

  // front_[r] = pub, keeps the ring and the settled count (settled_count_, or a lane's change
  // of it when `lane_settled` is given).
  void make_visible(std::size_t r, const Published& pub, double t, long* lane_settled = nullptr);
  // What sense() does once the capture's buffer is chosen, on the given scratch.
  void capture_into(std::size_t r, const PolicyContext& ctx, std::vector<Neighbour>& out,
                    std::vector<int>& ids, std::vector<Remembered>& fresh);
  // Algorithm 3 for robot r on `sensed` (update()'s body up to the publication); false when r
  // is outside the formation and publishes nothing.
  bool decide(int r, const PolicyContext& ctx, PolicyWriter& out,
              const std::vector<Neighbour>& sensed, Workspace& ws, DecisionCounts& counts);
  void start_robot(std::size_t r, const PolicyContext& ctx, PolicyWriter& out);
  const Published& seen(std::size_t k, double t) const;  // k's publication as seen at t
  void remember(std::vector<Neighbour>& out, std::size_t r, double t, const PolicyContext& ctx,
                std::vector<Remembered>& fresh);  // out (r's capture) += remembered neighbours
  void find_stopped(const PolicyContext& ctx);    // stopped_ and silent_'s capacity
  // With stopped robots: sets r's goal to `want` (p_des; p_clos outside the formation), or to
  // the way out of a pocket (pocket_exit, then way_round's legs) while r drives there.
  void drive_out_of_pockets(std::size_t r, Place want, Vec2 here,
                            std::span<const SilentDisc> silent, const FormationSpace& fs,
                            const SwarmState& state, PolicyWriter& out);
  // The stopped robots robot r senses (inside V_l), into silent_.
  std::span<const SilentDisc> sense_stopped(std::size_t r, const PolicyContext& ctx);
};

}  // namespace swarmform::local
