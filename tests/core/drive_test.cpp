// Preferred velocity (Eq. 2.10) and non-holonomic controls (Eq. 2.11).
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "swarmform/core/drive.hpp"

using namespace swarmform;
constexpr double pi = std::numbers::pi;

TEST(Drive, PreferredVelocityClosedForm) {
  const DriveParams p;  // V = 1 m/s, K = 0.2 m
  Vec2 v = preferred_velocity({0, 0}, {3, 4}, p);
  EXPECT_NEAR(v.x, 0.6, 1e-15);
  EXPECT_NEAR(v.y, 0.8, 1e-15);
  v = preferred_velocity({0, 0}, {0.1, 0}, p);  // inside K: V |g - p| / K = 0.5
  EXPECT_NEAR(v.x, 0.5, 1e-15);
  EXPECT_EQ(preferred_velocity({1, 1}, {1, 1}, p), (Vec2{0, 0}));
}

// The movement step's span form against the scalar Eq. 2.10, bit for bit: distances from 0
// (goal == position) through subnormal, inside K, at K exactly and far away, NaN and infinite
// coordinates, every length 0..9 (the odd last robot is scalar) and 2 x 10^5 robots; two
// parameter sets.
TEST(Drive, PreferredVelocitiesEqualTheScalarCallBitForBit) {
  std::mt19937_64 rng(20261223);
  std::uniform_real_distribution<double> pos(-50.0, 50.0), unit(-1.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 9), special(0, 47);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  DriveParams odd;
  odd.preferred_speed_mps = 0.73;
  odd.slowdown_distance_m = 1.3;
  long compared = 0;
  for (const DriveParams& p : {DriveParams{}, odd}) {
    for (std::size_t n : {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 200000}) {
      std::vector<double> x(n), y(n), gx(n), gy(n), vx(n, 7.0), vy(n, 7.0);
      for (std::size_t r = 0; r < n; ++r) {
        x[r] = pos(rng);
        y[r] = pos(rng);
        // Goal offsets: 0 (at the goal), subnormal, 1 nm, inside K, around K, far.
        constexpr double kOffsets[] = {0.0, 1e-310, 1e-9, 0.5, 1.0, 10.0, 10.0, 10.0, 10.0, 10.0};
        const double k = kOffsets[kind(rng)];
        const double scale = (k == 0.5 || k == 1.0) ? k * p.slowdown_distance_m : k;
        gx[r] = x[r] + scale * unit(rng);
        gy[r] = y[r] + scale * unit(rng);
        const int nonfinite = special(rng);  // 1 robot in 16 gets a non-finite coordinate
        if (nonfinite == 0) gx[r] = nan;
        if (nonfinite == 1) y[r] = inf;
        if (nonfinite == 2) gy[r] = -inf;
        if (r % 97 == 5) {  // exactly K away along an axis
          gx[r] = x[r] + p.slowdown_distance_m;
          gy[r] = y[r];
        }
      }
      preferred_velocities(x.data(), y.data(), gx.data(), gy.data(), n, p, vx.data(), vy.data());
      for (std::size_t r = 0; r < n; ++r) {
        const Vec2 want = preferred_velocity({x[r], y[r]}, {gx[r], gy[r]}, p);
        ASSERT_EQ(std::bit_cast<std::uint64_t>(vx[r]), std::bit_cast<std::uint64_t>(want.x))
            << "n " << n << " robot " << r << ": " << vx[r] << " vs " << want.x;
        ASSERT_EQ(std::bit_cast<std::uint64_t>(vy[r]), std::bit_cast<std::uint64_t>(want.y))
            << "n " << n << " robot " << r << ": " << vy[r] << " vs " << want.y;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 2 * (45 + 200000));
}

TEST(Drive, ZeroHeadingErrorKeepsFullSpeed) {
  const DriveParams p;
  const DriveControls c = nonholonomic_controls({0.7, 0.0}, 0.0, p);
  EXPECT_DOUBLE_EQ(c.linear_mps, 0.7);
  EXPECT_DOUBLE_EQ(c.angular_rps, 0.0);
}

TEST(Drive, SmallAngleLimitIsContinuous) {
  const DriveParams p;
  for (double theta : {1e-9, 1e-7, 1e-6, 1.0001e-6, 1e-5, 1e-3}) {
    const DriveControls c = nonholonomic_controls({std::cos(theta), std::sin(theta)}, 0.0, p);
    // Series of theta sin(theta) / (2 (1 - cos theta)) to fourth order (a closed-form truth
    // free of the cancellation in 1 - cos theta).
    const double series = 1.0 - theta * theta / 12.0 - theta * theta * theta * theta / 720.0;
    EXPECT_NEAR(c.linear_mps, series, 1e-14) << theta;
    EXPECT_NEAR(c.angular_rps, theta / p.orientation_time_s, 1e-12);
  }
}

TEST(Drive, Eq211FactorInsideReachableRange) {
  const DriveParams p;  // omega_max T = 0.792 rad
  const double theta = 0.7;
  const DriveControls c =
      nonholonomic_controls({2.0 * std::cos(theta), 2.0 * std::sin(theta)}, 0.0, p);
  EXPECT_NEAR(c.linear_mps, 2.0 * theta * std::sin(theta) / (2.0 * (1.0 - std::cos(theta))), 1e-12);
  EXPECT_NEAR(c.angular_rps, theta / 0.2, 1e-12);
}

TEST(Drive, TurnsInPlaceWhenErrorCannotBeClosed) {
  const DriveParams p;
  DriveControls c = nonholonomic_controls({-1.0, 0.0}, 0.0, p);  // theta = pi
  EXPECT_EQ(c.linear_mps, 0.0);
  EXPECT_DOUBLE_EQ(std::fabs(c.angular_rps), p.max_angular_speed_rps);
  c = nonholonomic_controls({std::cos(0.8), std::sin(0.8)}, 0.0, p);  // just beyond 0.792
  EXPECT_EQ(c.linear_mps, 0.0);
  EXPECT_DOUBLE_EQ(c.angular_rps, p.max_angular_speed_rps);
}

TEST(Drive, EngineTurnsInPlaceAtThetaOverT) {
  // houskan/swarm: omega = theta / T unclamped, v = 0 once |theta| / T > omega_max.
  DriveParams p;
  p.turn_in_place = RuleChoice::Engine;
  DriveControls c = nonholonomic_controls({-1.0, 1e-9}, 0.0, p);  // theta just below pi
  EXPECT_EQ(c.linear_mps, 0.0);
  EXPECT_NEAR(c.angular_rps, std::numbers::pi / p.orientation_time_s, 1e-6);  // 15.7 rad/s
  c = nonholonomic_controls({std::cos(-0.8), std::sin(-0.8)}, 0.0, p);
  EXPECT_EQ(c.linear_mps, 0.0);
  EXPECT_NEAR(c.angular_rps, -0.8 / p.orientation_time_s, 1e-12);
  // Inside the reachable range both choices are the same controls, bit for bit.
  const DriveParams text;
  const DriveControls a = nonholonomic_controls({std::cos(0.5), std::sin(0.5)}, 0.0, p);
  const DriveControls b = nonholonomic_controls({std::cos(0.5), std::sin(0.5)}, 0.0, text);
  EXPECT_EQ(a.linear_mps, b.linear_mps);
  EXPECT_EQ(a.angular_rps, b.angular_rps);
}

TEST(Drive, SignSymmetry) {
  const DriveParams p;
  for (double theta : {0.1, 0.5, 0.79, 1.5, 3.0}) {
    const DriveControls a = nonholonomic_controls({std::cos(theta), std::sin(theta)}, 0.0, p);
    const DriveControls b = nonholonomic_controls({std::cos(-theta), std::sin(-theta)}, 0.0, p);
    EXPECT_DOUBLE_EQ(a.linear_mps, b.linear_mps);
    EXPECT_DOUBLE_EQ(a.angular_rps, -b.angular_rps);
    EXPECT_GT(a.angular_rps, 0.0);
  }
}

TEST(Drive, HeadingWrapsAcrossPi) {
  const DriveParams p;
  // Heading 179 deg, desired -179 deg: error +2 deg, not -358 deg.
  const double h = 179.0 * pi / 180.0, g = -179.0 * pi / 180.0;
  const DriveControls c = nonholonomic_controls({std::cos(g), std::sin(g)}, h, p);
  EXPECT_NEAR(c.angular_rps, (2.0 * pi / 180.0) / 0.2, 1e-9);
  EXPECT_NEAR(wrap_angle(3 * pi), pi, 1e-12);
  EXPECT_NEAR(wrap_angle(-pi), pi, 1e-12);
}

TEST(Drive, ValidateRejectsOutOfRange) {
  DriveParams p;
  p.preferred_speed_mps = 2.0;  // above v_max
  EXPECT_THROW(p.validate(1.1), std::invalid_argument);
  p = {};
  p.orientation_time_s = NAN;
  EXPECT_THROW(p.validate(1.1), std::invalid_argument);
  p = {};
  EXPECT_NO_THROW(p.validate(1.1));
}

TEST(Drive, DirectionFormMatchesHeadingForm) {
  const DriveParams p;
  for (int k = 0; k < 2000; ++k) {
    const double h = -3.1 + 0.0031 * k, a = 0.5 - 0.0007 * k;
    const Vec2 v{0.9 * std::cos(a), 0.9 * std::sin(a)};
    const DriveControls x = nonholonomic_controls(v, h, p);
    const DriveControls y = nonholonomic_controls(v, Vec2{std::cos(h), std::sin(h)}, p);
    EXPECT_NEAR(x.linear_mps, y.linear_mps, 1e-12);
    EXPECT_NEAR(x.angular_rps, y.angular_rps, 1e-12);
    // Eq. 2.11 directly, where the robot can turn in time.
    const double theta = wrap_angle(a - h);
    if (std::fabs(theta) < 0.79 && std::fabs(theta) > 1e-3) {
      EXPECT_NEAR(y.linear_mps, 0.9 * theta * std::sin(theta) / (2 * (1 - std::cos(theta))), 1e-9);
    }
  }
}
