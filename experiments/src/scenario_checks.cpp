// The scenario checks across tables (scenario_reader.hpp): explicit positions' separation,
// the spacing against the robots, the physical cross-constraints and a shape's places.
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

/// Explicit start positions must be min_separation_m apart (two robots at one point would start
/// overlapping by a diameter). Grid of cell size `sep`: only the 3 x 3 cells around a robot can
/// hold a closer one, so the check is O(n log n); robots are visited in file order, so the pair
/// reported is the same on every platform.
void check_separation(const Reader& r, const std::vector<Vec2>& p,
                      const std::vector<unsigned>& lines, double sep) {
  std::map<std::pair<long long, long long>, std::vector<std::size_t>> grid;
  auto cell = [&](Vec2 q) {
    return std::pair<long long, long long>{static_cast<long long>(std::floor(q.x / sep)),
                                           static_cast<long long>(std::floor(q.y / sep))};
  };
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto [cx, cy] = cell(p[i]);
    std::size_t closest = p.size();
    for (long long dx = -1; dx <= 1; ++dx)
      for (long long dy = -1; dy <= 1; ++dy) {
        const auto it = grid.find({cx + dx, cy + dy});
        if (it == grid.end()) continue;
        for (const std::size_t j : it->second)
          if (abs(p[i] - p[j]) < sep && j < closest) closest = j;
      }
    if (closest < p.size()) {
      std::ostringstream s;
      s.precision(10);
      s << "robots " << closest << " (line " << lines[closest] << ") and " << i << " (line "
        << lines[i] << ") are " << abs(p[i] - p[closest])
        << " m apart, closer than robots.min_separation_m = " << sep
        << " m (allowed: every pair >= " << sep << " m apart)";
      r.fail_at(lines[i], "positions", s.str());
    }
    grid[{cx, cy}].push_back(i);
  }
}

/// Why a spacing d is too small for the robots, or "" when it is not: two robots at
/// neighbouring places, each up to eps from it, must not overlap, d >= 2 r + 2 eps. Shared by
/// formation.spacing_m and reorganise.spacing_m.
std::string spacing_below_robots(double d, const SimulationParams& sim) {
  const double r = sim.robot_radius_m, eps = sim.convergence.epsilon_m;
  const double min_d = 2.0 * r + 2.0 * eps;
  if (d >= min_d) return "";
  std::ostringstream s;
  s.precision(10);
  s << "value " << d << " is below the robot diameter plus margin, allowed [" << min_d
    << ", 100] m (2 x simulation.robot_radius_m " << r << " + 2 x simulation.convergence_epsilon_m "
    << eps << ", so robots holding neighbouring places do not overlap)";
  return s.str();
}

/// Cross-constraints between tables, reported at parse time with the range computed from the
/// other values (they used to fail at run time, naming LocalParams fields and no file).
void check_physical(const toml::table& root, const Reader& top, Scenario& sc) {
  const double d = sc.formation.spacing_m, r = sc.simulation.robot_radius_m;
  if (const std::string why = spacing_below_robots(d, sc.simulation); !why.empty())
    top.fail_at(line_of(root, "formation", "spacing_m"), "formation.spacing_m", why);
  std::ostringstream s;
  s.precision(10);
  // Algorithm 2 needs "reached" to decide one place only: reached_m < d / 2.
  const double reached = sc.local.reached_m;
  if (!(reached < 0.5 * d)) {
    const bool in_file = root["local"]["reached_m"].node() != nullptr;
    s << "value " << reached << (in_file ? "" : " (the default)")
      << " is out of range, allowed (0, " << 0.5 * d << ") m (below formation.spacing_m / 2 = " << d
      << " / 2)";
    top.fail_at(
        in_file ? line_of(root, "local", "reached_m") : line_of(root, "formation", "spacing_m"),
        "local.reached_m", s.str());
  }
  // A robot fits between two robots holding neighbouring places only when d - 2r >= 2r. Below
  // that a robot that ends up in the hole between four filled places (it fits there for
  // d >= 2 sqrt(2) r) is caged: ORCA cannot open the gap against robots holding their places, and
  // the run times out. Valid (the thesis, p. 2.3, names the case), so a warning, not an error.
  if (d < 4.0 * r) {
    std::ostringstream w;
    w.precision(10);
    w << sc.source << ':' << line_of(root, "formation", "spacing_m")
      << ": key 'formation.spacing_m': value " << d
      << " is below 4 x simulation.robot_radius_m = " << 4.0 * r
      << " m: a robot enclosed by four filled places cannot pass between two of them, so runs "
         "can time out (experiments/README.md, \"Held-out convergence series\")";
    sc.warnings.push_back(w.str());
  }
  try {
    sc.local.validate(d);  // anything else the local method's validator knows
  } catch (const std::invalid_argument& e) {
    top.fail_at(line_of(root, "local", "reached_m"), "local", e.what());
  }
}

