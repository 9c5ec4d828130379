// SPDX-License-Identifier: Apache-2.0
// The kinematic chain of Eq. 22 for a model tree of any shape.
//
// Every link's pose is a map from reference-frame pixels to current-frame pixels. A
// root (a link with no parent: the background, or a body the pruning left unattached)
// moves as a similarity about its centroid: translation, rotation and uniform scale,
// which is also how a background root follows the camera's pan and zoom. Every other
// link rotates about its incoming joint, relative to its parent, and scales along the
// direction from that joint to its centre of mass (scaled prismatic links, ref. [28]):
//
//   A_root = T(c + t) R(angle) S(scale) T(-c)
//   A_child = A_parent . T(J) R(angle) (I + (scale - 1) u u^T) T(-J)
//
// with c the root's centroid, J the joint and u the unit joint-to-centroid direction,
// all in reference-frame pixels.
#pragma once

#include <cstddef>
#include <string>

#include "core/geometry.h"
#include "model/model.h"
#include "track/pose.h"

namespace mn::track {

/// A link's place in the chain, fixed when the model is loaded.
struct ChainLink {
  int id = 0;           // the model's link id
  int model_index = 0;  // its position in Model::links
  int parent = -1;      // index into KinematicChain::links, -1 for a root
  Vec2 centroid;        // reference frame
  Vec2 joint;           // the incoming joint (a root: its centroid)
  Vec2 axis{1, 0};      // unit joint -> centroid direction (a root: +x; see set_axis_from_support)
  Vec2 tip;             // the support's far end along the axis (reference frame; the tracker sets it)
  bool leaf = true;
};

struct KinematicChain {
  int n = 0;
  ChainLink links[kMaxLinks];  // parents before children (breadth-first from the roots)
  int joint_of[kMaxLinks];     // per link: its model joint's index, -1 for a root
};

/// Each link's variable parameters: a root uses all four (tx, ty, angle, log scale), a
/// child the first two as (angle, log scale along its axis). Zero is the reference pose.
struct ChainState {
  double q[kMaxLinks][4] = {};
};

/// Builds the chain of `m` (a forest, as validate_model guarantees); every tip starts at
/// its link's centroid. Empty string on success, else why it cannot be tracked.
std::string build_chain(const Model& m, KinematicChain* out);

/// For a link whose centroid sits on its joint (no joint-to-centroid direction): the
/// axis becomes the support's long direction (its second moments about the joint), so
/// that the stretch parameter still means "along the limb". `x`, `y`: support pixels.
void set_axis_from_support(ChainLink* l, const float* x, const float* y, std::size_t n);

/// Whether chain link i is a root (4 parameters) or a child (2).
inline int param_count(const KinematicChain& c, int i) { return c.links[i].parent < 0 ? 4 : 2; }

/// The local map of link i (its parent's frame to its own, or image to image for a root).
Affine2 local_transform(const ChainLink& l, const double q[4]);

/// World transforms of every link, parents first: out[i] maps link i's reference pixels
/// to the current frame.
void chain_transforms(const KinematicChain& c, const ChainState& p, Affine2* out);

/// The pose-stream view of the transforms: link centroids, angles, scales, joints, tips.
void chain_pose(const KinematicChain& c, const Model& m, const Affine2* world, Pose* out);

}  // namespace mn::track
