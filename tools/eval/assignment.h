// SPDX-License-Identifier: Apache-2.0
// Optimal one-to-one assignment (Hungarian / Kuhn-Munkres), used to match estimated
// joints to ground-truth joints the way Table 1 pairs them.
#pragma once

#include <vector>

namespace mn::tools {

/// cost[r][c] for R rows and C columns (R, C >= 0, any shape). Returns for each row
/// the column it is assigned to, or -1, minimising the total cost of min(R, C)
/// pairs. Pairs whose cost exceeds `gate` are then dropped (-1): gating after the
/// optimal assignment, so a gated pair never displaces a good one.
std::vector<int> assign_min_cost(const std::vector<std::vector<double>>& cost, double gate);

}  // namespace mn::tools
