// Start geometry: the disc, regions and circle starts (see start_geometry.hpp for the design).
#include "swarmform/core/start_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include "swarmform/core/det_math.hpp"
#include "swarmform/core/rng.hpp"

namespace swarmform {
namespace {

/// The robots placed so far, with an ordered grid of cell size s for the separation test: a
/// robot closer than s lies in the 3 x 3 cells around a point. Ordered (std::map), so no hash
/// order can reach a result; the test itself is the exact |p - q|^2 < s^2.
class Placer {
 public:
  explicit Placer(double separation) : s_(separation), s2_(separation * separation) {}
  bool fits(Vec2 p) const {
    const auto [cx, cy] = cell(p);
    for (long dx = -1; dx <= 1; ++dx)
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = grid_.find({cx + dx, cy + dy});
        if (it == grid_.end()) continue;
        for (const int k : it->second)
          if (abs_sq(points_[static_cast<std::size_t>(k)] - p) < s2_) return false;
      }
    return true;
  }
  void add(Vec2 p) {
    grid_[cell(p)].push_back(static_cast<int>(points_.size()));
    points_.push_back(p);
  }
  void clear() {
    grid_.clear();
    points_.clear();
  }
  std::size_t size() const { return points_.size(); }
  std::vector<Vec2> take() { return std::move(points_); }

 private:
  std::pair<long, long> cell(Vec2 p) const {
    return {static_cast<long>(std::floor(p.x / s_)), static_cast<long>(std::floor(p.y / s_))};
  }
  double s_, s2_;
  std::map<std::pair<long, long>, std::vector<int>> grid_;
  std::vector<Vec2> points_;
};

void check_options(int robots, const DiscStartOptions& o) {
  const auto bad = [](const std::string& what) {
    throw std::invalid_argument("disc_start: " + what);
  };
  if (robots < 0) bad("robots = " + std::to_string(robots) + " < 0");
  if (!(o.radius_m > 0.0) || !std::isfinite(o.radius_m)) bad("radius_m must be finite and > 0");
  if (!(o.min_separation_m > 0.0) || !std::isfinite(o.min_separation_m))
    bad("min_separation_m must be finite and > 0");
  if (o.attempts < 1) bad("attempts must be >= 1");
  if (o.growth != DiscGrowth::Fixed && !(o.growth_factor > 1.0 && std::isfinite(o.growth_factor)))
    bad("growth_factor must be finite and > 1");
}

}  // namespace

double disc_radius(DiscRadiusRule rule, int robots, double separation_m) {
  const double n = static_cast<double>(robots);
  switch (rule) {
    case DiscRadiusRule::Packing035:
      return 0.5 * separation_m * std::sqrt(n / 0.35);
    case DiscRadiusRule::Packing025:
      // s sqrt(n) is 0.5 s sqrt(n / 0.25) in exact binary arithmetic (powers of two only), and
      // the random series always wrote it so.
      return separation_m * std::sqrt(n);
    case DiscRadiusRule::Packing030Floor5: {
      const double area = robots * std::numbers::pi * 0.25 * separation_m * separation_m / 0.3;
      return std::max(5.0, std::sqrt(area / std::numbers::pi));
    }
    case DiscRadiusRule::FormationBench:
      return std::max(5.0, 0.9 * std::sqrt(n));
  }
  throw std::invalid_argument("disc_radius: unknown rule");
}

Vec2 point_in_disc(Rng& rng, Vec2 c, double r, DiscSampling sampling) {
  switch (sampling) {
    case DiscSampling::SquareRejection:
      while (true) {
        const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(-1.0, 1.0);
        if (x * x + y * y <= 1.0) return {c.x + r * x, c.y + r * y};
      }
    case DiscSampling::SquareRejectionRadial:
      // A uniform point of the disc (no libm call) with its distance rescaled rho -> rho^2 / r,
      // which maps the area-uniform density to a radius-uniform one.
      while (true) {
        const double x = rng.uniform(-1.0, 1.0), y = rng.uniform(-1.0, 1.0);
        const double q = x * x + y * y;
        if (q <= 1.0 && q > 0.0) {
          const double s = std::sqrt(q);  // rho / r in [0, 1]; the new distance is s^2 r
          return {c.x + r * x * s, c.y + r * y * s};
        }
      }
    case DiscSampling::SquareRejectionSpan:
      while (true) {
        const double dx = rng.uniform(-r, r);
        const double dy = rng.uniform(-r, r);
        if (dx * dx + dy * dy <= r * r) return {c.x + dx, c.y + dy};
      }
    case DiscSampling::PolarTurn: {
      const double rho = r * std::sqrt(rng.uniform01());
      const double phi = 2.0 * std::numbers::pi * rng.uniform01();
      const SinCos d = det_sincos(phi);
      return {c.x + rho * d.cos, c.y + rho * d.sin};
    }
    case DiscSampling::PolarSigned: {
      const double rho = r * std::sqrt(rng.uniform01());
      const double phi = rng.uniform(-std::numbers::pi, std::numbers::pi);
      const SinCos d = det_sincos(phi);
      return {c.x + rho * d.cos, c.y + rho * d.sin};
    }
  }
  throw std::invalid_argument("point_in_disc: unknown sampling");
}

