// SPDX-License-Identifier: Apache-2.0
// Links registered held at a joint (estimate_link_motions with pins) and the joints below
// re-estimated from them (pin_and_rejoin), on the moving disc turned about a point on
// its rim, the way an upper arm turns about the shoulder: the pinned walk follows the
// disc, is invalid where its parent is, and takes out a slide of the disc's own motion
// that had moved its joint to a child.
#include "acquire/pinned_joints.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "moving_disc.h"

namespace mn::acquire {
namespace {

using namespace moving_disc;

// The shoulder: where the disc turns relative to the still background. The elbow: where
// a child link (not drawn; only its motion matters here) turns relative to the disc.
const Vec2 kShoulder = kCentre + Vec2{kRadius - 6, 0};
const Vec2 kElbow = kCentre - Vec2{kRadius - 6, 0};

Affine2 TurnAboutShoulder(int i) { return Affine2::rotation_about(0.025 * (i - kRef), kShoulder); }
Affine2 ChildMotion(int i) { return compose(TurnAboutShoulder(i), Affine2::rotation_about(0.03 * (i - kRef), kElbow)); }

std::vector<Link> Chain(const FrameWindow& w, int slip_from) {
  cv::Mat disc = DiscMask(), background;
  cv::dilate(disc, background, cv::Mat(), cv::Point(-1, -1), 3);
  background = ~background;
  Link bg = StillLink(background, w);
  Link upper = StillLink(disc, w);
  for (int t = 0; t < kFrames; ++t) {
    upper.motion.motion[t] = TurnAboutShoulder(t);
    // The slide a registration along a plain sleeve leaves behind.
    if (t >= slip_from) upper.motion.motion[t] = compose(Affine2::translation(-3.0, 1.5), TurnAboutShoulder(t));
  }
  cv::Mat hand = cv::Mat::zeros(kH, kW, CV_8U);
  cv::rectangle(hand, cv::Rect(static_cast<int>(kElbow.x) - 20, static_cast<int>(kElbow.y) - 6, 20, 12), 255, -1);
  Link child = StillLink(hand, w);
  for (int t = 0; t < kFrames; ++t) child.motion.motion[t] = ChildMotion(t);
  return {bg, upper, child};
}

KinematicTree TreeOf(const std::vector<Link>& links) {
  KinematicTree tree;
  tree.root = 0;
  tree.parent = {-1, 0, 1};
  JointCandidate shoulder;
  shoulder.a = 0;
  shoulder.b = 1;
  shoulder.position = kShoulder;
  shoulder.solvable = true;
  tree.joints.push_back(shoulder);
  tree.joints.push_back(
      estimate_joint(1, 2, links[1].motion, links[2].motion, links[1].shape, links[2].shape, JointOptions{}));
  return tree;
}

TEST(PinnedLinkMotions, APinnedWalkFollowsALinkTurningAboutItsPinAndLosesItsParentsGaps) {
  const FrameWindow w = Render(Affine2::identity(), true, TurnAboutShoulder);
  std::vector<Link> chain = Chain(w, kFrames);
  MotionTrack parent = chain[0].motion;
  for (int t : {20, 21, 22}) parent.valid[t] = false;
  std::vector<Link> held = {chain[1]};
  std::vector<MotionTrack> seeds = {chain[1].motion};
  held[0].layer = 0;
  estimate_link_motions(w, kRef, seeds, LinkMotionOptions{}, &held, {{kShoulder, &parent}});
  for (int t = 0; t < kFrames; ++t) {
    EXPECT_EQ(held[0].motion.valid[t], t < 20 || t > 22) << "frame " << t;
    if (!held[0].motion.valid[t]) continue;  // registered free there, with nothing to hold it to
    EXPECT_LT(norm(held[0].motion.motion[t].apply(kShoulder) - kShoulder), 1e-6) << "frame " << t;
    EXPECT_LT(WorstOnDisc(held[0].motion.motion[t], TurnAboutShoulder(t)), 0.1) << "frame " << t;
  }
}

TEST(PinAndRejoin, ASlideOfTheMiddleLinkIsTakenOutOfItsJointBelow) {
  const FrameWindow w = Render(Affine2::identity(), true, TurnAboutShoulder);
  const std::vector<Link> chain = Chain(w, 16);
  KinematicTree tree = TreeOf(chain);
  const double before = norm(tree.joints[1].position - kElbow);
  ASSERT_GT(before, 0.5) << "the slide should have moved the elbow";
  std::vector<std::string> lines;
  const int changed = pin_and_rejoin(w, kRef, chain, chain, LinkMotionOptions{}, JointOptions{}, TreeOptions{},
                                     PinnedJointOptions{}, &tree, [&](const char* line) { lines.emplace_back(line); });
  for (const std::string& l : lines) std::printf("%s\n", l.c_str());
  EXPECT_EQ(changed, 1);
  ASSERT_EQ(tree.joints.size(), 2u);
  EXPECT_EQ(tree.joints[0].position.x, kShoulder.x);  // the first level is what the tree found
  EXPECT_EQ(tree.joints[1].a, 1);
  EXPECT_EQ(tree.joints[1].b, 2);
  EXPECT_LT(norm(tree.joints[1].position - kElbow), 0.1) << "was " << before << " px off";
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_NE(lines[0].find("taken"), std::string::npos) << lines[0];

  // Turned off, nothing changes.
  KinematicTree untouched = TreeOf(chain);
  PinnedJointOptions off;
  off.enabled = false;
  EXPECT_EQ(pin_and_rejoin(w, kRef, chain, chain, LinkMotionOptions{}, JointOptions{}, TreeOptions{}, off, &untouched),
            0);
  EXPECT_EQ(norm(untouched.joints[1].position - kElbow), before);

  // A joint the tree would prune for its coincidence error is not taken either.
  KinematicTree strict = TreeOf(chain);
  TreeOptions no_error;
  no_error.max_coincidence_px = -1.0;
  EXPECT_EQ(pin_and_rejoin(w, kRef, chain, chain, LinkMotionOptions{}, JointOptions{}, no_error, PinnedJointOptions{},
                           &strict),
            0);
  EXPECT_EQ(norm(strict.joints[1].position - kElbow), before);
}

TEST(PinAndRejoin, TheMiddleLinkIsHeldWhereTheTreePutsTheJointAbove) {
  // The same slide, with the shoulder the tree found 6 px below the true one: the disc,
  // held there, cannot turn about its true shoulder, and the elbow from it is no longer
  // the true one. (A walk that ignored the pin would find the disc's motion and the
  // elbow as in the test above.)
  const FrameWindow w = Render(Affine2::identity(), true, TurnAboutShoulder);
  const std::vector<Link> chain = Chain(w, 16);
  KinematicTree tree = TreeOf(chain);
  tree.joints[0].position = kShoulder + Vec2{0, 6};
  std::vector<std::string> lines;
  pin_and_rejoin(w, kRef, chain, chain, LinkMotionOptions{}, JointOptions{}, TreeOptions{}, PinnedJointOptions{}, &tree,
                 [&](const char* line) { lines.emplace_back(line); });
  ASSERT_EQ(lines.size(), 1u);
  std::printf("%s\n", lines[0].c_str());
  EXPECT_NE(lines[0].find("1 held at (184.0, 126.0)"), std::string::npos) << lines[0];
  double x = 0, y = 0;
  ASSERT_EQ(std::sscanf(lines[0].c_str(), "pinned: joint 1-2, 1 held at (%*f, %*f): at (%lf, %lf)", &x, &y), 2);
  EXPECT_GT(norm(Vec2{x, y} - kElbow), 0.5) << lines[0];
}

}  // namespace
}  // namespace mn::acquire
