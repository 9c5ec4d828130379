// SPDX-License-Identifier: Apache-2.0
// Maximum spanning forest, median/threshold pruning and orientation of the link graph.
#include "acquire/tree.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <queue>
#include <utility>

namespace mn::acquire {
namespace {

// Union-find with path halving; the graphs have tens of links, so no rank is needed.
class DisjointSets {
 public:
  explicit DisjointSets(int n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0); }
  int find(int x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  bool unite(int a, int b) {
    a = find(a);
    b = find(b);
    if (a == b) return false;
    parent_[b] = a;
    return true;
  }

 private:
  std::vector<int> parent_;
};

bool usable(const JointCandidate& c, int link_count) {
  return c.solvable && std::isfinite(c.log_confidence) && c.a != c.b && c.a >= 0 && c.b >= 0 && c.a < link_count &&
         c.b < link_count;
}

double median(std::vector<double> v) {
  const size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + mid, v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  const double lower = *std::max_element(v.begin(), v.begin() + mid);
  return 0.5 * (lower + upper);
}

// The same joint seen from the other link: Eq. 16-17 are symmetric in (a, b), so only the
// ids and the per-link distances swap.
JointCandidate reversed(JointCandidate c) {
  std::swap(c.a, c.b);
  std::swap(c.s_a, c.s_b);
  return c;
}

// Whether `to` is reached from `from` in the forest `edges` without its edge `skip`.
bool connected_without(const std::vector<JointCandidate>& edges, std::size_t skip, int from, int to, int link_count) {
  std::vector<bool> seen(link_count, false);
  std::vector<int> stack = {from};
  seen[from] = true;
  while (!stack.empty()) {
    const int u = stack.back();
    stack.pop_back();
    if (u == to) return true;
    for (std::size_t e = 0; e < edges.size(); ++e) {
      if (e == skip || (edges[e].a != u && edges[e].b != u)) continue;
      const int v = edges[e].a == u ? edges[e].b : edges[e].a;
      if (!seen[v]) seen[v] = true, stack.push_back(v);
    }
  }
  return false;
}

// TreeOptions::same_joint_px: each spanning edge whose shared link has a candidate to
// another link at the same point, far more coincident, gives way to it when the swap
// keeps the forest a forest (the other link is on the edge's far side). Returns how many.
int give_shared_joints_to_the_coincident_pair(int link_count, const std::vector<const JointCandidate*>& order,
                                              const TreeOptions& params, std::vector<JointCandidate>* spanning) {
  if (params.same_joint_px <= 0 || params.same_joint_coincidence_ratio <= 0) return 0;
  int swapped = 0;
  for (std::size_t e = 0; e < spanning->size(); ++e) {
    const JointCandidate& edge = (*spanning)[e];
    const JointCandidate* best = nullptr;
    for (const JointCandidate* c : order) {
      const bool shares = (c->a == edge.a || c->b == edge.a || c->a == edge.b || c->b == edge.b);
      const bool same_pair =
          std::min(c->a, c->b) == std::min(edge.a, edge.b) && std::max(c->a, c->b) == std::max(edge.a, edge.b);
      if (!shares || same_pair || norm(c->position - edge.position) > params.same_joint_px) continue;
      if (!(c->coincidence_px < params.same_joint_coincidence_ratio * edge.coincidence_px)) continue;
      if (best && best->coincidence_px <= c->coincidence_px) continue;
      // The shared link keeps its joint; the candidate's other end must lie across the cut.
      const int shared = (c->a == edge.a || c->b == edge.a) ? edge.a : edge.b;
      const int other = c->a == shared ? c->b : c->a;
      const int across = edge.a == shared ? edge.b : edge.a;
      if (connected_without(*spanning, e, shared, other, link_count)) continue;
      if (!connected_without(*spanning, e, across, other, link_count)) continue;
      best = c;
    }
    if (best) {
      (*spanning)[e] = *best;
      ++swapped;
    }
  }
  return swapped;
}

// Kruskal, strongest edge first: the usable candidates in that order, ties by pair.
std::vector<const JointCandidate*> strongest_first(int link_count, const std::vector<JointCandidate>& candidates) {
  std::vector<const JointCandidate*> order;
  for (const JointCandidate& c : candidates)
    if (usable(c, link_count)) order.push_back(&c);
  auto key = [](const JointCandidate* c) { return std::make_pair(std::min(c->a, c->b), std::max(c->a, c->b)); };
  std::stable_sort(order.begin(), order.end(), [&](const JointCandidate* x, const JointCandidate* y) {
    if (x->log_confidence != y->log_confidence) return x->log_confidence > y->log_confidence;
    return key(x) < key(y);
  });
  return order;
}

std::vector<JointCandidate> spanning_forest(int link_count, const std::vector<const JointCandidate*>& order) {
  DisjointSets sets(link_count);
  std::vector<JointCandidate> spanning;
  for (const JointCandidate* c : order) {
    if (sets.unite(c->a, c->b)) spanning.push_back(*c);
    if (static_cast<int>(spanning.size()) == link_count - 1) break;
  }
  return spanning;
}

// Pruning: the edges kept, the others into `pruned`. The median is taken over the whole
// spanning forest before any edge is removed, as the paper compares "all edges of the
// tree with the median of all confidences of the tree".
std::vector<JointCandidate> prune(const std::vector<JointCandidate>& spanning, const TreeOptions& params,
                                  std::vector<JointCandidate>* pruned) {
  double cut = params.min_log_confidence;
  if (static_cast<int>(spanning.size()) >= std::max(1, params.median_rule_min_edges)) {
    std::vector<double> logs;
    logs.reserve(spanning.size());
    for (const JointCandidate& c : spanning) logs.push_back(c.log_confidence);
    cut = std::max(cut, median(std::move(logs)) - params.median_log_margin);
  }
  std::vector<JointCandidate> kept;
  for (const JointCandidate& c : spanning)
    (c.log_confidence < cut || c.coincidence_px > params.max_coincidence_px ? *pruned : kept).push_back(c);
  return kept;
}

// Orientation of the kept edges, breadth first from a root: parents and joints (parent
// first) into the tree.
struct Orienter {
  Orienter(int link_count, const std::vector<JointCandidate>& edges, KinematicTree* out)
      : kept(edges), incident(link_count), seen(link_count, false), tree(out) {
    for (int e = 0; e < static_cast<int>(kept.size()); ++e) {
      incident[kept[e].a].push_back(e);
      incident[kept[e].b].push_back(e);
    }
  }
  // Orients root's component; returns its size in links.
  int grow_from(int root) {
    int size = 0;
    std::queue<int> frontier;
    frontier.push(root);
    seen[root] = true;
    while (!frontier.empty()) {
      const int u = frontier.front();
      frontier.pop();
      ++size;
      for (int e : incident[u]) {
        const int v = kept[e].a == u ? kept[e].b : kept[e].a;
        if (seen[v]) continue;
        seen[v] = true;
        tree->parent[v] = u;
        tree->joints.push_back(kept[e].a == u ? kept[e] : reversed(kept[e]));
        frontier.push(v);
      }
    }
    return size;
  }

