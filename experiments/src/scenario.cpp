// Strict TOML parsing of scenario files (scenario.hpp, format reference in
// experiments/README.md). Design: every table is read through a `Reader` that first rejects
// keys it does not know (naming the allowed ones), then reads each value with its type and
// range; every message starts with "FILE:LINE: key 'table.key':". This file holds the entry
// points, the top-level table and the checks of the TOML text before toml++ sees it; the
// Reader is in scenario_reader.hpp, the per-table readers in scenario_tables.cpp, the [robots]
// generators in scenario_generators.cpp and the checks across tables in scenario_checks.cpp.
// toml++ is used only by these files (and by initial_configuration.cpp to name a region's line
// in an error).
#include "swarmform/experiments/scenario.hpp"

#include "scenario_reader.hpp"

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

namespace swarmform::experiments {

const char* to_string(PolicyKind kind) {
  switch (kind) {
    case PolicyKind::Local:
      return "local";
    case PolicyKind::Optimal:
      return "optimal";
    case PolicyKind::Plugin:
      return "plugin";
  }
  return "local";
}

const char* to_string(Pairing pairing) {
  switch (pairing) {
    case Pairing::None:
      return "none";
    case Pairing::Reference:
      return "reference";
    case Pairing::Paired:
      return "paired";
  }
  return "none";
}

namespace {
using namespace scenario_detail;

Scenario parse_table(const toml::table& root, const std::string& text, const std::string& source) {
  Scenario sc;
  sc.source = source;
  sc.text = text;
  Reader top(
      root, "", source,
      {"name", "description", "reproduce", "formation", "robots", "policy", "local", "rules",
       "simulation", "faults", "motion", "reorganise", "runs", "report", "calibration", "sweep"});
  const auto name = top.string("name");
  if (!name) top.fail_missing("name", "string of [a-z0-9_-]");
  if (name->empty() || !std::all_of(name->begin(), name->end(), [](char c) {
        return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-' || c == '_' || c == '.';
      }))
    top.fail(*top.node("name"), "name", "must be non-empty and use only [a-z0-9_.-]");
  sc.name = *name;
  sc.description = top.string("description").value_or("");
  sc.in_reproduce = top.boolean("reproduce").value_or(false);

  if (const toml::table* t = top.table("formation"))
    read_formation(Reader(*t, "formation", source,
                          {"origin", "column_dir", "spacing_m", "columns", "shape", "arc_radius_m",
                           "wedge_angle_deg", "path", "path_corner_radius_m"}),
                   sc.formation, sc.square_columns);
  if (const toml::table* t = top.table("simulation"))
    read_simulation(
        Reader(*t, "simulation", source,
               {"physics_rate_hz",     "update_period_s",       "sensing_period_s",
                "robot_radius_m",      "time_limit_s",          "orca_neighbour_distance_m",
                "orca_max_neighbours", "verlet_skin_m",         "overlap_tolerance_m",
                "overlap_max_sweeps",  "neighbour_backend",     "time_horizon_s",
                "max_speed_mps",       "preferred_speed_mps",   "slowdown_distance_m",
                "orientation_time_s",  "max_angular_speed_rps", "convergence_epsilon_m",
                "convergence_hold_s",  "stall_window_s",        "stall_distance_m"}),
        sc.simulation);
  if (const toml::table* t = top.table("faults"))  // after [simulation]: needs time_limit_s
    read_faults(
        Reader(*t, "faults", source,
               {"remove_fraction", "remove_at_s", "remove_at_convergence", "stop_fraction",
                "stop_at_s", "join_fraction", "join_at_s", "dropout_probability", "stale_delay_s"}),
        sc.simulation, sc.simulation.faults);
  if (const toml::table* t = top.table("motion"))  // after [simulation] and [faults]
    read_motion(Reader(*t, "motion", source,
                       {"start_s", "start_at_convergence", "waypoints", "speed_mps", "rotation_dps",
                        "duration_s", "settle_threshold_m"}),
                sc.simulation, sc.formation, sc.simulation.motion);
  if (const toml::table* t = top.table("local"))
    read_local(Reader(*t, "local", source,
                      {"vision_short_d", "vision_large_d", "improve_distance_d", "delay_full_s",
                       "delay_unsure_s", "delay_strategy_s", "delay_indicator_s", "reached_m",
                       "middle_column_tiebreak", "observation_memory_s", "avoid_stopped_robots",
                       "keep_neighbours_in_range", "lost_sight_probability", "goal_hold_s"}),
               sc.local);
  if (const toml::table* t = top.table("reorganise"))  // after [local]: checks the new d
    read_reorganise(Reader(*t, "reorganise", source,
                           {"at_s", "at_convergence", "columns", "spacing_m", "shape",
                            "arc_radius_m", "wedge_angle_deg", "path"}),
                    sc, sc.simulation.reorganise);
  bool last_row_explicit = false;
  if (const toml::table* t = top.table("rules"))
    read_rules(Reader(*t, "rules", source,
                      {"profile", "contested", "turn_in_place", "infeasible_orca", "end_test",
                       "optimal_last_row", "velocity_set", "orca_velocities", "update_phase",
                       "contact_response", "link_reset", "strategy_update"}),
               sc.rules, last_row_explicit);
  else
    sc.rules = RulesSpec{};
  sc.local.contested = sc.rules.contested;
  sc.local.link_reset = sc.rules.link_reset;
  sc.local.strategy_update = sc.rules.strategy_update;
  sc.simulation.drive.turn_in_place = sc.rules.turn_in_place;
  sc.simulation.orca.infeasible = sc.rules.infeasible_orca;
  sc.simulation.orca.velocity_set = sc.rules.velocity_set;
  sc.simulation.orca.velocities = sc.rules.orca_velocities;
  sc.simulation.update_phase = sc.rules.update_phase;
  sc.simulation.contact_response = sc.rules.contact_response;
  sc.simulation.convergence.end_test = sc.rules.end_test;
  const toml::table* robots = top.table("robots");
  if (!robots) top.fail_missing("robots", "[robots] table");
  read_robots(Reader(*robots, "robots", source,
                     {"generator", "count", "min_separation_m", "heading_rad", "heading_draw",
                      "layout_seed",
                      "positions", "region", "radius_min_m", "radius_max_m", "centre", "strata",
                      "fit_radius", "uniform_area"}),
              sc);
  if (const toml::table* t = top.table("policy")) {
    Reader r(*t, "policy", source,
             {"kind", "baseline", "pairing", "engine", "library", "options", "range_m",
              "update_rate_hz", "initial"});
    const std::string kind =
        r.string("kind", {"local", "local-crowd", "optimal", "plugin", "d-capt"}).value_or("local");
    sc.policy = kind == "optimal"  ? PolicyKind::Optimal
                : kind == "plugin" ? PolicyKind::Plugin
                                   : PolicyKind::Local;
    read_plugin(r, t, sc);
    read_dcapt(r, kind == "d-capt", sc);
    // local-crowd: the local method with the crowd rule (LocalParams::crowd); its
    // records are the local method's ("local"), the scenario and its manifest say which.
    sc.local.crowd = kind == "local-crowd";
    sc.baseline = r.string("baseline", {"row-major", "last-row-free", "bottleneck", "centred"})
                      .value_or("row-major");
    if (last_row_explicit && sc.rules.optimal_last_row == RuleChoice::Engine && r.has("baseline") &&
        sc.baseline != "row-major" && sc.baseline != "centred")
      r.fail(*r.node("baseline"), "baseline",
             "conflicts with rules.optimal_last_row = \"engine\" (the \"centred\" baseline); "
             "allowed with it: \"row-major\" or \"centred\"");
    sc.engine = r.string("engine", {"exact", "glpk"}).value_or("exact");
    const std::string p = r.string("pairing", {"none", "reference", "paired"}).value_or("paired");
    sc.pairing = p == "none"        ? Pairing::None
                 : p == "reference" ? Pairing::Reference
                                    : Pairing::Paired;
    if (sc.policy == PolicyKind::Optimal && sc.pairing != Pairing::None && r.has("pairing"))
      r.fail(*r.node("pairing"), "pairing", "must be \"none\" when kind = \"optimal\"");
  }
  if (sc.policy == PolicyKind::Optimal) sc.pairing = Pairing::None;
  // The engine's optimal baseline centres a partial last row; it replaces the thesis's
  // row-major places only (an explicitly chosen other baseline is kept).
  if (sc.rules.optimal_last_row == RuleChoice::Engine && sc.baseline == "row-major") {
    sc.baseline = "centred";
    // Records say "centred": say why, where users read them (issue 37).
    const toml::table* pt = top.table("policy");
    const bool said = pt && pt->contains("baseline");
    sc.baseline_note = std::string("baseline \"centred\" where the file ") +
                       (said ? "says \"row-major\"" : "leaves the default \"row-major\"") +
                       ": the engine rules profile (rules.optimal_last_row = \"engine\") centres "
                       "a partial last row of the optimal places, as the thesis's engine does; "
                       "`--rules text` or rules.optimal_last_row = \"text\" keeps row-major";
  }
  // d-capt trades among the optimal baseline's places where those are one of its two square
  // sets (row-major, centred), else among the row-major ones.
  if (sc.plugin.path == std::string(kBuiltinPolicyPrefix) + "d-capt")
    sc.plugin.options.emplace_back("last_row", sc.baseline == "centred" ? "centred" : "row-major");
  // Issue 36: the optimal policy's assignment is bounded like `swarmform assign`'s: a stored
  // cost matrix (glpk, bottleneck) at 20,000 robots took 3.7 GB, then bad_alloc. Exact and
  // sparse need O(n) (the policy solves exact with sparse from kSparseFromRobots robots).
  if (const toml::table* t = top.table("policy");
      t && (sc.policy == PolicyKind::Optimal || sc.pairing != Pairing::None)) {
    long most = sc.robots.count;
    if (sc.robots.generator == GeneratorKind::Explicit)
      most = static_cast<long>(sc.robots.positions.size());
    for (const CountStratum& st : sc.robots.strata) most = std::max<long>(most, st.max_robots);
    const auto baseline = assignment::parse_baseline(sc.baseline);
    const auto n = static_cast<std::size_t>(std::max(most, 0L));
    const auto engine = assignment::policy_engine(assignment::parse_engine(sc.engine), baseline, n);
    if (const double bytes =
            assignment::estimated_assignment_bytes(n, sc.formation.columns, baseline, engine);
        bytes > assignment::kAssignmentMemoryLimitBytes) {
      Reader r(*t, "policy", source,
               {"kind", "baseline", "pairing", "engine", "library", "options", "range_m",
                "update_rate_hz", "initial"});
      const char* key = r.has("engine") && sc.engine == "glpk" ? "engine" : "baseline";
      std::ostringstream m;
      m.setf(std::ios::fixed);
      m.precision(1);
      m << "the optimal policy's assignment of " << most << " robots needs about "
        << bytes / (1024.0 * 1024 * 1024) << " GiB with engine " << assignment::to_string(engine)
        << " and baseline " << sc.baseline << ", more than the limit of "
        << assignment::kAssignmentMemoryLimitBytes / (1024.0 * 1024 * 1024)
        << " GiB (engine \"exact\" with a baseline other than \"bottleneck\" needs O(n))";
      if (r.has(key)) r.fail(*r.node(key), key, m.str());
      r.fail(*t, key, m.str());
    }
  }

  const int strata_runs = [&] {  // <= kMaxRuns, checked stratum by stratum in read_robots
    int s = 0;
    for (const auto& st : sc.robots.strata) s += st.runs;
    return s;
  }();
  if (const toml::table* t = top.table("runs")) {
    Reader r(*t, "runs", source, {"count", "quick", "seed", "seed_name"});
    if (auto c = r.integer("count", 1, kMaxRuns)) {
      if (strata_runs > 0 && *c != strata_runs)
        r.fail(*r.node("count"), "count",
               "must equal the sum of robots.strata runs (" + std::to_string(strata_runs) + ")");
      sc.runs = static_cast<int>(*c);
    }
    if (strata_runs > 0) sc.runs = strata_runs;
    if (strata_runs > 0 && r.has("quick"))
      r.fail(*r.node("quick"), "quick", "not allowed with robots.strata (set quick per stratum)");
    sc.quick_runs = static_cast<int>(r.integer("quick", 0, sc.runs).value_or(std::min(sc.runs, 1)));
    sc.seed = static_cast<std::uint64_t>(r.integer("seed", 0, INT64_MAX).value_or(0));
    if (r.has("seed_name")) {
      sc.seed_name = r.string("seed_name").value_or("");
      if (sc.seed_name.empty() || sc.seed_name.size() > 200)
        r.fail(*r.node("seed_name"), "seed_name", "must be a scenario name of 1 to 200 characters");
    }
  } else if (strata_runs > 0) {
    sc.runs = strata_runs;
  }
  if (const toml::table* t = top.table("report"))
    sc.report = read_report(Reader(*t, "report", source,
                                   {"table", "order", "thesis_optimal_s", "thesis_avg_s",
                                    "thesis_sd_s", "thesis_ratio", "bins"}));
  if (const toml::table* t = top.table("sweep")) {  // `swarmform sweep`'s default grid
    Reader r(*t, "sweep", source, {"set"});
    if (const toml::node* n = r.node("set")) {
      const toml::array* a = n->as_array();
      if (!a) r.fail(*n, "set", "must be an array of strings such as [\"n=100:1000:x2\"]");
      for (const toml::node& e : *a) {
        if (!e.is_string())
          r.fail(e, "set", "must be an array of strings such as [\"n=100:1000:x2\"]");
        sc.sweep_set.push_back(*e.value<std::string>());
      }
    }
  }
  if (const toml::table* t = top.table("calibration")) {
    Reader r(*t, "calibration", source,
             {"thesis_optimal_s", "measured_optimal_s", "tolerance", "note"});
    sc.calibration.thesis_optimal_s =
        r.number_or("thesis_optimal_s", reports::kUndefined, 0, 1e5, true);
    sc.calibration.measured_optimal_s =
        r.number_or("measured_optimal_s", reports::kUndefined, 0, 1e5, true);
    sc.calibration.tolerance = r.number_or("tolerance", 0.15, 0, 1, true);
    sc.calibration.note = r.string("note").value_or("");
  }
  check_shape(root, top, sc);
  // Cross-checks of the core validators, re-labelled with this file.
  try {
    sc.formation.validate();
  } catch (const std::invalid_argument& e) {
    top.fail_at(top.line(), "formation", e.what());
  }
  try {
    sc.simulation.validate();
  } catch (const std::invalid_argument& e) {
    top.fail_at(top.line(), "simulation", e.what());
  }
  check_physical(root, top, sc);
  return sc;
}

bool bare_key_char(char c) {
  return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
         c == '-';
}

/// Two inputs on which Debian's toml++ 3.3.0 misbehaves are rejected here before it sees them:
///  - TOML allows bytes >= 0x80 only inside strings and comments; toml++ reaches
///    __builtin_unreachable on a non-ASCII bare key (marzer/tomlplusplus#190, #295, fixed
///    upstream by PR #305);
///  - a table header whose first key does not start with a bare-key character or a quote,
///    e.g. `[ =` or `[.`: toml++ asserts (`is_bare_key_character(*cp) ||
///    is_string_delimiter(*cp)`, parser.inl:3037) in builds without NDEBUG (the Debug preset),
///    and reports a syntax error only with NDEBUG. The message here is the Release one.
/// A small lexer: it tracks comments, the four string forms and whether a `[` opens a table
/// header (first on its line, outside a value) or an array (after `=`), nothing else.
void reject_non_ascii_outside_strings(const std::string& text, const std::string& source) {
  std::size_t line = 1, column = 1;
  enum class In { Code, Comment, Basic, Literal, MultiBasic, MultiLiteral } in = In::Code;
  bool line_start = true;  // only spaces and tabs so far on this line
  bool in_value = false;   // after the `=` of a key/value pair, until its line ends at depth 0
  int depth = 0;           // open [ and { of the current value
  for (std::size_t k = 0; k < text.size(); ++k, ++column) {
    const char c = text[k];
    const auto next_is = [&](const char* s) { return text.compare(k, std::strlen(s), s) == 0; };
    if (c == '\n') {
      if (in == In::Comment || in == In::Basic || in == In::Literal) in = In::Code;
      if (in == In::Code && depth == 0) in_value = false;
      line_start = true;
      ++line;
      column = 0;
      continue;
    }
    const bool at_line_start = line_start;
    if (c != ' ' && c != '\t') line_start = false;
    switch (in) {
      case In::Code:
        if (c == '[' && at_line_start && !in_value) {  // a table header: [ key or [[ key
          std::size_t q = k + 1;
          if (q < text.size() && text[q] == '[') ++q;
          while (q < text.size() && (text[q] == ' ' || text[q] == '\t')) ++q;
          if (q < text.size()) {
            const char f = text[q];
            if (!bare_key_char(f) && f != '"' && f != '\'' && f != ']' && f != '[' &&
                static_cast<unsigned char>(f) < 0x80) {
              std::ostringstream s;
              s << source << ':' << line << ':' << column + (q - k)
                << ": TOML syntax error: Error while parsing key: expected bare key starting "
                   "character or string delimiter, saw '"
                << (f == '\r' ? std::string("\\r") : std::string(1, f)) << "'";
              throw ScenarioError(s.str());
            }
          }
        }
        if (c == '=' && depth == 0) in_value = true;
        if (in_value && (c == '[' || c == '{')) ++depth;
        if (in_value && (c == ']' || c == '}') && depth > 0) --depth;
        if (static_cast<unsigned char>(c) >= 0x80) {
          std::ostringstream s;
          s << source << ':' << line << ':' << column
            << ": non-ASCII character outside a string or comment (bare keys may use only "
               "A-Z a-z 0-9 _ -; quote the key: \"...\" = value)";
          throw ScenarioError(s.str());
        }
        if (c == '#') {
          in = In::Comment;
        } else if (next_is("\"\"\"")) {
          in = In::MultiBasic;
          k += 2;
          column += 2;
        } else if (next_is("\'\'\'")) {
          in = In::MultiLiteral;
          k += 2;
          column += 2;
        } else if (c == '"') {
          in = In::Basic;
        } else if (c == '\'') {
          in = In::Literal;
        }
        break;
      case In::Comment:
        break;
      case In::Basic:
      case In::MultiBasic:
        if (c == '\\') {  // an escape: the next byte cannot close the string
          ++k;
          ++column;
          if (k < text.size() && text[k] == '\n') {
            ++line;
            column = 0;
          }
        } else if (in == In::Basic && c == '"') {
          in = In::Code;
        } else if (in == In::MultiBasic && next_is("\"\"\"")) {
          in = In::Code;
          k += 2;
          column += 2;
        }
        break;
      case In::Literal:
        if (c == '\'') in = In::Code;
        break;
      case In::MultiLiteral:
        if (next_is("\'\'\'")) {
          in = In::Code;
          k += 2;
          column += 2;
        }
        break;
    }
  }
}

toml::table parse_toml(const std::string& text, const std::string& source) {
  reject_non_ascii_outside_strings(text, source);
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    std::ostringstream s;
    s << source << ':' << e.source().begin.line << ':' << e.source().begin.column
      << ": TOML syntax error: " << e.description();
    throw ScenarioError(s.str());
  }
}

}  // namespace

