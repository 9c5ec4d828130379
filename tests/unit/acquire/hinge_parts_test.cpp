// SPDX-License-Identifier: Apache-2.0
// hinge_parts: the far ends of a long support, cut across its length inside the support,
// the split stage's candidates for an arm in one sleeve.
#include "acquire/hinge_parts.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

int overlap(const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a & b); }

cv::Mat capsule(cv::Size size, cv::Point a, cv::Point b, int radius) {
  cv::Mat m = cv::Mat::zeros(size, CV_8U);
  cv::line(m, a, b, cv::Scalar(255), 2 * radius, cv::LINE_8);
  cv::circle(m, a, radius, cv::Scalar(255), cv::FILLED);
  cv::circle(m, b, radius, cv::Scalar(255), cv::FILLED);
  return m;
}

TEST(HingeParts, ABentArmIsCutAtItsBendNotAcrossBothHalves) {
  // An upper arm from (40, 40) to the elbow at (140, 120), a forearm from there to
  // (240, 60): a V whose long axis (from the moments) runs left to right, so a cut
  // across that axis at its middle would take half of each limb. Cut inside the
  // support at half its length, the far piece is the forearm.
  const cv::Size size(280, 180);
  const cv::Mat upper = capsule(size, {40, 40}, {140, 120}, 12);
  const cv::Mat fore = capsule(size, {140, 120}, {240, 60}, 12);
  const cv::Mat arm = upper | fore;
  HingePartOptions o;
  o.cuts = {0.5};
  const std::vector<cv::Mat> parts = hinge_parts(arm, 300, o);
  ASSERT_EQ(parts.size(), 1u);
  const cv::Mat& far = parts[0];
  // Which end the walk starts from is the moments' choice; either way the piece is
  // (nearly) one limb, holding at most a sliver of the other round the elbow.
  const int in_upper = overlap(far, upper & ~fore), in_fore = overlap(far, fore & ~upper);
  const int mine = std::max(in_upper, in_fore), other = std::min(in_upper, in_fore);
  EXPECT_GE(mine, 0.8 * cv::countNonZero(far));
  EXPECT_LE(other, 0.05 * cv::countNonZero(far));
}

TEST(HingeParts, EachCutGivesOnePieceThatShrinksFartherOut) {
  const cv::Mat limb = capsule({300, 100}, {30, 50}, {270, 50}, 15);
  HingePartOptions o;
  o.cuts = {0.5, 0.35, 0.65};
  const std::vector<cv::Mat> parts = hinge_parts(limb, 200, o);
  ASSERT_EQ(parts.size(), 3u);
  const int total = cv::countNonZero(limb);
  EXPECT_NEAR(cv::countNonZero(parts[0]), 0.5 * total, 0.05 * total);
  EXPECT_GT(cv::countNonZero(parts[1]), cv::countNonZero(parts[0]));
  EXPECT_LT(cv::countNonZero(parts[2]), cv::countNonZero(parts[0]));
}

TEST(HingeParts, ACompactSupportGivesNothing) {
  cv::Mat disc = cv::Mat::zeros(200, 200, CV_8U);
  cv::circle(disc, {100, 100}, 60, cv::Scalar(255), cv::FILLED);
  EXPECT_TRUE(hinge_parts(disc, 200).empty());
  cv::Mat square = cv::Mat::zeros(200, 200, CV_8U);
  square(cv::Rect(40, 40, 120, 80)).setTo(255);  // 1.5 : 1, not a limb
  EXPECT_TRUE(hinge_parts(square, 200).empty());
}

TEST(HingeParts, PiecesUnderTheMinimumAreDropped) {
  const cv::Mat limb = capsule({300, 100}, {30, 50}, {270, 50}, 15);  // about 8100 px
  // min_area 3000: the 0.5 cut leaves two halves of about 4050, the 0.35 and 0.65
  // cuts leave one side under 3000, so only the middle cut is offered.
  HingePartOptions o;
  o.cuts = {0.5, 0.35, 0.65};
  EXPECT_EQ(hinge_parts(limb, 3000, o).size(), 1u);
  EXPECT_TRUE(hinge_parts(limb, 5000, o).empty());  // under twice 5000: no room for two pieces
  EXPECT_TRUE(hinge_parts(cv::Mat::zeros(100, 100, CV_8U), 10).empty());
}

}  // namespace
}  // namespace mn::acquire
