// Unicycle integration (closed form) and overlap resolution (invariants).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <vector>

#include "swarmform/core/det_math.hpp"
#include "swarmform/core/physics.hpp"
#include "swarmform/core/rng.hpp"

using namespace swarmform;

TEST(Physics, StraightLine) {
  const Pose p = integrate_unicycle({{1, 2}, 0.5}, 2.0, 0.0, 0.25);
  EXPECT_NEAR(p.position.x, 1 + 0.5 * std::cos(0.5), 1e-15);
  EXPECT_NEAR(p.position.y, 2 + 0.5 * std::sin(0.5), 1e-15);
  EXPECT_DOUBLE_EQ(p.heading, 0.5);
}

TEST(Physics, ArcStaysOnTurningCircle) {
  // v = 1, w = 2: radius 0.5, centre at p + 0.5 (-sin h, cos h).
  const Pose s{{0, 0}, 0.3};
  const Vec2 centre{-0.5 * std::sin(0.3), 0.5 * std::cos(0.3)};
  Pose p = s;
  for (int k = 0; k < 1000; ++k) {
    p = integrate_unicycle(p, 1.0, 2.0, 1.0 / 120);
    EXPECT_NEAR(abs(p.position - centre), 0.5, 1e-12);
  }
  // One full turn in pi seconds brings the robot back.
  const Pose q = integrate_unicycle(s, 1.0, 2.0, std::numbers::pi);
  EXPECT_NEAR(q.position.x, 0.0, 1e-12);
  EXPECT_NEAR(q.position.y, 0.0, 1e-12);
}

TEST(Physics, ArcAndLineAgreeAtTheSwitch) {
  const Pose a = integrate_unicycle({{0, 0}, 1.0}, 1.0, 1.2e-7, 1.0 / 120);  // arc branch
  const Pose b = integrate_unicycle({{0, 0}, 1.0}, 1.0, 1.1e-7, 1.0 / 120);  // line branch
  EXPECT_NEAR(a.position.x, b.position.x, 1e-12);
  EXPECT_NEAR(a.position.y, b.position.y, 1e-12);
}

TEST(Physics, ResolvesDenseOverlapsBelowTolerance) {
  Rng rng(5);
  const int n = 60;
  std::vector<double> xs(n), ys(n), radii(n, 0.3);
  for (int k = 0; k < n; ++k) xs[k] = rng.uniform(0, 4), ys[k] = rng.uniform(0, 4);
  xs[1] = xs[0];  // coincident centres
  ys[1] = ys[0];
  std::vector<CandidatePair> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) pairs.push_back({i, j});
  PhysicsParams p;
  p.max_iterations = 1000;
  double cx = 0, cy = 0;
  for (int k = 0; k < n; ++k) cx += xs[k], cy += ys[k];
  const OverlapStats s = resolve_overlaps(xs, ys, radii, pairs, p);
  EXPECT_GT(s.deepest_before_m, 0.5);  // the coincident pair
  EXPECT_LE(s.deepest_after_m, 1e-3);
  for (const auto& pr : pairs)
    EXPECT_GE(std::hypot(xs[pr.j] - xs[pr.i], ys[pr.j] - ys[pr.i]), 0.6 - 1e-3);
  // Equal and opposite pushes keep the centroid.
  double cx2 = 0, cy2 = 0;
  for (int k = 0; k < n; ++k) cx2 += xs[k], cy2 += ys[k];
  EXPECT_NEAR(cx, cx2, 1e-9);
  EXPECT_NEAR(cy, cy2, 1e-9);
}

TEST(Physics, SeparatedPairsAreUntouched) {
  std::vector<double> xs{0, 0.61}, ys{0, 0}, radii{0.3, 0.3};
  const std::vector<CandidatePair> pairs{{0, 1}};
  const OverlapStats s = resolve_overlaps(xs, ys, radii, pairs, PhysicsParams{});
  EXPECT_EQ(s.touching_pairs, 0);
  EXPECT_EQ(xs[1], 0.61);
}

