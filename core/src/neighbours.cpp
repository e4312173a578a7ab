// Neighbour search backends. Both return exactly the same lists: each candidate found by the
// backend is re-checked with the same double expression |p - q|^2 <= r^2, and lists are sorted.
#include "swarmform/core/neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "uniform_grid.hpp"

namespace swarmform {

NeighbourBackend parse_neighbour_backend(std::string_view name) {
  if (name == "grid") return NeighbourBackend::Grid;
  if (name == "cgal") return NeighbourBackend::CgalKdTree;
  throw std::invalid_argument("neighbour backend '" + std::string(name) +
                              "' is unknown: allowed grid, cgal");
}

std::string_view to_string(NeighbourBackend b) {
  return b == NeighbourBackend::Grid ? "grid" : "cgal";
}

std::unique_ptr<NeighbourIndex> make_cgal_kd_tree_index();  // cgal_kd_tree.cpp

std::unique_ptr<NeighbourIndex> make_neighbour_index(NeighbourBackend backend) {
  if (backend == NeighbourBackend::Grid) return std::make_unique<UniformGridIndex>();
  return make_cgal_kd_tree_index();
}

void brute_force_radius(std::span<const double> xs, std::span<const double> ys, Vec2 q, double r,
                        std::vector<int>& out) {
  out.clear();
  const double r2 = r * r;
  for (std::size_t k = 0; k < xs.size(); ++k) {
    const double dx = xs[k] - q.x, dy = ys[k] - q.y;
    if (dx * dx + dy * dy <= r2) out.push_back(static_cast<int>(k));
  }
}

// ---- UniformGridIndex -------------------------------------------------------------------

void UniformGridIndex::build(std::span<const double> xs, std::span<const double> ys,
                             double cell_hint_m) {
  const std::size_t n = xs.size();
  xs_.assign(xs.begin(), xs.end());
  ys_.assign(ys.begin(), ys.end());
  if (n == 0) {
    nx_ = ny_ = 1;
    cell_start_.assign(2, 0);
    sorted_.clear();
    return;
  }
  double min_x = xs[0], max_x = xs[0], min_y = ys[0], max_y = ys[0];
  for (std::size_t k = 1; k < n; ++k) {
    min_x = std::min(min_x, xs[k]);
    max_x = std::max(max_x, xs[k]);
    min_y = std::min(min_y, ys[k]);
    max_y = std::max(max_y, ys[k]);
  }
  // Cell size: the query radius, enlarged if the box would need more than ~4 cells per point
  // (sparse, spread-out swarms), so memory stays O(n).
  double cell = cell_hint_m > 0.0 ? cell_hint_m : 1.0;
  const double w = max_x - min_x, h = max_y - min_y;
  const double max_cells = 4.0 * static_cast<double>(n) + 16.0;
  while ((std::floor(w / cell) + 1.0) * (std::floor(h / cell) + 1.0) > max_cells) cell *= 1.5;
  cell_ = cell;
  inv_cell_ = 1.0 / cell;
  min_x_ = min_x;
  min_y_ = min_y;
  nx_ = static_cast<int>(std::floor(w * inv_cell_)) + 1;
  ny_ = static_cast<int>(std::floor(h * inv_cell_)) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_) * static_cast<std::size_t>(ny_);
  cell_start_.assign(cells + 1, 0);
  cell_of_.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const int cx = std::min(nx_ - 1, static_cast<int>((xs[k] - min_x_) * inv_cell_));
    const int cy = std::min(ny_ - 1, static_cast<int>((ys[k] - min_y_) * inv_cell_));
    cell_of_[k] = static_cast<std::uint32_t>(cy * nx_ + cx);
    ++cell_start_[cell_of_[k] + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) cell_start_[c + 1] += cell_start_[c];
  sorted_.resize(n);
  cursor_.assign(cell_start_.begin(), cell_start_.end() - 1);
  for (std::size_t k = 0; k < n; ++k) {  // counting sort, stable: ids ascend within a cell
    const std::uint32_t slot = cursor_[cell_of_[k]]++;
    sorted_[slot] = {xs[k], ys[k], static_cast<int>(k)};
  }
}

void UniformGridIndex::query_radius(Vec2 q, double r, std::vector<int>& out) const {
  query_radius_unordered(q, r, out);
  std::sort(out.begin(), out.end());
}

void UniformGridIndex::query_radius_unordered(Vec2 q, double r, std::vector<int>& out) const {
  out.clear();
  if (sorted_.empty() || !(r >= 0.0)) return;
  const double r2 = r * r;
  // Cell range of the query box, clamped in double first (no int overflow for far queries).
  auto cell_index = [](double v, int cells) {
    return static_cast<int>(std::clamp(std::floor(v), -1.0, static_cast<double>(cells)));
  };
  const int cx0 = std::max(0, cell_index((q.x - r - min_x_) * inv_cell_, nx_));
  const int cy0 = std::max(0, cell_index((q.y - r - min_y_) * inv_cell_, ny_));
  const int cx1 = std::min(nx_ - 1, cell_index((q.x + r - min_x_) * inv_cell_, nx_));
  const int cy1 = std::min(ny_ - 1, cell_index((q.y + r - min_y_) * inv_cell_, ny_));
  if (cx0 > cx1 || cy0 > cy1) return;  // the query box misses the grid
  for (int cy = cy0; cy <= cy1; ++cy) {
    const std::size_t row = static_cast<std::size_t>(cy) * static_cast<std::size_t>(nx_);
    const std::uint32_t begin = cell_start_[row + static_cast<std::size_t>(cx0)];
    const std::uint32_t end = cell_start_[row + static_cast<std::size_t>(cx1) + 1];
    // Cells of one row are contiguous. Branch-free append: whether a point is inside is a
    // coin flip (about a third are), so a branch would mispredict on every few points.
    std::size_t count = out.size();
    out.resize(count + (end - begin));
    int* const dst = out.data();
    for (std::uint32_t s = begin; s < end; ++s) {
      const double dx = sorted_[s].x - q.x, dy = sorted_[s].y - q.y;
      dst[count] = sorted_[s].id;
      count += dx * dx + dy * dy <= r2 ? 1 : 0;
    }
    out.resize(count);
  }
}

void UniformGridIndex::query_k_nearest(Vec2 q, std::size_t k, std::vector<int>& out) const {
  k_nearest_by_growing_radius(*this, xs_, ys_, q, k, cell_, out);
}

// Shared by both backends: grow the radius until at least k points lie inside, then the k
// nearest are among them (any point outside is farther than every point inside).
void k_nearest_by_growing_radius(const NeighbourIndex& index, std::span<const double> xs,
                                 std::span<const double> ys, Vec2 q, std::size_t k,
                                 double start_radius, std::vector<int>& out) {
  out.clear();
  const std::size_t n = xs.size();
  if (k == 0 || n == 0) return;
  k = std::min(k, n);
  double r = start_radius > 0.0 ? start_radius : 1.0;
  while (true) {
    index.query_radius(q, r, out);
    if (out.size() >= k) break;
    r *= 2.0;
  }
  auto key = [&](int id) {
    const double dx = xs[static_cast<std::size_t>(id)] - q.x;
    const double dy = ys[static_cast<std::size_t>(id)] - q.y;
    return dx * dx + dy * dy;
  };
  std::sort(out.begin(), out.end(), [&](int a, int b) {
    const double da = key(a), db = key(b);
    return da < db || (da == db && a < b);
  });
  out.resize(k);
}

}  // namespace swarmform
