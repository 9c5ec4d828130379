// SPDX-License-Identifier: Apache-2.0
// 2D transform algebra (see geometry.h for the conventions).
#include "core/geometry.h"

#include <cmath>

namespace mn {

double norm(Vec2 a) { return std::hypot(a.x, a.y); }

Affine2 Affine2::rotation_about(double angle, Vec2 centre) {
  const double c = std::cos(angle), s = std::sin(angle);
  Affine2 r{c, -s, s, c, 0.0, 0.0};
  // x' = R (x - c) + c
  const Vec2 rc = r.apply_linear(centre);
  r.tx = centre.x - rc.x;
  r.ty = centre.y - rc.y;
  return r;
}

std::optional<Affine2> Affine2::inverse() const {
  const double det = determinant();
  if (!(std::fabs(det) > 1e-12)) return std::nullopt;
  const double inv = 1.0 / det;
  Affine2 r{a22 * inv, -a12 * inv, -a21 * inv, a11 * inv, 0.0, 0.0};
  const Vec2 t = r.apply_linear({tx, ty});
  r.tx = -t.x;
  r.ty = -t.y;
  return r;
}

Affine2 compose(const Affine2& a, const Affine2& b) {
  Affine2 r;
  r.a11 = a.a11 * b.a11 + a.a12 * b.a21;
  r.a12 = a.a11 * b.a12 + a.a12 * b.a22;
  r.a21 = a.a21 * b.a11 + a.a22 * b.a21;
  r.a22 = a.a21 * b.a12 + a.a22 * b.a22;
  r.tx = a.a11 * b.tx + a.a12 * b.ty + a.tx;
  r.ty = a.a21 * b.tx + a.a22 * b.ty + a.ty;
  return r;
}

Affine2 Similarity2::to_affine() const {
  const double c = scale * std::cos(angle), s = scale * std::sin(angle);
  return {c, -s, s, c, tx, ty};
}

std::optional<Similarity2> Similarity2::inverse() const {
  if (!(std::fabs(scale) > 1e-12)) return std::nullopt;
  Similarity2 r;
  r.scale = 1.0 / scale;
  r.angle = -angle;
  const Vec2 t = r.to_affine().apply_linear({tx, ty});
  r.tx = -t.x;
  r.ty = -t.y;
  return r;
}

Similarity2 compose(const Similarity2& a, const Similarity2& b) {
  Similarity2 r;
  r.scale = a.scale * b.scale;
  r.angle = a.angle + b.angle;
  const Vec2 t = a.apply({b.tx, b.ty});
  r.tx = t.x;
  r.ty = t.y;
  return r;
}

Similarity2 nearest_similarity(const Affine2& m) {
  // Linear part [[c, -s], [s, c]] closest to A: c = (a11 + a22) / 2, s = (a21 - a12) / 2.
  const double c = 0.5 * (m.a11 + m.a22), s = 0.5 * (m.a21 - m.a12);
  Similarity2 r;
  r.scale = std::hypot(c, s);
  r.angle = std::atan2(s, c);
  r.tx = m.tx;
  r.ty = m.ty;
  return r;
}

}  // namespace mn