TEST(Physics, TouchingPairsAreTheOnesWithinTheMarginAfterResolution) {
  // Against brute force on the resolved positions, in the order of the pairs.
  Rng rng(11);
  const int n = 40;
  std::vector<double> xs(n), ys(n), radii(n);
  for (int k = 0; k < n; ++k)
    xs[k] = rng.uniform(0, 3), ys[k] = rng.uniform(0, 3), radii[k] = rng.uniform(0.2, 0.4);
  std::vector<CandidatePair> pairs;
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j) pairs.push_back({i, j});
  std::vector<std::uint64_t> touching{42, 43};  // stale entries: must be cleared
  resolve_overlaps(xs, ys, radii, pairs, PhysicsParams{}, {}, &touching);
  std::vector<std::uint64_t> expected;
  for (const auto& pr : pairs)
    if (std::hypot(xs[pr.j] - xs[pr.i], ys[pr.j] - ys[pr.i]) <
        radii[pr.i] + radii[pr.j] + kTouchMargin)
      expected.push_back((static_cast<std::uint64_t>(pr.i) << 32) |
                         static_cast<std::uint32_t>(pr.j));
  EXPECT_GT(expected.size(), 20u);  // the resolution leaves many discs in contact
  EXPECT_EQ(touching, expected);
  // Apart by less than the margin touches; by more does not; neither is pushed.
  std::vector<double> ax{0, 0.6 + 5e-7, 10, 10.6 + 5e-6}, ay{0, 0, 0, 0}, ar(4, 0.3);
  const std::vector<CandidatePair> two{{0, 1}, {2, 3}};
  resolve_overlaps(ax, ay, ar, two, PhysicsParams{}, {}, &touching);
  EXPECT_EQ(touching, std::vector<std::uint64_t>{1});
  EXPECT_EQ(ax[1], 0.6 + 5e-7);
}

TEST(Physics, ValidateRejects) {
  PhysicsParams p;
  p.overlap_tolerance_m = 0.0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
  p = {};
  p.max_iterations = 0;
  EXPECT_THROW(p.validate(), std::invalid_argument);
}

TEST(Physics, DirectedFormMatchesAngleForm) {
  Rng rng(8);
  for (int k = 0; k < 1000; ++k) {
    const double h = rng.uniform(-3.14159, 3.14159), v = rng.uniform(0, 1.1);
    const double w = rng.below(4) == 0 ? 0.0 : rng.uniform(-3.96, 3.96);
    const Pose a = integrate_unicycle({{1, 2}, h}, v, w, 1.0 / 120);
    const DirectedPose b =
        integrate_unicycle_directed({{1, 2}, h, {std::cos(h), std::sin(h)}}, v, w, 1.0 / 120);
    EXPECT_NEAR(a.position.x, b.position.x, 1e-13);
    EXPECT_NEAR(a.position.y, b.position.y, 1e-13);
    EXPECT_NEAR(std::remainder(a.heading - b.heading, 2 * std::numbers::pi), 0.0, 1e-13);
    EXPECT_GT(b.heading, -std::numbers::pi);
    EXPECT_LE(b.heading, std::numbers::pi);
    EXPECT_NEAR(b.direction.x, std::cos(b.heading), 1e-15);
  }
}

// The chord branch (0 < |w dt| < kChordTurn): the form that takes the chord direction, given
// det_sincos of the mid heading, is bit for bit the form that computes it, and on the chord
// both are the angle form's straight step exactly; turns just above the limit take the arc.
TEST(Physics, ChordDirectionFormEqualsTheComputingForm) {
  Rng rng(9);
  const double dt = 1.0 / 120;
  int chords = 0;
  for (int k = 0; k < 2000; ++k) {
    const double h = rng.uniform(-3.14159, 3.14159), v = rng.uniform(0, 1.1);
    const double dh = (rng.below(2) == 0 ? -1.0 : 1.0) * std::pow(10.0, rng.uniform(-15, -8.5));
    const double w = dh / dt;
    const SinCos s0 = det_sincos(h);
    const DirectedPose start{{1, 2}, h, {s0.cos, s0.sin}};
    const double h1 = end_heading(h, w, dt);
    const SinCos e = det_sincos(h1), mid = det_sincos(h + 0.5 * (w * dt));
    const DirectedPose a = integrate_unicycle_directed(start, v, w, dt, h1, {e.cos, e.sin});
    const DirectedPose b =
        integrate_unicycle_directed(start, v, w, dt, h1, {e.cos, e.sin}, {mid.cos, mid.sin});
    const auto bits = [](double d) { return std::bit_cast<std::uint64_t>(d); };
    ASSERT_EQ(bits(a.position.x), bits(b.position.x)) << "dh " << w * dt;
    ASSERT_EQ(bits(a.position.y), bits(b.position.y)) << "dh " << w * dt;
    if (std::fabs(w * dt) < kChordTurn) {
      ++chords;
      const Pose c = integrate_unicycle({{1, 2}, h}, v, w, dt);
      ASSERT_EQ(bits(a.position.x), bits(c.position.x)) << "dh " << w * dt;
      ASSERT_EQ(bits(a.position.y), bits(c.position.y)) << "dh " << w * dt;
    }
  }
  EXPECT_GT(chords, 1500);  // most draws are on the chord branch, some on the arc
  EXPECT_LT(chords, 2000);
}

