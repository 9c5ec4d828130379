// SPDX-License-Identifier: Apache-2.0
// Hinge candidates for the split stage (see hinge_parts.h).
#include "acquire/hinge_parts.h"

#include <cmath>
#include <cstdint>
#include <deque>

#include "acquire/joints.h"

namespace mn::acquire {

std::vector<cv::Mat> hinge_parts(const cv::Mat& mask, int min_area, const HingePartOptions& o) {
  std::vector<cv::Mat> parts;
  const LinkShape s = shape_from_mask(mask);
  if (s.area < 2.0 * min_area) return parts;
  // Eigen-decomposition of the 2x2 covariance: the long axis and the elongation.
  const double tr = s.cxx + s.cyy, det = s.cxx * s.cyy - s.cxy * s.cxy;
  const double disc = std::sqrt(std::max(0.0, tr * tr / 4.0 - det));
  const double l1 = tr / 2.0 + disc, l2 = std::max(1e-9, tr / 2.0 - disc);
  if (std::sqrt(l1 / l2) < o.min_elongation) return parts;
  const double theta = 0.5 * std::atan2(2.0 * s.cxy, s.cxx - s.cyy);
  const double ux = std::cos(theta), uy = std::sin(theta);

  // One end: the support pixel farthest back along the long axis.
  cv::Point end(-1, -1);
  double lowest = 1e300;
  for (int y = 0; y < mask.rows; ++y)
    for (int x = 0; x < mask.cols; ++x)
      if (mask.at<std::uint8_t>(y, x)) {
        const double p = (x - s.mean.x) * ux + (y - s.mean.y) * uy;
        if (p < lowest) lowest = p, end = {x, y};
      }
  if (end.x < 0) return parts;

  // Distances inside the support from that end (8-connected steps).
  cv::Mat dist(mask.size(), CV_32S, cv::Scalar(-1));
  std::deque<cv::Point> queue{end};
  dist.at<int>(end) = 0;
  int longest = 0;
  while (!queue.empty()) {
    const cv::Point p = queue.front();
    queue.pop_front();
    const int d = dist.at<int>(p);
    longest = std::max(longest, d);
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const cv::Point q(p.x + dx, p.y + dy);
        if (q.x < 0 || q.y < 0 || q.x >= mask.cols || q.y >= mask.rows) continue;
        if (!mask.at<std::uint8_t>(q) || dist.at<int>(q) >= 0) continue;
        dist.at<int>(q) = d + 1;
        queue.push_back(q);
      }
  }
  const int reached = cv::countNonZero(dist >= 0);
  for (double cut : o.cuts) {
    cv::Mat far = dist > static_cast<int>(std::lround(cut * longest));
    const int n = cv::countNonZero(far);
    if (n >= min_area && reached - n >= min_area) parts.push_back(far);
  }
  return parts;
}

}  // namespace mn::acquire
