// SPDX-License-Identifier: Apache-2.0
// Splitting non-rigid links: a textured disc that sits still near the reference frame
// (so EM would leave it in the background's layer) and moves later in the window is
// split off as a link of its own, with its motion; a rigid link is left alone; a disc
// EM left unassigned is adopted.
#include "acquire/link_split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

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

// A limb of plain cloth (a faint weave, far below the failing threshold) that turns about
// its top end after the reference frame, over a busy background: under the still link's
// motion the background it sweeps over fails far more than the limb itself, so the
// failing region is mostly background, and the motion estimated on it is lost. Retried
// as the one-colour pieces around it, the limb's cloth is one of them.
namespace plain_limb {
using moving_disc::kFrames, moving_disc::kH, moving_disc::kRef, moving_disc::kW;
inline const Vec2 kPivot{120, 80};

bool InLimb(const Vec2& p) {  // the limb in its own (reference) frame: a 90 x 26 px bar down and right
  const Vec2 d = p - kPivot;
  const double along = 0.6 * d.x + 0.8 * d.y, across = -0.8 * d.x + 0.6 * d.y;
  return along > 0 && along < 90 && std::fabs(across) < 13;
}

Affine2 LimbMotion(int i) {  // still until 4 frames after the reference, then turning
  const int t = std::max(0, i - kRef - 4);
  return Affine2::rotation_about(-0.025 * t, kPivot);
}

FrameWindow Render() {
  FrameWindow w;
  for (int i = 0; i < kFrames; ++i) {
    const Affine2 back = *LimbMotion(i).inverse();
    cv::Mat g(kH, kW, CV_8U), c(kH, kW, CV_8UC3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const Vec2 p{double(x), double(y)}, q = back.apply(p);
        cv::Vec3b rgb;
        if (InLimb(q)) {
          const double v = 6.0 * std::sin(0.5 * q.x) * std::sin(0.5 * q.y);
          rgb = cv::Vec3b(cv::saturate_cast<std::uint8_t>(60 + v), cv::saturate_cast<std::uint8_t>(150 + v),
                          cv::saturate_cast<std::uint8_t>(70 + v));
        } else {
          const double v = moving_disc::Background(x, y);
          rgb = cv::Vec3b(cv::saturate_cast<std::uint8_t>(v), cv::saturate_cast<std::uint8_t>(0.6 * v + 40),
                          cv::saturate_cast<std::uint8_t>(255 - v));
        }
        c.at<cv::Vec3b>(y, x) = rgb;
      }
    cv::cvtColor(c, g, cv::COLOR_RGB2GRAY);
    w.gray.push_back(g);
    w.rgb.push_back(c);
  }
  return w;
}

cv::Mat LimbMask() {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8U);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (InLimb({double(x), double(y)})) m.at<std::uint8_t>(y, x) = 255;
  return m;
}

// Splits the still whole-frame link; returns how many links were added, and the trace.
int Split(const FrameWindow& w, bool colour_retry, std::vector<Link>* links, std::string* trace) {
  Link l;
  l.layer = 0;
  l.mask = cv::Mat(kH, kW, CV_8U, cv::Scalar(255));
  describe_link(w.rgb[kRef], &l);
  l.motion.motion.assign(kFrames, Affine2::identity());
  l.motion.valid.assign(kFrames, true);
  *links = {l};
  SplitOptions o;
  o.colour_retry = colour_retry;
  o.trace = [trace](const char* line) { *trace += std::string(line) + "\n"; };
  return split_nonrigid_links(w, kRef, 400, o, LinkMotionOptions{}, cv::Mat(), links);
}
}  // namespace plain_limb

TEST(LinkSplit, RetriesALostRegionAsTheOneColourPiecesAroundIt) {
  using namespace plain_limb;  // NOLINT
  const FrameWindow w = Render();
  std::vector<Link> links;
  std::string trace;
  EXPECT_GE(Split(w, true, &links, &trace), 1) << trace;
  EXPECT_NE(trace.find("retried as"), std::string::npos) << trace;
  ASSERT_GE(links.size(), 2u) << trace;
  EXPECT_GT(moving_disc::Iou(links[1].mask, LimbMask()), 0.75) << trace;
  const Vec2 tip = kPivot + Vec2{54, 72};
  ASSERT_TRUE(links[1].motion.valid[kFrames - 1]);
  EXPECT_LT(norm(links[1].motion.motion[kFrames - 1].apply(tip) - LimbMotion(kFrames - 1).apply(tip)), 1.0);
  // Without the retry the limb is not found: the failing region alone loses it.
  std::vector<Link> without;
  std::string trace_without;
  Split(w, false, &without, &trace_without);
  EXPECT_NE(trace_without.find("lost its own motion"), std::string::npos) << trace_without;
  EXPECT_EQ(trace_without.find("retried as"), std::string::npos) << trace_without;
  for (std::size_t i = 1; i < without.size(); ++i)
    EXPECT_LT(moving_disc::Iou(without[i].mask, LimbMask()), 0.5) << trace_without;
}

}  // namespace
}  // namespace mn::acquire
