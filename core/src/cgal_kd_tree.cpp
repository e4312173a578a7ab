// CGAL backend of NeighbourIndex: CGAL::Kd_tree over (point, id) pairs with Fuzzy_sphere range
// queries (CGAL User Manual, "dD Spatial Searching"). The sphere is queried with a tiny
// margin so that no point at distance exactly r can be missed by CGAL's own rounding, and every reported point is then re-checked with the exact double predicate used
// by the grid backend, so both backends return identical lists.
#include <CGAL/Fuzzy_sphere.h>
#include <CGAL/Kd_tree.h>
#include <CGAL/Search_traits_2.h>
#include <CGAL/Search_traits_adapter.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/property_map.h>
#include <boost/iterator/function_output_iterator.hpp>
#include <boost/tuple/tuple.hpp>

#include <algorithm>
#include <memory>

#include "uniform_grid.hpp"

namespace swarmform {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_2;
using PointAndId = boost::tuple<Point, int>;
using BaseTraits = CGAL::Search_traits_2<Kernel>;
using Traits =
    CGAL::Search_traits_adapter<PointAndId, CGAL::Nth_of_tuple_property_map<0, PointAndId>,
                                BaseTraits>;
using Tree = CGAL::Kd_tree<Traits>;
using Sphere = CGAL::Fuzzy_sphere<Traits>;

// Re-checks a reported point with the exact predicate and keeps its id (copy-assignable, as
// CGAL's search requires of its output iterator).
struct ExactFilter {
  const std::vector<double>* xs;
  const std::vector<double>* ys;
  Vec2 q;
  double r2;
  std::vector<int>* out;
  void operator()(const PointAndId& p) const {
    const int id = boost::get<1>(p);
    const double dx = (*xs)[static_cast<std::size_t>(id)] - q.x;
    const double dy = (*ys)[static_cast<std::size_t>(id)] - q.y;
    if (dx * dx + dy * dy <= r2) out->push_back(id);
  }
};

class CgalKdTreeIndex final : public NeighbourIndex {
 public:
  void build(std::span<const double> xs, std::span<const double> ys, double cell_hint_m) override {
    cell_hint_ = cell_hint_m;
    xs_.assign(xs.begin(), xs.end());
    ys_.assign(ys.begin(), ys.end());
    points_.clear();
    points_.reserve(xs.size());
    for (std::size_t k = 0; k < xs.size(); ++k)
      points_.emplace_back(Point(xs[k], ys[k]), static_cast<int>(k));
    if (points_.empty()) {  // CGAL's Kd_tree binds a reference to the first point: no empty trees
      tree_.reset();
      return;
    }
    tree_ = std::make_unique<Tree>(points_.begin(), points_.end());
    tree_->build();  // build now, not lazily at the first (const) query
  }

  void query_radius(Vec2 q, double r, std::vector<int>& out) const override {
    out.clear();
    if (!tree_ || points_.empty() || !(r >= 0.0)) return;
    const double r2 = r * r;
    // Slightly enlarged exact sphere (epsilon 0): CGAL's own rounding can then only report
    // extra points, which the exact filter drops.
    const Sphere sphere(PointAndId(Point(q.x, q.y), -1), r * (1.0 + 1e-9) + 1e-12, 0.0);
    tree_->search(boost::make_function_output_iterator(ExactFilter{&xs_, &ys_, q, r2, &out}),
                  sphere);
    std::sort(out.begin(), out.end());
  }

  void query_k_nearest(Vec2 q, std::size_t k, std::vector<int>& out) const override {
    k_nearest_by_growing_radius(*this, xs_, ys_, q, k, cell_hint_ > 0.0 ? cell_hint_ : 1.0, out);
  }

  std::string_view name() const override { return "cgal"; }

 private:
  double cell_hint_ = 1.0;
  std::vector<double> xs_, ys_;
  std::vector<PointAndId> points_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace

std::unique_ptr<NeighbourIndex> make_cgal_kd_tree_index() {
  return std::make_unique<CgalKdTreeIndex>();
}

}  // namespace swarmform
