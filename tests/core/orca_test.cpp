/// \file orca_test.cpp
/// ORCA (core/src/orca.cpp) against the RVO2 reference outputs (tests/data/oracles/README.md)
/// plus closed-form cases and the parameter validator.
///
/// The oracle test recomputes every one of the 1338 recorded rows: each agent sees all other
/// agents of its scene, and each velocity component must agree within 2e-5 m/s (the README's
/// tolerance: float reference vs double implementation). The worst row is reported by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "../../core/src/orca_kernel.hpp"
#include "swarmform/core/orca.hpp"
#include "swarmform/core/rng.hpp"

namespace swarmform {
namespace {

constexpr double kOracleTol = 2e-5;  // [m/s] per component, oracles/README.md

/// One row of orca_rvo2_vectors.csv.
struct OracleRow {
  int scene = 0;
  int agent = 0;
  Vec2 p, v, pref;
  double radius = 0, max_speed = 0, time_horizon = 0, time_step = 0;
  Vec2 expected;
  int line = 0;  // 1-based line in the file
};

std::vector<std::string_view> split(std::string_view s) {
  std::vector<std::string_view> out;
  while (true) {
    const auto comma = s.find(',');
    out.push_back(s.substr(0, comma));
    if (comma == std::string_view::npos) return out;
    s.remove_prefix(comma + 1);
  }
}

double parse(std::string_view cell, int line) {
  double x = 0;
  const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), x);
  if (ec != std::errc{} || end != cell.data() + cell.size() || !std::isfinite(x)) {
    throw std::runtime_error("oracle line " + std::to_string(line) + ": bad number '" +
                             std::string(cell) + "'");
  }
  return x;
}

/// Reads the oracle by header name (column order is not assumed).
std::vector<OracleRow> load_oracle() {
  const std::string path = SWARMFORM_TEST_DATA_DIR "/oracles/orca_rvo2_vectors.csv";
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open " + path);
  std::string text;
  std::getline(in, text);
  const auto header = split(text);
  std::map<std::string, std::size_t, std::less<>> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[std::string(header[i])] = i;
  const auto at = [&](std::string_view name) {
    const auto it = col.find(name);
    if (it == col.end()) throw std::runtime_error("oracle lacks column " + std::string(name));
    return it->second;
  };
  const std::size_t c_scene = at("scene"), c_agent = at("agent"), c_px = at("px"), c_py = at("py"),
                    c_vx = at("vx"), c_vy = at("vy"), c_pvx = at("pref_vx"), c_pvy = at("pref_vy"),
                    c_r = at("radius"), c_vmax = at("max_speed"), c_tau = at("time_horizon"),
                    c_dt = at("time_step"), c_nvx = at("new_vx"), c_nvy = at("new_vy");
  std::vector<OracleRow> rows;
  int line = 1;
  while (std::getline(in, text)) {
    ++line;
    if (!text.empty() && text.back() == '\r') text.pop_back();
    if (text.empty()) continue;
    const auto cells = split(text);
    if (cells.size() != header.size()) {
      throw std::runtime_error("oracle line " + std::to_string(line) + ": wrong cell count");
    }
    const auto num = [&](std::size_t c) { return parse(cells[c], line); };
    OracleRow r;
    r.scene = static_cast<int>(num(c_scene));
    r.agent = static_cast<int>(num(c_agent));
    r.p = {num(c_px), num(c_py)};
    r.v = {num(c_vx), num(c_vy)};
    r.pref = {num(c_pvx), num(c_pvy)};
    r.radius = num(c_r);
    r.max_speed = num(c_vmax);
    r.time_horizon = num(c_tau);
    r.time_step = num(c_dt);
    r.expected = {num(c_nvx), num(c_nvy)};
    r.line = line;
    rows.push_back(r);
  }
  return rows;
}

const std::vector<OracleRow>& oracle() {
  static const std::vector<OracleRow> rows = load_oracle();
  return rows;
}

/// Row indices grouped by scene, each group in file order.
std::map<int, std::vector<std::size_t>> scenes(const std::vector<OracleRow>& rows) {
  std::map<int, std::vector<std::size_t>> out;
  for (std::size_t i = 0; i < rows.size(); ++i) out[rows[i].scene].push_back(i);
  return out;
}

OrcaParams params_of(const OracleRow& r) {
  OrcaParams p;
  p.time_horizon_s = r.time_horizon;
  p.max_speed_mps = r.max_speed;
  p.time_step_s = r.time_step;
  return p;
}

