// Policy factory (policies.hpp). The stand-in min-sum assignment uses the classic O(n^3)
// Hungarian algorithm with potentials (Kuhn-Munkres in the shortest-augmenting-path form);
// ties are broken by the lowest index, so the assignment is deterministic.
#include "swarmform/experiments/policies.hpp"

#include <limits>
#include <vector>

#include "swarmform/local/local_policy.hpp"

namespace swarmform::experiments {
namespace {

/// Min-cost perfect matching of the n x n row-major matrix `c`; returns column of each row.
std::vector<int> hungarian(const std::vector<double>& c, int n) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0), minv(n + 1);
  std::vector<int> p(n + 1, 0), way(n + 1, 0);
  std::vector<char> used(n + 1);
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::fill(minv.begin(), minv.end(), inf);
    std::fill(used.begin(), used.end(), 0);
    do {
      used[j0] = 1;
      const int i0 = p[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = c[static_cast<std::size_t>(i0 - 1) * n + (j - 1)] - u[i0] - v[j];
        if (cur < minv[j]) {
          minv[j] = cur;
          way[j] = j0;
        }
        if (minv[j] < delta) {
          delta = minv[j];
          j1 = j;
        }
      }
      for (int j = 0; j <= n; ++j) {
        if (used[j]) {
          u[p[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (p[j0] != 0);
    do {
      const int j1 = way[j0];
      p[j0] = p[j1];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> col(n);
  for (int j = 1; j <= n; ++j) col[p[j] - 1] = j - 1;
  return col;
}

}  // namespace

void StaticAssignmentPolicy::initialise(const PolicyContext& ctx, SwarmState& state) {
  const int n = static_cast<int>(state.size());
  const FormationSpace& space = ctx.formation();
  std::vector<double> c(static_cast<std::size_t>(n) * n);
  for (int r = 0; r < n; ++r)
    for (int k = 0; k < n; ++k) {
      const Vec2 g = space.to_world(space.place_of_index(k));
      c[static_cast<std::size_t>(r) * n + k] = abs_sq(g - state.position(r));
    }
  const std::vector<int> col = hungarian(c, n);
  for (int r = 0; r < n; ++r) state.set_goal(r, space.place_of_index(col[r]), space);
}

std::unique_ptr<GoalPolicy> make_policy(PolicyKind kind, const Scenario& scenario, std::uint64_t run_seed) {
  (void)run_seed;  // both policies are deterministic given the core's seeded schedule
  if (kind == PolicyKind::Local)
    return std::make_unique<local::LocalPolicy>(scenario.local, scenario.formation.spacing_m);
  return std::make_unique<StaticAssignmentPolicy>();
}

std::string policy_backend(PolicyKind kind) {
  if (kind == PolicyKind::Local) return "solvers/local LocalPolicy";
  return "stand-in: static min-sum assignment of the first n places (Hungarian; "
         "solvers/assignment OptimalPolicy not yet available)";
}

}  // namespace swarmform::experiments
