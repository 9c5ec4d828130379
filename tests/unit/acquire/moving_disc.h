// SPDX-License-Identifier: Apache-2.0
// A test window for the window-wide stages: a textured disc over a textured background,
// the disc still until 5 frames after the reference and then drifting and turning, the
// camera optionally panning. Shared by link_split_test, support_refine_test, links_test
// and motion_rewalk_test.
#pragma once

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "acquire/links.h"
#include "acquire/window.h"

namespace mn::acquire::moving_disc {

constexpr int kW = 320, kH = 240, kFrames = 30, kRef = 5;
inline const Vec2 kCentre{150, 120};
constexpr double kRadius = 40;

inline double Background(double x, double y) {
  return 120 + 45 * std::sin(0.23 * x + 0.07 * y) + 35 * std::cos(0.17 * y - 0.11 * x);
}
inline double Disc(double x, double y) { return 130 + 60 * std::sin(0.35 * x) * std::cos(0.29 * y); }

// Still until 5 frames after the reference, then drifting and turning.
inline Affine2 DiscMotion(int index) {
  const int t = std::max(0, index - kRef - 5);
  return compose(Affine2::translation(1.6 * t, 0.7 * t), Affine2::rotation_about(0.02 * t, kCentre));
}

// The camera's motion from the reference to frame i when it pans by `pan` a frame.
inline Affine2 CameraAt(int i, const Affine2& pan) {
  Affine2 cam = Affine2::identity();
  for (int k = kRef; k < i; ++k) cam = compose(pan, cam);
  for (int k = i; k < kRef; ++k) cam = compose(*pan.inverse(), cam);
  return cam;
}

// The disc over the background; `disc_moves` false glues it to the background, and
// `disc_motion` (reference to frame i) moves it another way than DiscMotion.
inline FrameWindow Render(const Affine2& pan, bool disc_moves, Affine2 (*disc_motion)(int) = DiscMotion) {
  FrameWindow w;
  for (int i = 0; i < kFrames; ++i) {
    const Affine2 cam = CameraAt(i, pan);
    const Affine2 ci = *cam.inverse(), di = *compose(cam, disc_moves ? disc_motion(i) : Affine2::identity()).inverse();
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

inline cv::Mat DiscMask() {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8U);
  cv::circle(m, {static_cast<int>(kCentre.x), static_cast<int>(kCentre.y)}, static_cast<int>(kRadius) - 1, 255, -1);
  return m;
}

inline Link StillLink(const cv::Mat& mask, const FrameWindow& w) {
  Link l;
  l.layer = 0;
  l.mask = mask.clone();
  describe_link(w.rgb[kRef], &l);
  l.motion.motion.assign(kFrames, Affine2::identity());
  l.motion.valid.assign(kFrames, true);
  return l;
}

// The worst distance, over the disc's outline and centre, between where two motions carry it.
inline double WorstOnDisc(const Affine2& a, const Affine2& b) {
  double worst = norm(a.apply(kCentre) - b.apply(kCentre));
  for (int k = 0; k < 16; ++k) {
    const Vec2 p = kCentre + Vec2{kRadius * std::cos(0.39 * k), kRadius * std::sin(0.39 * k)};
    worst = std::max(worst, norm(a.apply(p) - b.apply(p)));
  }
  return worst;
}

inline double Iou(const cv::Mat& a, const cv::Mat& b) {
  return static_cast<double>(cv::countNonZero(a & b)) / std::max(1, cv::countNonZero(a | b));
}

}  // namespace mn::acquire::moving_disc
