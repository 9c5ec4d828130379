// SPDX-License-Identifier: Apache-2.0
// Kinematic tree: maximum spanning forest, median/threshold pruning, orientation, on hand-made graphs.
#include "acquire/tree.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <utility>

namespace mn::acquire {
namespace {

JointCandidate edge(int a, int b, double log_c) {
  JointCandidate c;
  c.a = a;
  c.b = b;
  c.position = {10.0 * a + b, 10.0 * b + a};
  c.s_a = 0.1 * a;
  c.s_b = 0.1 * b;
  c.log_confidence = log_c;
  c.frames = 30;
  c.solvable = true;
  return c;
}

using Pair = std::pair<int, int>;

Pair unordered(const JointCandidate& c) { return {std::min(c.a, c.b), std::max(c.a, c.b)}; }

std::set<Pair> edge_set(const std::vector<JointCandidate>& edges) {
  std::set<Pair> s;
  for (const JointCandidate& c : edges) s.insert(unordered(c));
  return s;
}

// Links of a 5-link upper body: 0 background with the static torso, 1-2 left upper and
// fore arm, 3-4 right upper and fore arm.
std::vector<JointCandidate> upper_body() {
  return {
      edge(0, 1, -4.5),  edge(1, 2, -6.5),  edge(0, 3, -4.8),  edge(3, 4, -6.8),   // true joints
      edge(0, 2, -14.0), edge(0, 4, -15.0), edge(1, 3, -12.0), edge(2, 4, -18.0),  // spurious
      edge(1, 4, -13.0), edge(2, 3, -13.5),
  };
}

TEST(BuildTree, MaximumSpanningTreeKeepsTheTrueJoints) {
  const KinematicTree tree = build_tree(5, upper_body(), TreeOptions{}, 0);
  EXPECT_EQ(edge_set(tree.joints), (std::set<Pair>{{0, 1}, {1, 2}, {0, 3}, {3, 4}}));
  EXPECT_TRUE(tree.pruned.empty());
  EXPECT_EQ(tree.root, 0);
  EXPECT_EQ(tree.parent, (std::vector<int>{-1, 0, 1, 0, 3}));
}

TEST(BuildTree, JointsAreOrientedParentToChildBreadthFirst) {
  // Root at the left forearm: the chain runs 2 -> 1 -> 0 -> 3 -> 4.
  const KinematicTree tree = build_tree(5, upper_body(), TreeOptions{}, 2);
  EXPECT_EQ(tree.root, 2);
  EXPECT_EQ(tree.parent, (std::vector<int>{1, 2, -1, 0, 3}));
  ASSERT_EQ(tree.joints.size(), 4u);
  const std::vector<Pair> expected{{2, 1}, {1, 0}, {0, 3}, {3, 4}};
  for (size_t k = 0; k < expected.size(); ++k) {
    EXPECT_EQ(tree.joints[k].a, expected[k].first);
    EXPECT_EQ(tree.joints[k].b, expected[k].second);
    EXPECT_EQ(tree.parent[tree.joints[k].b], tree.joints[k].a);
  }
  // Reversing an edge swaps the per-link distances with the ids; the joint point stays.
  const JointCandidate& j21 = tree.joints[0];  // given as edge(1, 2)
  EXPECT_DOUBLE_EQ(j21.s_a, 0.2);
  EXPECT_DOUBLE_EQ(j21.s_b, 0.1);
  EXPECT_DOUBLE_EQ(j21.position.x, 12.0);
  EXPECT_DOUBLE_EQ(j21.position.y, 21.0);
}

TEST(BuildTree, ResultDoesNotDependOnCandidateOrderOrDirection) {
  std::vector<JointCandidate> shuffled = upper_body();
  std::reverse(shuffled.begin(), shuffled.end());
  for (JointCandidate& c : shuffled) std::swap(c.a, c.b);
  const KinematicTree tree = build_tree(5, shuffled, TreeOptions{}, 0);
  EXPECT_EQ(tree.parent, (std::vector<int>{-1, 0, 1, 0, 3}));
}

TEST(BuildTree, UnsolvableEdgesAreNeverUsed) {
  std::vector<JointCandidate> c = upper_body();
  // An unsolvable candidate, even with a (bogus) high score, and a non-finite one.
  JointCandidate bogus = edge(2, 4, 100.0);
  bogus.solvable = false;
  c.push_back(bogus);
  c.push_back(edge(1, 4, std::numeric_limits<double>::quiet_NaN()));
  c.push_back(edge(2, 2, 50.0));  // a self-loop
  c.push_back(edge(0, 9, 50.0));  // an unknown link
  const KinematicTree tree = build_tree(5, c, TreeOptions{}, 0);
  EXPECT_EQ(tree.parent, (std::vector<int>{-1, 0, 1, 0, 3}));
}

// 7 links: the upper body, a head (5) on the torso, and a spurious segment (6) whose best
// edge is joint-like in absolute terms but far weaker than every real joint.
std::vector<JointCandidate> seven_links() {
  std::vector<JointCandidate> c = upper_body();
  c.push_back(edge(0, 5, -5.5));
  c.push_back(edge(5, 6, -15.0));  // above the -20 floor, 9 below the tree's median of -6
  c.push_back(edge(0, 6, -19.0));
  c.push_back(edge(2, 6, -25.0));
  c.push_back(edge(1, 5, -16.0));
  return c;
}

TEST(BuildTree, MedianRulePrunesAFarWeakerEdge) {
  const KinematicTree tree = build_tree(7, seven_links(), TreeOptions{}, 0);
  EXPECT_EQ(edge_set(tree.joints), (std::set<Pair>{{0, 1}, {1, 2}, {0, 3}, {3, 4}, {0, 5}}));
  EXPECT_EQ(edge_set(tree.pruned), (std::set<Pair>{{5, 6}}));
  EXPECT_EQ(tree.parent, (std::vector<int>{-1, 0, 1, 0, 3, 0, -1}));

  // The same edge survives when the margin is wide or the rule is switched off.
  TreeOptions wide;
  wide.median_log_margin = 10.0;
  EXPECT_EQ(build_tree(7, seven_links(), wide, 0).parent[6], 5);
  TreeOptions no_median;
  no_median.median_rule_min_edges = 7;
  EXPECT_EQ(build_tree(7, seven_links(), no_median, 0).parent[6], 5);
}

TEST(BuildTree, MedianOfAnEvenCountIsTheMeanOfTheMiddlePair) {
  // Tree edges -4, -5, -11, -12: median -8, cut at -14, nothing pruned. Taking either middle
  // value alone (-5 or -11) would cut at -11 or -17 and change the answer one way or the other.
  const std::vector<JointCandidate> c{edge(0, 1, -4.0), edge(1, 2, -5.0), edge(2, 3, -11.0), edge(3, 4, -12.0)};
  const KinematicTree tree = build_tree(5, c, TreeOptions{}, 0);
  EXPECT_TRUE(tree.pruned.empty());
  TreeOptions tighter;
  tighter.median_log_margin = 3.5;  // cut at -11.5
  EXPECT_EQ(edge_set(build_tree(5, c, tighter, 0).pruned), (std::set<Pair>{{3, 4}}));
}

TEST(BuildTree, FewLinksUseTheAbsoluteThreshold) {
  // With 3 links the tree has 2 edges: the median rule would drag the median halfway to
  // the weak edge, so only the floor decides.
  const TreeOptions params;
  const KinematicTree kept = build_tree(3, {edge(0, 1, -5.0), edge(1, 2, -15.0), edge(0, 2, -30.0)}, params, 0);
  EXPECT_EQ(kept.parent, (std::vector<int>{-1, 0, 1}));
  EXPECT_TRUE(kept.pruned.empty());

  const KinematicTree cut = build_tree(3, {edge(0, 1, -5.0), edge(1, 2, -21.0), edge(0, 2, -30.0)}, params, 0);
  EXPECT_EQ(cut.parent, (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(edge_set(cut.pruned), (std::set<Pair>{{1, 2}}));
}

TEST(BuildTree, AnEdgeWithLargeCoincidenceIsNeverAJoint) {
  // A strong-looking edge whose two links do not really share a point (a swaying torso
  // against the background: 5.6 px of average coincidence) is pruned, whatever its score.
  std::vector<JointCandidate> c = {edge(0, 1, -5.0), edge(1, 2, -6.0)};
  c[1].coincidence_px = 5.6;
  const KinematicTree t = build_tree(3, c, TreeOptions{}, 0);
  EXPECT_EQ(t.parent, (std::vector<int>{-1, 0, -1}));
  EXPECT_EQ(edge_set(t.pruned), (std::set<Pair>{{1, 2}}));
  c[1].coincidence_px = 0.4;
  EXPECT_EQ(build_tree(3, c, TreeOptions{}, 0).parent, (std::vector<int>{-1, 0, 1}));
}

// Background 0, upper arm 1, forearm 2, the upper arm turning little: the forearm's
// elbow is a candidate with the background too, at the same point, more confident (the
// background's support reaches everywhere) but 25 times less coincident.
std::vector<JointCandidate> ElbowSeenFromTwoParents(double background_elbow_offset_px) {
  std::vector<JointCandidate> c = {edge(0, 1, -2.0), edge(0, 2, -5.0), edge(1, 2, -7.0)};
  c[0].position = {100, 100};
  c[0].coincidence_px = 0.01;
  c[1].position = Vec2{180, 150} + Vec2{background_elbow_offset_px, 0};
  c[1].coincidence_px = 1.23;
  c[2].position = {180.4, 149};
  c[2].coincidence_px = 0.05;
  return c;
}

TEST(BuildTree, AJointSeenFromTwoParentsGoesToTheMoreCoincidentPair) {
  const KinematicTree t = build_tree(3, ElbowSeenFromTwoParents(0), TreeOptions{}, 0);
  EXPECT_EQ(t.parent, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(edge_set(t.joints), (std::set<Pair>{{0, 1}, {1, 2}}));
  // Off, the maximum spanning tree hangs the forearm on the background.
  TreeOptions off;
  off.same_joint_coincidence_ratio = 0;
  EXPECT_EQ(build_tree(3, ElbowSeenFromTwoParents(0), off, 0).parent, (std::vector<int>{-1, 0, 0}));
  // Two different points are two joints: the stronger stays.
  EXPECT_EQ(build_tree(3, ElbowSeenFromTwoParents(8), TreeOptions{}, 0).parent, (std::vector<int>{-1, 0, 0}));
  // Nor does a candidate of nearly the same coincidence take the edge.
  std::vector<JointCandidate> close = ElbowSeenFromTwoParents(0);
  close[2].coincidence_px = 0.8;
  EXPECT_EQ(build_tree(3, close, TreeOptions{}, 0).parent, (std::vector<int>{-1, 0, 0}));
}

TEST(BuildTree, TheFloorAppliesUnderTheMedianRuleToo) {
  // All edges are weak and alike, so the median rule keeps them; the floor still cuts one.
  const std::vector<JointCandidate> c{edge(0, 1, -24.0), edge(1, 2, -25.0), edge(2, 3, -26.0), edge(3, 4, -19.0)};
  const KinematicTree tree = build_tree(5, c, TreeOptions{}, 4);
  EXPECT_EQ(edge_set(tree.joints), (std::set<Pair>{{3, 4}}));
  EXPECT_EQ(tree.pruned.size(), 3u);
  EXPECT_EQ(tree.parent, (std::vector<int>{-1, -1, -1, 4, -1}));
}

TEST(BuildTree, DisconnectedComponentsGetTheirOwnRoots) {
  // {0, 1, 2} with preferred root 1, a star {3, 4, 5, 6} centred on 5, and 7 alone.
  const std::vector<JointCandidate> c{edge(0, 1, -5.0), edge(1, 2, -6.0), edge(3, 5, -5.0),
                                      edge(4, 5, -5.5), edge(5, 6, -6.5), edge(3, 4, -9.0)};
  const KinematicTree tree = build_tree(8, c, TreeOptions{}, 1);
  EXPECT_EQ(tree.root, 1);
  EXPECT_EQ(tree.parent, (std::vector<int>{1, -1, 1, 5, 5, -1, 5, -1}));
  EXPECT_EQ(tree.joints.size(), 5u);

  // Without a preferred root, the root is that of the largest component.
  EXPECT_EQ(build_tree(8, c, TreeOptions{}, -1).root, 5);
  // Equal-sized components: the lower root id wins.
  EXPECT_EQ(build_tree(4, {edge(2, 3, -5.0), edge(0, 1, -5.0)}, TreeOptions{}, -1).root, 0);
  // A two-link component is rooted at the lower id.
  EXPECT_EQ(build_tree(4, {edge(3, 2, -5.0)}, TreeOptions{}, 0).parent, (std::vector<int>{-1, -1, -1, 2}));
}

TEST(BuildTree, EmptyAndSingleLinkInputs) {
  const KinematicTree none = build_tree(0, {}, TreeOptions{}, 0);
  EXPECT_EQ(none.root, -1);
  EXPECT_TRUE(none.parent.empty());
  const KinematicTree one = build_tree(1, {}, TreeOptions{}, 0);
  EXPECT_EQ(one.root, 0);
  EXPECT_EQ(one.parent, (std::vector<int>{-1}));
}

// Walks each link up to its root; a cycle would never reach -1 within link_count steps.
bool acyclic(const std::vector<int>& parent) {
  const int n = static_cast<int>(parent.size());
  for (int i = 0; i < n; ++i) {
    int u = i, steps = 0;
    while (u != -1 && steps <= n) {
      if (u < -1 || u >= n) return false;
      u = parent[u];
      ++steps;
    }
    if (u != -1) return false;
  }
  return true;
}

TEST(BuildTree, RandomGraphsGiveAcyclicMaximalForests) {
  std::mt19937 rng(20240607);
  const TreeOptions params;
  for (int trial = 0; trial < 300; ++trial) {
    const int n = std::uniform_int_distribution<int>(1, 12)(rng);
    std::uniform_real_distribution<double> score(-30.0, 0.0);
    std::bernoulli_distribution present(0.6), unsolvable(0.15);
    std::vector<JointCandidate> c;
    for (int a = 0; a < n; ++a)
      for (int b = a + 1; b < n; ++b) {
        if (!present(rng)) continue;
        JointCandidate e = edge(a, b, score(rng));
        if (unsolvable(rng)) {
          e.solvable = false;
          e.log_confidence = 5.0;  // must be ignored all the same
        }
        c.push_back(e);
      }
    const int preferred = std::uniform_int_distribution<int>(-1, n - 1)(rng);
    const KinematicTree tree = build_tree(n, c, params, preferred);
    SCOPED_TRACE(testing::Message() << "trial " << trial << ", " << n << " links");

    ASSERT_EQ(static_cast<int>(tree.parent.size()), n);
    ASSERT_TRUE(acyclic(tree.parent));
    const int roots = static_cast<int>(std::count(tree.parent.begin(), tree.parent.end(), -1));
    EXPECT_EQ(static_cast<int>(tree.joints.size()), n - roots);
    if (preferred >= 0) {
      EXPECT_EQ(tree.parent[preferred], -1);
    }
    ASSERT_GE(tree.root, 0);
    EXPECT_EQ(tree.parent[tree.root], -1);
    for (const JointCandidate& j : tree.joints) {
      EXPECT_EQ(tree.parent[j.b], j.a);
      EXPECT_TRUE(j.solvable);
      EXPECT_GE(j.log_confidence, params.min_log_confidence);
    }

    // Maximality (the cycle property): every usable candidate outside the forest is no
    // stronger than the weakest forest edge on the path between its ends, and joins two
    // links the forest (before pruning) already connects.
    std::vector<JointCandidate> forest = tree.joints;
    forest.insert(forest.end(), tree.pruned.begin(), tree.pruned.end());
    const std::set<Pair> in_forest = edge_set(forest);
    EXPECT_EQ(in_forest.size(), forest.size());
    std::vector<std::vector<std::pair<int, double>>> adj(n);
    for (const JointCandidate& f : forest) {
      adj[f.a].push_back({f.b, f.log_confidence});
      adj[f.b].push_back({f.a, f.log_confidence});
    }
    // weakest[u] = the smallest edge weight on the forest path from `from` to u.
    auto weakest_path = [&](int from) {
      std::vector<double> weakest(n, std::numeric_limits<double>::quiet_NaN());
      std::vector<int> stack{from};
      weakest[from] = std::numeric_limits<double>::infinity();
      while (!stack.empty()) {
        const int u = stack.back();
        stack.pop_back();
        for (auto [v, w] : adj[u])
          if (std::isnan(weakest[v])) {
            weakest[v] = std::min(weakest[u], w);
            stack.push_back(v);
          }
      }
      return weakest;
    };
    for (const JointCandidate& e : c) {
      if (!e.solvable || in_forest.count(unordered(e))) continue;
      const std::vector<double> weakest = weakest_path(e.a);
      ASSERT_FALSE(std::isnan(weakest[e.b])) << "edge " << e.a << "-" << e.b << " joins two forest components";
      EXPECT_LE(e.log_confidence, weakest[e.b]);
    }
  }
}

}  // namespace
}  // namespace mn::acquire
