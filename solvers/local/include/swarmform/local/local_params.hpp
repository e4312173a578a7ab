#pragma once
/// \file local_params.hpp
/// Parameters of the local method (thesis Table 2.1), thesis values as defaults.
///
/// Distances are given as multiples of the formation spacing d so that one parameter set
/// serves every formation; `validate(d)` checks them against Eq. 2.4 for a concrete d.
/// Delays are in seconds of simulated time.
#include "swarmform/core/rule_choice.hpp"

namespace swarmform::local {

/// Tunables of the local method. Defaults equal Table 2.1 of the thesis.
struct LocalParams {
  double vision_short_d = 1.4;  ///< V_s / d: short vision radius, Eq. 2.4: 1 < V_s/d < 1.5
  double vision_large_d = 1.9;  ///< V_l / d: large vision radius, Eq. 2.4: V_s/d <= V_l/d < 2
  double improve_distance_d =
      0.9;  ///< D_I / d: p_des must be closer than this to look for p_impr (Eq. 2.8), (0, 10]
  double delay_full_s =
      2.8;  ///< d_F: a FULL status must see another status this long uninterrupted [s], >= 0
  double delay_unsure_s = 1.2;  ///< d_U: minimum time on a U status before a C status [s], >= 0
  double delay_strategy_s =
      0.1;  ///< d_M: wish against the movement strategy must last this long [s], >= 0
  double delay_indicator_s =
      0.2;  ///< d_B: B_left/B_right false -> true must hold this long [s], >= 0
  /// Distance to p_des counted as "reached" in Algorithm 2 [m], (0, d/2). The thesis engine's
  /// 10 cm (squared distance < 100 cm^2); equal to the convergence epsilon.
  double reached_m = 0.1;
  /// Tolerance added to elapsed time when comparing with a delay [s], [0, 0.01]; absorbs the
  /// rounding of instants phase + k * period so a delay of one period takes one period.
  double delay_tolerance_s = 1e-6;
  /// Not in the thesis: hold of a returning goal [s], [0, 10]. A robot that has
  /// stood still (moved less than 1 cm) since it adopted its p_des does not return to the
  /// p_des before it until it has held the current one this long. Breaks the goal cycles in
  /// which a group of robots turns in place for ever (each goal flips back before the drive
  /// has turned far enough to drive; the thesis's engine escapes them through its drifting
  /// timer phases). 0 = off: Algorithm 3 alone, bit for bit.
  double goal_hold_s = 0.5;
  /// Algorithm 4's neighbour-invariant comparisons. Text: contested when i_top >= i, when a
  /// dominant Left-link has j_left > j, or a dominant Right-link has j_right < j (as printed).
  /// Engine: i_top > i, j_left >= j, j_right <= j (houskan/swarm `IsLocationConflicted`).
  RuleChoice contested = RuleChoice::Text;
  /// When a robot's links (Algorithm 1) are dropped. Text (Algorithm 3 line 1 as printed): a
  /// link lasts until its robot leaves V_s or fails Eq. 2.6. Engine (houskan/swarm
  /// `UpdateGoalLocation`, as written): at every update a Top/Down link is also dropped unless
  /// its robot's published p_des is in R's p_des row, a Left/Right link unless it is in R's
  /// p_des column (the axes look swapped, so nearly every link is dropped), and the links are
  /// made again from the capture, which then needs the other robot's consent (Algorithm 1 with
  /// no own link). O(1) per link.
  RuleChoice link_reset = RuleChoice::Text;
  /// When the movement strategy M (Eq. 2.8) is set. Text: when a side place is adopted (M is
  /// "the last action taken"). Engine (houskan/swarm `GetImprovedLocation`): when a side place
  /// is proposed, before Algorithm 4 checks it; the d_M timer is reset only when the side of
  /// M is wished or the other side is taken (not when the wish lapses), and d_M is waived when
  /// the other side is free (B_left / B_right) and the Down-link makes space (status C).
  RuleChoice strategy_update = RuleChoice::Text;
  /// Tie-break of Eq. 2.5 for two robots whose closest places are both in the middle column
  /// and that see each other sideways: Eq. 2.5 makes each dominate the other (the middle column
  /// is dominated by Left and Right), which can lock the pair into swapping goals for ever
  /// (solvers/local/README.md, interpretation 14). True: only the one nearer the front
  /// (smaller row coordinate i; then the smaller id) dominates. False: the literal, mutual rule.
  bool middle_column_tiebreak = true;
  /// Not in the thesis (for lossy sensing): a neighbour missing from a sensing
  /// instant is kept, as last observed, if it was observed within this many seconds [s],
  /// [0, 10]. 0 (the default, the thesis's method): every instant uses only what it observed.
  double observation_memory_s = 0.0;
  /// Not in the thesis (for lossy sensing): true (the default) keeps a neighbour
  /// missing from a sensing instant, as last observed, while it cannot have left V_l since:
  /// R's distance now to where it was observed, plus v_max x the time since, is below V_l (it
  /// is there; only its observation was lost).
  /// Acts only in runs with `faults.dropout_probability` > 0: otherwise no neighbour inside
  /// V_l goes unobserved, and either value is the thesis's method bit for bit. False: only
  /// `observation_memory_s` keeps anything.
  bool keep_neighbours_in_range = true;
  /// Not in the thesis (for lossy sensing): a neighbour missing from a sensing
  /// instant, and no longer certain to be in V_l (`keep_neighbours_in_range`), is still kept,
  /// as last observed, while it is likely to be there: while `p^k` stays above this value,
  /// p the observation loss rate R has measured itself (of the neighbours certain to be in
  /// V_l, the fraction it did not observe) and k the sensing instants since the neighbour was
  /// last observed. The chance that a neighbour still there goes unseen k instants in a row
  /// is p^k; below this value R takes it as gone. [0, 0.5]; 0 turns it off; default 1e-3
  /// (p = 0.8: kept up to 3.0 s; p = 0.5: 0.9 s; p = 0.1: 0.2 s). Not sound: a neighbour
  /// that did leave is kept until then. Acts only with `keep_neighbours_in_range` in runs with
  /// `faults.dropout_probability` > 0 (without dropout R measures p = 0 and keeps nothing).
  double lost_sight_probability = 1e-3;
  /// Not in the thesis (robots stopped by a fault): true (the default) senses a
  /// stopped robot as a disc that publishes nothing, and a place it blocks is taken
  /// (rules.hpp `update_goal`); false: a stopped robot is not sensed at all (the previous
  /// behaviour). Acts only in runs with `faults.stop_fraction` > 0: without stopped robots
  /// either value is the thesis's method, bit for bit.
  bool avoid_stopped_robots = true;
  /// Not in the thesis (policy.kind = "local-crowd"): the crowd rules of rules.hpp
  /// (`backup` inwards beside the formation; crowd pressure and `crowd_slide`;
  /// `crossing_claim`), for crowds the border columns alone would carry down (thesis section
  /// 3.3, level 5; solvers/local/README.md "local-crowd"). False (the default): the thesis's
  /// method.
  bool crowd = false;

  /// Throws std::invalid_argument naming the field and its allowed range when a value is out
  /// of range or NaN; `spacing_m` is the formation spacing d [m] (> 0).
  void validate(double spacing_m) const;
  /// V_s [m] for spacing d.
  double vision_short_m(double spacing_m) const { return vision_short_d * spacing_m; }
  /// V_l [m] for spacing d.
  double vision_large_m(double spacing_m) const { return vision_large_d * spacing_m; }
};

}  // namespace swarmform::local