Vec2 uniform_in_disc(Rng& rng, Vec2 centre, double radius) {
  return point_in_disc(rng, centre, radius, DiscSampling::PolarTurn);
}

DiscStart disc_start(Rng& rng, int robots, const DiscStartOptions& o) {
  check_options(robots, o);
  DiscStart out;
  Placer placer(o.min_separation_m);
  double r = o.radius_m;
  const auto heading = [&] {
    if (o.interleaved_headings)
      out.headings.push_back(rng.uniform(-std::numbers::pi, std::numbers::pi));
  };
  switch (o.growth) {
    case DiscGrowth::RestartGrow:
      while (true) {
        placer.clear();
        out.headings.clear();
        bool ok = true;
        for (int k = 0; k < robots && ok; ++k) {
          ok = false;
          for (long a = 0; a < o.attempts && !ok; ++a) {
            const Vec2 p = point_in_disc(rng, o.centre, r, o.sampling);
            if (placer.fits(p)) {
              placer.add(p);
              heading();
              ok = true;
            }
          }
        }
        if (ok) break;
        r *= o.growth_factor;  // grow where the robots would not fit, and start again
      }
      break;
    case DiscGrowth::KeepGrow: {
      long failed = 0;  // consecutive
      while (static_cast<int>(placer.size()) < robots) {
        const Vec2 p = point_in_disc(rng, o.centre, r, o.sampling);
        if (!placer.fits(p)) {
          if (++failed % o.attempts == 0) r *= o.growth_factor;
          continue;
        }
        failed = 0;
        placer.add(p);
        heading();
      }
      break;
    }
    case DiscGrowth::Fixed: {
      long failed = 0;  // in all
      while (static_cast<int>(placer.size()) < robots) {
        const Vec2 p = point_in_disc(rng, o.centre, r, o.sampling);
        if (!placer.fits(p)) {
          if (++failed > o.attempts)
            throw std::runtime_error("disc_start: cannot place " + std::to_string(robots) +
                                     " robots in radius " + std::to_string(r) + " m");
          continue;
        }
        placer.add(p);
        heading();
      }
      break;
    }
  }
  out.radius_m = r;
  out.positions = placer.take();
  return out;
}

RegionFill fill_regions(Rng& rng, std::span<const StartRegion> regions, double min_separation_m,
                        long attempts) {
  RegionFill out;
  Placer placer(min_separation_m);
  for (std::size_t g = 0; g < regions.size(); ++g) {
    const StartRegion& reg = regions[g];
    for (int k = 0; k < reg.count; ++k) {
      bool placed = false;
      for (long a = 0; a < attempts && !placed; ++a) {
        const Vec2 p =
            reg.disc ? point_in_disc(rng, reg.centre, reg.radius_m, DiscSampling::SquareRejection)
                     : Vec2{reg.centre.x + reg.size.x * (rng.uniform01() - 0.5),
                            reg.centre.y + reg.size.y * (rng.uniform01() - 0.5)};
        if (placer.fits(p)) {
          placer.add(p);
          placed = true;
        }
      }
      if (!placed) {
        out.failed_region = g;
        out.placed_in_failed = k;
        out.positions = placer.take();
        return out;
      }
    }
  }
  out.positions = placer.take();
  return out;
}

std::vector<double> draw_headings(Rng& rng, std::size_t n, std::optional<double> fixed) {
  std::vector<double> h(n);
  for (double& v : h) v = fixed ? *fixed : rng.uniform(-std::numbers::pi, std::numbers::pi);
  return h;
}

std::vector<Vec2> circle_start(int robots, double radius) {
  if (robots < 0) throw std::invalid_argument("circle_start: robots must be >= 0");
  std::vector<Vec2> p;
  p.reserve(static_cast<std::size_t>(robots));
  for (int i = 0; i < robots; ++i) {
    const double a = 2.0 * std::numbers::pi * i / robots;
    const SinCos d = det_sincos(a);
    p.push_back({radius * d.cos, radius * d.sin});
  }
  return p;
}

}  // namespace swarmform
