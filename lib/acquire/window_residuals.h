// SPDX-License-Identifier: Apache-2.0
// Per-pixel residuals of a link's motion over many frames of the window: what the
// split stage and the support refinement judge a motion by.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "acquire/window.h"

namespace mn::acquire {

/// The stages that judge a motion over the whole window (the split, the refinement, the
/// rewalk) compare every this many frames of it: neighbouring frames add little that
/// their neighbours do not say.
inline constexpr int kCompareFrameStep = 3;

/// Gray levels: in those comparisons one frame's residual counts at most this much, so
/// that a frame in which a pixel is occluded cannot decide alone.
inline constexpr double kResidualCap = 48.0;

/// Per pixel of `mask` inside `roi`: the summed truncated residual |I_0(x) - I_t(M_t x)|
/// (each frame's at most `cap`) over `frames`, how many frames exceed `tau`, and in how
/// many the point stayed inside the frame. All CV_32F, the size of the reference.
struct ResidualMaps {
  cv::Mat cost, fails, count;
};

ResidualMaps residual_maps(const FrameWindow& w, int ref, const cv::Mat& mask, const cv::Rect& roi,
                           const MotionTrack& m, const std::vector<int>& frames, double tau, double cap);

/// Mean truncated residual (each frame's at most `cap`) per compared frame of `mask`'s
/// pixels under `m` over `frames`; infinite when no pixel stayed inside any frame.
double mean_residual(const FrameWindow& w, int ref, const cv::Mat& mask, const MotionTrack& m,
                     const std::vector<int>& frames, double cap);

/// `r` grown by `by` of its size plus 8 px on every side, clipped to `bounds`: the
/// neighbourhood in which a link's pixels are compared with its neighbours'.
cv::Rect grown(const cv::Rect& r, double by, const cv::Size& bounds);

/// The pixels within `px` of `mask` (a dilation by a disc of that radius), `mask` included.
cv::Mat within_px(const cv::Mat& mask, int px);

/// The largest 4-connected component of a mask, or with `prefer` the one overlapping it
/// most (an empty mask when there is none).
cv::Mat largest_component(const cv::Mat& mask, const cv::Mat* prefer = nullptr);

}  // namespace mn::acquire
