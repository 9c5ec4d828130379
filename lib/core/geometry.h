// SPDX-License-Identifier: Apache-2.0
// 2D transforms used everywhere: the affine motion of Eq. 8-9 and the similarity
// (rotation, uniform scale, translation) that kinematic links and cameras use.
//
// Convention: a transform maps a point x to A x + t (column vectors), and
// `compose(a, b)` is "first b, then a", i.e. (a * b)(x) = a(b(x)), as in Eq. 22.
#pragma once

#include <array>
#include <optional>

namespace mn {

struct Vec2 {
  double x = 0.0;
  double y = 0.0;
};

inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
double norm(Vec2 a);

/// x' = A x + t with A = [[a11, a12], [a21, a22]]; the six parameters of Eq. 9.
struct Affine2 {
  double a11 = 1.0, a12 = 0.0, a21 = 0.0, a22 = 1.0;
  double tx = 0.0, ty = 0.0;

  static Affine2 identity() { return {}; }
  static Affine2 translation(double x, double y) { return {1.0, 0.0, 0.0, 1.0, x, y}; }
  /// Rotation by `angle` radians (counter-clockwise in x-right, y-up axes, which
  /// is clockwise on screen where y points down) about `centre`.
  static Affine2 rotation_about(double angle, Vec2 centre);

  Vec2 apply(Vec2 p) const { return {a11 * p.x + a12 * p.y + tx, a21 * p.x + a22 * p.y + ty}; }
  /// The linear part only (for directions and displacements).
  Vec2 apply_linear(Vec2 v) const { return {a11 * v.x + a12 * v.y, a21 * v.x + a22 * v.y}; }
  double determinant() const { return a11 * a22 - a12 * a21; }
  /// The inverse, or nothing when A is singular (|det| below 1e-12).
  std::optional<Affine2> inverse() const;
  /// The parameters in the order of Eq. 9: (A11, A12, A21, A22, t1, t2).
  std::array<double, 6> params() const { return {a11, a12, a21, a22, tx, ty}; }
};

/// (a * b)(x) = a(b(x)).
Affine2 compose(const Affine2& a, const Affine2& b);
inline Affine2 operator*(const Affine2& a, const Affine2& b) { return compose(a, b); }

/// x' = s R(angle) x + t: rotation, uniform scale, translation.
struct Similarity2 {
  double scale = 1.0;
  double angle = 0.0;  // radians
  double tx = 0.0, ty = 0.0;

  Affine2 to_affine() const;
  Vec2 apply(Vec2 p) const { return to_affine().apply(p); }
  /// The inverse; nothing when scale is 0.
  std::optional<Similarity2> inverse() const;
};

/// (a * b)(x) = a(b(x)); similarities are closed under composition.
Similarity2 compose(const Similarity2& a, const Similarity2& b);

/// The closest similarity to an affine map in the Frobenius sense of its linear part
/// (keeps the rotation+uniform-scale component); translation is kept as is.
Similarity2 nearest_similarity(const Affine2& a);

}  // namespace mn
