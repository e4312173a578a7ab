/// \file orca.cpp
/// ORCA's public entry points (core/include/swarmform/core/orca.hpp). The algorithm, with its
/// design note, is in orca_kernel.hpp, which the movement step includes too.
#include "swarmform/core/orca.hpp"

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include "orca_kernel.hpp"

namespace swarmform {

namespace {

/// Throws std::invalid_argument unless `value` is finite and > 0.
void require_positive(double value, const char* field, const char* unit) {
  if (std::isfinite(value) && value > 0.0) return;
  char buf[160];
  std::snprintf(buf, sizeof buf, "OrcaParams.%s must be finite and > 0 [%s], got %g", field, unit,
                value);
  throw std::invalid_argument(buf);
}

}  // namespace

void OrcaParams::validate() const {
  require_positive(time_horizon_s, "time_horizon_s", "s");
  require_positive(max_speed_mps, "max_speed_mps", "m/s");
  require_positive(time_step_s, "time_step_s", "s");
}

void OrcaScratch::reserve(std::size_t max_neighbours) {
  lines.reserve(max_neighbours);
  projected.reserve(max_neighbours);
}

Vec2 orca_velocity(Vec2 position, Vec2 velocity, double radius_m, Vec2 preferred,
                   std::span<const OrcaNeighbour> neighbours, const OrcaParams& params,
                   OrcaScratch& scratch, Vec2 heading) {
  return orca_detail::orca_velocity_of(
      position, velocity, radius_m, preferred, neighbours.size(),
      [&](std::size_t c) -> const OrcaNeighbour& { return neighbours[c]; }, params, scratch,
      heading);
}

Vec2 orca_velocity(Vec2 position, Vec2 velocity, double radius_m, Vec2 preferred,
                   std::span<const int> neighbour_ids, const OrcaColumns& columns,
                   const OrcaParams& params, OrcaScratch& scratch, Vec2 heading) {
  return orca_detail::orca_velocity_columns(position, velocity, radius_m, preferred, neighbour_ids,
                                            columns, params, scratch, heading);
}

}  // namespace swarmform
