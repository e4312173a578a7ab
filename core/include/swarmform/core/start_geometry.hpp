#pragma once
/// \file start_geometry.hpp
/// Start geometry: where the robots of a run stand at t = 0. The one home of every start
/// position in swarmform: the scenario generators (experiments/initial_configuration.hpp), the
/// random series of the assignment baseline (assignment/random_series.hpp), the local runner
/// (local/local_run.hpp) and the benchmarks' formation-N and circle-N scenes
/// (core/movement_scenarios.hpp) all draw their positions here, so tests, tools and benchmarks
/// share one generator per shape.
///
/// Design. A disc start is one generator, disc_start(): robots placed one by one, each drawn
/// uniform in the disc and kept when it is at least a minimum centre distance from every robot
/// placed before (random sequential placement, exact distance test on an ordered grid of cell
/// size = the separation, so no hash order reaches the result). What the older builders did
/// differently is kept as named options, because the bits of their configurations are pinned by
/// tests, golden records and oracle files: how a point in the disc is drawn (DiscSampling),
/// what happens when a robot does not fit (DiscGrowth), whether a heading is drawn after each
/// robot, and the smallest radius that holds n robots (DiscRadiusRule). The scenario
/// generators' choices are the defaults. Every draw comes from the caller's swarmform::Rng, in
/// a fixed order, so a start is a pure function of (options, robots, generator state).
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "swarmform/core/vec2.hpp"