/// Velocity of row `self` with every other row of `group` as a neighbour, in `group` order
/// (or reversed).
Vec2 solve_row(const std::vector<OracleRow>& rows, const std::vector<std::size_t>& group,
               std::size_t self, OrcaScratch& scratch, bool reversed = false) {
  std::vector<OrcaNeighbour> nbs;
  for (std::size_t k : group) {
    if (k != self) nbs.push_back({rows[k].p, rows[k].v, rows[k].radius});
  }
  if (reversed) std::reverse(nbs.begin(), nbs.end());
  const OracleRow& r = rows[self];
  return orca_velocity(r.p, r.v, r.radius, r.pref, nbs, params_of(r), scratch);
}

TEST(OrcaOracle, MatchesRvo2OnEveryRow) {
  const auto& rows = oracle();
  ASSERT_EQ(rows.size(), 1338u);
  OrcaScratch scratch;
  double worst = -1;
  std::size_t worst_row = 0;
  Vec2 worst_got;
  int bad = 0;
  int over_speed = 0;
  for (const auto& [scene, group] : scenes(rows)) {
    for (std::size_t i : group) {
      const Vec2 got = solve_row(rows, group, i, scratch);
      const double err =
          std::max(std::fabs(got.x - rows[i].expected.x), std::fabs(got.y - rows[i].expected.y));
      if (!(err <= kOracleTol)) ++bad;  // also counts NaN
      if (!(err <= worst)) {
        worst = err;
        worst_row = i;
        worst_got = got;
      }
      if (!(abs(got) <= rows[i].max_speed + kOracleTol)) ++over_speed;
    }
  }
  const OracleRow& w = rows[worst_row];
  char msg[256];
  std::snprintf(msg, sizeof msg,
                "worst row: scene %d agent %d (line %d): got (%.17g, %.17g), expected (%.17g, "
                "%.17g), max |dv| = %.3g m/s",
                w.scene, w.agent, w.line, worst_got.x, worst_got.y, w.expected.x, w.expected.y,
                worst);
  EXPECT_EQ(bad, 0) << bad << " rows off by more than " << kOracleTol << "; " << msg;
  EXPECT_LE(worst, kOracleTol) << msg;
  EXPECT_EQ(over_speed, 0) << over_speed << " rows faster than max_speed + tolerance";
  std::printf("[ oracle   ] %zu rows, %s\n", rows.size(), msg);
}

// Where RVO2 returned the preferred velocity unchanged (feasible, inside the disc), so must we,
// bit for bit.
TEST(OrcaOracle, FeasiblePreferredVelocityIsReturnedExactly) {
  const auto& rows = oracle();
  OrcaScratch scratch;
  int unchanged = 0;
  for (const auto& [scene, group] : scenes(rows)) {
    for (std::size_t i : group) {
      if (!(rows[i].expected == rows[i].pref)) continue;
      ++unchanged;
      const Vec2 got = solve_row(rows, group, i, scratch);
      EXPECT_TRUE(got == rows[i].pref) << "scene " << rows[i].scene << " agent " << rows[i].agent;
    }
  }
  EXPECT_GT(unchanged, 200);  // the README counts 229
}

// The reference sorts neighbours by distance; the README notes the result does not depend on
// the order. Reversing ours must change nothing beyond rounding (fallback rows included).
TEST(OrcaOracle, NeighbourOrderDoesNotMatter) {
  const auto& rows = oracle();
  OrcaScratch scratch;
  double worst = 0;
  for (const auto& [scene, group] : scenes(rows)) {
    for (std::size_t i : group) {
      const Vec2 a = solve_row(rows, group, i, scratch);
      const Vec2 b = solve_row(rows, group, i, scratch, true);
      worst = std::max({worst, std::fabs(a.x - b.x), std::fabs(a.y - b.y)});
    }
  }
  EXPECT_LE(worst, 1e-9);
}

TEST(Orca, DoesNotReallocateReservedScratch) {
  const auto& rows = oracle();
  const auto groups = scenes(rows);
  std::size_t largest = 0;
  for (const auto& [scene, group] : groups) largest = std::max(largest, group.size());
  OrcaScratch scratch;
  scratch.reserve(largest);
  const auto* lines = scratch.lines.data();
  const auto* projected = scratch.projected.data();
  for (const auto& [scene, group] : groups) {
    for (std::size_t i : group) solve_row(rows, group, i, scratch);
  }
  EXPECT_EQ(scratch.lines.data(), lines);
  EXPECT_EQ(scratch.projected.data(), projected);
}

