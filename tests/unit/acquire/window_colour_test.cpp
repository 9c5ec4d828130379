// SPDX-License-Identifier: Apache-2.0
// Acquisition reads colour at the reference frame alone (acquire.h, reference_position),
// which is what lets the pipeline keep its calibration window in gray with one RGB
// frame (pipeline/frame_slots.h). A window whose other frames carry no colour at all
// must give the very same layers, links and textures as one with colour everywhere: a
// stage that read another frame's colour would throw on the empty planes or differ.
#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/core.hpp>

#include "acquire/acquire.h"
#include "turning_disc.h"

namespace mn::acquire {
namespace {

bool Same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && (a.empty() || cv::norm(a, b, cv::NORM_INF) == 0);
}

TEST(WindowColour, TheReferencePositionIsFrameTenOrTheMiddleOfAShortWindow) {
  AcquireOptions o;
  EXPECT_EQ(reference_position(o, 60), 10);
  EXPECT_EQ(reference_position(o, 12), 6);
  EXPECT_EQ(reference_position(o, 9), 4);  // N_F = 4 frames on each side
  o.reference = 55;
  EXPECT_EQ(reference_position(o, 60), 55);
  o.reference = 58;
  EXPECT_EQ(reference_position(o, 60), 55) << "kept N_F frames from the end";
}

TEST(WindowColour, AcquisitionReadsColourAtTheReferenceFrameOnly) {
  const FrameWindow full = TurningDisc();
  AcquireOptions o;
  const int ref = reference_position(o, full.size());
  FrameWindow gray_only = full;
  for (int t = 0; t < gray_only.size(); ++t)
    if (t != ref) gray_only.rgb[static_cast<std::size_t>(t)] = cv::Mat();

  const AcquireResult a = acquire_model(full, o);
  const AcquireResult b = acquire_model(gray_only, o);
  ASSERT_FALSE(a.links.empty()) << "the window must reach the colour stages: " << a.reason;
  EXPECT_EQ(a.failure, b.failure) << a.reason << " / " << b.reason;
  EXPECT_TRUE(Same(a.labels, b.labels));
  ASSERT_EQ(a.links.size(), b.links.size());
  for (std::size_t i = 0; i < a.links.size(); ++i) {
    EXPECT_TRUE(Same(a.links[i].mask, b.links[i].mask)) << "link " << i;
    EXPECT_TRUE(Same(a.links[i].texture, b.links[i].texture)) << "link " << i;
  }
  ASSERT_EQ(a.model.joints.size(), b.model.joints.size());
  for (std::size_t i = 0; i < a.model.joints.size(); ++i) {
    EXPECT_EQ(a.model.joints[i].position.x, b.model.joints[i].position.x);
    EXPECT_EQ(a.model.joints[i].position.y, b.model.joints[i].position.y);
  }

  // Without the reference frame's colour the window is refused, with the reason.
  FrameWindow no_colour = gray_only;
  no_colour.rgb[static_cast<std::size_t>(ref)] = cv::Mat();
  EXPECT_EQ(acquire_model(no_colour, o).failure, Failure::kFramesDiffer);
}

}  // namespace
}  // namespace mn::acquire