Scenario parse_scenario(const std::string& text, const std::string& source) {
  const toml::table root = parse_toml(text, source);
  return parse_table(root, text, source);
}

Scenario load_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw ScenarioError(path + ": is a directory, not a scenario file");
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw ScenarioError(path +
                        ": cannot read the scenario file (does it exist and is it readable?)");
  // Read at most the cap plus one byte: a device (/dev/zero) or a runaway pipe must end in a
  // clear error, not in std::bad_alloc. FIFOs and process substitution stay usable.
  std::string text;
  char buf[65536];
  while (in.read(buf, sizeof buf) || in.gcount() > 0) {
    text.append(buf, static_cast<std::size_t>(in.gcount()));
    if (text.size() > kMaxScenarioFileBytes)
      throw ScenarioError(path + ": larger than 16 MiB (" + std::to_string(kMaxScenarioFileBytes) +
                          " bytes), not a scenario file (a device?)");
  }
  if (in.bad()) throw ScenarioError(path + ": read error");
  // A UTF-8 byte-order mark (editors on Windows write one) is not part of the TOML text.
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  return parse_scenario(text, path);
}

namespace {
bool integral_leaf(const std::string& leaf) {
  return leaf == "count" || leaf == "columns" || leaf == "orca_max_neighbours" || leaf == "seed" ||
         leaf == "quick";
}
}  // namespace

