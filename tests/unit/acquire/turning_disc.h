// SPDX-License-Identifier: Apache-2.0
// A small window that acquisition takes as far as links and their textures: a reddish
// textured disc turning and drifting over a still bluish background from the first
// frame on. Shared by window_colour_test and stage_flags_test.
#pragma once

#include <cmath>
#include <opencv2/core.hpp>

#include "acquire/window.h"
#include "core/geometry.h"

namespace mn::acquire {

constexpr int kTurningW = 240, kTurningH = 180, kTurningFrames = 24;

// A reddish textured disc turning and drifting over a still bluish textured
// background, from the first frame on, so that the EM around the reference sees two
// motions and acquisition gets as far as links and their textures.
inline FrameWindow TurningDisc() {
  FrameWindow w;
  const Vec2 centre{110, 90};
  for (int i = 0; i < kTurningFrames; ++i) {
    const Affine2 inv =
        *compose(Affine2::translation(1.2 * i, 0.5 * i), Affine2::rotation_about(0.03 * i, centre)).inverse();
    cv::Mat g(kTurningH, kTurningW, CV_8U), c(kTurningH, kTurningW, CV_8UC3);
    for (int y = 0; y < kTurningH; ++y)
      for (int x = 0; x < kTurningW; ++x) {
        const Vec2 d = inv.apply({double(x), double(y)});
        const bool in_disc = norm(d - centre) < 35;
        const double v = in_disc ? 130 + 60 * std::sin(0.35 * d.x) * std::cos(0.29 * d.y)
                                 : 120 + 45 * std::sin(0.23 * x + 0.07 * y) + 35 * std::cos(0.17 * y - 0.11 * x);
        g.at<std::uint8_t>(y, x) = cv::saturate_cast<std::uint8_t>(v);
        c.at<cv::Vec3b>(y, x) =
            in_disc ? cv::Vec3b(cv::saturate_cast<std::uint8_t>(v + 40), cv::saturate_cast<std::uint8_t>(v),
                                cv::saturate_cast<std::uint8_t>(v - 40))
                    : cv::Vec3b(cv::saturate_cast<std::uint8_t>(v - 30), cv::saturate_cast<std::uint8_t>(v),
                                cv::saturate_cast<std::uint8_t>(v + 30));
      }
    w.gray.push_back(g);
    w.rgb.push_back(c);
  }
  return w;
}

}  // namespace mn::acquire