namespace swarmform {

class Rng;

/// How one point uniform over a disc of radius r around c is drawn. Each rule consumes the
/// generator in its own order; the rule is part of the bits of every start that uses it.
enum class DiscSampling {
  /// x, y = U(-1, 1) each, redrawn outside the unit disc, point c + r (x, y): area-uniform, no
  /// libm call (the scenario generators' rule, `uniform_area = true`, and their disc regions).
  SquareRejection,
  /// SquareRejection (origin redrawn too), then the distance rescaled rho -> rho^2 / r: uniform
  /// in distance and angle, denser near the centre (scenario `uniform_area = false`).
  SquareRejectionRadial,
  /// dx, dy = U(-r, r) each, redrawn when dx^2 + dy^2 > r^2: area-uniform (the random series
  /// of the assignment baseline and its oracle files).
  SquareRejectionSpan,
  /// rho = r sqrt(U), phi = 2 pi U, (cos, sin) by det_sincos: area-uniform by inverse CDF
  /// (the benchmarks' formation-N scene; uniform_in_disc()).
  PolarTurn,
  /// rho = r sqrt(U), phi = U(-pi, pi), det_sincos: area-uniform (the local runner's disc).
  PolarSigned,
};

/// What happens when a drawn point is too close to a robot already placed.
enum class DiscGrowth {
  /// After `attempts` failed draws for one robot, the radius grows by `growth_factor` and the
  /// placement starts again from the first robot (the scenario generators').
  RestartGrow,
  /// After every `attempts` consecutive failed draws, the radius grows by `growth_factor`; the
  /// robots placed so far stay (the random series).
  KeepGrow,
  /// The radius never grows; more than `attempts` failed draws in all throw
  /// std::runtime_error (the local runner; formation-N).
  Fixed,
};

/// The smallest disc radius [m] that holds n robots at separation s, by the rule of each
/// builder (the packing fraction is the area of the n discs of diameter s over the disc's).
enum class DiscRadiusRule {
  /// 0.5 s sqrt(n / 0.35): packing fraction 0.35, well below the ~0.55 jamming limit of random
  /// sequential placement (the scenario generators' `fit_radius`; the one rule for new code).
  Packing035,
  /// 0.5 s sqrt(n / 0.25) = s sqrt(n): packing fraction 0.25 (the random series, s = 0.6 m).
  Packing025,
  /// max(5, sqrt(n pi s^2 / (4 0.3) / pi)): packing fraction 0.3, never below 5 m (the local
  /// runner's disc_radius_floor, written as area then radius: its bits differ from Packing035's
  /// formula at 0.3).
  Packing030Floor5,
  /// max(5, 0.9 sqrt(n)) (s not used; packing fraction ~0.13 at s = 0.65 m): formation-N.
  FormationBench,
};

/// The radius of `rule` for n >= 0 robots at separation `separation_m` > 0 [m]. O(1).
double disc_radius(DiscRadiusRule rule, int robots, double separation_m);

/// Options of disc_start(); the defaults are the scenario generators'.
struct DiscStartOptions {
  Vec2 centre{};                   ///< disc centre [m]
  double radius_m = 10.0;          ///< initial disc radius [m], > 0
  double min_separation_m = 0.65;  ///< minimum centre distance of two robots [m], > 0
  DiscSampling sampling = DiscSampling::SquareRejection;  ///< how a point is drawn
  DiscGrowth growth = DiscGrowth::RestartGrow;            ///< when a robot does not fit
  long attempts = 2000;        ///< failed draws before growing (or, Fixed, in all), >= 1
  double growth_factor = 1.1;  ///< radius multiplier of a growth, > 1 (not used by Fixed)
  /// Draw a heading U(-pi, pi) [rad] right after each placed robot (the local runner's order);
  /// else no headings are drawn (the caller draws them, e.g. draw_headings()).
  bool interleaved_headings = false;
};

/// A generated start: positions, headings (when drawn) and the radius finally used.
struct DiscStart {
  std::vector<Vec2> positions;   ///< (robots) [m], pairwise distance >= min_separation_m
  std::vector<double> headings;  ///< (robots) [rad] with interleaved_headings, else empty
  double radius_m = 0.0;         ///< radius after growth [m]
};

/// Places `robots` >= 0 robots in a disc by `options`, drawing from `rng`. Throws
/// std::invalid_argument for robots < 0 or options out of range, std::runtime_error when a
/// Fixed disc cannot hold them. Cost O(n log n) expected (ordered-grid separation test).
DiscStart disc_start(Rng& rng, int robots, const DiscStartOptions& options);

/// One point uniform in the disc of `radius` [m] around `centre` by `sampling`; consumes `rng`
/// as disc_start() does for one draw.
Vec2 point_in_disc(Rng& rng, Vec2 centre, double radius, DiscSampling sampling);

/// Uniform point in the disc of radius `radius` around `centre` (inverse-CDF radius):
/// point_in_disc with DiscSampling::PolarTurn.
Vec2 uniform_in_disc(Rng& rng, Vec2 centre, double radius);

/// A region of a regions start (the five test levels): a disc or an axis-aligned rectangle.
struct StartRegion {
  Vec2 centre{};          ///< centre [m]
  bool disc = false;      ///< a disc of radius_m, else a rectangle of size
  double radius_m = 0.0;  ///< disc radius [m]
  Vec2 size{};            ///< rectangle width and height [m]
  int count = 0;          ///< robots in the region, >= 0
};

/// Outcome of fill_regions(): the positions, or where it stopped.
struct RegionFill {
  std::vector<Vec2> positions;  ///< (robots) [m], region by region, in placement order
  /// The region (index) that could not hold its robots, with how many of them were placed;
  /// empty when every robot was placed.
  std::optional<std::size_t> failed_region;
  int placed_in_failed = 0;  ///< robots of failed_region placed before it stopped
};

/// Fills the regions in order, each robot drawn uniform in its region (a disc by
/// SquareRejection, a rectangle by centre + size (U - 1/2)) and kept at `min_separation_m`
/// from every robot placed before, in any region; `attempts` failed draws for one robot stop
/// the fill (RegionFill::failed_region). Cost O(n log n) expected.
RegionFill fill_regions(Rng& rng, std::span<const StartRegion> regions, double min_separation_m,
                        long attempts = 2000);

/// n headings [rad]: `fixed` for every robot, else each U(-pi, pi) from `rng` in robot order.
std::vector<double> draw_headings(Rng& rng, std::size_t n, std::optional<double> fixed);

/// n robots evenly on a circle of `radius` [m] around the origin, robot i at angle 2 pi i / n
/// (det_sincos). Deterministic, no generator. O(n).
std::vector<Vec2> circle_start(int robots, double radius);

}  // namespace swarmform
