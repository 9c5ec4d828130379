// SPDX-License-Identifier: Apache-2.0
// The kinematic structure from the joint candidates (paper Sect. 4, last paragraph):
// maximum spanning tree of the confidence graph, spurious edges pruned, oriented from roots.
#pragma once

#include <vector>

#include "acquire/joints.h"

namespace mn::acquire {

/// Pruning of the maximum spanning tree, in log confidence (natural log of Eq. 21).
///
/// The defaults are set for JointOptions' a_d = a_s = 1.5, with which a true joint scores
/// about log c = -1.2 - 1.5 d - 1.5 (s_a + s_b): a joint at the end of a limb has s = 1.5
/// (the tip of a uniform bar is sqrt(3) standard deviations from its centre), one on the
/// background or a large torso has s near 0, and d is 0-2 px, so true joints lie between
/// about -3.5 (shoulder on the background) and -9 (elbow with 2 px coincidence error).
struct TreeOptions {
  /// The median rule runs only when the spanning forest has at least this many edges. With
  /// fewer the median is an average of one or two edges, which a single spurious edge drags
  /// halfway to itself. 4 edges is the paper's five-segment upper body (Fig. 5).
  int median_rule_min_edges = 4;
  /// An edge is spurious when log c < median(log c over the tree edges) - margin. 6 is
  /// twice the spread of true joints above, a confidence e^6 (~400) times below the typical
  /// edge: 4 px more coincidence error than the typical joint, or a joint well outside one of
  /// its supports (s about 4 higher).
  double median_log_margin = 6.0;
  /// No edge below this is ever a joint, with or without the median rule: -1.2 (the
  /// normalisers) - 1.5 * 3 px (three pixels of coincidence error, the paper's mean error) -
  /// 1.5 * (4.5 + 4.5) (Mahalanobis distance 3 from both supports) = -19.2, rounded to -20.
  double min_log_confidence = -20.0;
  /// No edge whose average coincidence d (Eq. 17) exceeds this (px) is a joint either: it
  /// lies well above true joints (under a pixel on synthetic scenes, with room for real
  /// footage) and below the worst spurious edges that pass the log-confidence floor (a
  /// swaying torso against the background).
  double max_coincidence_px = 3.0;
  /// One joint, two parents: a tree edge (a, b) is replaced by a candidate (c, b) at the
  /// same point (within same_joint_px, in px) whose coincidence error is under
  /// same_joint_coincidence_ratio of the edge's, when that keeps a tree. If b turned about
  /// one point relative to both a and c, c turned about it relative to a as well: where c
  /// has its own joint to a elsewhere, that is only c moving little, and the pair whose
  /// motions agree on the point is the one joined there. The confidence cannot tell, since
  /// the background's support puts any point within its reach: a forearm made the
  /// background's child at its elbow is tracked where the background carries it. 0 turns
  /// the rule off.
  double same_joint_px = 3.0;
  /// ... the replacement's coincidence error over the edge's, below which it is taken.
  double same_joint_coincidence_ratio = 0.5;
};

/// Links and the joints between them, as a forest: one tree per connected component.
struct KinematicTree {
  /// The root of preferred_root's component (preferred_root itself); without a valid
  /// preferred_root, the root of the component with the most links. -1 when there are no links.
  int root = -1;
  /// parent[i] is link i's parent, -1 for the root of each component (isolated links too).
  std::vector<int> parent;
  /// Kept edges, oriented parent -> child (a = parent, b = child; s_a/s_b follow), listed
  /// breadth first from each root so that a parent's joint always precedes its children's.
  std::vector<JointCandidate> joints;
  /// Spanning-tree edges removed by pruning, as they were given.
  std::vector<JointCandidate> pruned;
};

/// Maximum spanning forest of the candidates (Kruskal on log confidence; candidates that
/// are unsolvable, non-finite, self-loops or name a link outside [0, link_count) are never
/// used), pruned by `params`, then oriented. Each component is rooted at preferred_root if
/// it contains it, else at its link of largest degree in the pruned forest (a hub such as a
/// torso), the lowest id among equals. Ties between equal confidences go to the lower
/// (min id, max id) pair, so reordering the candidates does not change the tree.
KinematicTree build_tree(int link_count, const std::vector<JointCandidate>& candidates, const TreeOptions& params,
                         int preferred_root);

}  // namespace mn::acquire