TEST(Orca, NoNeighboursReturnsPreferredExactly) {
  OrcaScratch scratch;
  const OrcaParams params;
  const Vec2 pref{0.3, -0.7};  // |pref| < 1.1
  const Vec2 got = orca_velocity({1, 2}, {0.5, 0.5}, 0.3, pref, {}, params, scratch);
  EXPECT_EQ(got.x, pref.x);
  EXPECT_EQ(got.y, pref.y);
}

TEST(Orca, TooFastPreferredIsScaledToMaxSpeed) {
  OrcaScratch scratch;
  OrcaParams params;
  params.max_speed_mps = 1.0;
  const Vec2 got = orca_velocity({0, 0}, {0, 0}, 0.3, {3.0, 4.0}, {}, params, scratch);
  EXPECT_NEAR(got.x, 0.6, 1e-15);
  EXPECT_NEAR(got.y, 0.8, 1e-15);
  // A far, slow neighbour imposes no active constraint: still just scaled.
  const OrcaNeighbour far{{-50, -50}, {0, 0}, 0.3};
  const Vec2 got2 = orca_velocity({0, 0}, {0, 0}, 0.3, {3.0, 4.0}, {&far, 1}, params, scratch);
  EXPECT_EQ(got2.x, got.x);
  EXPECT_EQ(got2.y, got.y);
}

// Two robots flying straight at each other: the problem is point-symmetric, so the answers
// must be exact negatives; both dodge to their own right (the tie rule), and the new relative
// velocity just grazes the velocity obstacle (each took half of u).
TEST(Orca, HeadOnPairIsSymmetricAndGrazes) {
  OrcaScratch scratch;
  const OrcaParams params;  // tau 1 s, v_max 1.1
  const double r = 0.3;
  const Vec2 pa{-1, 0}, pb{1, 0}, va{1, 0}, vb{-1, 0};
  const OrcaNeighbour b_seen_by_a{pb, vb, r}, a_seen_by_b{pa, va, r};
  const Vec2 a = orca_velocity(pa, va, r, va, {&b_seen_by_a, 1}, params, scratch);
  const Vec2 b = orca_velocity(pb, vb, r, vb, {&a_seen_by_b, 1}, params, scratch);
  EXPECT_EQ(a.x, -b.x);
  EXPECT_EQ(a.y, -b.y);
  EXPECT_LT(a.y, 0.0);  // A heads +x, its right is -y
  EXPECT_GT(b.y, 0.0);
  // Closest approach of the relative motion over [0, tau] is the combined radius.
  const Vec2 p = pb - pa, v = a - b;
  const double t = std::clamp(dot(p, v) / abs_sq(v), 0.0, params.time_horizon_s);
  EXPECT_NEAR(abs(p - t * v), 2 * r, 1e-9);
}

// Overlapping pair (|p| <= R): the disc of radius R/dt at p/dt. A at 0, B at (0.4, 0), both
// at rest, R = 0.6, dt = 0.1: u = (-2, 0), A's half-plane is x <= -1, and the velocity
// nearest to v_pref = 0 is (-1, 0), which restores the contact distance in one step.
TEST(Orca, OverlappingPairSeparatesWithinOneStep) {
  OrcaScratch scratch;
  OrcaParams params;
  params.max_speed_mps = 2.0;
  params.time_step_s = 0.1;
  const OrcaNeighbour b{{0.4, 0}, {0, 0}, 0.3};
  const Vec2 got = orca_velocity({0, 0}, {0, 0}, 0.3, {0, 0}, {&b, 1}, params, scratch);
  EXPECT_NEAR(got.x, -1.0, 1e-12);
  EXPECT_NEAR(got.y, 0.0, 1e-12);
}

// Degenerate inputs must not produce NaN: coincident robots, and a relative velocity exactly
// at the centre of the overlap disc.
TEST(Orca, DegenerateOverlapIsFinite) {
  OrcaScratch scratch;
  OrcaParams params;
  params.time_step_s = 0.5;
  const OrcaNeighbour same{{0, 0}, {0, 0}, 0.3};
  const Vec2 a = orca_velocity({0, 0}, {0, 0}, 0.3, {0.2, 0}, {&same, 1}, params, scratch);
  EXPECT_TRUE(std::isfinite(a.x) && std::isfinite(a.y));
  // v - p/dt = 0: v_A = (0.2, 0), B at (0.1, 0) at rest.
  const OrcaNeighbour centre{{0.1, 0}, {0, 0}, 0.3};
  const Vec2 c = orca_velocity({0, 0}, {0.2, 0}, 0.3, {0.2, 0}, {&centre, 1}, params, scratch);
  EXPECT_TRUE(std::isfinite(c.x) && std::isfinite(c.y));
  EXPECT_LT(c.x, 0.2);  // pushed away from the neighbour
}

