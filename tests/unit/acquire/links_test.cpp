// SPDX-License-Identifier: Apache-2.0
// Link extraction from a hand-made label image: which components become links.
#include "acquire/links.h"

#include <gtest/gtest.h>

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

}  // namespace
}  // namespace mn::acquire
