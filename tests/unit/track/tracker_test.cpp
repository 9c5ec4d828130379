// SPDX-License-Identifier: Apache-2.0
// The particle-filter tracker on a rendered arm whose joints are known exactly.
#include "track/tracker.h"

#include <gtest/gtest.h>

#include <cmath>

#include "scene.h"

namespace mn::track {
namespace {

using testing::ArmScene;

double JointError(const Pose& pose, const ArmScene& s, const ChainParams& truth, int joint) {
  Affine2 w[kMaxLinks];
  chain_transforms(s.chain, truth, w);
  const ModelJoint& mj = s.model.joints[joint];
  int child = 0;
  while (s.chain.links[child].id != mj.child) ++child;
  const Vec2 want = w[child].apply(mj.position);
  for (int j = 0; j < pose.n_joints; ++j)
    if (pose.joints[j].child == mj.child) return norm(pose.joints[j].position - want);
  return 1e9;
}

TEST(Tracker, FollowsASwingingArmToASubPixelJointError) {
  ArmScene s;
  std::string why;
  auto t = Tracker::create(s.model, s.templates, {}, &why);
  ASSERT_TRUE(t) << why;
  double worst = 0, sum = 0;
  int n = 0;
  for (int f = 1; f <= 60; ++f) {
    const ChainParams truth = ArmScene::motion(f);
    const auto img = s.render(truth);
    const Pose& p = t->track(img.data(), ArmScene::kW, f, f * 33333);
    ASSERT_EQ(p.state, TrackState::kTracking) << "frame " << f;
    EXPECT_GT(p.confidence, 0.8) << "frame " << f;
    for (int j = 0; j < 2; ++j) {
      const double e = JointError(p, s, truth, j);
      worst = std::max(worst, e);
      sum += e;
      ++n;
    }
  }
  EXPECT_LT(sum / n, 0.3) << "mean joint error (px)";
  EXPECT_LT(worst, 1.0) << "worst joint error (px)";
}

TEST(Tracker, ReportsLostOnBlankFramesAndRecovers) {
  ArmScene s;
  std::string why;
  auto t = Tracker::create(s.model, s.templates, {}, &why);
  ASSERT_TRUE(t) << why;
  const std::vector<std::uint8_t> black(ArmScene::kW * ArmScene::kH, 0);
  int lost_at = -1, back_at = -1;
  for (int f = 1; f <= 50; ++f) {
    const ChainParams truth = ArmScene::motion(f);
    const bool blank = f >= 15 && f < 25;
    const auto img = blank ? black : s.render(truth);
    const Pose& p = t->track(img.data(), ArmScene::kW, f, 0);
    if (f < 15) {
      ASSERT_EQ(p.state, TrackState::kTracking) << "frame " << f;
    }
    if (blank && p.state == TrackState::kLost && lost_at < 0) lost_at = f;
    if (!blank && f >= 25 && p.state == TrackState::kTracking && back_at < 0) back_at = f;
    if (back_at > 0 && f >= back_at + 3) {
      EXPECT_LT(JointError(p, s, truth, 1), 2.0) << "frame " << f;
    }
  }
  EXPECT_GE(lost_at, 15);
  EXPECT_LE(lost_at, 20) << "LOST should come within a few blank frames";
  EXPECT_GT(back_at, 0) << "never recovered";
  EXPECT_LE(back_at, 25 + 30) << "recovered too late (the issue allows 30 frames)";
}

TEST(Tracker, RefusesAModelWithoutTemplates) {
  ArmScene s;
  std::string why;
  EXPECT_FALSE(Tracker::create(s.model, {}, {}, &why));
  EXPECT_NE(why.find("template"), std::string::npos) << why;
  Model bad = s.model;
  bad.links[2].parent = 7;  // no such link
  EXPECT_FALSE(Tracker::create(bad, s.templates, {}, &why));
  EXPECT_NE(why.find("invalid model"), std::string::npos) << why;
}

}  // namespace
}  // namespace mn::track
