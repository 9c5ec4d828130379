// SPDX-License-Identifier: Apache-2.0
// Joints re-estimated along the tree with middle links pinned (see pinned_joints.h).
#include "acquire/pinned_joints.h"

#include <algorithm>
#include <map>

namespace mn::acquire {

int pin_and_rejoin(const FrameWindow& w, int ref, const std::vector<Link>& links, const std::vector<Link>& insides,
                   const LinkMotionOptions& motion, const JointParams& params, const TreeParams& tree_params,
                   const PinnedJointOptions& o, KinematicTree* tree, const TraceFn& trace) {
  if (!o.enabled) return 0;
  const int L = static_cast<int>(links.size());
  const std::vector<Link>& inner = insides.size() == links.size() ? insides : links;
  // Each link's joint to its parent (an index into tree->joints) and its depth; the
  // joints are listed breadth first, so a parent's depth is known before its children's.
  std::vector<int> up(L, -1), depth(L, 0);
  std::vector<bool> has_children(L, false);
  for (int k = 0; k < static_cast<int>(tree->joints.size()); ++k) {
    const JointCandidate& j = tree->joints[k];
    if (j.a < 0 || j.a >= L || j.b < 0 || j.b >= L) return 0;
    up[j.b] = k;
    depth[j.b] = depth[j.a] + 1;
    has_children[j.a] = true;
  }
  const int max_depth = L > 0 ? *std::max_element(depth.begin(), depth.end()) : 0;

  // Link -> its motion held at its joint to its parent, and whether its joints below were
  // taken from that motion: a child is pinned to the motion its joint came from.
  std::map<int, MotionTrack> pinned;
  std::vector<bool> taken(tree->joints.size(), false);
  const auto motion_above = [&](int child) -> const MotionTrack& {
    const int parent = tree->joints[up[child]].a;
    const auto it = pinned.find(parent);
    return it != pinned.end() && taken[up[child]] ? it->second : links[parent].motion;
  };
  int changed = 0;
  for (int d = 1; d <= max_depth; ++d) {
    std::vector<int> middle;  // this depth's links with children: their joints below are redone
    for (int i = 0; i < L; ++i)
      if (depth[i] == d && up[i] >= 0 && has_children[i]) middle.push_back(i);
    if (middle.empty()) continue;
    std::vector<Link> held;
    std::vector<MotionTrack> seeds;
    std::vector<LinkPin> pins;
    for (int i : middle) {
      Link inside = inner[i];
      inside.layer = static_cast<int>(seeds.size());  // estimate_link_motions' seed index
      seeds.push_back(links[i].motion);
      held.push_back(std::move(inside));
      const JointCandidate& j = tree->joints[up[i]];
      pins.push_back({j.position, &motion_above(i)});  // std::map keeps references across inserts
    }
    estimate_link_motions(w, ref, seeds, motion, &held, pins);
    for (std::size_t k = 0; k < middle.size(); ++k) pinned[middle[k]] = std::move(held[k].motion);
    for (int i : middle) {
      const MotionTrack& mi = pinned[i];
      for (std::size_t k = 0; k < tree->joints.size(); ++k) {
        JointCandidate& j = tree->joints[k];
        if (j.a != i) continue;
        JointCandidate again = estimate_joint(i, j.b, mi, links[j.b].motion, links[i].shape, links[j.b].shape, params);
        const JointCandidate inside =
            estimate_joint(i, j.b, mi, inner[j.b].motion, links[i].shape, links[j.b].shape, params);
        if (inside.solvable && (!again.solvable || inside.log_confidence > again.log_confidence)) again = inside;
        // More confident, and not a joint the tree would have pruned: a lower s can buy a
        // higher d, and no joint of the tree has d over max_coincidence_px.
        const bool take = again.solvable && again.log_confidence > j.log_confidence &&
                          again.coincidence_px <= tree_params.max_coincidence_px;
        tracef(trace,
               "pinned: joint %d-%d, %d held at (%.1f, %.1f): at (%.1f, %.1f) d %.2f px log c %.2f, was (%.1f, %.1f) d "
               "%.2f px log c %.2f: %s",
               i, j.b, i, tree->joints[up[i]].position.x, tree->joints[up[i]].position.y, again.position.x,
               again.position.y, again.coincidence_px, again.log_confidence, j.position.x, j.position.y,
               j.coincidence_px, j.log_confidence, take ? "taken" : "kept");
        if (!take) continue;
        j = again;
        taken[k] = true;
        ++changed;
      }
    }
  }
  return changed;
}

}  // namespace mn::acquire
