#include "swarmform/assignment/random_series.hpp"

#include <stdexcept>
#include <string>
#include <utility>

#include "swarmform/core/rng.hpp"
#include "swarmform/core/start_geometry.hpp"

namespace swarmform::assignment {

RandomSeriesInstance random_series_instance(int n, std::uint64_t seed) {
  if (n < 0)
    throw std::invalid_argument("random_series_instance: n = " + std::to_string(n) + " < 0");
  constexpr double kMinDistance = 0.6;
  RandomSeriesInstance inst;
  inst.formation.origin = {0.0, 0.0};
  inst.formation.column_dir = {0.0, 1.0};
  inst.formation.spacing_m = 1.4;
  inst.formation.columns = 10;
  inst.centre = {0.0, inst.formation.spacing_m};  // middle of row 1 (b1 = +y)
  Rng rng(seed);
  DiscStartOptions o;
  o.centre = inst.centre;
  o.radius_m = rng.uniform(5.0, 20.0);
  const double crowded = disc_radius(DiscRadiusRule::Packing025, n, kMinDistance);
  if (o.radius_m < crowded) o.radius_m = crowded;
  o.min_separation_m = kMinDistance;
  o.sampling = DiscSampling::SquareRejectionSpan;
  o.growth = DiscGrowth::KeepGrow;  // every 20 000 consecutive rejections: R x 1.05
  o.attempts = 20000;
  o.growth_factor = 1.05;
  DiscStart d = disc_start(rng, n, o);
  inst.robots = std::move(d.positions);
  inst.radius_m = d.radius_m;
  return inst;
}

}  // namespace swarmform::assignment
