// SPDX-License-Identifier: Apache-2.0
// Layered EM (Eq. 1-10) on two layers with known motions: the segmentation is right
// for more than 99% of pixels and the motions are refined from a perturbed start.
#include "acquire/layers.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mn::acquire {
namespace {

double Background(double x, double y) {
  return 120 + 45 * std::sin(0.23 * x + 0.07 * y) + 35 * std::cos(0.17 * y - 0.11 * x);
}
double Disc(double x, double y) { return 130 + 60 * std::sin(0.35 * x) * std::cos(0.29 * y); }

constexpr int kW = 320, kH = 240;
const Vec2 kCentre{160, 120};
constexpr double kRadius = 55;

Affine2 BackgroundMotion(int t) { return Affine2::translation(0.8 * t, 0.3 * t); }
Affine2 DiscMotion(int t) {
  return compose(Affine2::translation(-1.5 * t, 1.0 * t), Affine2::rotation_about(0.03 * t, kCentre));
}

// Frame t of a textured disc moving over a moving textured background (RGB: the disc is reddish).
void RenderFrame(int t, cv::Mat* gray, cv::Mat* rgb) {
  const Affine2 bi = *BackgroundMotion(t).inverse(), di = *DiscMotion(t).inverse();
  gray->create(kH, kW, CV_8U);
  rgb->create(kH, kW, CV_8UC3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const Vec2 p{static_cast<double>(x), static_cast<double>(y)};
      const Vec2 d = di.apply(p);
      const bool in_disc = norm(d - kCentre) < kRadius;
      const Vec2 b = bi.apply(p);
      const double v = in_disc ? Disc(d.x, d.y) : Background(b.x, b.y);
      const auto g = cv::saturate_cast<std::uint8_t>(v);
      gray->at<std::uint8_t>(y, x) = g;
      rgb->at<cv::Vec3b>(y, x) = in_disc ? cv::Vec3b(g, g / 2, g / 3) : cv::Vec3b(g / 2, g, g);
    }
}

TEST(Layers, SeparatesTwoLayersWithKnownMotions) {
  FrameWindow w;
  for (int t = -4; t <= 4; ++t) {
    cv::Mat g, c;
    RenderFrame(t, &g, &c);
    w.gray.push_back(g);
    w.rgb.push_back(c);
  }
  const int ref = 4;
  std::vector<int> fwd = {5, 6, 7, 8}, bwd = {3, 2, 1, 0};
  // Start from motions that are off by half a pixel and a little rotation.
  auto init = [&](const std::vector<int>& frames) {
    std::vector<std::vector<Affine2>> m(2);
    for (int f : frames) {
      const int t = f - ref;
      m[0].push_back(compose(Affine2::translation(0.5, -0.4), BackgroundMotion(t)));
      m[1].push_back(
          compose(Affine2::rotation_about(0.01, kCentre), compose(Affine2::translation(-0.5, 0.5), DiscMotion(t))));
    }
    return m;
  };
  LayerOptions o;
  const LayerPass f = segment_layers(w, ref, fwd, init(fwd), o);
  const LayerPass b = segment_layers(w, ref, bwd, init(bwd), o);
  const cv::Mat labels = intersect_passes(f, b);
  int right = 0, outliers = 0;
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      const int truth = norm(Vec2{static_cast<double>(x), static_cast<double>(y)} - kCentre) < kRadius ? 1 : 0;
      right += labels.at<int>(y, x) == truth;
      outliers += labels.at<int>(y, x) < 0;
    }
  EXPECT_GT(right, 0.99 * kW * kH) << "right " << right << " of " << kW * kH << ", outliers " << outliers;
  // The M-step refined the perturbed motions back to the truth.
  for (std::size_t i = 0; i < fwd.size(); ++i) {
    const int t = fwd[i] - ref;
    EXPECT_LT(norm(f.motion[1][i].apply(kCentre) - DiscMotion(t).apply(kCentre)), 0.05) << "frame " << t;
    EXPECT_LT(norm(f.motion[0][i].apply({30, 30}) - BackgroundMotion(t).apply({30, 30})), 0.05) << "frame " << t;
  }
}

TEST(Layers, OnePassLabelsFollowTheHighestPosterior) {
  LayerPass p;
  p.width = 2;
  p.height = 1;
  p.lambda = {cv::Mat(1, 2, CV_32F), cv::Mat(1, 2, CV_32F), cv::Mat(1, 2, CV_32F)};
  p.lambda[0].at<float>(0, 0) = 0.7f, p.lambda[1].at<float>(0, 0) = 0.2f, p.lambda[2].at<float>(0, 0) = 0.1f;
  p.lambda[0].at<float>(0, 1) = 0.1f, p.lambda[1].at<float>(0, 1) = 0.3f, p.lambda[2].at<float>(0, 1) = 0.6f;
  const cv::Mat l = pass_labels(p);
  EXPECT_EQ(l.at<int>(0, 0), 0);
  EXPECT_EQ(l.at<int>(0, 1), -1);  // the outlier class won
  LayerPass q = p;
  q.lambda = {p.lambda[1].clone(), p.lambda[0].clone(), p.lambda[2].clone()};
  const cv::Mat both = intersect_passes(p, q);
  EXPECT_EQ(both.at<int>(0, 0), -1);  // the passes name different layers
  EXPECT_EQ(both.at<int>(0, 1), -1);  // both say outlier
  LayerPass r = p;
  r.lambda = {p.lambda[2].clone(), p.lambda[1].clone(), p.lambda[0].clone()};  // pixel 0: outlier, pixel 1: layer 0
  const cv::Mat one_side = intersect_passes(p, r);
  EXPECT_EQ(one_side.at<int>(0, 0), 0);  // occluded in one pass: the other decides
  EXPECT_EQ(one_side.at<int>(0, 1), 0);
}

}  // namespace
}  // namespace mn::acquire
