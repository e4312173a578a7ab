#pragma once
// Private: the uniform-grid backend of NeighbourIndex (see neighbours.hpp).
#include <cstdint>
#include <span>
#include <vector>

#include "swarmform/core/neighbours.hpp"

namespace swarmform {

/// Bucket grid with cells of the query radius; points stored cell by cell (counting sort) so
/// a query scans 3 contiguous runs of memory for r <= cell size.
class UniformGridIndex final : public NeighbourIndex {
 public:
  void build(std::span<const double> xs, std::span<const double> ys, double cell_hint_m) override;
  void query_radius(Vec2 q, double r, std::vector<int>& out) const override;
  void query_radius_unordered(Vec2 q, double r, std::vector<int>& out) const override;
  void query_k_nearest(Vec2 q, std::size_t k, std::vector<int>& out) const override;
  std::string_view name() const override { return "grid"; }

 private:
  struct Entry {
    double x, y;
    int id;
  };
  double cell_ = 1.0, inv_cell_ = 1.0, min_x_ = 0.0, min_y_ = 0.0;
  int nx_ = 1, ny_ = 1;
  std::vector<double> xs_, ys_;
  std::vector<std::uint32_t> cell_start_, cell_of_, cursor_;
  std::vector<Entry> sorted_;
};

/// k nearest by radius doubling over any backend (ties by id); see neighbours.cpp.
void k_nearest_by_growing_radius(const NeighbourIndex& index, std::span<const double> xs,
                                 std::span<const double> ys, Vec2 q, std::size_t k,
                                 double start_radius, std::vector<int>& out);

}  // namespace swarmform
