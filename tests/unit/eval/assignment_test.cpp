// SPDX-License-Identifier: Apache-2.0
// The Hungarian assignment: optimal where greedy is not, rectangular, gated.
#include "eval/assignment.h"

#include <gtest/gtest.h>

namespace mn::tools {
namespace {

TEST(Assignment, BeatsGreedyMatching) {
  // Greedy takes (0,0)=1 and then must pay (1,1)=100; optimal is (0,1)+(1,0) = 2+3.
  const std::vector<std::vector<double>> c = {{1, 2}, {3, 100}};
  const auto m = assign_min_cost(c, 1e9);
  EXPECT_EQ(m[0], 1);
  EXPECT_EQ(m[1], 0);
}

TEST(Assignment, RectangularBothWays) {
  const std::vector<std::vector<double>> tall = {{5}, {1}, {3}};
  auto m = assign_min_cost(tall, 1e9);
  EXPECT_EQ(m, (std::vector<int>{-1, 0, -1}));
  const std::vector<std::vector<double>> wide = {{4, 9, 0.5, 7}};
  m = assign_min_cost(wide, 1e9);
  EXPECT_EQ(m, (std::vector<int>{2}));
}

TEST(Assignment, GateDropsFarPairsWithoutDisplacingNearOnes) {
  const std::vector<std::vector<double>> c = {{1, 40}, {35, 50}};
  const auto m = assign_min_cost(c, 30);
  EXPECT_EQ(m[0], 0);
  EXPECT_EQ(m[1], -1);
}

TEST(Assignment, EmptyInputs) {
  EXPECT_TRUE(assign_min_cost({}, 30).empty());
  const std::vector<std::vector<double>> no_cols = {{}, {}};
  EXPECT_EQ(assign_min_cost(no_cols, 30), (std::vector<int>{-1, -1}));
}

TEST(Assignment, MatchesBruteForceOnPermutations) {
  // 5x5 with distinct costs: compare against trying all 120 permutations.
  std::vector<std::vector<double>> c(5, std::vector<double>(5));
  unsigned s = 12345;
  for (auto& r : c)
    for (auto& v : r) v = (s = s * 1103515245u + 12345u) % 1000;
  std::vector<int> perm = {0, 1, 2, 3, 4};
  double best = 1e18;
  do {
    double t = 0;
    for (int i = 0; i < 5; ++i) t += c[i][perm[i]];
    best = std::min(best, t);
  } while (std::next_permutation(perm.begin(), perm.end()));
  const auto m = assign_min_cost(c, 1e9);
  double got = 0;
  for (int i = 0; i < 5; ++i) got += c[i][m[i]];
  EXPECT_DOUBLE_EQ(got, best);
}

}  // namespace
}  // namespace mn::tools
