/// \file cmd_orca.cpp
/// `swarmform-dev orca --input FILE`: one ORCA step (core/orca.hpp) for every agent of a table in
/// the oracle format (tests/data/oracles/README.md), printed as `scene,agent,new_vx,new_vy`.
///
/// Semantics are exactly those of the oracle test (tests/core/orca_test.cpp): rows with the
/// same `scene` cell form one scene; each agent sees every other agent of its scene as a
/// neighbour, in input order; radius, max speed, time horizon and time step are read per
/// row (the agent's own row sets its parameters, a neighbour's row its radius). Output rows
/// follow input order and use `%.17g`, so doubles round-trip exactly.
///
/// Input columns (by name, any order, extra columns such as new_vx/new_vy ignored):
///   scene, agent (text ids), px, py [m], vx, vy, pref_vx, pref_vy [m/s], radius [m] (>= 0),
///   max_speed [m/s], time_horizon [s], time_step [s] (each finite and > 0). Every number must
///   be within [-1e6, 1e6] and an agent id may appear once per scene.
/// Any error (missing file or column, malformed number, bad range) is reported with the
/// file, line and column before anything is printed; exit status 2.
/// Two agents of a scene with the same position and velocity are split (-x for the first in
/// input order, +x for the second; see run_orca), where the kernel alone sends both along -x.
#include <array>
#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "command.hpp"
#include "swarmform/core/orca.hpp"
#include "swarmform/experiments/csv.hpp"

