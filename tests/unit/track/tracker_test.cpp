// SPDX-License-Identifier: Apache-2.0
// The particle-filter tracker on a rendered arm whose joints are known exactly.
#include "track/tracker.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "scene.h"

namespace mn::track {
namespace {

using testing::ArmScene;

double JointError(const Pose& pose, const ArmScene& s, const ChainState& truth, int joint) {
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
    const ChainState truth = ArmScene::motion(f);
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
    const ChainState truth = ArmScene::motion(f);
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
  EXPECT_LE(back_at, 25 + 30) << "recovered too late (more than 30 frames, a second at 30 fps, after the user is back)";
}

// The scene's templates with the background's thinned to every 8th pixel, as
// make_templates would subsample it: searches over many frames then take seconds.
std::vector<LinkTemplate> ThinBackground(const ArmScene& s) {
  std::vector<LinkTemplate> templates = s.templates;
  LinkTemplate thin;
  for (std::size_t k = 0; k < templates[0].x.size(); k += 8) {
    thin.x.push_back(templates[0].x[k]);
    thin.y.push_back(templates[0].y[k]);
    thin.value.push_back(templates[0].value[k]);
    thin.weight.push_back(templates[0].weight[k]);
  }
  templates[0] = thin;
  return templates;
}

// After a blank the swinging arm is somewhere else. The wide search that finds it again
// is confirmed by a search of the usual width around what it found, not by a second
// wide search that must be as lucky: once the search has found every link (its mean
// share over 0.9 means each link's is over 0.7), the next frame is TRACKING, and right.
TEST(Tracker, OnceTheSearchFindsTheArmAgainTheNextFrameIsTracking) {
  ArmScene s;
  const std::vector<LinkTemplate> templates = ThinBackground(s);
  std::string why;
  TrackerOptions cfg;
  std::vector<std::vector<std::uint8_t>> frames(71);  // the same frames for every seed
  for (int f = 1; f <= 70; ++f)
    frames[f] =
        f >= 15 && f < 25 ? std::vector<std::uint8_t>(ArmScene::kW * ArmScene::kH, 0) : s.render(ArmScene::motion(f));
  int worst_delay = 0;
  for (std::uint64_t seed = 1; seed <= 4; ++seed) {
    cfg.seed = seed;
    auto t = Tracker::create(s.model, templates, cfg, &why);
    ASSERT_TRUE(t) << why;
    int found_at = -1, back_at = -1;
    for (int f = 1; f <= 70; ++f) {
      const Pose& p = t->track(frames[f].data(), ArmScene::kW, f, 0);
      if (f < 25 || back_at > 0) continue;
      if (p.state == TrackState::kTracking) {
        back_at = f;
        for (int j = 0; j < 2; ++j)
          EXPECT_LT(JointError(p, s, ArmScene::motion(f), j), 2.0) << "seed " << seed << " joint " << j;
      }
      if (found_at < 0 && p.confidence > 0.9) found_at = f;
    }
    ASSERT_GT(found_at, 0) << "seed " << seed << ": the search never found the arm";
    ASSERT_GT(back_at, 0) << "seed " << seed << ": never recovered";
    worst_delay = std::max(worst_delay, back_at - found_at);
  }
  EXPECT_LE(worst_delay, 1) << "frames from the search's first good frame to TRACKING";
}

// The confirmation starts where the search's first good frame left it; it must not make
// a background that matches vouch for an arm that is gone: with the arm out of the
// picture after the blank, the state stays LOST.
TEST(Tracker, StaysLostWhileTheArmIsGone) {
  ArmScene s;
  const std::vector<LinkTemplate> templates = ThinBackground(s);
  std::vector<std::uint8_t> background(ArmScene::kW * ArmScene::kH);
  for (int y = 0; y < ArmScene::kH; ++y)
    for (int x = 0; x < ArmScene::kW; ++x)
      background[y * ArmScene::kW + x] =
          static_cast<std::uint8_t>(std::lround(std::clamp(ArmScene::texture(0, x, y), 0.0f, 255.0f)));
  const std::vector<std::uint8_t> black(ArmScene::kW * ArmScene::kH, 0);
  std::string why;
  TrackerOptions cfg;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    cfg.seed = seed;
    auto t = Tracker::create(s.model, templates, cfg, &why);
    ASSERT_TRUE(t) << why;
    for (int f = 1; f <= 60; ++f) {
      const auto img = f < 15 ? s.render(ArmScene::motion(f)) : f < 25 ? black : background;
      const Pose& p = t->track(img.data(), ArmScene::kW, f, 0);
      if (f >= 25) {
        ASSERT_EQ(p.state, TrackState::kLost) << "seed " << seed << " frame " << f;
      }
    }
  }
}

TEST(Templates, ComeFromTheTexturesSupportInTheFramesGray) {
  Model m;
  m.width = 100;
  m.height = 80;
  m.links = {{0, -1, {10, 20, 30, 20}, {25, 30}, 300, "link0.png"}};
  // A 30x20 RGBA texture: the left half opaque in one colour, the right half transparent.
  std::vector<std::uint8_t> rgba(30 * 20 * 4, 0);
  for (int v = 0; v < 20; ++v)
    for (int u = 0; u < 15; ++u) {
      std::uint8_t* px = &rgba[(v * 30 + u) * 4];
      px[0] = 200, px[1] = 100, px[2] = 50, px[3] = 255;
    }
  std::vector<LinkTemplate> t;
  ASSERT_EQ(make_templates(m, {rgba.data()}, {30 * 4}, 10000, &t), "");
  ASSERT_EQ(t.size(), 1u);
  ASSERT_EQ(t[0].x.size(), 15u * 20u) << "every opaque pixel, none of the transparent ones";
  for (std::size_t k = 0; k < t[0].x.size(); ++k) {
    EXPECT_LT(t[0].x[k], 10 + 15) << "a transparent pixel was taken";
    EXPECT_GE(t[0].y[k], 20);  // in reference-frame coordinates: the box's origin added
    EXPECT_EQ(t[0].value[k], (77 * 200 + 150 * 100 + 29 * 50 + 128) >> 8) << "the library's gray";
    EXPECT_EQ(t[0].weight[k], 1.0f);
  }
  // Subsampled on a grid when there are more pixels than asked for.
  ASSERT_EQ(make_templates(m, {rgba.data()}, {30 * 4}, 80, &t), "");
  EXPECT_LE(t[0].x.size(), 80u);
  EXPECT_GE(t[0].x.size(), 40u);
  // One texture per link, and an all-transparent one is refused.
  EXPECT_NE(make_templates(m, {}, {}, 100, &t), "");
  std::vector<std::uint8_t> clear(30 * 20 * 4, 0);
  EXPECT_NE(make_templates(m, {clear.data()}, {30 * 4}, 100, &t).find("transparent"), std::string::npos);
}

TEST(Tracker, RefusesAModelWithoutTemplates) {
  ArmScene s;
  std::string why;
  EXPECT_FALSE(Tracker::create(s.model, {}, {}, &why));
  EXPECT_NE(why.find("template"), std::string::npos) << why;
  std::vector<LinkTemplate> empty = s.templates;
  empty[1] = {};
  EXPECT_FALSE(Tracker::create(s.model, empty, {}, &why));
  EXPECT_NE(why.find("empty template"), std::string::npos) << why;
  Model bad = s.model;
  bad.links[2].parent = 7;  // no such link
  EXPECT_FALSE(Tracker::create(bad, s.templates, {}, &why));
  EXPECT_NE(why.find("invalid model"), std::string::npos) << why;
}

}  // namespace
}  // namespace mn::track
