// SPDX-License-Identifier: Apache-2.0
// Check window (beyond the paper): a window no segmentation can use is refused with a
// reason the user can act on, before any stage spends time on it.
#include <algorithm>
#include <opencv2/core.hpp>

#include "acquire/stages/state.h"

namespace mn::acquire::stages {
namespace {

// Gray levels: a window darker than this on average is too dark.
constexpr double kMinMeanBrightness = 12.0;
// Gray levels: a window brighter than this on average, whose frames vary by less than
// kSaturatedMaxStddev (their mean standard deviation), is saturated.
constexpr double kSaturatedMean = 243.0;
constexpr double kSaturatedMaxStddev = 8.0;

// The frames' brightness and change, to refuse windows no segmentation can use.
// Colour is needed at the reference frame `ref` only; elsewhere it may be absent.
Failure window_failure(const FrameWindow& w, int need, int ref, std::string* why) {
  if (w.size() < need || w.rgb.size() != w.gray.size()) {
    *why = "need at least " + std::to_string(need) + " frames, got " + std::to_string(w.size());
    return Failure::kTooFewFrames;
  }
  for (int t = 0; t < w.size(); ++t) {
    const bool colour_ok =
        (t != ref && w.rgb[t].empty()) || (w.rgb[t].size() == w.gray[0].size() && w.rgb[t].type() == CV_8UC3);
    if (w.gray[t].size() != w.gray[0].size() || w.gray[t].type() != CV_8UC1 || !colour_ok) {
      *why = "frame " + std::to_string(w.first_index + t) + " differs in size or type from the first";
      return Failure::kFramesDiffer;
    }
  }
  double mean = 0, stddev_sum = 0, change = 0;
  for (int t = 0; t < w.size(); ++t) {
    cv::Scalar m, s;
    cv::meanStdDev(w.gray[t], m, s);
    mean += m[0];
    stddev_sum += s[0];
    if (t > 0) change = std::max(change, cv::norm(w.gray[t], w.gray[t - 1], cv::NORM_INF));
  }
  mean /= w.size();
  if (mean < kMinMeanBrightness) {
    *why = "the picture is too dark (mean brightness " + std::to_string(static_cast<int>(mean)) + " of 255)";
    return Failure::kTooDark;
  }
  if (mean > kSaturatedMean && stddev_sum / w.size() < kSaturatedMaxStddev) {
    *why = "the picture is saturated (mean brightness " + std::to_string(static_cast<int>(mean)) + " of 255)";
    return Failure::kSaturated;
  }
  if (change == 0.0) {
    *why = "all frames are identical: nothing moved";
    return Failure::kNoMotion;
  }
  return Failure::kNone;
}

}  // namespace

bool check_window(AcquireState& s) {
  std::string why;
  if (Failure f = window_failure(s.w, 2 * s.nf + 1, s.ref, &why); f != Failure::kNone) return s.fail(f, why);
  return true;
}

}  // namespace mn::acquire::stages