  const std::vector<JointCandidate>& kept;
  std::vector<std::vector<int>> incident;  // indices into kept
  std::vector<bool> seen;
  KinematicTree* tree;
};

void orient(int link_count, const std::vector<JointCandidate>& kept, int preferred_root, KinematicTree* tree) {
  Orienter o(link_count, kept, tree);
  const bool has_preferred = preferred_root >= 0 && preferred_root < link_count;
  if (has_preferred) {
    o.grow_from(preferred_root);
    tree->root = preferred_root;
  }
  // Remaining components: the root is the link of largest degree, lowest id among equals.
  // Every component has a unique such link, and visiting links by (degree desc, id asc)
  // reaches it before any other link of its component.
  std::vector<int> by_degree(link_count);
  std::iota(by_degree.begin(), by_degree.end(), 0);
  std::stable_sort(by_degree.begin(), by_degree.end(),
                   [&](int x, int y) { return o.incident[x].size() > o.incident[y].size(); });
  int largest = 0;
  for (int r : by_degree) {
    if (o.seen[r]) continue;
    const int size = o.grow_from(r);
    if (!has_preferred && (size > largest || (size == largest && r < tree->root))) {
      largest = size;
      tree->root = r;
    }
  }
}

}  // namespace

KinematicTree build_tree(int link_count, const std::vector<JointCandidate>& candidates, const TreeOptions& params,
                         int preferred_root) {
  KinematicTree tree;
  if (link_count <= 0) return tree;
  tree.parent.assign(link_count, -1);
  const std::vector<const JointCandidate*> order = strongest_first(link_count, candidates);
  std::vector<JointCandidate> spanning = spanning_forest(link_count, order);
  give_shared_joints_to_the_coincident_pair(link_count, order, params, &spanning);
  const std::vector<JointCandidate> kept = prune(spanning, params, &tree.pruned);
  orient(link_count, kept, preferred_root, &tree);
  return tree;
}

}  // namespace mn::acquire
