#pragma once
/// \file random_series.hpp
/// The random-series start geometry (and of the shared assignment oracle): n robots
/// uniform in a disc around the middle of the second formation row, no two closer than
/// 0.6 m, in front of a 10-column formation with d = 1.4 m. Shared by the benchmarks, the
/// tests and the experiments so that every measurement uses the same instances.
#include <cstdint>
#include <vector>

#include "swarmform/core/formation.hpp"
#include "swarmform/core/vec2.hpp"

namespace swarmform::assignment {

/// One start configuration.
struct RandomSeriesInstance {
  FormationDef
      formation;  ///< origin (0, 0), b1 = (0, 1) (rows go +y, y-down frame), d = 1.4, n_c = 10
  double radius_m = 0.0;  ///< disc radius actually used [m]: uniform in [5, 20], grown if crowded
  Vec2 centre{};          ///< disc centre = middle of row 1 = (0, d) [m]
  std::vector<Vec2> robots;  ///< (n) robot positions [m], pairwise distance >= 0.6 m
};

/// Draws instance `seed` with n robots (n >= 0) using swarmform::Rng only (no std
/// distributions, so the same bits on every platform). R ~ U[5, 20] m is drawn first; if
/// R < 0.6 sqrt(n) m (at most 25% of the disc covered by 0.6 m discs), R is raised to that so
/// that rejection sampling stays fast; every 20 000 consecutive rejections grow R by 5%.
/// Points are drawn uniform in the disc by rejection from its bounding square (exact
/// arithmetic, no trigonometry). Drawn by core/start_geometry.hpp's disc_start()
/// (DiscSampling::SquareRejectionSpan, DiscGrowth::KeepGrow, DiscRadiusRule::Packing025).
/// Cost O(n log n) expected (ordered-grid distance checks).
RandomSeriesInstance random_series_instance(int n, std::uint64_t seed);

}  // namespace swarmform::assignment
