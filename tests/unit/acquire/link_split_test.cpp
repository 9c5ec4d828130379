// SPDX-License-Identifier: Apache-2.0
// Splitting non-rigid links: a textured disc that sits still near the reference frame
// (so EM would leave it in the background's layer) and moves later in the window is
// split off as a link of its own, with its motion; a rigid link is left alone; a disc
// EM left unassigned is adopted.
#include "acquire/link_split.h"

#include <gtest/gtest.h>

#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

constexpr int kW = 320, kH = 240, kFrames = 30, kRef = 5;
const Vec2 kCentre{150, 120};
constexpr double kRadius = 40;

double Background(double x, double y) {
  return 120 + 45 * std::sin(0.23 * x + 0.07 * y) + 35 * std::cos(0.17 * y - 0.11 * x);
}
double Disc(double x, double y) { return 130 + 60 * std::sin(0.35 * x) * std::cos(0.29 * y); }

// Still until 5 frames after the reference, then drifting and turning.
Affine2 DiscMotion(int index) {
  const int t = std::max(0, index - kRef - 5);
  return compose(Affine2::translation(1.6 * t, 0.7 * t), Affine2::rotation_about(0.02 * t, kCentre));
}

// The camera's motion from the reference to frame i when it pans by `pan` a frame.
Affine2 CameraAt(int i, const Affine2& pan) {
  Affine2 cam = Affine2::identity();
  for (int k = kRef; k < i; ++k) cam = compose(pan, cam);
  for (int k = i; k < kRef; ++k) cam = compose(*pan.inverse(), cam);
  return cam;
}

// The disc over the background; `disc_moves` false glues it to the background.
FrameWindow Render(const Affine2& pan, bool disc_moves) {
  FrameWindow w;
  for (int i = 0; i < kFrames; ++i) {
    const Affine2 cam = CameraAt(i, pan);
    const Affine2 ci = *cam.inverse(), di = *compose(cam, disc_moves ? DiscMotion(i) : Affine2::identity()).inverse();
    cv::Mat g(kH, kW, CV_8U), c(kH, kW, CV_8UC3);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        const Vec2 p{double(x), double(y)};
        const Vec2 d = di.apply(p), b = ci.apply(p);
        const bool in_disc = norm(d - kCentre) < kRadius;
        const auto v = cv::saturate_cast<std::uint8_t>(in_disc ? Disc(d.x, d.y) : Background(b.x, b.y));
        g.at<std::uint8_t>(y, x) = v;
        c.at<cv::Vec3b>(y, x) = cv::Vec3b(v, v, v);
      }
    w.gray.push_back(g);
    w.rgb.push_back(c);
  }
  return w;
}

cv::Mat DiscMask() {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8U);
  cv::circle(m, {static_cast<int>(kCentre.x), static_cast<int>(kCentre.y)}, static_cast<int>(kRadius) - 1, 255, -1);
  return m;
}

Link StillLink(const cv::Mat& mask, const FrameWindow& w) {
  Link l;
  l.layer = 0;
  l.mask = mask.clone();
  describe_link(w.rgb[kRef], &l);
  l.motion.motion.assign(kFrames, Affine2::identity());
  l.motion.valid.assign(kFrames, true);
  return l;
}

double Iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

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
