// SPDX-License-Identifier: Apache-2.0
// The kinematic chain of Eq. 22 on hand-made models: closed-form transforms, joints
// that stay put under their child's rotation, a chain of any shape ordered parents first.
#include "track/chain.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace mn::track {
namespace {

// Background (0) with an upper arm (1) hanging at (100, 100) and a forearm (2) at (100, 160).
Model ArmModel() {
  Model m;
  m.width = 640;
  m.height = 480;
  m.links = {{0, -1, {0, 0, 640, 480}, {320, 240}, 1000, "link0.png"},
             {1, 0, {90, 100, 20, 60}, {100, 130}, 1200, "link1.png"},
             {2, 1, {90, 160, 20, 60}, {100, 190}, 1200, "link2.png"}};
  m.joints = {{0, 1, {100, 100}, 0.9, 0.1}, {1, 2, {100, 160}, 0.9, 0.1}};
  return m;
}

TEST(Chain, OrdersParentsFirstWhateverTheModelOrder) {
  Model m = ArmModel();
  std::swap(m.links[0], m.links[2]);  // forearm first in the file
  KinematicChain c;
  ASSERT_EQ(build_chain(m, &c), "");
  ASSERT_EQ(c.n, 3);
  EXPECT_EQ(c.links[0].id, 0);
  EXPECT_EQ(c.links[1].id, 1);
  EXPECT_EQ(c.links[2].id, 2);
  EXPECT_EQ(c.links[2].parent, 1);
  EXPECT_NEAR(c.links[2].axis.y, 1.0, 1e-12);  // joint (100,160) -> centroid (100,190)
  EXPECT_TRUE(c.links[2].leaf);
  EXPECT_FALSE(c.links[1].leaf);
}

TEST(Chain, ReferencePoseIsTheIdentity) {
  KinematicChain c;
  ASSERT_EQ(build_chain(ArmModel(), &c), "");
  Affine2 w[kMaxLinks];
  chain_transforms(c, ChainState{}, w);
  for (int i = 0; i < c.n; ++i) {
    const Vec2 p = w[i].apply({123.0, 45.0});
    EXPECT_NEAR(p.x, 123.0, 1e-12);
    EXPECT_NEAR(p.y, 45.0, 1e-12);
  }
}

TEST(Chain, ChildRotatesAboutItsJointAndCarriesItsChildren) {
  KinematicChain c;
  ASSERT_EQ(build_chain(ArmModel(), &c), "");
  ChainState p;
  p.q[1][0] = M_PI / 2;  // the upper arm turns 90 degrees (+x towards +y) about (100, 100)
  Affine2 w[kMaxLinks];
  chain_transforms(c, p, w);
  const Vec2 shoulder = w[1].apply({100, 100});
  EXPECT_NEAR(shoulder.x, 100, 1e-9);
  EXPECT_NEAR(shoulder.y, 100, 1e-9);
  // The elbow, 60 px below the shoulder, is now 60 px to its left ((0,60) turned: (-60, 0)).
  const Vec2 elbow = w[1].apply({100, 160});
  EXPECT_NEAR(elbow.x, 40, 1e-9);
  EXPECT_NEAR(elbow.y, 100, 1e-9);
  // The forearm goes along: its joint follows the parent's.
  const Vec2 elbow2 = w[2].apply({100, 160});
  EXPECT_NEAR(elbow2.x, 40, 1e-9);
  EXPECT_NEAR(elbow2.y, 100, 1e-9);
}

TEST(Chain, ChildScalesAlongItsAxisOnly) {
  KinematicChain c;
  ASSERT_EQ(build_chain(ArmModel(), &c), "");
  ChainState p;
  p.q[2][1] = std::log(1.5);  // the forearm stretches 1.5x from the elbow along +y
  Affine2 w[kMaxLinks];
  chain_transforms(c, p, w);
  const Vec2 a = w[2].apply({100, 200});  // 40 px below the elbow
  EXPECT_NEAR(a.x, 100, 1e-9);
  EXPECT_NEAR(a.y, 220, 1e-9);
  const Vec2 b = w[2].apply({110, 160});  // across the axis: unchanged
  EXPECT_NEAR(b.x, 110, 1e-9);
  EXPECT_NEAR(b.y, 160, 1e-9);
}

TEST(Chain, RootIsASimilarityAboutItsCentroid) {
  KinematicChain c;
  ASSERT_EQ(build_chain(ArmModel(), &c), "");
  ChainState p;
  p.q[0][0] = 5;
  p.q[0][1] = -3;
  p.q[0][2] = 0.1;
  p.q[0][3] = std::log(1.2);
  Affine2 w[kMaxLinks];
  chain_transforms(c, p, w);
  const Vec2 centre = w[0].apply({320, 240});
  EXPECT_NEAR(centre.x, 325, 1e-9);
  EXPECT_NEAR(centre.y, 237, 1e-9);
  const Vec2 q = w[0].apply({420, 240});  // 100 px right of the centroid
  EXPECT_NEAR(q.x, 325 + 120 * std::cos(0.1), 1e-9);
  EXPECT_NEAR(q.y, 237 + 120 * std::sin(0.1), 1e-9);
}

TEST(Chain, PoseReportsJointsTipsAndAngles) {
  Model m = ArmModel();
  KinematicChain c;
  ASSERT_EQ(build_chain(m, &c), "");
  c.links[2].tip = c.links[2].joint + 55.0 * c.links[2].axis;  // what the tracker sets from the support
  ChainState p;
  p.q[2][0] = -M_PI / 2;  // the forearm turns to point +x
  Affine2 w[kMaxLinks];
  chain_transforms(c, p, w);
  Pose pose;
  chain_pose(c, m, w, &pose);
  EXPECT_EQ(pose.n_links, 3);
  ASSERT_EQ(pose.n_joints, 2);
  EXPECT_NEAR(pose.joints[1].position.x, 100, 1e-9);
  EXPECT_NEAR(pose.joints[1].position.y, 160, 1e-9);
  ASSERT_EQ(pose.n_tips, 1);  // the forearm is the only leaf with a parent
  EXPECT_EQ(pose.tips[0].link, 2);
  // Tip 55 px from the elbow along the turned axis: +y turned by -90 degrees is +x.
  EXPECT_NEAR(pose.tips[0].position.x, 155, 1e-9);
  EXPECT_NEAR(pose.tips[0].position.y, 160, 1e-9);
  EXPECT_NEAR(pose.links[2].angle, -M_PI / 2, 1e-9);
  EXPECT_NEAR(pose.links[2].scale, 1.0, 1e-12);
}

TEST(Chain, ALinkCentredOnItsJointTakesItsSupportsLongDirection) {
  ChainLink l;
  l.joint = {100, 100};
  l.centroid = {100, 100};
  // A support stretched along the diagonal through the joint.
  std::vector<float> x, y;
  for (int k = -20; k <= 20; ++k)
    for (int w = -2; w <= 2; ++w) {
      x.push_back(100.0f + k + w);
      y.push_back(100.0f + k - w);
    }
  set_axis_from_support(&l, x.data(), y.data(), x.size());
  EXPECT_NEAR(std::fabs(l.axis.x), std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(l.axis.x * l.axis.y, 0.5, 1e-9);  // along (1, 1), either sign
}

TEST(Chain, AForestGivesEachRootItsOwnSimilarity) {
  Model m = ArmModel();
  m.links.push_back({3, -1, {300, 300, 20, 20}, {310, 310}, 400, "link3.png"});  // a second root
  KinematicChain c;
  ASSERT_EQ(build_chain(m, &c), "");
  ASSERT_EQ(c.n, 4);
  int roots = 0;
  for (int i = 0; i < c.n; ++i) roots += c.links[i].parent < 0;
  EXPECT_EQ(roots, 2);
  ChainState p;
  int second = 0;
  while (c.links[second].id != 3) ++second;
  p.q[second][0] = 7;  // only the second root moves
  Affine2 w[kMaxLinks];
  chain_transforms(c, p, w);
  EXPECT_NEAR(w[second].apply({310, 310}).x, 317, 1e-9);
  EXPECT_NEAR(w[0].apply({310, 310}).x, 310, 1e-9);
}

TEST(Chain, RefusesWhatItCannotTrack) {
  Model m = ArmModel();
  m.joints.pop_back();  // the forearm hangs from the upper arm with no joint
  KinematicChain c;
  EXPECT_NE(build_chain(m, &c).find("no joint"), std::string::npos);
  Model big = ArmModel();
  for (int i = 3; i < kMaxLinks + 2; ++i) big.links.push_back({i, -1, {0, 0, 4, 4}, {2, 2}, 16, ""});
  EXPECT_NE(build_chain(big, &c).find("at most"), std::string::npos);
}

}  // namespace
}  // namespace mn::track
