// SPDX-License-Identifier: Apache-2.0
// Link extraction from a hand-made label image: which components become links.
#include "acquire/links.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "moving_disc.h"

namespace mn::acquire {
namespace {

TEST(ExtractLinks, EveryLargeEnoughComponentOfALayerIsALinkLargestFirst) {
  // Layer 0 is the background around everything; layer 1 holds two separate regions
  // (a head and a plain upper arm that moved alike over the EM's frames) and a speck.
  cv::Mat labels(80, 100, CV_32S, cv::Scalar(0));
  labels(cv::Rect(10, 10, 20, 15)).setTo(1);   // 300 px
  labels(cv::Rect(50, 40, 30, 20)).setTo(1);   // 600 px
  labels(cv::Rect(90, 5, 3, 3)).setTo(1);      // 9 px: under the least link
  labels(cv::Rect(0, 70, 100, 10)).setTo(-1);  // outliers belong to no link
  const cv::Mat rgb(80, 100, CV_8UC3, cv::Scalar(10, 20, 30));
  const std::vector<Link> links = extract_links(labels, 2, rgb, 100);
  ASSERT_EQ(links.size(), 3u);
  EXPECT_EQ(links[0].layer, 0);
  EXPECT_EQ(links[0].shape.area, 100 * 70 - 300 - 600 - 9);
  EXPECT_EQ(links[1].layer, 1);
  EXPECT_EQ(links[1].shape.area, 600);
  EXPECT_EQ(links[1].bbox.x, 50);
  EXPECT_EQ(links[1].bbox.w, 30);
  EXPECT_EQ(links[2].layer, 1);
  EXPECT_EQ(links[2].shape.area, 300);
  EXPECT_EQ(links[2].bbox.y, 10);
  EXPECT_EQ(links[2].texture.cols, 20);
  EXPECT_EQ(links[2].texture.rows, 15);
}

TEST(ExtractLinks, ALayerWithNothingLargeEnoughGivesNoLink) {
  cv::Mat labels(40, 40, CV_32S, cv::Scalar(-1));
  labels(cv::Rect(5, 5, 5, 5)).setTo(0);
  labels(cv::Rect(20, 20, 6, 6)).setTo(0);
  const cv::Mat rgb(40, 40, CV_8UC3, cv::Scalar(0, 0, 0));
  EXPECT_TRUE(extract_links(labels, 1, rgb, 50).empty());
  EXPECT_EQ(extract_links(labels, 1, rgb, 30).size(), 1u);
}

TEST(InsetSupports, TakesTheRimOffAndKeepsWhatHasNoInside) {
  cv::Mat block = cv::Mat::zeros(60, 80, CV_8U), bar = block.clone(), edge = block.clone();
  block(cv::Rect(10, 10, 40, 20)).setTo(255);
  bar(cv::Rect(10, 40, 40, 4)).setTo(255);  // 4 px wide: a 2 px rim leaves nothing inside
  edge(cv::Rect(0, 0, 20, 20)).setTo(255);  // cut by the image's corner
  std::vector<Link> links(3);
  links[0].mask = block;
  links[1].mask = bar;
  links[2].mask = edge;
  const std::vector<Link> inset = inset_supports(links, 2, 16);
  ASSERT_EQ(inset.size(), 3u);
  EXPECT_EQ(cv::countNonZero(inset[0].mask), 36 * 16);
  EXPECT_EQ(cv::countNonZero(inset[0].mask(cv::Rect(12, 12, 36, 16))), 36 * 16);
  EXPECT_EQ(cv::countNonZero(inset[1].mask != bar), 0) << "the bar has no inside and keeps its rim";
  EXPECT_EQ(cv::countNonZero(inset[2].mask), 16 * 16) << "the image's edge is the support's edge too";
  EXPECT_EQ(cv::countNonZero(inset[2].mask(cv::Rect(2, 2, 16, 16))), 16 * 16);
  EXPECT_EQ(cv::countNonZero(links[0].mask), 40 * 20) << "the input is left as it was";
  const std::vector<Link> none = inset_supports(links, 0, 16);
  EXPECT_EQ(cv::countNonZero(none[0].mask != block), 0);
  // A support whose inside is under min_area keeps its rim as well.
  EXPECT_EQ(cv::countNonZero(inset_supports(links, 2, 600)[0].mask), 40 * 20);
}

using moving_disc::WorstOnDisc;

TEST(ReachableRegion, IsTheCarriedBoxGrownAndAlignedToThePyramid) {
  const cv::Size frame(640, 480);
  const std::vector<cv::Rect2d> box = {{100, 100, 20, 10}};
  // Two levels: grown by 40 + 8 px, corners on even pixels.
  EXPECT_EQ(reachable_region(box, {Affine2::identity()}, frame, 2), cv::Rect(52, 52, 116, 106));
  // Carried by the prediction first: x 130.5..150.5, y 93..103.
  EXPECT_EQ(reachable_region(box, {Affine2::translation(30.5, -7)}, frame, 2), cv::Rect(82, 44, 118, 108));
  // Three levels: grown by 40 + 16 px, corners on multiples of 4.
  EXPECT_EQ(reachable_region(box, {Affine2::identity()}, frame, 3), cv::Rect(44, 44, 132, 124));
  // Clamped to the frame at its corner.
  EXPECT_EQ(reachable_region({{600, 450, 30, 25}}, {Affine2::identity()}, frame, 2), cv::Rect(552, 402, 88, 78));
  // Two supports: the union of both.
  EXPECT_EQ(
      reachable_region({{100, 100, 20, 10}, {300, 200, 10, 10}}, {Affine2::identity(), Affine2::identity()}, frame, 2),
      cv::Rect(52, 52, 306, 206));
}

TEST(ReachableRegion, IsTheWholeFrameWhenACropWouldNotHelpOrMeanNothing) {
  const cv::Size frame(640, 480);
  const cv::Rect whole(0, 0, 640, 480);
  // Over half the frame: the background link.
  EXPECT_EQ(reachable_region({{0, 0, 500, 400}}, {Affine2::identity()}, frame, 2), whole);
  // No support, or only empty ones.
  EXPECT_EQ(reachable_region({}, {}, frame, 2), whole);
  EXPECT_EQ(reachable_region({{0, 0, 0, 0}}, {Affine2::identity()}, frame, 2), whole);
  // Predicted far outside the frame, or a motion gone to NaN: defined, the whole frame.
  EXPECT_EQ(reachable_region({{100, 100, 20, 10}}, {Affine2::translation(1e12, -1e12)}, frame, 2), whole);
  EXPECT_EQ(reachable_region({{100, 100, 20, 10}}, {Affine2::translation(std::nan(""), 0)}, frame, 2), whole);
  // An empty support beside a real one does not pull the origin in.
  EXPECT_EQ(reachable_region({{0, 0, 0, 0}, {100, 100, 20, 10}}, {Affine2::identity(), Affine2::identity()}, frame, 2),
            cv::Rect(52, 52, 116, 106));
}

// The motion options with pyramids cropped to what the links can reach (the default,
// set here so that each test says which path it covers).
LinkMotionOptions Cropped() {
  LinkMotionOptions o;
  o.crop_to_reach = true;
  return o;
}

TEST(EstimateLinkMotions, FollowsADriftingTurningDiscThroughTheWindow) {
  // The disc alone: its frames' pyramids cover only the part of each frame it can reach,
  // which must not change what the registration finds, 30 px and 0.38 rad from the start.
  using namespace moving_disc;
  const FrameWindow w = Render(Affine2::identity(), true);
  std::vector<Link> links(1);
  links[0].mask = DiscMask();
  describe_link(w.rgb[kRef], &links[0]);
  estimate_link_motions(w, kRef, {}, Cropped(), &links);
  for (int t = 0; t < kFrames; ++t) {
    EXPECT_TRUE(links[0].motion.valid[t]) << "frame " << t;
    EXPECT_LT(WorstOnDisc(links[0].motion.motion[t], DiscMotion(t)), 0.1) << "frame " << t;
  }
}

TEST(EstimateLinkMotions, FollowsTheDiscOnThreePyramidLevels) {
  // A coarser pyramid aligns its crops to 4 px and grows them further; still exact.
  using namespace moving_disc;
  const FrameWindow w = Render(Affine2::identity(), true);
  std::vector<Link> links(1);
  links[0].mask = DiscMask();
  describe_link(w.rgb[kRef], &links[0]);
  LinkMotionOptions three = Cropped();
  three.levels = 3;
  estimate_link_motions(w, kRef, {}, three, &links);
  for (int t = 0; t < kFrames; ++t)
    EXPECT_LT(WorstOnDisc(links[0].motion.motion[t], DiscMotion(t)), 0.1) << "frame " << t;
}

TEST(EstimateLinkMotions, FollowsTheDiscAndThePanningBackgroundTogether) {
  // Whole-frame pyramids (crop_to_reach off; with the background as a second link, a
  // crop would be the whole frame too).
  using namespace moving_disc;
  const Affine2 pan = Affine2::translation(0.8, -0.3);
  const FrameWindow w = Render(pan, true);
  std::vector<Link> links(2);
  links[0].mask = DiscMask();
  links[1].mask = 255 - DiscMask();
  for (Link& l : links) describe_link(w.rgb[kRef], &l);
  LinkMotionOptions whole;
  whole.crop_to_reach = false;
  estimate_link_motions(w, kRef, {}, whole, &links);
  for (int t = 0; t < kFrames; ++t) {
    const Affine2 cam = CameraAt(t, pan);
    EXPECT_LT(WorstOnDisc(links[0].motion.motion[t], compose(cam, DiscMotion(t))), 0.1) << "frame " << t;
    EXPECT_LT(norm(links[1].motion.motion[t].apply({20, 20}) - cam.apply({20, 20})), 0.1) << "frame " << t;
    EXPECT_LT(norm(links[1].motion.motion[t].apply({300, 220}) - cam.apply({300, 220})), 0.1) << "frame " << t;
  }
}

TEST(EstimateLinkMotions, ADiscsInsideIsNotPulledByARimOfBackground) {
  // A support 3 px too large carries a ring of background, which keeps still while the
  // disc drifts and turns: its registration is pulled towards the background's motion.
  // The same support less a 4 px rim is the disc's inside alone and follows the disc.
  using namespace moving_disc;
  const FrameWindow w = Render(Affine2::identity(), true);
  cv::Mat grown = cv::Mat::zeros(kH, kW, CV_8U);
  cv::circle(grown, {static_cast<int>(kCentre.x), static_cast<int>(kCentre.y)}, static_cast<int>(kRadius) + 2, 255, -1);
  std::vector<Link> links(1);
  links[0].mask = grown;
  describe_link(w.rgb[kRef], &links[0]);
  std::vector<Link> inside = inset_supports(links, 4, 16);
  estimate_link_motions(w, kRef, {}, Cropped(), &links);
  estimate_link_motions(w, kRef, {}, Cropped(), &inside);
  double worst_grown = 0.0, worst_inside = 0.0;
  for (int t = 0; t < kFrames; ++t) {
    worst_grown = std::max(worst_grown, WorstOnDisc(links[0].motion.motion[t], DiscMotion(t)));
    worst_inside = std::max(worst_inside, WorstOnDisc(inside[0].motion.motion[t], DiscMotion(t)));
  }
  std::printf("worst over the window: %.3f px with the rim, %.3f px without\n", worst_grown, worst_inside);
  EXPECT_LT(worst_inside, 0.1);
  EXPECT_GT(worst_grown, 2.0 * worst_inside);
}

}  // namespace
}  // namespace mn::acquire
