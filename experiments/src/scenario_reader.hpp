#pragma once
// The strict TOML reader shared by the scenario parser's files (private to experiments/src):
// scenario.cpp (entry points, the top-level table, the TOML pre-checks), scenario_tables.cpp
// (one reader per table), scenario_generators.cpp (the [robots] generators and the robot
// counts they give) and scenario_checks.cpp (the checks across tables). Every message starts
// with "FILE:LINE: key 'table.key':".
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <sstream>
#include <string>
#include <vector>
#include "toml.hpp"

#include "swarmform/experiments/scenario.hpp"

namespace swarmform::experiments::scenario_detail {

inline std::string range_text(double lo, double hi, bool lo_open, bool hi_open) {
  std::ostringstream s;
  s.precision(10);
  s << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  return s.str();
}

inline std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a float";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    default:
      return "a date/time";
  }
}

class Reader;

/// Reads one TOML table strictly.
class Reader {
 public:
  Reader(const toml::table& t, std::string prefix, const std::string& file,
         std::vector<std::string> allowed)
      : t_(t), prefix_(std::move(prefix)), file_(file) {
    for (auto&& [k, v] : t_) {
      const std::string key(k.str());
      if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
        std::string list;
        for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
        fail(v, key, "unknown key (allowed in " + where() + ": " + list + ")");
      }
    }
  }

  [[noreturn]] void fail(const toml::node& n, const std::string& key,
                         const std::string& msg) const {
    fail_at(n.source().begin.line, key, msg);
  }
  [[noreturn]] void fail_at(unsigned line, const std::string& key, const std::string& msg) const {
    std::ostringstream s;
    s << file_ << ':' << line << ": key '" << full(key) << "': " << msg;
    throw ScenarioError(s.str());
  }
  [[noreturn]] void fail_missing(const std::string& key, const std::string& what) const {
    fail_at(t_.source().begin.line, key, "required key missing (" + what + ")");
  }

  const toml::node* node(const std::string& key) const { return t_.get(key); }
  bool has(const std::string& key) const { return t_.contains(key); }
  std::string full(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }
  std::string where() const { return prefix_.empty() ? "the top level" : "[" + prefix_ + "]"; }
  unsigned line() const { return t_.source().begin.line; }
  const std::string& file() const { return file_; }

  std::optional<double> number(const std::string& key, double lo, double hi, bool lo_open = false,
                               bool hi_open = false) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const std::string range = range_text(lo, hi, lo_open, hi_open);
    double v = 0;
    if (auto i = n->as_integer())
      v = static_cast<double>(i->get());
    else if (auto f = n->as_floating_point())
      v = f->get();
    else
      fail(*n, key, "must be a number in " + range + ", got " + type_name(*n));
    const bool ok =
        std::isfinite(v) && (lo_open ? v > lo : v >= lo) && (hi_open ? v < hi : v <= hi);
    if (!ok) {
      std::ostringstream s;
      s.precision(17);
      s << "value " << v << " is out of range, allowed " << range;
      fail(*n, key, s.str());
    }
    return v;
  }
  double number_or(const std::string& key, double def, double lo, double hi, bool lo_open = false,
                   bool hi_open = false) const {
    return number(key, lo, hi, lo_open, hi_open).value_or(def);
  }

  std::optional<long long> integer(const std::string& key, long long lo, long long hi) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    // Appended piece by piece: "[" + std::to_string(lo) trips GCC 12's false -Wrestrict
    // (GCC bug 105329) once this is inlined.
    std::string range = "[";
    range += std::to_string(lo);
    range += ", ";
    range += std::to_string(hi);
    range += "]";
    auto i = n->as_integer();
    if (!i) fail(*n, key, "must be an integer in " + range + ", got " + type_name(*n));
    if (i->get() < lo || i->get() > hi)
      fail(*n, key, "value " + std::to_string(i->get()) + " is out of range, allowed " + range);
    return i->get();
  }

  std::optional<std::string> string(const std::string& key,
                                    const std::vector<std::string>& choices = {}) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    std::string list;
    for (const auto& c : choices) list += (list.empty() ? "" : ", ") + ("\"" + c + "\"");
    auto s = n->as_string();
    if (!s)
      fail(*n, key,
           choices.empty() ? "must be a string, got " + type_name(*n)
                           : "must be one of " + list + ", got " + type_name(*n));
    const std::string v = s->get();
    if (!choices.empty() && std::find(choices.begin(), choices.end(), v) == choices.end())
      fail(*n, key, "value \"" + v + "\" is not allowed, allowed: " + list);
    return v;
  }

  std::optional<bool> boolean(const std::string& key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    auto b = n->as_boolean();
    if (!b) fail(*n, key, "must be a boolean (true or false), got " + type_name(*n));
    return b->get();
  }

  Vec2 vec2_of(const toml::node& n, const std::string& key, double bound) const {
    auto a = n.as_array();
    std::ostringstream range;  // shortest form: [-1e+06, 1e+06], not [-1000000.000000, ...]
    range << "[" << -bound << ", " << bound << "]";
    const std::string what =
        "must be an array of two finite numbers [x, y], each in " + range.str() + " m";
    if (!a || a->size() != 2) fail(n, key, what);
    double xy[2];
    for (int k = 0; k < 2; ++k) {
      const toml::node& e = *a->get(static_cast<std::size_t>(k));
      if (auto i = e.as_integer())
        xy[k] = static_cast<double>(i->get());
      else if (auto f = e.as_floating_point())
        xy[k] = f->get();
      else
        fail(n, key, what);
      if (!std::isfinite(xy[k]) || std::abs(xy[k]) > bound) fail(n, key, what);
    }
    return {xy[0], xy[1]};
  }
  std::optional<Vec2> vec2(const std::string& key, double bound = 1e6) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    return vec2_of(*n, key, bound);
  }

  const toml::table* table(const std::string& key) const {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->as_table())
      fail(*n, key, "must be a table ([" + full(key) + "]), got " + type_name(*n));
    return n->as_table();
  }
  const toml::array* array(const std::string& key) const {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->as_array()) fail(*n, key, "must be an array, got " + type_name(*n));
    return n->as_array();
  }
  /// Array of tables ([[prefix.key]]).
  std::vector<const toml::table*> tables(const std::string& key) const {
    std::vector<const toml::table*> out;
    const toml::array* a = array(key);
    if (!a) return out;
    for (const toml::node& e : *a) {
      if (!e.as_table()) fail(e, key, "must be an array of tables ([[" + full(key) + "]])");
      out.push_back(e.as_table());
    }
    return out;
  }

 private:
  const toml::table& t_;
  std::string prefix_;
  const std::string& file_;
};

