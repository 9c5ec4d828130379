// SPDX-License-Identifier: Apache-2.0
// Hungarian algorithm, O(n^3), on the cost matrix padded to a square.
#include "eval/assignment.h"

#include <algorithm>
#include <limits>

namespace mn::tools {

std::vector<int> assign_min_cost(const std::vector<std::vector<double>>& cost, double gate) {
  const int rows = static_cast<int>(cost.size());
  const int cols = rows ? static_cast<int>(cost[0].size()) : 0;
  std::vector<int> result(rows, -1);
  if (rows == 0 || cols == 0) return result;
  const int n = std::max(rows, cols);
  // Gated-out pairs cost the same as padding: the assignment is free to leave them unmatched.
  double big = 1.0;
  for (const auto& r : cost)
    for (double c : r) big = std::max(big, std::min(c, gate) + 1.0);
  big *= n + 1;
  auto at = [&](int r, int c) {
    if (r >= rows || c >= cols) return big;
    return cost[r][c] > gate ? big : cost[r][c];
  };
  // Potentials formulation (1-based, row 0 / column 0 are sentinels).
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(n + 1, 0.0), v(n + 1, 0.0);
  std::vector<int> match_col(n + 1, 0), way(n + 1, 0);
  for (int i = 1; i <= n; ++i) {
    match_col[0] = i;
    int j0 = 0;
    std::vector<double> minv(n + 1, inf);
    std::vector<char> used(n + 1, 0);
    do {
      used[j0] = 1;
      const int i0 = match_col[j0];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= n; ++j) {
        if (used[j]) continue;
        const double cur = at(i0 - 1, j - 1) - u[i0] - v[j];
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
          u[match_col[j]] += delta;
          v[j] -= delta;
        } else {
          minv[j] -= delta;
        }
      }
      j0 = j1;
    } while (match_col[j0] != 0);
    do {
      const int j1 = way[j0];
      match_col[j0] = match_col[j1];
      j0 = j1;
    } while (j0 != 0);
  }
  for (int j = 1; j <= n; ++j) {
    const int r = match_col[j] - 1, c = j - 1;
    if (r < rows && c < cols && cost[r][c] <= gate) result[r] = c;
  }
  return result;
}

}  // namespace mn::tools
