// SPDX-License-Identifier: Apache-2.0
// Joints re-estimated along the tree with middle links pinned (see pinned_joints.h).
#include "acquire/pinned_joints.h"

#include <algorithm>
#include <map>

namespace mn::acquire {

namespace {

// Each link's joint to its parent (an index into tree->joints, -1 for a root), its
// depth, and whether it has children.
struct TreeShape {
  std::vector<int> up, depth;
  std::vector<bool> has_children;
  int max_depth = 0;
};

// False when a joint names a link out of range. The joints are listed breadth first, so
// a parent's depth is known before its children's.
bool shape_of(const KinematicTree& tree, int L, TreeShape* s) {
  s->up.assign(L, -1);
  s->depth.assign(L, 0);
  s->has_children.assign(L, false);
  for (int k = 0; k < static_cast<int>(tree.joints.size()); ++k) {
    const JointCandidate& j = tree.joints[k];
    if (j.a < 0 || j.a >= L || j.b < 0 || j.b >= L) return false;
    s->up[j.b] = k;
    s->depth[j.b] = s->depth[j.a] + 1;
    s->has_children[j.a] = true;
  }
  s->max_depth = L > 0 ? *std::max_element(s->depth.begin(), s->depth.end()) : 0;
  return true;
}

// Depth d's links with a parent and children: their joints below are redone.
std::vector<int> middle_links(const TreeShape& s, int d) {
  std::vector<int> middle;
  for (int i = 0; i < static_cast<int>(s.depth.size()); ++i)
    if (s.depth[i] == d && s.up[i] >= 0 && s.has_children[i]) middle.push_back(i);
  return middle;
}

// The walk down the tree.
struct Rejoin {
  const std::vector<Link>& links;
  const std::vector<Link>& inner;
  const JointOptions& params;
  const TreeOptions& tree_params;
  const TraceFn& trace;
  KinematicTree* tree;
  TreeShape shape;
  // Link -> its motion held at its joint to its parent, and whether its joints below were
  // taken from that motion: a child is pinned to the motion its joint came from.
  std::map<int, MotionTrack> pinned;
  std::vector<bool> taken;  // per joint of the tree
};

const MotionTrack& motion_above(const Rejoin& r, int child) {
  const int parent = r.tree->joints[r.shape.up[child]].a;
  const auto it = r.pinned.find(parent);
  return it != r.pinned.end() && r.taken[r.shape.up[child]] ? it->second : r.links[parent].motion;
}

// The `middle` links registered on their insides, pinned at their joints above.
void pin_middle(const FrameWindow& w, int ref, const std::vector<int>& middle, const LinkMotionOptions& motion,
                Rejoin* r) {
  std::vector<Link> held;
  std::vector<MotionTrack> seeds;
  std::vector<LinkPin> pins;
  for (int i : middle) {
    Link inside = r->inner[i];
    inside.layer = static_cast<int>(seeds.size());  // estimate_link_motions' seed index
    seeds.push_back(r->links[i].motion);
    held.push_back(std::move(inside));
    const JointCandidate& j = r->tree->joints[r->shape.up[i]];
    pins.push_back({j.position, &motion_above(*r, i)});  // std::map keeps references across inserts
  }
  estimate_link_motions(w, ref, seeds, motion, &held, pins);
  for (std::size_t k = 0; k < middle.size(); ++k) r->pinned[middle[k]] = std::move(held[k].motion);
}

// Link i's joints to its children estimated again from its pinned motion; returns how
// many were taken.
int rejoin_below(int i, Rejoin* r) {
  const std::vector<Link>& links = r->links;
  const JointOptions& params = r->params;
  const JointCandidate& above = r->tree->joints[r->shape.up[i]];
  const MotionTrack& mi = r->pinned[i];
  int changed = 0;
  for (std::size_t k = 0; k < r->tree->joints.size(); ++k) {
    JointCandidate& j = r->tree->joints[k];
    if (j.a != i) continue;
    JointCandidate again = estimate_joint(i, j.b, mi, links[j.b].motion, links[i].shape, links[j.b].shape, params);
    const JointCandidate inside =
        estimate_joint(i, j.b, mi, r->inner[j.b].motion, links[i].shape, links[j.b].shape, params);
    if (inside.solvable && (!again.solvable || inside.log_confidence > again.log_confidence)) again = inside;
    // More confident, and not a joint the tree would have pruned: a lower s can buy a
    // higher d, and no joint of the tree has d over max_coincidence_px.
    const bool take = again.solvable && again.log_confidence > j.log_confidence &&
                      again.coincidence_px <= r->tree_params.max_coincidence_px;
    tracef(r->trace,
           "pinned: joint %d-%d, %d held at (%.1f, %.1f): at (%.1f, %.1f) d %.2f px log c %.2f, was (%.1f, %.1f) d "
           "%.2f px log c %.2f: %s",
           i, j.b, i, above.position.x, above.position.y, again.position.x, again.position.y, again.coincidence_px,
           again.log_confidence, j.position.x, j.position.y, j.coincidence_px, j.log_confidence,
           take ? "taken" : "kept");
    if (!take) continue;
    j = again;
    r->taken[k] = true;
    ++changed;
  }
  return changed;
}

}  // namespace

int pin_and_rejoin(const FrameWindow& w, int ref, const std::vector<Link>& links, const std::vector<Link>& insides,
                   const LinkMotionOptions& motion, const JointOptions& params, const TreeOptions& tree_params,
                   const PinnedJointOptions& o, KinematicTree* tree, const TraceFn& trace) {
  if (!o.enabled) return 0;
  const std::vector<Link>& inner = insides.size() == links.size() ? insides : links;
  Rejoin r{links, inner, params, tree_params, trace, tree, {}, {}, {}};
  if (!shape_of(*tree, static_cast<int>(links.size()), &r.shape)) return 0;
  r.taken.assign(tree->joints.size(), false);
  int changed = 0;
  for (int d = 1; d <= r.shape.max_depth; ++d) {
    const std::vector<int> middle = middle_links(r.shape, d);
    if (middle.empty()) continue;
    pin_middle(w, ref, middle, motion, &r);
    for (int i : middle) changed += rejoin_below(i, &r);
  }
  return changed;
}

}  // namespace mn::acquire
