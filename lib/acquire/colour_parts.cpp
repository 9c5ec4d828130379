// SPDX-License-Identifier: Apache-2.0
// Colour-homogeneous parts of a support (see colour_parts.h).
#include "acquire/colour_parts.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

using Lab = std::array<float, 3>;

float distance2(const Lab& a, const Lab& b) {
  const float d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}

int nearest(const Lab& p, const std::vector<Lab>& centres) {
  int best = 0;
  float bd = std::numeric_limits<float>::max();
  for (int k = 0; k < static_cast<int>(centres.size()); ++k)
    if (const float d = distance2(p, centres[k]); d < bd) {
      bd = d;
      best = k;
    }
  return best;
}

// k-means from a farthest-point start (the middle sample, then each next centre the
// sample farthest from those chosen): the same classes on every run, and a small
// second colour (a hand on a sleeve) gets a centre of its own.
std::vector<Lab> colour_classes(const std::vector<Lab>& samples, const ColourPartOptions& o) {
  std::vector<Lab> centres{samples[samples.size() / 2]};
  std::vector<float> d(samples.size(), std::numeric_limits<float>::max());
  while (static_cast<int>(centres.size()) < o.clusters) {
    std::size_t far = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      d[i] = std::min(d[i], distance2(samples[i], centres.back()));
      if (d[i] > d[far]) far = i;
    }
    if (d[far] < o.min_class_distance * o.min_class_distance) break;
    centres.push_back(samples[far]);
  }
  for (int it = 0; it < o.iterations; ++it) {
    std::vector<std::array<double, 4>> sum(centres.size(), {0, 0, 0, 0});
    for (const Lab& s : samples) {
      auto& a = sum[nearest(s, centres)];
      for (int c = 0; c < 3; ++c) a[c] += s[c];
      a[3] += 1;
    }
    for (std::size_t k = 0; k < centres.size(); ++k)
      if (sum[k][3] > 0)
        for (int c = 0; c < 3; ++c) centres[k][c] = static_cast<float>(sum[k][c] / sum[k][3]);
  }
  return centres;
}

}  // namespace

std::vector<cv::Mat> colour_parts(const cv::Mat& rgb, const cv::Mat& mask, int min_area, const ColourPartOptions& o) {
  std::vector<cv::Mat> parts;
  const int support = cv::countNonZero(mask);
  if (support < 2 * min_area || o.clusters < 2) return parts;
  const cv::Rect box = cv::boundingRect(mask);
  cv::Mat lab;
  cv::Mat rgb_f;
  rgb(box).convertTo(rgb_f, CV_32FC3, 1.0 / 255.0);
  cv::cvtColor(rgb_f, lab, cv::COLOR_RGB2Lab);
  const cv::Mat m = mask(box);

  std::vector<Lab> samples;
  const int step = std::max(1, o.sample_step);
  for (int y = 0; y < m.rows; y += step)
    for (int x = 0; x < m.cols; x += step)
      if (m.at<std::uint8_t>(y, x)) {
        const cv::Vec3f& v = lab.at<cv::Vec3f>(y, x);
        samples.push_back({v[0], v[1], v[2]});
      }
  if (samples.empty()) return parts;
  const std::vector<Lab> centres = colour_classes(samples, o);
  if (centres.size() < 2) return parts;

  cv::Mat cls(m.size(), CV_8U, cv::Scalar(255));
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      if (m.at<std::uint8_t>(y, x)) {
        const cv::Vec3f& v = lab.at<cv::Vec3f>(y, x);
        cls.at<std::uint8_t>(y, x) = static_cast<std::uint8_t>(nearest({v[0], v[1], v[2]}, centres));
      }
  // Each class's regions, opened a little so that single-pixel speckle (an edge's
  // blend of two colours) neither joins two parts nor counts as one.
  const cv::Mat kernel = cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5});
  for (int k = 0; k < static_cast<int>(centres.size()); ++k) {
    cv::Mat in = cls == k;
    cv::morphologyEx(in, in, cv::MORPH_OPEN, kernel);
    cv::Mat cc, stats, centroids;
    const int n = cv::connectedComponentsWithStats(in, cc, stats, centroids, 8, CV_32S);
    for (int c = 1; c < n; ++c) {
      const int area = stats.at<int>(c, cv::CC_STAT_AREA);
      if (area < min_area || area > o.max_share * support) continue;
      cv::Mat full = cv::Mat::zeros(mask.size(), CV_8U);
      full(box).setTo(255, cc == c);
      parts.push_back(full);
    }
  }
  std::sort(parts.begin(), parts.end(),
            [](const cv::Mat& a, const cv::Mat& b) { return cv::countNonZero(a) > cv::countNonZero(b); });
  if (static_cast<int>(parts.size()) > o.max_parts) parts.resize(o.max_parts);
  return parts;
}

}  // namespace mn::acquire