/// The spacing checks of a non-column shape built for `f.rows` rows (issue 13): every two places
/// at least d apart in the world, and row and column neighbours within V_s. Errors at `line`,
/// `key`; `what` says which formation (the file's, or the one after [reorganise]).
void check_shape_places(const Reader& top, const Scenario& sc, const FormationDef& f, long most,
                        unsigned line, const std::string& key, const std::string& what) {
  try {
    f.validate();
  } catch (const std::invalid_argument& e) {
    top.fail_at(
        line, key,
        std::string(e.what()) + " (for up to " + std::to_string(most) + " robots" + what + ")");
  }
  const double closest = FormationSpace(f).min_place_distance(f.rows);
  // 1e-9 relative: places exactly d apart (the arc's inner column) pass despite rounding.
  if (closest < f.spacing_m * (1.0 - 1e-9)) {
    std::ostringstream m;
    m.precision(6);
    m << "shape \"" << to_string(f.shape) << "\"" << what << ": two places of rows 0.."
      << f.rows - 1 << " (" << most << " robots + 2 rows) are " << closest
      << " m apart, closer than spacing_m = " << f.spacing_m
      << " m (allowed: every two places >= d apart)";
    top.fail_at(line, key, m.str());
  }
  // The other way round: the rules link a robot only to neighbours inside V_s (Eq. 2.6, 2.7),
  // as the thesis's 1 < V_s / d < 1.5 (Eq. 2.4) guarantees for the column's neighbours d apart.
  // A shape that spreads row or column neighbours beyond V_s leaves robots blind to the place
  // next to theirs (measured: every arc run with n_c = 10, R = 20 m and over 100 robots timed
  // out, outer columns 2.7 m = 1.9 d apart), so it is rejected.
  const FormationSpace space(f);
  const double vs = sc.local.vision_short_m(f.spacing_m);
  double widest = 0.0;
  Place at{0, 0}, next{0, 0};
  for (int i = 0; i < f.rows; ++i)
    for (int j = 0; j < f.columns; ++j)
      for (const Place q : {Place{i + 1, j}, Place{i, j + 1}}) {
        if (q.i >= f.rows || q.j >= f.columns) continue;
        const double gap = abs(space.to_world(q) - space.to_world(Place{i, j}));
        if (gap > widest) {
          widest = gap;
          at = {i, j};
          next = q;
        }
      }
  if (widest > vs) {
    std::ostringstream m;
    m.precision(6);
    m << "shape \"" << to_string(f.shape) << "\"" << what << ": neighbouring places (" << at.i
      << ", " << at.j << ") and (" << next.i << ", " << next.j << ") are " << widest
      << " m apart, farther than V_s = local.vision_short_d d = " << vs
      << " m: the local rules link only inside V_s (allowed: row and column neighbours <= V_s "
         "apart)";
    top.fail_at(line, key, m.str());
  }
}

/// Rows a non-column shape is built for, and its spacing checks (check_shape_places), for the
/// file's formation and for the one a [reorganise] changes it into. The rows cover the largest
/// robot count of the scenario plus two rows of slack for the local rules' moves below the last
/// row.
void check_shape(const toml::table& root, const Reader& top, Scenario& sc) {
  FormationDef& f = sc.formation;
  const ReorganiseParams& g = sc.simulation.reorganise;
  long most = sc.robots.count;
  if (sc.robots.generator == GeneratorKind::Explicit)
    most = static_cast<long>(sc.robots.positions.size());
  for (const CountStratum& st : sc.robots.strata) most = std::max<long>(most, st.max_robots);
  // The error points at the shape's parameter when given in `table` (the one to change), else
  // at `fallback`.
  const auto key_in = [&](const char* table, FormationShape shape, const char* fallback) {
    const char* param = shape == FormationShape::Arc     ? "arc_radius_m"
                        : shape == FormationShape::Wedge ? "wedge_angle_deg"
                                                         : "path";
    const toml::table* t = root.get_as<toml::table>(table);
    if (shape == FormationShape::Path && t && t->contains("path_corner_radius_m"))
      return "path_corner_radius_m";
    return t && t->contains(param) ? param : fallback;
  };
  if (f.shape != FormationShape::Column) {
    f.rows = static_cast<int>((most + f.columns - 1) / f.columns) + 2;
    const char* key = key_in("formation", f.shape, "shape");
    check_shape_places(top, sc, f, most, line_of(root, "formation", key),
                       std::string("formation.") + key, "");
  }
  if (!g.any()) return;
  const toml::table* rt = root.get_as<toml::table>("reorganise");
  const char* changed = "columns";
  for (const char* k : kReorganiseChanges)
    if (rt && rt->contains(k)) {
      changed = k;
      break;
    }
  const char* key = key_in("reorganise", g.shape.value_or(f.shape), changed);
  FormationDef after;  // what Simulation::apply_reorganise() builds
  try {
    after = reorganised_formation(f, g, most);
  } catch (const std::invalid_argument& e) {  // read_shape has refused these already
    top.fail_at(line_of(root, "reorganise", key), std::string("reorganise.") + key, e.what());
  }
  if (after.shape == FormationShape::Column) return;
  check_shape_places(top, sc, after, most, line_of(root, "reorganise", key),
                     std::string("reorganise.") + key, " after the reorganisation");
}

}  // namespace swarmform::experiments::scenario_detail
