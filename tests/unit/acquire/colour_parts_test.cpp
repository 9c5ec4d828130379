// SPDX-License-Identifier: Apache-2.0
// colour_parts: the one-colour regions of a support, the split stage's candidates
// where residuals cannot see (plain sleeves).
#include "acquire/colour_parts.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

// A 200x120 RGB picture: an "arm" of two plain cloths (purple upper, green fore) with a
// skin "hand", on a grey ground that lies outside the support.
struct ArmPicture {
  cv::Mat rgb{120, 200, CV_8UC3, cv::Scalar(128, 128, 128)};
  cv::Mat mask = cv::Mat::zeros(120, 200, CV_8U);
  ArmPicture() {
    cv::rectangle(rgb, cv::Rect(20, 40, 80, 30), cv::Scalar(120, 60, 150), cv::FILLED);    // upper
    cv::rectangle(rgb, cv::Rect(100, 40, 60, 30), cv::Scalar(70, 140, 60), cv::FILLED);    // fore
    cv::rectangle(rgb, cv::Rect(160, 40, 20, 30), cv::Scalar(230, 180, 150), cv::FILLED);  // hand
    mask(cv::Rect(20, 40, 160, 30)).setTo(255);
  }
};

int overlap(const cv::Mat& a, const cv::Rect& r) {
  cv::Mat b = cv::Mat::zeros(a.size(), CV_8U);
  b(r).setTo(255);
  return cv::countNonZero(a & b);
}

TEST(ColourParts, FindsEachCloth) {
  ArmPicture p;
  const std::vector<cv::Mat> parts = colour_parts(p.rgb, p.mask, 200);
  ASSERT_EQ(parts.size(), 3u);
  // Largest first: the upper arm (80x30, less the opened corners), the forearm, the hand.
  EXPECT_GE(overlap(parts[0], {20, 40, 80, 30}), 0.95 * cv::countNonZero(parts[0]));
  EXPECT_GE(cv::countNonZero(parts[0]), 0.95 * 80 * 30);
  EXPECT_GE(overlap(parts[1], {100, 40, 60, 30}), 0.95 * cv::countNonZero(parts[1]));
  EXPECT_GE(overlap(parts[2], {160, 40, 20, 30}), 0.95 * cv::countNonZero(parts[2]));
  for (const cv::Mat& m : parts) EXPECT_EQ(cv::countNonZero(m & ~p.mask), 0) << "a part leaves the support";
}

TEST(ColourParts, SmallPartsAreDropped) {
  ArmPicture p;
  // The hand (20x30 = 600 px) is below a min_area of 700; the cloths are not.
  EXPECT_EQ(colour_parts(p.rgb, p.mask, 700).size(), 2u);
}

TEST(ColourParts, OneColourGivesNothing) {
  cv::Mat rgb(120, 200, CV_8UC3, cv::Scalar(120, 60, 150));
  cv::Mat noise(rgb.size(), CV_8UC3);
  cv::randn(noise, cv::Scalar::all(0), cv::Scalar::all(3));  // sensor noise, well below a colour edge
  rgb += noise;
  cv::Mat mask = cv::Mat::zeros(rgb.size(), CV_8U);
  mask(cv::Rect(20, 40, 160, 30)).setTo(255);
  EXPECT_TRUE(colour_parts(rgb, mask, 200).empty());
}

TEST(ColourParts, AColourOutsideTheSupportDoesNotCount) {
  ArmPicture p;
  // Only the upper arm is the support: one colour, so no parts, whatever lies beside it.
  cv::Mat mask = cv::Mat::zeros(p.mask.size(), CV_8U);
  mask(cv::Rect(20, 40, 80, 30)).setTo(255);
  EXPECT_TRUE(colour_parts(p.rgb, mask, 200).empty());
}

}  // namespace
}  // namespace mn::acquire
