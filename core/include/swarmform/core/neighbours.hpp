#pragma once
/// \file neighbours.hpp
/// 2-D fixed-radius neighbour search over the robots' positions, used to build the Verlet
/// lists from which the V_s / V_l sensing queries and the ORCA neighbourhoods are answered.
///
/// Two interchangeable backends answer the same queries with the same (exact) results:
///  - CgalKdTreeIndex: CGAL's Kd_tree with Fuzzy_sphere range search (design card);
///  - UniformGridIndex: a bucket grid with cell size equal to the query radius, counting-sort
///    built (O(n)), cache-friendly cell-ordered storage.
/// Results are sorted by robot id, so every backend returns bit-identical lists. A point at
/// distance exactly r is inside (|p - q|^2 <= r^2 evaluated in double).
#include <memory>
#include <span>
#include <string_view>
#include <vector>

#include "swarmform/core/vec2.hpp"

namespace swarmform {

/// Which spatial index builds the neighbour lists.
enum class NeighbourBackend { Grid, CgalKdTree };

/// Parses "grid" or "cgal"; throws std::invalid_argument otherwise.
NeighbourBackend parse_neighbour_backend(std::string_view name);
/// "grid" or "cgal".
std::string_view to_string(NeighbourBackend b);

/// A spatial index over a point set, rebuilt whenever the points move.
class NeighbourIndex {
 public:
  virtual ~NeighbourIndex() = default;
  /// (Re)builds the index over points (xs[k], ys[k]), k = 0..n-1. `cell_hint_m` is the radius
  /// of the queries to come (the grid uses it as its cell size). Reuses storage.
  virtual void build(std::span<const double> xs, std::span<const double> ys,
                     double cell_hint_m) = 0;
  /// Appends to `out` the ids k with |p_k - q|^2 <= r^2, sorted by id. `out` is cleared first.
  virtual void query_radius(Vec2 q, double r, std::vector<int>& out) const = 0;
  /// The same set as query_radius() in the backend's own (deterministic) order, without the
  /// sort: for callers that order the result themselves (the Verlet-list build).
  virtual void query_radius_unordered(Vec2 q, double r, std::vector<int>& out) const {
    query_radius(q, r, out);
  }
  /// Appends to `out` the ids of the k nearest points to q (ties by smaller id), sorted by
  /// (distance, id). `out` is cleared first. Returns fewer if fewer points exist.
  virtual void query_k_nearest(Vec2 q, std::size_t k, std::vector<int>& out) const = 0;
  /// Backend name for reports.
  virtual std::string_view name() const = 0;
};

/// Creates an index of the given backend.
std::unique_ptr<NeighbourIndex> make_neighbour_index(NeighbourBackend backend);

/// Brute-force O(n) reference of query_radius (tests and tiny swarms).
void brute_force_radius(std::span<const double> xs, std::span<const double> ys, Vec2 q, double r,
                        std::vector<int>& out);

}  // namespace swarmform
