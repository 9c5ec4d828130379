// SPDX-License-Identifier: Apache-2.0
// The articulated "cardboard" model (paper Sect. 4-5): links with their support in
// the reference frame, and joints between pairs of links forming a tree.
// Its file form is model.json (docs/design.md, "Model file"); see model_io.h.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/geometry.h"

namespace mn {

struct BoxI {
  int x = 0, y = 0, w = 0, h = 0;
};

/// One link: a rigid region of the reference frame. `parent` is the id of the
/// link it hangs from in the kinematic tree, -1 for a root. Link 0 may be the
/// background.
struct ModelLink {
  int id = 0;
  int parent = -1;
  BoxI bbox;            // tight box of the support in the reference frame, pixels
  Vec2 centroid;        // centre of mass of the support, image coordinates
  double area = 0.0;    // support size, pixels
  std::string texture;  // sidecar RGBA PNG (alpha = support), relative to model.json; may be empty
};

/// A rotational joint between `parent` and `child` (link ids); x, y in image
/// coordinates of the reference frame (Eq. 16), with its confidence (Eq. 21) and
/// average coincidence d_ij (Eq. 17).
struct ModelJoint {
  int parent = -1;
  int child = -1;
  Vec2 position;
  double confidence = 0.0;
  double coincidence_px = 0.0;
};

struct Model {
  static constexpr int kFormatVersion = 1;
  int width = 0;
  int height = 0;
  int reference_frame = 0;
  std::vector<ModelLink> links;
  std::vector<ModelJoint> joints;

  /// The link with this id, or nullptr.
  const ModelLink* find_link(int id) const;
};

/// Checks the invariants every consumer relies on: positive image size, unique
/// link ids, parents that exist, a forest (no cycles), joints between existing
/// links matching the parent relation, finite numbers. Returns an empty string
/// when valid, else the first problem found, in words. O(n log n) in the links and
/// joints, so a huge (hostile) model costs little more than its parsing.
std::string validate_model(const Model& m);

}  // namespace mn