// Boxed in by four neighbours closing from all sides: no velocity satisfies every half-plane,
// so the least-violation fallback runs; its answer is finite and inside the speed disc.
TEST(Orca, InfeasibleFallsBackInsideSpeedDisc) {
  OrcaScratch scratch;
  const OrcaParams params;
  const double r = 0.3, d = 0.7, s = 1.0;
  const OrcaNeighbour box[] = {
      {{d, 0}, {-s, 0}, r}, {{-d, 0}, {s, 0}, r}, {{0, d}, {0, -s}, r}, {{0, -d}, {0, s}, r}};
  const Vec2 got = orca_velocity({0, 0}, {0, 0}, r, {0.5, 0.1}, box, params, scratch);
  ASSERT_EQ(scratch.lines.size(), 4u);
  double worst = 0;
  for (const OrcaLine& l : scratch.lines) worst = std::max(worst, det(l.direction, l.point - got));
  EXPECT_GT(worst, 0.0);  // really infeasible
  EXPECT_LE(abs(got), params.max_speed_mps + 1e-12);
  // By symmetry the least-violation velocity is (near) rest.
  EXPECT_NEAR(got.x, 0.0, 1e-9);
  EXPECT_NEAR(got.y, 0.0, 1e-9);
}

// The engine's rule (OrcaParams::infeasible = Engine): the same infeasible box gives exactly
// zero, an asymmetric one too (where least violation does not); feasible cases are unchanged.
TEST(Orca, InfeasibleEngineChoiceWaits) {
  OrcaScratch scratch;
  OrcaParams text, engine;
  engine.infeasible = RuleChoice::Engine;
  const double r = 0.3, d = 0.7, s = 1.0;
  const OrcaNeighbour box[] = {{{d, 0}, {-s, 0}, r},
                               {{-d, 0}, {s, 0}, r},
                               {{0, d}, {0, -s}, r},
                               {{0, -d + 0.05}, {0.3, s}, r}};
  const Vec2 t = orca_velocity({0, 0}, {0, 0}, r, {0.5, 0.1}, box, text, scratch);
  const Vec2 e = orca_velocity({0, 0}, {0, 0}, r, {0.5, 0.1}, box, engine, scratch);
  EXPECT_GT(abs(t), 1e-6);  // least violation creeps
  EXPECT_EQ(e.x, 0.0);
  EXPECT_EQ(e.y, 0.0);
  const OrcaNeighbour one{{2.0, 0}, {0, 0}, r};  // feasible: both choices agree bit for bit
  const Vec2 a = orca_velocity({0, 0}, {0.5, 0}, r, {1.0, 0}, {&one, 1}, text, scratch);
  const Vec2 b = orca_velocity({0, 0}, {0.5, 0}, r, {1.0, 0}, {&one, 1}, engine, scratch);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.y, b.y);
}

TEST(OrcaParams, DefaultsAreValid) { EXPECT_NO_THROW(OrcaParams{}.validate()); }

TEST(OrcaParams, ValidateNamesTheField) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const auto expect_rejects = [](OrcaParams p, const char* field) {
    try {
      p.validate();
      ADD_FAILURE() << "accepted bad " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("> 0"), std::string::npos) << e.what();
    }
  };
  for (double bad : {nan, -1.0, 0.0, inf}) {
    OrcaParams p;
    p.time_horizon_s = bad;
    expect_rejects(p, "time_horizon_s");
    p = {};
    p.max_speed_mps = bad;
    expect_rejects(p, "max_speed_mps");
    p = {};
    p.time_step_s = bad;
    expect_rejects(p, "time_step_s");
  }
}

}  // namespace
}  // namespace swarmform

