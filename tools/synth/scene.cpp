// SPDX-License-Identifier: Apache-2.0
// Scene geometry: shapes, the kinematic composition and texture look-up (see scene.h).
#include "synth/scene.h"

#include <algorithm>
#include <cmath>

namespace mn::synth {

namespace {
constexpr double kTwoPi = 6.283185307179586;

Affine2 translate(Vec2 v) { return Affine2::translation(v.x, v.y); }
Affine2 rotate(double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c, -s, s, c, 0.0, 0.0};
}
}  // namespace

double Wave::at(double t) const { return amp * std::sin(kTwoPi * t / period + phase); }

Rgb8 quantize(const Rgbf& c) {
  auto q = [](double v) { return static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v)))); };
  return {q(c.r), q(c.g), q(c.b)};
}

double Shape::signed_distance(Vec2 p) const {
  if (kind == Kind::kCapsule) {
    const Vec2 ab = b - a, ap = p - a;
    const double len2 = ab.x * ab.x + ab.y * ab.y;
    double u = len2 > 0.0 ? (ap.x * ab.x + ap.y * ab.y) / len2 : 0.0;
    u = std::min(1.0, std::max(0.0, u));
    const double dx = ap.x - u * ab.x, dy = ap.y - u * ab.y;
    return std::sqrt(dx * dx + dy * dy) - radius;
  }
  // Ellipse: with f = |D (p - c)|, a disc of radius |f - 1| * min(rx, ry) around p stays
  // on p's side of the boundary (triangle inequality in the D-scaled norm).
  const double dx = (p.x - a.x) / b.x, dy = (p.y - a.y) / b.y;
  return (std::sqrt(dx * dx + dy * dy) - 1.0) * std::min(b.x, b.y);
}

int Scene::link_index(const std::string& name) const {
  for (int i = 0; i < link_count(); ++i)
    if (link_names_[i] == name) return i;
  return -1;
}

Affine2 Scene::background_transform(double t) const {
  if (!camera_) return placement_;
  return placement_ * camera_(t).to_affine();
}

std::vector<Affine2> Scene::link_transforms(double t) const {
  std::vector<Affine2> out(links_.size());
  const Affine2 world = background_transform(t) * body_;
  // Links are stored parents first, so one pass composes the whole tree.
  for (std::size_t i = 0; i < links_.size(); ++i) {
    const Link& l = links_[i];
    if (l.parent < 0) {
      out[i] = world * l.root_motion(t).to_affine();
    } else {
      const SceneJoint& j = joints_[l.joint];
      out[i] = out[l.parent] * translate(j.in_parent) * rotate(joint_angle(l.joint, t)) *
               translate({-j.in_child.x, -j.in_child.y});
    }
  }
  return out;
}

Vec2 Scene::joint_position(int joint, double t) const {
  const SceneJoint& j = joints_[joint];
  return link_transform(j.parent, t).apply(j.in_parent);
}

double Scene::joint_angle(int joint, double t) const {
  const JointMotion& m = motions_[joint];
  double a = m.rest;
  for (const Wave& w : m.waves) a += w.at(t);
  return a;
}

double Scene::signed_distance(int link, Vec2 local) const {
  double d = 1e300;
  for (const Shape& s : links_[link].shapes) d = std::min(d, s.signed_distance(local));
  return d;
}

Rgbf Scene::colour(int link, Vec2 local) const {
  const Link& l = links_[link];
  int material = 0;
  for (const Shape& s : l.shapes)
    if (s.contains(local)) material = s.material;
  return l.materials[material].eval(local);
}

}  // namespace mn::synth
