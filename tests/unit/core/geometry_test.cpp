// SPDX-License-Identifier: Apache-2.0
// 2D transforms: composition order, inversion, similarity <-> affine agreement.
#include "core/geometry.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mn {
namespace {

constexpr double kPi = 3.14159265358979323846;

void ExpectNear(Vec2 a, Vec2 b, double tol = 1e-12) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
}

TEST(Geometry, ComposeAppliesRightOperandFirst) {
  const Affine2 t = Affine2::translation(10, 0);
  const Affine2 r = Affine2::rotation_about(kPi / 2, {0, 0});
  // r(t(x)): (1,0) -> (11,0) -> (0,11)
  ExpectNear(compose(r, t).apply({1, 0}), {0, 11});
  // t(r(x)): (1,0) -> (0,1) -> (10,1)
  ExpectNear(compose(t, r).apply({1, 0}), {10, 1});
  ExpectNear((r * t).apply({1, 0}), compose(r, t).apply({1, 0}));
}

TEST(Geometry, RotationAboutKeepsTheCentreFixed) {
  const Vec2 c{123.5, -7.25};
  const Affine2 r = Affine2::rotation_about(0.7, c);
  ExpectNear(r.apply(c), c);
  EXPECT_NEAR(norm(r.apply({c.x + 5, c.y}) - c), 5.0, 1e-12);
}

TEST(Geometry, AffineInverseUndoesTheMap) {
  const Affine2 a{1.2, 0.3, -0.4, 0.9, 17.0, -3.5};
  const auto inv = a.inverse();
  ASSERT_TRUE(inv.has_value());
  for (Vec2 p : {Vec2{0, 0}, Vec2{100, 50}, Vec2{-3.25, 7.5}}) {
    ExpectNear(inv->apply(a.apply(p)), p, 1e-10);
    ExpectNear(a.apply(inv->apply(p)), p, 1e-10);
  }
  const auto id = compose(a, *inv).params();
  const auto want = Affine2::identity().params();
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(id[i], want[i], 1e-12);
}

TEST(Geometry, SingularAffineHasNoInverse) {
  EXPECT_FALSE((Affine2{1, 2, 2, 4, 0, 0}.inverse().has_value()));
  EXPECT_FALSE((Affine2{0, 0, 0, 0, 1, 1}.inverse().has_value()));
}

TEST(Geometry, SimilarityMatchesItsAffineAndComposesLikeIt) {
  const Similarity2 a{1.5, 0.4, 10, 20};
  const Similarity2 b{0.8, -1.1, -5, 3};
  const Vec2 p{7, -2};
  ExpectNear(compose(a, b).apply(p), a.apply(b.apply(p)), 1e-12);
  ExpectNear(compose(a, b).to_affine().apply(p), compose(a.to_affine(), b.to_affine()).apply(p), 1e-12);
  const auto inv = a.inverse();
  ASSERT_TRUE(inv.has_value());
  ExpectNear(inv->apply(a.apply(p)), p, 1e-12);
  EXPECT_FALSE((Similarity2{0.0, 0.3, 1, 1}.inverse().has_value()));
}

TEST(Geometry, NearestSimilarityRecoversASimilarityExactly) {
  const Similarity2 s{1.25, -0.6, 3, 4};
  const Similarity2 n = nearest_similarity(s.to_affine());
  EXPECT_NEAR(n.scale, s.scale, 1e-12);
  EXPECT_NEAR(n.angle, s.angle, 1e-12);
  EXPECT_NEAR(n.tx, 3, 1e-12);
  EXPECT_NEAR(n.ty, 4, 1e-12);
}

TEST(Geometry, ParamsFollowEquation9Order) {
  const Affine2 a{1, 2, 3, 4, 5, 6};
  const auto p = a.params();
  for (int i = 0; i < 6; ++i) EXPECT_EQ(p[i], i + 1);
}

}  // namespace
}  // namespace mn