bool override_is_integral(const std::string& text, const std::string& source,
                          const std::string& dotted_key) {
  if (dotted_key == "n") return true;
  const toml::table root = parse_toml(text, source);
  const std::string leaf =
      dotted_key.substr(dotted_key.rfind('.') == std::string::npos ? 0 : dotted_key.rfind('.') + 1);
  const toml::node* old = root.at_path(dotted_key).node();
  return (old && old->is_integer()) || integral_leaf(leaf);
}

std::string with_override(const std::string& text, const std::string& source,
                          const std::string& dotted_key, double value) {
  toml::table root = parse_toml(text, source);
  std::string key = dotted_key;
  if (key == "n") {
    key = "robots.count";
    if (auto* robots = root["robots"].as_table()) robots->erase("strata");
  }
  // Walk to the parent table, creating tables that do not exist yet.
  toml::table* t = &root;
  std::size_t start = 0;
  std::string leaf;
  while (true) {
    const std::size_t dot = key.find('.', start);
    const std::string part =
        key.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (part.empty()) throw ScenarioError(source + ": bad --set key '" + dotted_key + "'");
    if (dot == std::string::npos) {
      leaf = part;
      break;
    }
    if (!t->contains(part)) t->insert(part, toml::table{});
    toml::node* child = t->get(part);
    if (!child->is_table())
      throw ScenarioError(source + ": --set key '" + dotted_key + "': '" + part +
                          "' is not a table");
    t = child->as_table();
    start = dot + 1;
  }
  const toml::node* old = t->get(leaf);
  const bool integral = (old && old->is_integer()) || integral_leaf(leaf);
  std::ostringstream value_text;
  value_text.precision(12);
  if (integral) {
    if (value != std::floor(value))
      throw ScenarioError(source + ": --set " + dotted_key + " needs integer values");
    t->insert_or_assign(leaf, static_cast<std::int64_t>(value));
    value_text << static_cast<long long>(value);
  } else {
    t->insert_or_assign(leaf, value);
    value_text << value;
  }
  const std::string base_name = root["name"].value_or(std::string("scenario"));
  std::string suffix =
      dotted_key.substr(dotted_key.rfind('.') == std::string::npos ? 0 : dotted_key.rfind('.') + 1);
  suffix += "-" + value_text.str();
  // A name holds only [a-z0-9_.-]: a key typed in capitals (an unknown key, reported below by
  // the strict parser) or a value such as 1e+20 must not fail as a bad *name*.
  for (char& c : suffix) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    const bool ok =
        (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' || c == '.' || c == '-';
    if (!ok) c = '_';
  }
  root.insert_or_assign("name", base_name + "-" + suffix);
  std::ostringstream out;
  out << root << '\n';
  const std::string new_text = out.str();
  // Re-validate with the strict parser so an unknown key fails here.
  parse_scenario(new_text, source + " (--set " + dotted_key + "=" + value_text.str() + ")");
  return new_text;
}

}  // namespace swarmform::experiments