// The engine's contact response (sweep_and_slide), hand-worked. Robot 0 at (0, 0) plans the
// move (1, 0); robot 1 stands at (1, 0.36); R = 0.6. Contact where (t - 1)^2 + 0.36^2 = 0.36,
// t = 1 - 0.48 = 0.52, at (0.52, 0); normal n = ((0.52, 0) - (1, 0.36)) / 0.6 = (-0.8, -0.6).
// The rest (0.48, 0) minus its normal part (-0.384) n slides to (0.1728, -0.2304): the end is
// (0.6928, -0.2304), 0.6655 m from robot 1, which is not moved. The text response would move
// robot 0 to (1, 0), 0.36 m from robot 1, then push both apart.
TEST(Physics, SweepStopsAtTheContactAndSlidesAlongIt) {
  std::vector<double> xs{1.0, 1.0}, ys{0.0, 0.36};
  const std::vector<double> x0{0.0, 1.0}, y0{0.0, 0.36}, radii{0.3, 0.3};
  const std::vector<CandidatePair> pairs{{0, 1}};
  SweepScratch scratch;
  EXPECT_EQ(sweep_and_slide(xs, ys, radii, x0, y0, pairs, scratch), 1);
  EXPECT_NEAR(xs[0], 0.6928, 1e-12);
  EXPECT_NEAR(ys[0], -0.2304, 1e-12);
  EXPECT_EQ(xs[1], 1.0);
  EXPECT_EQ(ys[1], 0.36);
  EXPECT_GT(std::hypot(xs[0] - 1.0, ys[0] - 0.36), 0.6);
}

// Head-on: the slide has no tangential part, so the robot stops at the contact (0.6, 0);
// a move away from a touching partner is free; a pair that never meets is untouched.
TEST(Physics, SweepHeadOnStopsMovingAwayIsFree) {
  const std::vector<double> radii{0.3, 0.3};
  const std::vector<CandidatePair> pairs{{0, 1}};
  SweepScratch scratch;
  {
    std::vector<double> xs{1.0, 1.2}, ys{0.0, 0.0};
    const std::vector<double> x0{0.0, 1.2}, y0{0.0, 0.0};
    EXPECT_EQ(sweep_and_slide(xs, ys, radii, x0, y0, pairs, scratch), 1);
    EXPECT_NEAR(xs[0], 0.6, 1e-12);
    EXPECT_EQ(ys[0], 0.0);
  }
  {
    std::vector<double> xs{-0.5, 0.6}, ys{0.0, 0.0};  // touching at the start, 0 moves away
    const std::vector<double> x0{0.0, 0.6}, y0{0.0, 0.0};
    EXPECT_EQ(sweep_and_slide(xs, ys, radii, x0, y0, pairs, scratch), 0);
    EXPECT_EQ(xs[0], -0.5);
  }
  {
    std::vector<double> xs{1.0, 1.0}, ys{0.0, 0.7};  // passes 0.7 m from robot 1
    const std::vector<double> x0{0.0, 1.0}, y0{0.0, 0.7};
    EXPECT_EQ(sweep_and_slide(xs, ys, radii, x0, y0, pairs, scratch), 0);
    EXPECT_EQ(xs[0], 1.0);
  }
}

// Id order: robot 0 moves first and meets robot 1 at its start; robot 1 then meets robot 0 at
// its final place. Both plan to swap places along x (2 m apart, moves of 1.5 m): robot 0
// stops at x = 1.4 (0.6 short of robot 1's start 2.0); robot 1 then stops 0.6 short of 1.4.
TEST(Physics, SweepMovesRobotsOneAfterTheOtherInIdOrder) {
  std::vector<double> xs{1.5, 0.5}, ys{0.0, 0.0};
  const std::vector<double> x0{0.0, 2.0}, y0{0.0, 0.0}, radii{0.3, 0.3};
  const std::vector<CandidatePair> pairs{{0, 1}};
  SweepScratch scratch;
  EXPECT_EQ(sweep_and_slide(xs, ys, radii, x0, y0, pairs, scratch), 2);
  EXPECT_NEAR(xs[0], 1.4, 1e-12);
  EXPECT_NEAR(xs[1], 2.0, 1e-12);
}