namespace swarmform::cli {
namespace {

using experiments::CsvTable;

/// One input row, parsed and range-checked.
struct AgentRow {
  OrcaNeighbour self;  // position, velocity, radius
  Vec2 preferred;      // [m/s]
  OrcaParams params;   // from this row
};

/// Largest magnitude of any input cell [m, m/s, s]. ORCA squares and divides these values;
/// past ~1e154 the squares overflow and it returned 3e299 m/s, so absurd inputs are refused.
constexpr double kMaxMagnitude = 1e6;

/// Reads the cell as a number with |value| <= kMaxMagnitude.
double bounded(const CsvTable& t, std::size_t row, std::size_t col) {
  const double x = t.number(row, col);
  if (std::abs(x) <= kMaxMagnitude) return x;
  throw UsageError(t.cell_error(
      row, col, "|" + std::string(t.cell(row, col)) + "| is absurdly large, allowed [-1e6, 1e6]"));
}

/// Reads the cell as a number and requires value > 0 (or >= 0 when `allow_zero`).
double positive(const CsvTable& t, std::size_t row, std::size_t col, bool allow_zero = false) {
  const double x = bounded(t, row, col);
  if (allow_zero ? x >= 0.0 : x > 0.0) return x;
  throw UsageError(t.cell_error(row, col,
                                std::string("must be ") + (allow_zero ? ">= 0" : "> 0") + ", got " +
                                    std::string(t.cell(row, col))));
}

void run_orca(const std::string& input) {
  const CsvTable t = experiments::read_csv(input);
  // Look every column up first, so a missing one is reported before any cell error.
  const std::size_t c_scene = t.column("scene"), c_agent = t.column("agent"), c_px = t.column("px"),
                    c_py = t.column("py"), c_vx = t.column("vx"), c_vy = t.column("vy"),
                    c_pvx = t.column("pref_vx"), c_pvy = t.column("pref_vy"),
                    c_radius = t.column("radius"), c_vmax = t.column("max_speed"),
                    c_tau = t.column("time_horizon"), c_dt = t.column("time_step");

  std::vector<AgentRow> rows(t.rows());
  std::map<std::string_view, std::vector<std::size_t>> scenes;  // scene id -> rows, input order
  // (scene, agent) -> line: an agent listed twice would be its own neighbour at distance 0.
  std::map<std::pair<std::string_view, std::string_view>, std::size_t> agent_line;
  for (std::size_t r = 0; r < t.rows(); ++r) {
    AgentRow& a = rows[r];
    const auto [it, fresh] =
        agent_line.emplace(std::pair{t.cell(r, c_scene), t.cell(r, c_agent)}, t.line(r));
    if (!fresh)
      throw UsageError(t.cell_error(r, c_agent,
                                    "duplicate agent id '" + std::string(t.cell(r, c_agent)) +
                                        "' in scene '" + std::string(t.cell(r, c_scene)) +
                                        "' (first on line " + std::to_string(it->second) + ")"));
    a.self.position = {bounded(t, r, c_px), bounded(t, r, c_py)};
    a.self.velocity = {bounded(t, r, c_vx), bounded(t, r, c_vy)};
    a.self.radius_m = positive(t, r, c_radius, true);
    a.preferred = {bounded(t, r, c_pvx), bounded(t, r, c_pvy)};
    a.params.max_speed_mps = positive(t, r, c_vmax);
    a.params.time_horizon_s = positive(t, r, c_tau);
    a.params.time_step_s = positive(t, r, c_dt);
    a.params.validate();  // cannot fail after the checks above; kept as the single source of truth
    scenes[t.cell(r, c_scene)].push_back(r);
  }

  // Every agent sees every other of its scene: n^2 half-planes. 10^6 agents would run for hours.
  constexpr std::size_t kMaxSceneAgents = 20000;
  for (const auto& [scene, members] : scenes)
    if (members.size() > kMaxSceneAgents)
      throw UsageError(t.cell_error(members.front(), c_scene,
                                    "scene '" + std::string(scene) + "' has " +
                                        std::to_string(members.size()) + " agents (" +
                                        std::to_string(members.size() * members.size()) +
                                        " neighbour pairs), more than the limit of " +
                                        std::to_string(kMaxSceneAgents) + " agents per scene"));

  std::vector<Vec2> result(t.rows());
  OrcaScratch scratch;
  std::vector<OrcaNeighbour> neighbours;
  for (const auto& [scene, members] : scenes) {
    scratch.reserve(members.size());
    neighbours.reserve(members.size());
    // Coincident agents (issue 36): two agents at the same position with the same velocity
    // give the kernel p = 0 and w = 0, where its half-plane pushes each one along -x
    // (core/src/orca_kernel.hpp), so both leave the same way and stay together. Here agents
    // sharing (position, velocity) are ranked in input order and every odd-ranked one is
    // computed in the frame mirrored at the y axis (x -> -x in, result x -> -x out): ORCA
    // commutes with that mirror except for this tie-break, so such a pair splits into -x and
    // +x. Only this oracle path does it; the kernel, and so every simulation record, is as
    // before (three or more coincident agents alternate, they cannot all part).
    std::map<std::array<double, 4>, int> same_state;  // (px, py, vx, vy) -> agents seen so far
    for (const std::size_t r : members) {
      const AgentRow& a = rows[r];
      const bool mirror = same_state[{a.self.position.x, a.self.position.y, a.self.velocity.x,
                                      a.self.velocity.y}]++ %
                              2 ==
                          1;
      const auto frame = [mirror](Vec2 v) { return mirror ? Vec2{-v.x, v.y} : v; };
      neighbours.clear();
      for (const std::size_t k : members) {
        if (k != r)
          neighbours.push_back(
              {frame(rows[k].self.position), frame(rows[k].self.velocity), rows[k].self.radius_m});
      }
      result[r] =
          frame(orca_velocity(frame(a.self.position), frame(a.self.velocity), a.self.radius_m,
                              frame(a.preferred), neighbours, a.params, scratch));
    }
  }

  std::string out = "scene,agent,new_vx,new_vy\n";
  char buf[64];
  for (std::size_t r = 0; r < t.rows(); ++r) {
    out += t.cell(r, c_scene);
    out += ',';
    out += t.cell(r, c_agent);
    std::snprintf(buf, sizeof buf, ",%.17g,%.17g\n", result[r].x, result[r].y);
    out += buf;
  }
  write_stdout(out);
}

const CommandRegistration reg{
    "orca", [](CLI::App& app) {
      auto* sub = app.add_subcommand(
          "orca",
          "one ORCA step for every agent of a scene table (oracle CSV format); prints "
          "scene,agent,new_vx,new_vy");
      auto input = std::make_shared<std::string>();
      sub->add_option("--input", *input,
                      "CSV with columns scene,agent,px,py,vx,vy,pref_vx,pref_vy,radius,max_speed,"
                      "time_horizon,time_step (others ignored)")
          ->required()
          ->type_name("FILE");
      sub->callback([input] { run_orca(*input); });
    }};

}  // namespace
}  // namespace swarmform::cli