namespace swarmform {
namespace {
// The SSE2 pair path (two neighbours per call) must give the scalar path's lines (one
// neighbour per call) bit for bit, in every case mix: arc + arc, arc + leg, leg + leg, both
// legs, and an overlapping pair beside an apart one (the scalar fallback).
TEST(Orca, PairedLanesEqualTheScalarPath) {
  swarmform::Rng rng(20261216);
  OrcaParams params;
  OrcaScratch pair_scratch, one_scratch;
  int arcs = 0, legs = 0, overlaps = 0;
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  for (int trial = 0; trial < 20000; ++trial) {
    const Vec2 position{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const Vec2 velocity{rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)};
    OrcaNeighbour nb[2];
    for (OrcaNeighbour& n : nb) {
      // Mostly 0.6-3 m away (arc and leg cases), sometimes overlapping (< 0.6 m).
      const double dist = rng.uniform01() < 0.05 ? rng.uniform(0.01, 0.59) : rng.uniform(0.61, 3.0);
      const double angle = rng.uniform(-3.14159, 3.14159);
      n = {{position.x + dist * std::cos(angle), position.y + dist * std::sin(angle)},
           {rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)},
           0.3};
    }
    orca_velocity(position, velocity, 0.3, {0.5, 0.0}, std::span<const OrcaNeighbour>(nb, 2),
                  params, pair_scratch);
    for (int k = 0; k < 2; ++k) {
      orca_velocity(position, velocity, 0.3, {0.5, 0.0}, std::span<const OrcaNeighbour>(nb + k, 1),
                    params, one_scratch);
      const OrcaLine& a = pair_scratch.lines[static_cast<std::size_t>(k)];
      const OrcaLine& b = one_scratch.lines[0];
      ASSERT_TRUE(same_bits(a.point.x, b.point.x) && same_bits(a.point.y, b.point.y) &&
                  same_bits(a.direction.x, b.direction.x) &&
                  same_bits(a.direction.y, b.direction.y))
          << "trial " << trial << " neighbour " << k;
      // Classify as half_plane() does, to check every case was exercised.
      const Vec2 p = nb[k].position - position, v = velocity - nb[k].velocity;
      const double R = 0.6;
      if (abs_sq(p) <= R * R) {
        ++overlaps;
      } else {
        const Vec2 w = v - (1.0 / params.time_horizon_s) * p;
        const double wp = dot(w, p);
        (wp < 0.0 && wp * wp > R * R * abs_sq(w)) ? ++arcs : ++legs;
      }
    }
  }
  EXPECT_GT(arcs, 1000);
  EXPECT_GT(legs, 1000);
  EXPECT_GT(overlaps, 100);
}

}  // namespace
}  // namespace swarmform

namespace swarmform {
namespace {

TEST(Orca, ColumnFormEqualsTheSpanForm) {
  // orca_velocity(ids, columns): the movement step's form. Scenes of 0-14 neighbours drawn in
  // a crowd (arc, leg and overlapping pairs, feasible and infeasible LPs, both infeasible
  // choices), the neighbours stored in columns in a shuffled order: the result and every
  // half-plane must be bit for bit those of the span form on the same neighbours.
  Rng rng(20261222);
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  OrcaScratch span_scratch, column_scratch;
  int infeasible = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    OrcaParams params;
    params.infeasible = trial % 2 == 0 ? RuleChoice::Text : RuleChoice::Engine;
    const Vec2 position{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const Vec2 velocity{rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)};
    const Vec2 preferred{rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0)};
    const auto count = static_cast<std::size_t>(trial % 15);
    std::vector<OrcaNeighbour> nb(count);
    std::vector<double> x(count + 3), y(count + 3), vx(count + 3), vy(count + 3), radius(count + 3);
    std::vector<int> ids(count);
    for (std::size_t c = 0; c < count; ++c) {
      const double dist = rng.uniform01() < 0.05 ? rng.uniform(0.01, 0.59) : rng.uniform(0.61, 3.0);
      const double angle = rng.uniform(-3.14159, 3.14159);
      nb[c] = {{position.x + dist * std::cos(angle), position.y + dist * std::sin(angle)},
               {rng.uniform(-1.2, 1.2), rng.uniform(-1.2, 1.2)},
               rng.uniform(0.25, 0.35)};
    }
    std::vector<int> slots(count + 3);  // distinct column slots in a shuffled order
    for (std::size_t k = 0; k < slots.size(); ++k) slots[k] = static_cast<int>(k);
    for (std::size_t k = slots.size() - 1; k > 0; --k)
      std::swap(
          slots[k],
          slots[static_cast<std::size_t>(rng.uniform01() * static_cast<double>(k + 1)) % (k + 1)]);
    for (std::size_t c = 0; c < count; ++c) ids[c] = slots[c];
    for (std::size_t c = 0; c < count; ++c) {
      const auto k = static_cast<std::size_t>(ids[c]);
      x[k] = nb[c].position.x;
      y[k] = nb[c].position.y;
      vx[k] = nb[c].velocity.x;
      vy[k] = nb[c].velocity.y;
      radius[k] = nb[c].radius_m;
    }
    const Vec2 a = orca_velocity(position, velocity, 0.3, preferred, nb, params, span_scratch);
    const Vec2 b = orca_velocity(position, velocity, 0.3, preferred, ids,
                                 {x.data(), y.data(), vx.data(), vy.data(), radius.data()}, params,
                                 column_scratch);
    ASSERT_TRUE(same_bits(a.x, b.x) && same_bits(a.y, b.y)) << "trial " << trial;
    ASSERT_EQ(span_scratch.lines.size(), column_scratch.lines.size());
    for (std::size_t c = 0; c < count; ++c) {
      const OrcaLine& p = span_scratch.lines[c];
      const OrcaLine& q = column_scratch.lines[c];
      ASSERT_TRUE(same_bits(p.point.x, q.point.x) && same_bits(p.point.y, q.point.y) &&
                  same_bits(p.direction.x, q.direction.x) &&
                  same_bits(p.direction.y, q.direction.y))
          << "trial " << trial << " line " << c;
    }
    if (params.infeasible == RuleChoice::Engine && a.x == 0.0 && a.y == 0.0 && count > 0)
      ++infeasible;
  }
  EXPECT_GT(infeasible, 20);  // the fallback choice was exercised
}

}  // namespace
}  // namespace swarmform

