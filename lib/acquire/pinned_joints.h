// SPDX-License-Identifier: Apache-2.0
// The joints below the first along the kinematic tree, re-estimated with each middle
// link held at its joint to its parent (beyond the paper).
//
// Eq. 16 takes each link's motion as registered on its own. A middle link of a chain
// (an upper arm: a plain sleeve between the torso and the forearm) can slide along
// itself when the forearm covers one end and plain torso lies at the other, and the
// elbow it carries slides with it. Once the tree is known, the upper arm's motion is a
// turn and scale about the shoulder, which its parent carries: the link is registered
// again as a similarity pinned there (MotionModel::kPinnedSimilarity), and its joints
// to its own children are estimated again from that motion. A new joint replaces the
// tree's when it is the more confident (Eq. 21), so a pin that is itself off cannot make a joint worse by that measure.
#pragma once

#include <vector>

#include "acquire/joints.h"
#include "acquire/links.h"
#include "acquire/trace.h"
#include "acquire/tree.h"
#include "acquire/window.h"

namespace mn::acquire {

struct PinnedJointOptions {
  bool enabled = true;  // the pinned-joints stage
};

/// For every joint parent -> child of `tree` whose child has children of its own: the
/// child registered on its inside, pinned at that joint to its parent's motion (the
/// parent's pinned motion when that joint was taken from it), seeded by its own motion;
/// then each of its joints to its children estimated again from the pinned motion against
/// the grandchild's motion, and against its inside's motion, the more confident of the
/// two. A joint replaces the tree's when more confident and within the tree's
/// max_coincidence_px. `insides` are the links less their
/// rims, with their motions (inset_supports, the similarity joints' motions); when it is
/// not one per link, `links` stand in. The tree is walked by depth, so a joint further
/// down uses the pins above as they end. Returns how many joints were replaced.
int pin_and_rejoin(const FrameWindow& w, int ref, const std::vector<Link>& links, const std::vector<Link>& insides,
                   const LinkMotionOptions& motion, const JointOptions& params, const TreeOptions& tree_params,
                   const PinnedJointOptions& o, KinematicTree* tree, const TraceFn& trace = {});

}  // namespace mn::acquire
