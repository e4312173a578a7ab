// The science gate (reports/science_compare.hpp) on synthetic records: identical records pass
// without tests, a planted 15 % shift of one bin's ratios moves that cell only, a changed
// trajectory with the same distribution (resampled ratios) does not move, a collapse of the
// converged share moves the cell, the deterministic reference cell moves by the floor alone.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "swarmform/core/rng.hpp"
#include "swarmform/reports/science_compare.hpp"

using namespace swarmform::reports;

namespace {

/// A random series of 60 paired runs: n in [4, 80], ratio ~ U(1.2, 1.8) * (shift if n > 40).
std::vector<RunRecord> series(std::uint64_t seed, double shift_big = 1.0,
                              double converged_share = 1.0) {
  swarmform::Rng rng(seed);
  std::vector<RunRecord> out;
  for (long run = 0; run < 60; ++run) {
    RunRecord r;
    r.scenario = "random-nc4";
    r.policy = "local";
    r.run = run;
    r.n = 4 + static_cast<int>(run % 77);
    r.seed = static_cast<std::uint64_t>(run);
    r.optimal_time_s = 10.0;
    r.converged = rng.uniform01() < converged_share;
    if (r.converged) {
      r.ratio = rng.uniform(1.2, 1.8) * (r.n > 40 ? shift_big : 1.0);
      r.convergence_time_s = 10.0 * r.ratio;
    }
    r.label = r.converged ? "converged" : "timeout";
    out.push_back(r);
  }
  RunRecord ref;
  ref.scenario = "level-1";
  ref.policy = "optimal";
  ref.n = 41;
  ref.converged = true;
  ref.convergence_time_s = 8.0;
  out.push_back(ref);
  return out;
}

std::vector<ScienceCell> cells() {
  ScienceCell small{"up to 40", "random-nc4", "local", 1, 40, CellMetric::Ratio};
  ScienceCell big{"40 to 80", "random-nc4", "local", 41, 80, CellMetric::Ratio};
  ScienceCell ref{"level-1 ref", "level-1", "optimal", 1, 1 << 30, CellMetric::ConvergenceTime};
  return {small, big, ref};
}

TEST(ScienceCompare, IdenticalRecordsPass) {
  const auto g = series(1);
  auto n = g;
  for (RunRecord& r : n) r.wall_time_s = 99.0;  // not deterministic: ignored
  const ScienceComparison c = compare_science(g, n, cells(), {});
  EXPECT_TRUE(c.identical());
  EXPECT_FALSE(c.any_moved());
  EXPECT_NE(science_markdown(c, {}).find("identical"), std::string::npos);
}

TEST(ScienceCompare, PlantedShiftMovesOnlyItsCell) {
  const ScienceComparison c = compare_science(series(1), series(1, 1.15), cells(), {});
  EXPECT_FALSE(c.identical());
  EXPECT_GT(c.differing, 0);
  ASSERT_EQ(c.cells.size(), 3u);
  EXPECT_FALSE(c.cells[0].moved);
  EXPECT_EQ(c.cells[0].differing, 0);
  EXPECT_TRUE(c.cells[1].moved);
  EXPECT_NEAR(c.cells[1].shift_pct, 15.0, 0.5);  // same draws, scaled
  EXPECT_LT(c.cells[1].p, 0.01);
  EXPECT_FALSE(c.cells[2].moved);
  const std::string md = science_markdown(c, {});
  EXPECT_NE(md.find("| 40 to 80 |"), std::string::npos) << md;
  EXPECT_NE(md.find("**moved**"), std::string::npos);
  EXPECT_EQ(md.find("| up to 40 |"), std::string::npos) << "unchanged cells are not listed";
}

TEST(ScienceCompare, ResampledTrajectoriesDoNotMove) {
  // Every record differs (other draws), the distributions are the same: 50 seeds, no cell moves.
  int moved = 0;
  for (std::uint64_t s = 0; s < 50; ++s) {
    const ScienceComparison c = compare_science(series(100 + s), series(900 + s), cells(), {});
    EXPECT_FALSE(c.identical());
    moved += c.any_moved();
  }
  EXPECT_EQ(moved, 0);
}

TEST(ScienceCompare, ConvergedShareCollapseMoves) {
  const ScienceComparison c = compare_science(series(1), series(1, 1.0, 0.4), cells(), {});
  EXPECT_TRUE(c.cells[0].moved);
  EXPECT_LT(c.cells[0].converged_shift, -0.3);
  EXPECT_LT(c.cells[0].converged_p, 0.01);
}

TEST(ScienceCompare, ReferenceRunMovesByTheFloorAlone) {
  auto n = series(1);
  n.back().convergence_time_s = 8.2;  // +2.5 %: under the 5 % floor
  EXPECT_FALSE(compare_science(series(1), n, cells(), {}).cells[2].moved);
  n.back().convergence_time_s = 9.0;  // +12.5 %
  EXPECT_TRUE(compare_science(series(1), n, cells(), {}).cells[2].moved);
}

TEST(ScienceCompare, MissingAndExtraRecordsAreCounted) {
  auto n = series(1);
  n.pop_back();
  const ScienceComparison c = compare_science(series(1), n, cells(), {});
  EXPECT_EQ(c.missing, 1);
  EXPECT_TRUE(c.cells[2].moved);  // the cell vanished
  ScienceOptions bad;
  bad.alpha = 0;
  EXPECT_THROW(compare_science(series(1), n, cells(), bad), std::invalid_argument);
}

}  // namespace