inline constexpr std::size_t kMaxRobots = 100000;  // robots per scenario (any generator)
inline constexpr long long kMaxRuns = 10000000;    // runs per scenario (runs.count or strata total)

/// Line of `table.key` in the file, else of [table], else 1 (for cross-checks after parsing).
inline unsigned line_of(const toml::table& root, const char* table, const char* key) {
  const toml::table* t = root.get_as<toml::table>(table);
  if (!t) return 1;
  if (const toml::node* n = t->get(key)) return n->source().begin.line;
  return t->source().begin.line;
}

/// The [reorganise] keys that say what changes, in the order a message names the first given.
inline constexpr const char* kReorganiseChanges[] = {"columns",      "spacing_m",       "shape",
                                                     "arc_radius_m", "wedge_angle_deg", "path"};

// scenario_checks.cpp
void check_separation(const Reader& r, const std::vector<Vec2>& p,
                      const std::vector<unsigned>& lines, double sep);
std::string spacing_below_robots(double d, const SimulationParams& sim);
void check_physical(const toml::table& root, const Reader& top, Scenario& sc);
void check_shape(const toml::table& root, const Reader& top, Scenario& sc);
// scenario_tables.cpp
void read_faults(const Reader& r, const SimulationParams& sim, FaultParams& f);
void read_motion(const Reader& r, const SimulationParams& sim, const FormationDef& formation,
                 MotionParams& m);
void read_reorganise(const Reader& r, const Scenario& sc, ReorganiseParams& g);
void read_formation(const Reader& r, FormationDef& f, bool& square);
void read_shape(const Reader& r, FormationDef& f, bool square, const std::string& what);
void read_simulation(const Reader& r, SimulationParams& p);
void read_local(const Reader& r, local::LocalParams& p);
void read_rules(const Reader& r, RulesSpec& rules, bool& last_row_explicit);
void read_dcapt(const Reader& r, bool on, Scenario& sc);
void read_plugin(const Reader& r, const toml::table* t, Scenario& sc);
ReportSpec read_report(const Reader& r);
// scenario_generators.cpp
void read_robots(const Reader& r, Scenario& sc);
}  // namespace swarmform::experiments::scenario_detail
