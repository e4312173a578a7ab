#pragma once
// Maximum-cardinality bipartite matching (J. E. Hopcroft, R. M. Karp, "An n^{5/2} algorithm
// for maximum matchings in bipartite graphs", SIAM J. Comput. 2(4), 1973), used where only
// the existence of a perfect matching matters: the feasibility seed of the GLPK column
// generation, the threshold test of the bottleneck baseline and the repair of fractional LP
// optima. The graph is implicit: `for_each_neighbour(r, visit)` calls visit(p) for every
// allowed column p of row r, in increasing p (so results are deterministic).
#include <cstddef>
#include <limits>
#include <vector>

namespace swarmform::assignment::detail {

/// Grows the (possibly partial, possibly empty) matching col_of_row / row_of_col (-1 = free,
/// both of size n) to a maximum one and returns its size. Cost O(E sqrt(n)).
template <class ForEachNeighbour>
int maximum_matching(int n, ForEachNeighbour&& for_each_neighbour, std::vector<int>& col_of_row,
                     std::vector<int>& row_of_col) {
  constexpr int kInf = std::numeric_limits<int>::max();
  std::vector<int> dist(static_cast<std::size_t>(n));
  std::vector<int> queue(static_cast<std::size_t>(n));
  int size = 0;
  for (int r = 0; r < n; ++r)
    if (col_of_row[r] >= 0) ++size;
  while (true) {
    // BFS from free rows through alternating paths; dist = layer of each row.
    int head = 0, tail = 0;
    for (int r = 0; r < n; ++r) {
      if (col_of_row[r] < 0) {
        dist[r] = 0;
        queue[tail++] = r;
      } else {
        dist[r] = kInf;
      }
    }
    int free_layer = kInf;
    while (head < tail) {
      const int r = queue[head++];
      if (dist[r] >= free_layer) continue;
      for_each_neighbour(r, [&](int p) {
        const int r2 = row_of_col[p];
        if (r2 < 0) {
          if (free_layer == kInf) free_layer = dist[r] + 1;
        } else if (dist[r2] == kInf) {
          dist[r2] = dist[r] + 1;
          queue[tail++] = r2;
        }
      });
    }
    if (free_layer == kInf) return size;
    // DFS along layered edges from each free row; a row that fails is removed (dist = inf).
    int found = 0;
    for (int r0 = 0; r0 < n; ++r0) {
      if (col_of_row[r0] >= 0) continue;
      // Recursive search written with an explicit path; candidate columns are re-enumerated
      // per row (the implicit graph offers no cursor), which keeps memory O(n).
      std::vector<int> path_rows{r0};
      std::vector<int> path_cols;
      bool augmented = false;
      while (!path_rows.empty() && !augmented) {
        const int r = path_rows.back();
        int next_col = -1, next_row = -1;
        for_each_neighbour(r, [&](int p) {
          if (next_col >= 0) return;
          const int r2 = row_of_col[p];
          if (r2 < 0) {
            if (dist[r] + 1 == free_layer) next_col = p;
          } else if (dist[r2] == dist[r] + 1) {
            next_col = p;
            next_row = r2;
          }
        });
        if (next_col < 0) {
          dist[r] = kInf;  // dead end
          path_rows.pop_back();
          if (!path_cols.empty()) path_cols.pop_back();
          continue;
        }
        path_cols.push_back(next_col);
        if (next_row < 0) {
          augmented = true;
        } else {
          path_rows.push_back(next_row);
        }
      }
      if (!augmented) continue;
      for (std::size_t k = 0; k < path_rows.size(); ++k) {
        const int r = path_rows[k];
        const int p = path_cols[k];
        col_of_row[r] = p;
        row_of_col[p] = r;
      }
      for (const int r : path_rows) dist[r] = kInf;  // vertex-disjoint paths per phase
      ++found;
    }
    if (found == 0) return size;
    size += found;
  }
}

}  // namespace swarmform::assignment::detail
