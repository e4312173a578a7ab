// One strict reader per scenario table (scenario_reader.hpp; format reference in
// experiments/README.md): [faults], [motion], [reorganise], [formation] and its shape keys,
// [simulation], [local], [rules], [policy] d-capt and plug-in keys, [report].
#include "scenario_reader.hpp"

#include "swarmform/experiments/scenario.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include "toml.hpp"

#include "swarmform/assignment/baseline.hpp"
#include "swarmform/assignment/optimal_policy.hpp"
#include "swarmform/core/rng.hpp"
#include "swarmform/core/seed_streams.hpp"

namespace swarmform::experiments::scenario_detail {

/// The [faults] table (core/faults.hpp; ranges in experiments/README.md "Fault injection").
void read_faults(const Reader& r, const SimulationParams& sim, FaultParams& f) {
  f.remove_fraction = r.number_or("remove_fraction", 0.0, 0.0, 1.0, false, true);
  f.stop_fraction = r.number_or("stop_fraction", 0.0, 0.0, 1.0, false, true);
  f.join_fraction = r.number_or("join_fraction", 0.0, 0.0, 1.0, false, true);
  f.dropout_probability = r.number_or("dropout_probability", 0.0, 0.0, 1.0, false, true);
  f.stale_delay_s = r.number_or("stale_delay_s", 0.0, 0.0, 60.0);
  // A fault time must fall inside the run: [0, simulation.time_limit_s).
  const double limit = sim.time_limit_s;
  f.remove_at_s = r.number_or("remove_at_s", 0.0, 0.0, limit, false, true);
  f.stop_at_s = r.number_or("stop_at_s", 0.0, 0.0, limit, false, true);
  f.join_at_s = r.number_or("join_at_s", 0.0, 0.0, limit, false, true);
  f.remove_at_convergence = r.boolean("remove_at_convergence").value_or(false);
  if (f.remove_at_convergence && r.has("remove_at_s"))
    r.fail(*r.node("remove_at_convergence"), "remove_at_convergence",
           "excludes faults.remove_at_s (remove either at a time or at the first convergence)");
  const double sum = f.remove_fraction + f.stop_fraction + f.join_fraction;
  if (!(sum < 1.0)) {
    std::ostringstream s;
    s.precision(10);
    s << "remove_fraction + stop_fraction + join_fraction = " << sum
      << ", allowed [0, 1) (at least one robot must stay unaffected)";
    const char* key = r.has("join_fraction") ? "join_fraction" : "stop_fraction";
    r.fail(*r.node(key), key, s.str());
  }
}

/// The [motion] table (core/motion.hpp; ranges in experiments/README.md "Moving formation").
/// After [simulation] and [faults]: the speeds are bounded by v_max, the motion by the time
/// limit, and robot faults exclude a motion.
void read_motion(const Reader& r, const SimulationParams& sim, const FormationDef& formation,
                 MotionParams& m) {
  const double v_max = sim.orca.max_speed_mps;
  const double limit = sim.time_limit_s;
  m.start_at_convergence = r.boolean("start_at_convergence").value_or(false);
  if (m.start_at_convergence && r.has("start_s"))
    r.fail(*r.node("start_at_convergence"), "start_at_convergence",
           "excludes motion.start_s (start either at a time or at the first convergence)");
  m.start_s = r.number_or("start_s", 0.0, 0.0, limit, false, true);
  if (const toml::array* a = r.array("waypoints")) {
    if (a->empty() || a->size() > 1000)
      r.fail(*a, "waypoints", "must hold [1, 1000] waypoints [x, y] [m]");
    for (const toml::node& e : *a) {
      const Vec2 p = r.vec2_of(e, "waypoints", 1e6);
      // A zero-length move does nothing; as with formation.path, it is taken for a typo.
      const Vec2 from = m.waypoints.empty() ? formation.origin : m.waypoints.back();
      if (!(abs(p - from) > 1e-9)) {
        std::ostringstream msg;
        msg.precision(10);
        msg << "waypoint " << m.waypoints.size() << " [" << p.x << ", " << p.y << "] equals ";
        if (m.waypoints.empty())
          msg << "o (formation.origin)";
        else
          msg << "the waypoint before it";
        msg << ": a zero-length move (allowed: each waypoint > 1e-9 m from the one before, the "
               "first from o)";
        r.fail(e, "waypoints", msg.str());
      }
      m.waypoints.push_back(p);
    }
  }
  const std::string speed_range =
      range_text(0.0, v_max, true, false) + " m/s (simulation.max_speed_mps, v_max)";
  if (const toml::node* n = r.node("speed_mps")) {
    if (m.waypoints.empty()) r.fail(*n, "speed_mps", "only allowed with motion.waypoints");
    if (const toml::array* a = n->as_array()) {
      if (a->size() != m.waypoints.size())
        r.fail(*n, "speed_mps",
               std::to_string(a->size()) + " speeds for " + std::to_string(m.waypoints.size()) +
                   " waypoints (allowed: one number for every segment, or one per waypoint)");
      for (const toml::node& e : *a) {
        const auto v = e.value<double>();
        if (!v || !(*v > 0.0 && *v <= v_max)) {
          std::ostringstream s;
          s.precision(10);
          s << "speed " << (v ? *v : NAN) << " is out of range, allowed " << speed_range;
          r.fail(e, "speed_mps", s.str());
        }
        m.speeds_mps.push_back(*v);
      }
    } else {
      // One range in every message, (0, v_max] (0 used to be reported against (0, 10^6]).
      const auto v = n->value<double>();
      if (!v) r.fail(*n, "speed_mps", "must be a number in " + speed_range);
      if (!(*v > 0.0 && *v <= v_max)) {
        std::ostringstream s;
        s.precision(10);
        s << "value " << *v << " is out of range, allowed " << speed_range;
        r.fail(*n, "speed_mps", s.str());
      }
      m.speeds_mps.assign(m.waypoints.size(), *v);
    }
  } else if (!m.waypoints.empty()) {
    r.fail_missing("speed_mps", "number or array of speeds in " + speed_range);
  }
  m.rotation_dps = r.number_or("rotation_dps", 0.0, -90.0, 90.0);
  m.duration_s = r.number_or("duration_s", 0.0, 0.0, limit);
  m.settle_threshold_m = r.number_or("settle_threshold_m", 0.2, 0.0, 100.0, true);
  if (!m.any()) r.fail_missing("waypoints", "waypoints or a non-zero rotation_dps");
  if (m.waypoints.empty() && !(m.duration_s > 0.0))
    r.fail_missing("duration_s", "a rotation alone needs a duration in (0, time_limit_s]");
  if (sim.faults.changes_robots())
    r.fail_at(r.line(), "waypoints",
              "a moving formation excludes faults that change the robots ([faults] "
              "remove/stop/join_fraction): allowed one or the other");
  const double length = m.duration(formation.origin);
  if (!m.start_at_convergence && !(m.start_s + length < limit)) {
    std::ostringstream s;
    s.precision(10);
    s << "the motion runs from " << m.start_s << " s for " << length
      << " s, past simulation.time_limit_s = " << limit << " s (allowed: ends before it)";
    r.fail_at(r.line(), r.has("duration_s") ? "duration_s" : "waypoints", s.str());
  }
}

/// The [reorganise] table (core/reorganise.hpp; experiments/README.md "Reorganisation"). After
/// [simulation], [faults], [motion] and [local]: the time is bounded by the time limit, the
/// new d by the local method's parameters, and a motion or robot faults exclude it.
void read_reorganise(const Reader& r, const Scenario& sc, ReorganiseParams& g) {
  g.at_convergence = r.boolean("at_convergence").value_or(false);
  if (g.at_convergence && r.has("at_s"))
    r.fail(*r.node("at_convergence"), "at_convergence",
           "excludes reorganise.at_s (change either at a time or at the first convergence)");
  g.at_s = r.number_or("at_s", 0.0, 0.0, sc.simulation.time_limit_s, false, true);
  g.columns = static_cast<int>(r.integer("columns", 1, 1000).value_or(0));
  g.spacing_m = r.number_or("spacing_m", 0.0, 0.0, 100.0, true);
  if (g.columns > 0 && sc.square_columns)
    r.fail(*r.node("columns"), "columns", "excludes formation.columns = \"square\"");
  // The shape keys through the formation's own reader, applied to the formation after the
  // new n_c and d (reorganised_formation() builds the same at run time).
  FormationDef after = sc.formation;
  if (g.columns > 0) after.columns = g.columns;
  if (g.spacing_m > 0.0) after.spacing_m = g.spacing_m;
  read_shape(r, after, sc.square_columns, " after the reorganisation");
  if (r.has("shape")) g.shape = after.shape;
  if (r.has("arc_radius_m")) g.arc_radius_m = after.arc_radius_m;
  if (r.has("wedge_angle_deg")) g.wedge_angle_deg = after.wedge_angle_deg;
  if (r.has("path")) g.path = after.path;
  if (!g.any())
    r.fail_missing("columns",
                   "columns, spacing_m and/or shape (or a shape's parameter): the new formation");
  const char* first = *std::find_if(std::begin(kReorganiseChanges), std::end(kReorganiseChanges),
                                    [&](const char* k) { return r.has(k); });
  if (sc.simulation.motion.any() || sc.simulation.faults.changes_robots())
    r.fail_at(r.line(), first,
              "a reorganisation excludes [motion] and faults that change the robots ([faults] "
              "remove/stop/join_fraction): allowed one of them");
  if (g.spacing_m > 0.0) {
    // As formation.spacing_m: below it no run could converge after the change.
    if (const std::string why = spacing_below_robots(g.spacing_m, sc.simulation); !why.empty())
      r.fail(*r.node("spacing_m"), "spacing_m", why);
    try {
      sc.local.validate(g.spacing_m);
    } catch (const std::invalid_argument& e) {
      r.fail(*r.node("spacing_m"), "spacing_m",
             std::string("the local method's parameters do not allow this d: ") + e.what());
    }
  }
}

void read_formation(const Reader& r, FormationDef& f, bool& square) {
  f.origin = r.vec2("origin").value_or(f.origin);
  if (auto b = r.vec2("column_dir")) {
    if (b->x == 0.0 && b->y == 0.0)
      r.fail(*r.node("column_dir"), "column_dir", "must be a non-zero vector");
    f.column_dir = *b;
  }
  f.spacing_m = r.number_or("spacing_m", f.spacing_m, 0.0, 100.0, true);
  // "square": n_c = ceil(sqrt(n)) per run (issue 10); `f.columns` then keeps the default and
  // Scenario::formation_for(n) supplies the run's value.
  const toml::node* c = r.node("columns");
  square = c && c->is_string();
  if (square) {
    if (c->value<std::string>().value_or("") != "square")
      r.fail(*c, "columns",
             "must be an integer in [1, 1000], got a string other than \"square\" (the "
             "only string allowed: n_c = ceil(sqrt(n)))");
  } else {
    f.columns = static_cast<int>(r.integer("columns", 1, 1000).value_or(f.columns));
  }
  read_shape(r, f, square, "");
}

/// The shape keys `shape`, `arc_radius_m`, `wedge_angle_deg` and `path` of [formation] or
/// [reorganise] (issue 13) into `f`, which holds the formation before them (n_c and d already
/// final: the arc radius's range depends on them). A shape's parameter is required when the
/// shape changes into it (the file's default is the column) and may be given only when the
/// resulting shape is its own; `what` tells which formation the message is about.
void read_shape(const Reader& r, FormationDef& f, bool square, const std::string& what) {
  const FormationShape before = f.shape;
  if (auto sh = r.string("shape", {"column", "arc", "wedge", "path"}))
    f.shape = parse_formation_shape(*sh);
  if (square && f.shape != FormationShape::Column)
    r.fail(*r.node("shape"), "shape",
           "columns = \"square\" needs shape \"column\" (allowed with arc, wedge and path: an "
           "integer columns in [1, 1000])");
  auto only_for = [&](const char* key, FormationShape needed) {
    if (r.has(key) && f.shape != needed)
      r.fail(*r.node(key), key,
             std::string("only allowed with shape = \"") + to_string(needed) + "\"" +
                 (what.empty()
                      ? ""
                      : std::string(" (the shape") + what + " is \"" + to_string(f.shape) + "\")"));
  };
  only_for("arc_radius_m", FormationShape::Arc);
  only_for("wedge_angle_deg", FormationShape::Wedge);
  only_for("path", FormationShape::Path);
  const bool changed = f.shape != before;
  if (f.shape == FormationShape::Arc && (changed || r.has("arc_radius_m"))) {
    // Inner column radius R - (n_c - 1) d / 2 >= d / 2, or its neighbouring places are closer
    // than d.
    const double lo = 0.5 * f.columns * f.spacing_m;
    if (!r.has("arc_radius_m"))
      r.fail_missing("arc_radius_m", "number in [n_c d / 2, 1e9] m for shape \"arc\"");
    f.arc_radius_m = *r.number("arc_radius_m", lo, 1e9);
  }
  if (f.shape == FormationShape::Wedge && (changed || r.has("wedge_angle_deg"))) {
    // Given, as the issue asks (and no default: with the default V_s = 1.4 d a wedge needs
    // alpha >= 91.2 deg for its rows, d / sin(alpha / 2) apart, to stay inside V_s).
    if (!r.has("wedge_angle_deg"))
      r.fail_missing("wedge_angle_deg", "number in [1, 180] deg for shape \"wedge\"");
    f.wedge_angle_deg = *r.number("wedge_angle_deg", 1.0, 180.0);
  }
  if (f.shape == FormationShape::Path && (changed || r.has("path"))) {
    // The path's first point is o and its first segment b1: origin and column_dir would say it
    // twice, so they are refused rather than silently overridden.
    for (const char* key : {"origin", "column_dir"})
      if (r.has(key))
        r.fail(*r.node(key), key,
               "not allowed with shape = \"path\" (o is the first point of formation.path, b1 "
               "the direction of its first segment)");
    const toml::array* a = r.array("path");
    if (!a) r.fail_missing("path", "array of 2 to 1000 waypoints [x, y] [m] for shape \"path\"");
    if (a->size() < 2 || a->size() > 1000)
      r.fail(*a, "path",
             "has " + std::to_string(a->size()) +
                 " points (allowed: 2 to 1000 waypoints [x, y] [m], one segment or more)");
    f.path.clear();
    for (const toml::node& e : *a) {
      const Vec2 p = r.vec2_of(e, "path", 1e6);
      if (!f.path.empty() && !(abs(p - f.path.back()) > 1e-9)) {
        std::ostringstream m;
        m.precision(10);
        m << "segment " << f.path.size() - 1 << " from [" << f.path.back().x << ", "
          << f.path.back().y << "] to [" << p.x << ", " << p.y
          << "] has zero length (allowed: consecutive points > 1e-9 m apart)";
        r.fail(e, "path", m.str());
      }
      f.path.push_back(p);
    }
    f.origin = f.path[0];
    f.column_dir = f.path[1] - f.path[0];
  }
  // Rounded path corners ([formation] only: a [reorganise] into a path keeps the formation's
  // corners, which are sharp unless the formation is a path itself; its reader has no such key).
  if (r.has("path_corner_radius_m")) {
    only_for("path_corner_radius_m", FormationShape::Path);
    const double lo = 0.5 * (f.columns + 1) * f.spacing_m;
    const double v = *r.number("path_corner_radius_m", 0.0, 1e9);
    if (v != 0.0 && v < lo) {
      std::ostringstream m;
      m.precision(10);
      m << "value " << v << " is out of range, allowed 0 (sharp corners) or [" << lo
        << ", 1e9] m ((n_c + 1) d / 2: the inner column's radius must be at least d)";
      r.fail(*r.node("path_corner_radius_m"), "path_corner_radius_m", m.str());
    }
    f.path_corner_radius_m = v;
  }
}

void read_simulation(const Reader& r, SimulationParams& p) {
  p.physics_rate_hz = r.number_or("physics_rate_hz", p.physics_rate_hz, 10, 10000);
  p.update_period_s = r.number_or("update_period_s", p.update_period_s, 0, 10, true);
  p.sensing_period_s = r.number_or("sensing_period_s", p.sensing_period_s, 0, 10, true);
  p.robot_radius_m = r.number_or("robot_radius_m", p.robot_radius_m, 0, 10, true);
  p.time_limit_s = r.number_or("time_limit_s", p.time_limit_s, 0, 1e5, true);
  p.orca_neighbour_distance_m =
      r.number_or("orca_neighbour_distance_m", p.orca_neighbour_distance_m, 0, 100, true);
  p.orca_max_neighbours =
      static_cast<int>(r.integer("orca_max_neighbours", 1, 1000).value_or(p.orca_max_neighbours));
  p.verlet_skin_m = r.number_or("verlet_skin_m", p.verlet_skin_m, 0, 10, true);
  p.physics.overlap_tolerance_m =
      r.number_or("overlap_tolerance_m", p.physics.overlap_tolerance_m, 0, 0.01, true);
  p.physics.max_iterations =
      static_cast<int>(r.integer("overlap_max_sweeps", 1, 1000).value_or(p.physics.max_iterations));
  if (auto b = r.string("neighbour_backend", {"grid", "cgal"}))
    p.neighbour_backend = parse_neighbour_backend(*b);
  p.orca.time_horizon_s = r.number_or("time_horizon_s", p.orca.time_horizon_s, 0, 100, true);
  p.orca.max_speed_mps = r.number_or("max_speed_mps", p.orca.max_speed_mps, 0, 100, true);
  p.drive.preferred_speed_mps =
      r.number_or("preferred_speed_mps", p.drive.preferred_speed_mps, 0, 100, true);
  p.drive.slowdown_distance_m =
      r.number_or("slowdown_distance_m", p.drive.slowdown_distance_m, 0, 100, true);
  p.drive.orientation_time_s =
      r.number_or("orientation_time_s", p.drive.orientation_time_s, 0, 100, true);
  p.drive.max_angular_speed_rps =
      r.number_or("max_angular_speed_rps", p.drive.max_angular_speed_rps, 0, 100, true);
  p.convergence.epsilon_m =
      r.number_or("convergence_epsilon_m", p.convergence.epsilon_m, 0, 1, true);
  p.convergence.hold_s = r.number_or("convergence_hold_s", p.convergence.hold_s, 0, 100);
  p.convergence.stall_window_s =
      r.number_or("stall_window_s", p.convergence.stall_window_s, 0, 1e5, true);
  p.convergence.still_m = r.number_or("stall_distance_m", p.convergence.still_m, 0, 1, true);
  if (p.drive.preferred_speed_mps > p.orca.max_speed_mps)
    r.fail_at(r.line(), "preferred_speed_mps", "must not exceed max_speed_mps (V <= v_max)");
}

void read_local(const Reader& r, local::LocalParams& p) {
  p.vision_short_d = r.number_or("vision_short_d", p.vision_short_d, 1.0, 1.5, true, true);
  p.vision_large_d = r.number_or("vision_large_d", p.vision_large_d, 1.0, 2.0, true, true);
  if (p.vision_large_d < p.vision_short_d)
    r.fail_at(r.line(), "vision_large_d", "must be >= vision_short_d (Eq. 2.4: V_s <= V_l < 2 d)");
  p.improve_distance_d = r.number_or("improve_distance_d", p.improve_distance_d, 0, 10, true);
  p.delay_full_s = r.number_or("delay_full_s", p.delay_full_s, 0, 100);
  p.delay_unsure_s = r.number_or("delay_unsure_s", p.delay_unsure_s, 0, 100);
  p.delay_strategy_s = r.number_or("delay_strategy_s", p.delay_strategy_s, 0, 100);
  p.delay_indicator_s = r.number_or("delay_indicator_s", p.delay_indicator_s, 0, 100);
  p.reached_m = r.number_or("reached_m", p.reached_m, 0, 10, true);
  p.goal_hold_s = r.number_or("goal_hold_s", p.goal_hold_s, 0, 10);
  p.middle_column_tiebreak = r.boolean("middle_column_tiebreak").value_or(p.middle_column_tiebreak);
  p.observation_memory_s = r.number_or("observation_memory_s", p.observation_memory_s, 0, 10);
  p.avoid_stopped_robots = r.boolean("avoid_stopped_robots").value_or(p.avoid_stopped_robots);
  p.keep_neighbours_in_range =
      r.boolean("keep_neighbours_in_range").value_or(p.keep_neighbours_in_range);
  p.lost_sight_probability =
      r.number_or("lost_sight_probability", p.lost_sight_probability, 0, 0.5);
}

// [rules]: the profile first, then the single choices (README "Rules profiles").
void read_rules(const Reader& r, RulesSpec& rules, bool& last_row_explicit) {
  auto choice = [&](const char* key) -> std::optional<RuleChoice> {
    if (auto v = r.string(key, {"text", "engine"})) return parse_rule_choice(*v);
    return std::nullopt;
  };
  const RuleChoice profile = choice("profile").value_or(rules.profile);
  rules.profile = profile;
  rules.contested = choice("contested").value_or(profile);
  rules.turn_in_place = choice("turn_in_place").value_or(profile);
  rules.infeasible_orca = choice("infeasible_orca").value_or(profile);
  rules.end_test = choice("end_test").value_or(profile);
  last_row_explicit = r.has("optimal_last_row");
  rules.optimal_last_row = choice("optimal_last_row").value_or(profile);
  rules.velocity_set = choice("velocity_set").value_or(profile);
  // Not part of either profile (measured, not adopted): today's behaviour unless asked for.
  rules.orca_velocities = choice("orca_velocities").value_or(RuleChoice::Text);
  rules.update_phase = choice("update_phase").value_or(RuleChoice::Text);
  rules.contact_response = choice("contact_response").value_or(RuleChoice::Text);
  rules.link_reset = choice("link_reset").value_or(RuleChoice::Text);
  rules.strategy_update = choice("strategy_update").value_or(RuleChoice::Text);
}

// kind = "d-capt": D-CAPT (solvers/dcapt), a table of the published interface linked in, run
// as a plug-in without a library ("builtin:d-capt", policy_library.hpp). Its keys are checked
// here, with file and line, and handed to it as the interface's options; the policy checks
// them again (DcaptOptions::parse). The goal set follows the optimal baseline's places.
void read_dcapt(const Reader& r, bool on, Scenario& sc) {
  for (const char* key : {"range_m", "update_rate_hz", "initial"})
    if (r.has(key) && !on) r.fail(*r.node(key), key, "allowed only with kind = \"d-capt\"");
  if (!on) return;
  for (const char* k : {"library", "options"})
    if (r.has(k)) r.fail(*r.node(k), k, "only with kind = \"plugin\"");
  sc.policy = PolicyKind::Plugin;
  sc.plugin.library = sc.plugin.path = std::string(kBuiltinPolicyPrefix) + "d-capt";
  const auto text = [](double x) {
    char b[64];
    const auto res = std::to_chars(b, b + sizeof b, x);  // shortest exact text
    return std::string(b, res.ptr);
  };
  if (auto h = r.number("range_m", 0.0, 1000.0)) sc.plugin.options.emplace_back("range_m", text(*h));
  // At most f_update: a robot offers trades only at its update instants.
  const double f_update = 1.0 / sc.simulation.update_period_s;
  if (auto f = r.number("update_rate_hz", 0.0, f_update, true))
    sc.plugin.options.emplace_back("update_rate_hz", text(*f));
  sc.plugin.options.emplace_back("initial",
                                 r.string("initial", {"shuffled", "id"}).value_or("shuffled"));
}

void read_plugin(const Reader& r, const toml::table* t, Scenario& sc) {
  (void)t;
  if (sc.policy != PolicyKind::Plugin) {
    for (const char* k : {"library", "options"})
      if (r.has(k)) r.fail(*r.node(k), k, "only with kind = \"plugin\"");
    return;
  }
  const std::optional<std::string> lib = r.string("library");
  if (!lib)
    r.fail_missing("library", "the policy library's path, relative to the scenario file");
  if (lib->empty() || lib->find('\0') != std::string::npos)
    r.fail(*r.node("library"), "library", "must be a path to a shared library, got \"\"");
  sc.plugin.library = *lib;
  std::filesystem::path p(*lib);
  if (p.is_relative() && r.file().rfind("builtin:", 0) != 0)
    p = std::filesystem::path(r.file()).parent_path() / p;
  sc.plugin.path = p.lexically_normal().string();
  if (const toml::node* o = r.node("options")) {
    const toml::table* ot = o->as_table();
    if (!ot) r.fail(*o, "options", "must be a table ([policy.options]), got " + type_name(*o));
    for (auto&& [k, v] : *ot) {
      const std::string key(k.str());
      std::string text;
      if (const auto* str = v.as_string()) {
        text = str->get();
      } else if (const auto* i = v.as_integer()) {
        text = std::to_string(i->get());
      } else if (const auto* f = v.as_floating_point()) {
        char b[64];
        const auto res = std::to_chars(b, b + sizeof b, f->get());  // shortest exact text
        text.assign(b, res.ptr);
      } else if (const auto* bo = v.as_boolean()) {
        text = bo->get() ? "true" : "false";
      } else {
        r.fail(v, "options." + key, "must be a string, number or boolean, got " + type_name(v));
      }
      sc.plugin.options.emplace_back(key, std::move(text));
    }
  }
}

ReportSpec read_report(const Reader& r) {
  ReportSpec rep;
  const std::string table = r.string("table", {"none", "3.1", "3.2"}).value_or("none");
  rep.table = table == "3.1"   ? ReportTable::Table31
              : table == "3.2" ? ReportTable::Table32
                               : ReportTable::None;
  rep.order = static_cast<int>(r.integer("order", -1000000, 1000000).value_or(0));
  for (const char* k : {"thesis_optimal_s", "thesis_avg_s", "thesis_sd_s", "thesis_ratio"})
    if (r.has(k) && rep.table != ReportTable::Table31)
      r.fail(*r.node(k), k, "only allowed with table = \"3.1\"");
  if (r.has("bins") && rep.table != ReportTable::Table32)
    r.fail(*r.node("bins"), "bins", "only allowed with table = \"3.2\"");
  rep.thesis_level.optimal_s = r.number_or("thesis_optimal_s", reports::kUndefined, 0, 1e5);
  rep.thesis_level.avg_s = r.number_or("thesis_avg_s", reports::kUndefined, 0, 1e5);
  rep.thesis_level.sd_s = r.number_or("thesis_sd_s", reports::kUndefined, 0, 1e5);
  rep.thesis_level.ratio = r.number_or("thesis_ratio", reports::kUndefined, 0, 1e5);
  for (const toml::table* t : r.tables("bins")) {
    Reader rr(*t, r.full("bins"), r.file(),
              {"label", "min", "max", "thesis_tests", "thesis_p10", "thesis_p25", "thesis_median",
               "thesis_p75", "thesis_p90", "thesis_avg"});
    reports::BinSpec b;
    const auto label = rr.string("label");
    if (!label) rr.fail_missing("label", "string, e.g. \"up to 40\"");
    b.label = *label;
    const auto mn = rr.integer("min", 1, 100000), mx = rr.integer("max", 1, 100000);
    if (!mn || !mx) rr.fail_missing(!mn ? "min" : "max", "integer robot count in [1, 100000]");
    if (*mx < *mn) rr.fail(*rr.node("max"), "max", "must be >= min");
    b.min_robots = static_cast<int>(*mn);
    b.max_robots = static_cast<int>(*mx);
    b.thesis.tests = static_cast<int>(rr.integer("thesis_tests", 0, 1000000).value_or(-1));
    b.thesis.p10 = rr.number_or("thesis_p10", reports::kUndefined, 0, 1e5);
    b.thesis.p25 = rr.number_or("thesis_p25", reports::kUndefined, 0, 1e5);
    b.thesis.median = rr.number_or("thesis_median", reports::kUndefined, 0, 1e5);
    b.thesis.p75 = rr.number_or("thesis_p75", reports::kUndefined, 0, 1e5);
    b.thesis.p90 = rr.number_or("thesis_p90", reports::kUndefined, 0, 1e5);
    b.thesis.avg = rr.number_or("thesis_avg", reports::kUndefined, 0, 1e5);
    rep.bins.push_back(b);
  }
  return rep;
}

}  // namespace swarmform::experiments::scenario_detail
