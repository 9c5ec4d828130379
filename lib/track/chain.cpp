// SPDX-License-Identifier: Apache-2.0
// The kinematic chain of Eq. 22 (see chain.h).
#include "track/chain.h"

#include <cmath>

namespace mn::track {

std::string build_chain(const Model& m, KinematicChain* out) {
  *out = KinematicChain{};
  const int n = static_cast<int>(m.links.size());
  if (n == 0) return "the model has no links";
  if (n > kMaxLinks)
    return "the model has " + std::to_string(n) + " links; the tracker takes at most " + std::to_string(kMaxLinks);
  // Breadth-first from the roots, so that every parent is placed before its children.
  int model_index[kMaxLinks], placed = 0;
  bool done[kMaxLinks] = {};
  for (int i = 0; i < n; ++i)
    if (m.links[i].parent < 0) {
      model_index[placed++] = i;
      done[i] = true;
    }
  for (int head = 0; head < placed; ++head)
    for (int i = 0; i < n; ++i)
      if (!done[i] && m.links[i].parent == m.links[model_index[head]].id) {
        model_index[placed++] = i;
        done[i] = true;
      }
  if (placed != n) return "the model's links do not form a tree (a parent is missing or there is a cycle)";
  out->n = n;
  int chain_of[kMaxLinks];
  for (int k = 0; k < n; ++k) chain_of[model_index[k]] = k;
  for (int k = 0; k < n; ++k) {
    const ModelLink& ml = m.links[model_index[k]];
    ChainLink& cl = out->links[k];
    cl.id = ml.id;
    cl.model_index = model_index[k];
    cl.centroid = ml.centroid;
    cl.joint = ml.centroid;
    out->joint_of[k] = -1;
    if (ml.parent >= 0) {
      for (int p = 0; p < n; ++p)
        if (m.links[p].id == ml.parent) cl.parent = chain_of[p];
      out->links[cl.parent].leaf = false;
      for (std::size_t j = 0; j < m.joints.size(); ++j)
        if (m.joints[j].child == ml.id && m.joints[j].parent == ml.parent) {
          out->joint_of[k] = static_cast<int>(j);
          cl.joint = m.joints[j].position;
        }
      if (out->joint_of[k] < 0) return "link " + std::to_string(ml.id) + " has a parent but no joint to it";
      const Vec2 d = cl.centroid - cl.joint;
      const double len = norm(d);
      // A centroid on the joint gives no direction: +x until the support gives one
      // (set_axis_from_support).
      cl.axis = len > 1e-6 ? Vec2{d.x / len, d.y / len} : Vec2{1, 0};
    }
    cl.tip = cl.centroid;
  }
  return {};
}

void set_axis_from_support(ChainLink* l, const float* x, const float* y, std::size_t n) {
  double sxx = 0, sxy = 0, syy = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double dx = x[k] - l->joint.x, dy = y[k] - l->joint.y;
    sxx += dx * dx;
    sxy += dx * dy;
    syy += dy * dy;
  }
  // The principal direction of [[sxx, sxy], [sxy, syy]].
  const double angle = 0.5 * std::atan2(2 * sxy, sxx - syy);
  if (n > 0 && std::isfinite(angle)) l->axis = {std::cos(angle), std::sin(angle)};
}

Affine2 local_transform(const ChainLink& l, const double q[4]) {
  if (l.parent < 0) {
    const double s = std::exp(q[3]);
    const Affine2 rs{s * std::cos(q[2]), -s * std::sin(q[2]), s * std::sin(q[2]), s * std::cos(q[2]), 0, 0};
    // T(c + t) R S T(-c)
    const Vec2 c = l.centroid;
    const Vec2 moved = rs.apply_linear(c);
    return {rs.a11, rs.a12, rs.a21, rs.a22, c.x + q[0] - moved.x, c.y + q[1] - moved.y};
  }
  // T(J) R(angle) (I + (s - 1) u u^T) T(-J)
  const double k = std::exp(q[1]) - 1.0;
  const Vec2 u = l.axis;
  const double s11 = 1 + k * u.x * u.x, s12 = k * u.x * u.y, s22 = 1 + k * u.y * u.y;
  const double c = std::cos(q[0]), s = std::sin(q[0]);
  const Affine2 lin{c * s11 - s * s12, c * s12 - s * s22, s * s11 + c * s12, s * s12 + c * s22, 0, 0};
  const Vec2 moved = lin.apply_linear(l.joint);
  return {lin.a11, lin.a12, lin.a21, lin.a22, l.joint.x - moved.x, l.joint.y - moved.y};
}

void chain_transforms(const KinematicChain& c, const ChainState& p, Affine2* out) {
  for (int i = 0; i < c.n; ++i) {
    const Affine2 local = local_transform(c.links[i], p.q[i]);
    out[i] = c.links[i].parent < 0 ? local : compose(out[c.links[i].parent], local);
  }
}

void chain_pose(const KinematicChain& c, const Model& m, const Affine2* world, Pose* out) {
  out->n_links = out->n_joints = out->n_tips = 0;
  for (int i = 0; i < c.n; ++i) {
    const ChainLink& l = c.links[i];
    const Affine2& a = world[i];
    LinkPose& lp = out->links[out->n_links++];
    lp.id = l.id;
    const Vec2 at = a.apply(l.centroid);
    lp.x = at.x;
    lp.y = at.y;
    // The axis as the frame shows it: its turn from the reference and its stretch.
    const Vec2 ax = a.apply_linear(l.axis);
    lp.angle = std::atan2(ax.y, ax.x) - std::atan2(l.axis.y, l.axis.x);
    lp.angle = std::remainder(lp.angle, 2.0 * M_PI);
    lp.scale = norm(ax);
    if (c.joint_of[i] >= 0) {
      const ModelJoint& mj = m.joints[c.joint_of[i]];
      out->joints[out->n_joints++] = {mj.parent, mj.child, a.apply(l.joint)};
    }
    if (l.leaf && l.parent >= 0) out->tips[out->n_tips++] = {l.id, a.apply(l.tip)};
  }
}

}  // namespace mn::track