namespace swarmform {
namespace {

// The movement step skips ORCA when orca_detail::preferred_is_certainly_allowed() holds and
// takes v_pref. The claim: whenever it holds, the full computation returns v_pref bit for bit,
// because v_pref violates no computed half-plane. Checked on crowd scenes (neighbours moving
// with the robot, so that most of them are arc pairs that v_pref clears, as in a formation,
// and some random ones for legs and overlaps), and on adversarial ones: v_pref put on a
// computed line and moved off it by 1e-16 to 1e-3 m/s to either side, where a certificate
// without its margin, or without its arc test, certifies velocities that the LP moves. Scenes
// of one radius also ask the form that takes the combined radius once (the movement step's).
TEST(Orca, CertificateImpliesThePreferredVelocityBitForBit) {
  Rng rng(20261223);
  auto same_bits = [](double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; };
  OrcaScratch scratch;
  int certified = 0, certified_near = 0, feasible_arc_scenes = 0, certified_scenes = 0;
  constexpr double kOffsets[] = {0.0,    1e-16, -1e-16, 1e-14, -1e-14, 1e-12, -1e-12, 1e-10,
                                 -1e-10, 1e-8,  -1e-8,  1e-6,  -1e-6,  1e-3,  -1e-3};
  for (int trial = 0; trial < 20000; ++trial) {
    OrcaParams params;
    params.time_horizon_s = trial % 3 == 0 ? 2.0 : 1.0;
    params.infeasible = trial % 2 == 0 ? RuleChoice::Text : RuleChoice::Engine;
    const Vec2 position{rng.uniform(-5, 5), rng.uniform(-5, 5)};
    const Vec2 velocity{rng.uniform(-0.8, 0.8), rng.uniform(-0.8, 0.8)};
    const auto count = static_cast<std::size_t>(trial % 12);
    const bool crowd = trial % 4 != 0;
    std::vector<OrcaNeighbour> nb(count);
    for (OrcaNeighbour& n : nb) {
      const double dist =
          (!crowd && rng.uniform01() < 0.1) ? rng.uniform(0.01, 0.59) : rng.uniform(0.61, 3.0);
      const double angle = rng.uniform(-3.14159, 3.14159);
      const Vec2 v =
          crowd ? Vec2{velocity.x + rng.uniform(-0.2, 0.2), velocity.y + rng.uniform(-0.2, 0.2)}
                : Vec2{rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1)};
      // Every fifth scene of one radius, where the movement step passes the combined radius.
      n = {{position.x + dist * std::cos(angle), position.y + dist * std::sin(angle)},
           v,
           trial % 5 == 0 ? 0.3 : rng.uniform(0.25, 0.35)};
    }
    const double uniform_R = trial % 5 == 0 ? 0.3 + 0.3 : -1.0;
    const auto neighbour = [&](std::size_t c) -> const OrcaNeighbour& { return nb[c]; };
    // The lines do not depend on v_pref: compute them once, then probe many v_pref.
    orca_velocity(position, velocity, 0.3, {0.0, 0.0}, nb, params, scratch);
    const std::vector<OrcaLine> lines = scratch.lines;
    std::vector<Vec2> probes;
    const Vec2 drift = velocity + Vec2{rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3)};
    probes.push_back(drift);
    probes.push_back({rng.uniform(-1.1, 1.1), rng.uniform(-1.1, 1.1)});
    if (!lines.empty()) {
      const OrcaLine& l = lines[static_cast<std::size_t>(trial) % lines.size()];
      const Vec2 inward{-l.direction.y, l.direction.x};  // towards the allowed side
      for (double off : kOffsets) probes.push_back(l.point + off * inward);
    }
    for (std::size_t k = 0; k < probes.size(); ++k) {
      const Vec2 pref = probes[k];
      const bool verdict = orca_detail::preferred_is_certainly_allowed(
          position, velocity, 0.3, pref, count, neighbour, params);
      if (uniform_R > 0.0) {  // the one-radius form decides alike
        ASSERT_EQ(verdict, orca_detail::preferred_is_certainly_allowed(
                               position, velocity, 0.3, pref, count, neighbour, params, uniform_R))
            << "trial " << trial << " probe " << k;
      }
      if (!verdict) continue;
      ++certified;
      if (k >= 2 && std::fabs(kOffsets[k - 2]) <= 1e-10) ++certified_near;
      for (const OrcaLine& l : lines)
        ASSERT_LE(orca_detail::violation(l, pref), 0.0) << "trial " << trial << " probe " << k;
      const Vec2 got = orca_velocity(position, velocity, 0.3, pref, nb, params, scratch);
      ASSERT_TRUE(same_bits(got.x, pref.x) && same_bits(got.y, pref.y))
          << "trial " << trial << " probe " << k;
    }
    // Completeness where it pays: scenes whose v_pref (the drift probe) the LP keeps, with arc
    // pairs only, should mostly be certified.
    bool arcs_only = true;
    for (const OrcaNeighbour& n : nb) {
      const Vec2 p = n.position - position, v = velocity - n.velocity;
      const double R = 0.3 + n.radius_m;
      const Vec2 w = v - (1.0 / params.time_horizon_s) * p;
      const double wp = dot(w, p);
      arcs_only = arcs_only && abs_sq(p) > R * R && wp < 0.0 && wp * wp > R * R * abs_sq(w);
    }
    const Vec2 kept = orca_velocity(position, velocity, 0.3, drift, nb, params, scratch);
    if (arcs_only && same_bits(kept.x, drift.x) && same_bits(kept.y, drift.y)) {
      ++feasible_arc_scenes;
      if (orca_detail::preferred_is_certainly_allowed(position, velocity, 0.3, drift, count,
                                                      neighbour, params))
        ++certified_scenes;
    }
  }
  EXPECT_GT(certified, 10000);
  EXPECT_EQ(certified_near, 0);  // within 1e-10 m/s of a line: never certified
  EXPECT_GT(feasible_arc_scenes, 2000);
  EXPECT_GT(certified_scenes, feasible_arc_scenes * 99 / 100);
}

