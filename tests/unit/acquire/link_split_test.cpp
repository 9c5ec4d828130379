// SPDX-License-Identifier: Apache-2.0
// Splitting non-rigid links: a textured disc that sits still near the reference frame
// (so EM would leave it in the background's layer) and moves later in the window is
// split off as a link of its own, with its motion; a rigid link is left alone; a disc
// EM left unassigned is adopted.
#include "acquire/link_split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

#include "moving_disc.h"

namespace mn::acquire {
namespace {

using namespace moving_disc;  // NOLINT: the fixture's names read best unqualified

TEST(LinkSplit, SplitsOffAPartThatMovesOnlyLaterInTheWindow) {
  const FrameWindow w = Render(Affine2::identity(), true);
  std::vector<Link> links = {StillLink(cv::Mat(kH, kW, CV_8U, cv::Scalar(255)), w)};
  const int added = split_nonrigid_links(w, kRef, 400, SplitOptions{}, LinkMotionOptions{}, cv::Mat(), &links);
  ASSERT_EQ(added, 1);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_GT(Iou(links[1].mask, DiscMask()), 0.9);
  EXPECT_EQ(links[1].layer, -1);
  // The new link's motion is the disc's, where it moved most.
  for (int i : {20, 29}) {
    ASSERT_TRUE(links[1].motion.valid[i]) << "frame " << i;
    for (const Vec2 p : {kCentre, kCentre + Vec2{25, 0}, kCentre + Vec2{0, -25}})
      EXPECT_LT(norm(links[1].motion.motion[i].apply(p) - DiscMotion(i).apply(p)), 0.3) << "frame " << i;
  }
}

TEST(LinkSplit, LeavesARigidLinkAlone) {
  // Everything pans together, and the link's motion is that pan: nothing to split.
  const Affine2 pan = Affine2::translation(0.9, -0.4);
  const FrameWindow w = Render(pan, false);
  Link l = StillLink(cv::Mat(kH, kW, CV_8U, cv::Scalar(255)), w);
  for (int i = 0; i < kFrames; ++i) l.motion.motion[i] = CameraAt(i, pan);
  std::vector<Link> links = {l};
  EXPECT_EQ(split_nonrigid_links(w, kRef, 400, SplitOptions{}, LinkMotionOptions{}, cv::Mat(), &links), 0);
  EXPECT_EQ(links.size(), 1u);
}

TEST(LinkSplit, AdoptsAPartEmLeftUnassigned) {
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = DiscMask();
  cv::Mat unassigned;
  cv::dilate(disc, unassigned, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  std::vector<Link> links = {StillLink(~unassigned, w)};
  const int added = split_nonrigid_links(w, kRef, 400, SplitOptions{}, LinkMotionOptions{}, unassigned, &links);
  ASSERT_EQ(added, 1);
  ASSERT_EQ(links.size(), 2u);  // the background and the adopted disc, not the unassigned pixels
  EXPECT_GT(Iou(links[1].mask, disc), 0.85);
  EXPECT_LT(norm(links[1].motion.motion[29].apply(kCentre) - DiscMotion(29).apply(kCentre)), 0.3);
}

}  // namespace
}  // namespace mn::acquire