namespace swarmform::experiments {

std::string RulesSpec::describe() const {
  std::string out(to_string(profile));
  std::string diff;
  auto add = [&](const char* name, RuleChoice c) {
    if (c != profile)
      diff += (diff.empty() ? "" : ", ") + std::string(name) + " = " + std::string(to_string(c));
  };
  add("contested", contested);
  add("turn_in_place", turn_in_place);
  add("infeasible_orca", infeasible_orca);
  add("end_test", end_test);
  add("optimal_last_row", optimal_last_row);
  add("velocity_set", velocity_set);
  // Outside the profiles (measured, not adopted): named only when not at today's behaviour.
  auto add_outside = [&](const char* name, RuleChoice c) {
    if (c != RuleChoice::Text)
      diff += (diff.empty() ? "" : ", ") + std::string(name) + " = " + std::string(to_string(c));
  };
  add_outside("orca_velocities", orca_velocities);
  add_outside("update_phase", update_phase);
  add_outside("contact_response", contact_response);
  add_outside("link_reset", link_reset);
  add_outside("strategy_update", strategy_update);
  return diff.empty() ? out : out + " (" + diff + ")";
}

std::string with_rules_profile(const std::string& text, const std::string& source,
                               RuleChoice profile) {
  toml::table root = parse_toml(text, source);
  if (!root.contains("rules")) root.insert("rules", toml::table{});
  toml::table* rules = root["rules"].as_table();
  if (!rules) throw ScenarioError(source + ": 'rules' is not a table");
  rules->insert_or_assign("profile", std::string(to_string(profile)));
  std::ostringstream out;
  out << root << '\n';
  const std::string new_text = out.str();
  parse_scenario(new_text, source + " (--rules " + std::string(to_string(profile)) + ")");
  return new_text;
}

}  // namespace swarmform::experiments