// The engine's velocity set (OrcaParams::velocity_set = Engine): a nonagon inscribed in the
// v_max circle, vertices at heading + 20 + 40 k degrees. Hand-worked with v_max = 1.1 m/s:
// inscribed radius 1.1 cos 20 = 1.033662 m/s, edge j's outward normal at heading + 40 j.
TEST(OrcaVelocitySet, NonagonProjectsOntoTheEdgeAndTurnsWithTheHeading) {
  OrcaScratch scratch;
  OrcaParams disc, nonagon;
  nonagon.velocity_set = RuleChoice::Engine;
  const double deg = std::acos(-1.0) / 180.0;
  // Heading +x, v_pref = (0, 1.08) at 90 degrees: inside the disc, outside the nonagon's edge
  // 2 (normal n at 80 degrees, foot 1.033662): projected onto it, v - (v.n - foot) n.
  const Vec2 pref{0.0, 1.08};
  const Vec2 on_disc = orca_velocity({0, 0}, {0, 0}, 0.3, pref, {}, disc, scratch, {1, 0});
  EXPECT_EQ(on_disc.x, pref.x);
  EXPECT_EQ(on_disc.y, pref.y);
  const Vec2 n{std::cos(80 * deg), std::sin(80 * deg)};
  const double foot = 1.1 * std::cos(20 * deg);
  const Vec2 expected = pref - (dot(pref, n) - foot) * n;  // (-0.005197, 1.050526)
  const Vec2 got = orca_velocity({0, 0}, {0, 0}, 0.3, pref, {}, nonagon, scratch, {1, 0});
  EXPECT_NEAR(got.x, expected.x, 1e-12);
  EXPECT_NEAR(got.y, expected.y, 1e-12);
  // Heading +y: 90 degrees is straight ahead, edge 0's midpoint: (0, 1.1 cos 20).
  const Vec2 ahead = orca_velocity({0, 0}, {0, 0}, 0.3, pref, {}, nonagon, scratch, {0, 1});
  EXPECT_NEAR(ahead.x, 0.0, 1e-12);
  EXPECT_NEAR(ahead.y, foot, 1e-12);
  // Mirrored heading, mirrored answer: heading +x, v_pref (0, -1.08).
  const Vec2 mirror = orca_velocity({0, 0}, {0, 0}, 0.3, {0, -1.08}, {}, nonagon, scratch, {1, 0});
  EXPECT_NEAR(mirror.x, got.x, 1e-15);
  EXPECT_NEAR(mirror.y, -got.y, 1e-15);
  // Straight behind is a vertex on the circle: (-1.2, 0) goes to (-1.1, 0), as on the disc.
  const Vec2 back = orca_velocity({0, 0}, {0, 0}, 0.3, {-1.2, 0}, {}, nonagon, scratch, {1, 0});
  EXPECT_NEAR(back.x, -1.1, 1e-12);
  EXPECT_NEAR(back.y, 0.0, 1e-12);
  // The edges lead the constraint list.
  ASSERT_EQ(scratch.lines.size(), kVelocitySetEdges);
  // The certificate must not wave through a v_pref outside the nonagon (1.08 > 1.0337) but
  // may one inside it.
  const auto none = [](std::size_t) { return OrcaNeighbour{}; };
  EXPECT_FALSE(
      orca_detail::preferred_is_certainly_allowed({0, 0}, {0, 0}, 0.3, pref, 0, none, nonagon));
  EXPECT_TRUE(
      orca_detail::preferred_is_certainly_allowed({0, 0}, {0, 0}, 0.3, {0, 1.0}, 0, none, nonagon));
}

