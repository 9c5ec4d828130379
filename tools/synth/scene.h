// SPDX-License-Identifier: Apache-2.0
// Articulated synthetic scenes with exact ground truth (the paper's Sect. 6 experiments).
//
// A scene is a kinematic tree of planar links. Each link is a union of capsules and
// ellipses in its own local frame, textured by functions of local coordinates. Its
// pose in the image is a similarity composed down the tree (Eq. 22):
//
//   T_child(t) = T_parent(t) * Translate(in_parent) * Rotate(angle(t)) * Translate(-in_child)
//
// so the joint point `in_parent` (parent frame) and `in_child` (child frame) map to the
// same image point at every t. Roots are placed by their own motion and everything,
// background included, goes through the camera: image = Placement * Camera(t) * world,
// where Placement scales the 640x480 design uniformly into the output size, centred.
// Image coordinates put pixel (i, j)'s centre at (i, j).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/image.h"
#include "synth/texture.h"

namespace mn::synth {

/// A capsule (segment a-b, radius) or an axis-aligned ellipse (centre a, semi-axes b.x, b.y)
/// in link-local coordinates; `material` indexes the link's textures.
struct Shape {
  enum class Kind { kCapsule, kEllipse };
  Kind kind = Kind::kCapsule;
  Vec2 a, b;
  double radius = 0.0;
  int material = 0;

  /// Signed distance to the boundary (negative inside) for capsules; for ellipses a
  /// lower bound on its magnitude with the exact sign. Either way a disc of radius
  /// |d| around p lies wholly on one side of the boundary.
  double signed_distance(Vec2 p) const;
  bool contains(Vec2 p) const { return signed_distance(p) < 0.0; }
};

struct SceneOptions {
  int width = 640;
  int height = 480;
  std::uint64_t seed = 1;
  bool same_sleeve = false;  // upper and lower limb share one texture
};

/// A joint between `parent` and `child` (link indices) and its point in both frames.
struct SceneJoint {
  std::string name;
  int parent = -1;
  int child = -1;
  Vec2 in_parent;
  Vec2 in_child;
};

/// One term of a joint or root motion: amp * sin(2 pi t / period + phase).
struct Wave {
  double amp = 0.0;
  double period = 1.0;
  double phase = 0.0;
  double at(double t) const;
};

using Rgb8 = std::array<std::uint8_t, 3>;

/// Rounds a colour to 8 bits per channel (clamped).
Rgb8 quantize(const Rgbf& c);

class Scene {
 public:
  /// "upper-body", "walker-leg", "arm", "sway", "zoom".
  static const std::vector<std::string>& names();
  /// Builds a scene; std::invalid_argument naming the valid scenes for an unknown name.
  static Scene build(const std::string& name, const SceneOptions& options);

  const std::string& name() const { return name_; }
  int width() const { return width_; }
  int height() const { return height_; }
  /// Image pixels per design pixel (min(W / 640, H / 480)).
  double design_scale() const { return design_scale_; }

  int link_count() const { return static_cast<int>(links_.size()); }
  const std::vector<std::string>& link_names() const { return link_names_; }
  /// The index of a link by name, -1 if none.
  int link_index(const std::string& name) const;
  /// The parent link (the other side of the incoming joint), -1 for a root.
  int parent(int link) const { return links_[link].parent; }
  const std::vector<std::string>& static_links() const { return static_links_; }
  const std::vector<SceneJoint>& joints() const { return joints_; }
  /// Back-to-front drawing order (link indices).
  const std::vector<int>& draw_order() const { return draw_order_; }

  /// Local -> image transform of every link at time t (frames; fractional allowed), camera included.
  std::vector<Affine2> link_transforms(double t) const;
  Affine2 link_transform(int link, double t) const { return link_transforms(t)[link]; }
  /// World (background texture) -> image at time t.
  Affine2 background_transform(double t) const;
  /// Whether the camera moves (the background image changes over time).
  bool camera_moves() const { return static_cast<bool>(camera_); }
  /// The image position of joint `joint` at t: the parent's transform applied to in_parent.
  Vec2 joint_position(int joint, double t) const;
  /// The child's rotation relative to its parent at t, radians (the joint angle).
  double joint_angle(int joint, double t) const;

  const std::vector<Shape>& shapes(int link) const { return links_[link].shapes; }
  /// Lower-bounded signed distance to the link's support (min over its shapes), local units.
  double signed_distance(int link, Vec2 local) const;
  bool contains(int link, Vec2 local) const { return signed_distance(link, local) < 0.0; }
  /// The link's texture at a local point: its last shape containing the point picks the
  /// material (e.g. skin for the head), else material 0 (the cloth).
  Rgbf colour(int link, Vec2 local) const;
  Rgb8 texture_colour(int link, Vec2 local) const { return quantize(colour(link, local)); }
  /// The link's cloth (material 0) texture.
  const Texture& cloth(int link) const { return links_[link].materials[0]; }
  Rgbf background_colour(Vec2 world) const { return background_.eval(world); }

  /// Renders the clean frame t into `out` (width x height, 3 channels R G B) and, when
  /// `labels` is non-empty (width x height, 1 channel), the topmost link at each pixel
  /// centre (-1 for background). See render.h.
  void render(int t, RgbView out, ImageView<std::int16_t> labels = {}) const;

 private:
  friend class SceneBuilder;
  struct Link {
    std::string name;
    int parent = -1;
    int joint = -1;  // incoming joint
    std::vector<Shape> shapes;
    std::vector<Texture> materials;
    std::function<Similarity2(double)> root_motion;  // design coordinates; roots only
  };
  struct JointMotion {
    double rest = 0.0;
    std::vector<Wave> waves;
  };

  std::string name_;
  int width_ = 640, height_ = 480;
  double design_scale_ = 1.0;
  Affine2 placement_;                          // design -> image
  Affine2 body_;                               // seed jitter of the subject, design -> design
  std::function<Similarity2(double)> camera_;  // design -> design; empty = fixed
  std::vector<Link> links_;
  std::vector<std::string> link_names_;
  std::vector<std::string> static_links_;
  std::vector<SceneJoint> joints_;
  std::vector<JointMotion> motions_;
  std::vector<int> draw_order_;
  BackgroundTexture background_;
};

}  // namespace mn::synth
