// SPDX-License-Identifier: Apache-2.0
// Per-pixel residuals of a motion over the window (see window_residuals.h).
#include "acquire/window_residuals.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "acquire/registration.h"
#include "kernels/warp_kernels.h"

namespace mn::acquire {

ResidualMaps residual_maps(const FrameWindow& w, int ref, const cv::Mat& mask, const cv::Rect& roi,
                           const MotionTrack& m, const std::vector<int>& frames, double tau, double cap) {
  ResidualMaps r;
  for (cv::Mat* a : {&r.cost, &r.fails, &r.count}) *a = cv::Mat::zeros(mask.size(), CV_32F);
  const cv::Mat& i0 = w.gray[ref];
  const cv::Rect in = roi & cv::Rect(cv::Point(0, 0), mask.size());
  if (in.empty()) return r;
  for (int t : frames) {
    const cv::Mat& img = w.gray[t];
    const kernels::PlaneU8 plane{img.ptr<std::uint8_t>(), img.cols, img.rows, static_cast<std::ptrdiff_t>(img.step)};
    const kernels::AffineF a = affine_f(m.motion[t]);
    for (int y = in.y; y < in.y + in.height; ++y)
      kernels::residual_row_u8(i0.ptr<std::uint8_t>(y), mask.ptr<std::uint8_t>(y), y, in.x, in.x + in.width, plane, a,
                               static_cast<float>(tau), static_cast<float>(cap), r.cost.ptr<float>(y),
                               r.fails.ptr<float>(y), r.count.ptr<float>(y));
  }
  return r;
}

cv::Rect grown(const cv::Rect& r, double by, const cv::Size& bounds) {
  const int dx = static_cast<int>(r.width * by) + 8, dy = static_cast<int>(r.height * by) + 8;
  return cv::Rect(r.x - dx, r.y - dy, r.width + 2 * dx, r.height + 2 * dy) & cv::Rect(cv::Point(0, 0), bounds);
}

double mean_residual(const FrameWindow& w, int ref, const cv::Mat& mask, const MotionTrack& m,
                     const std::vector<int>& frames, double cap) {
  const ResidualMaps r = residual_maps(w, ref, mask, cv::boundingRect(mask), m, frames, cap, cap);
  const double n = cv::sum(r.count)[0];
  return n > 0 ? cv::sum(r.cost)[0] / n : std::numeric_limits<double>::infinity();
}

cv::Mat within_px(const cv::Mat& mask, int px) {
  cv::Mat out;
  cv::dilate(mask, out, cv::getStructuringElement(cv::MORPH_ELLIPSE, {2 * px + 1, 2 * px + 1}));
  return out;
}

cv::Mat largest_component(const cv::Mat& mask, const cv::Mat* prefer) {
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(mask, cc, stats, centroids, 4, CV_32S);
  // A component's score: its area, or with `prefer` how many of its pixels that holds
  // (counted in one pass over the image, not one per component).
  std::vector<long> score(n, 0);
  if (prefer) {
    for (int y = 0; y < cc.rows; ++y) {
      const int* c = cc.ptr<int>(y);
      const std::uint8_t* p = prefer->ptr<std::uint8_t>(y);
      for (int x = 0; x < cc.cols; ++x)
        if (c[x] > 0 && p[x]) ++score[c[x]];
    }
  } else {
    for (int c = 1; c < n; ++c) score[c] = stats.at<int>(c, cv::CC_STAT_AREA);
  }
  int best = -1;
  long best_score = 0;
  for (int c = 1; c < n; ++c)
    if (score[c] > best_score) best = c, best_score = score[c];
  return best < 0 ? cv::Mat::zeros(mask.size(), CV_8U) : cv::Mat(cc == best);
}

}  // namespace mn::acquire