// A half-plane the disc can meet but the nonagon cannot. B overlaps A from below: A at 0, B at
// (0, -0.01), both at rest, R = 0.6, dt = 0.27 s: u = (0.59 / 0.27)(0, 1), A's half-plane is
// v_y >= 0.295 / 0.27 = 1.0926 m/s. The disc (reach 1.1 along +y) meets it at (0, 1.0926); the
// nonagon with heading +x reaches only 1.1 sin 100 = 1.0833 along +y (its vertex at 100
// degrees), so the set is empty: the engine waits (zero); the least-violation fallback keeps
// the nonagon hard and returns that vertex.
TEST(OrcaVelocitySet, EmptyOnlyForTheNonagon) {
  OrcaScratch scratch;
  OrcaParams disc;
  disc.time_step_s = 0.27;
  OrcaParams nonagon = disc;
  nonagon.velocity_set = RuleChoice::Engine;
  const OrcaNeighbour b{{0, -0.01}, {0, 0}, 0.3};
  const Vec2 d = orca_velocity({0, 0}, {0, 0}, 0.3, {0, 0}, {&b, 1}, disc, scratch, {1, 0});
  EXPECT_NEAR(d.x, 0.0, 1e-12);
  EXPECT_NEAR(d.y, 0.295 / 0.27, 1e-12);
  const Vec2 least = orca_velocity({0, 0}, {0, 0}, 0.3, {0, 0}, {&b, 1}, nonagon, scratch, {1, 0});
  const double deg = std::acos(-1.0) / 180.0;
  EXPECT_NEAR(least.x, 1.1 * std::cos(100 * deg), 1e-9);
  EXPECT_NEAR(least.y, 1.1 * std::sin(100 * deg), 1e-9);
  nonagon.infeasible = RuleChoice::Engine;
  const Vec2 wait = orca_velocity({0, 0}, {0, 0}, 0.3, {0, 0}, {&b, 1}, nonagon, scratch, {1, 0});
  EXPECT_EQ(wait.x, 0.0);
  EXPECT_EQ(wait.y, 0.0);
  disc.infeasible = RuleChoice::Engine;  // the disc's set is not empty: no wait
  const Vec2 d2 = orca_velocity({0, 0}, {0, 0}, 0.3, {0, 0}, {&b, 1}, disc, scratch, {1, 0});
  EXPECT_EQ(d2.y, d.y);
}

}  // namespace
}  // namespace swarmform
