// SPDX-License-Identifier: Apache-2.0
// The shared vocabulary of the acquisition stages (paper Sect. 3-4): the window of
// frames they read, feature tracks, and per-frame link motions.
//
// Frame indices inside lib/acquire are positions in the window (0 .. size()-1);
// the window knows the absolute index of its first frame for reporting. A motion
// maps reference-frame coordinates to frame-t coordinates, x_t = A x_ref + t, which
// is P_i^t of Sect. 4 and the warp P(x; theta_if) of Eq. 4 (r = I_0(x) - I_f(P(x))).
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "core/geometry.h"

namespace mn::acquire {

/// Calibration frames: 8-bit gray (CV_8UC1) for motion, RGB (CV_8UC3, R G B order) for colour.
/// Every stage reads colour at the reference frame alone (acquire.h, reference_position),
/// so rgb[t] may be an empty Mat at every other position: the pipeline keeps its window
/// that way (gray is a quarter of gray + RGB). rgb has one entry per frame either way.
struct FrameWindow {
  std::vector<cv::Mat> gray;
  std::vector<cv::Mat> rgb;
  int first_index = 0;  // absolute frame number of gray[0]

  int size() const { return static_cast<int>(gray.size()); }
  int width() const { return gray.empty() ? 0 : gray[0].cols; }
  int height() const { return gray.empty() ? 0 : gray[0].rows; }
};

/// Feature tracks that all span the same frames [t0, t1] (window positions) and pass
/// through the reference frame: points[i][t - t0] is track i in frame t.
struct TrackSet {
  int t0 = 0;
  int t1 = -1;
  int ref = 0;
  std::vector<std::vector<Vec2>> points;

  int frames() const { return t1 - t0 + 1; }
  int size() const { return static_cast<int>(points.size()); }
  /// Track i at the reference frame.
  Vec2 at_ref(int i) const { return points[i][ref - t0]; }
};

/// One region's motion over the window: motion[t] maps reference coordinates to
/// frame t (identity at the reference frame); valid[t] is false where it is unknown.
struct MotionTrack {
  std::vector<Affine2> motion;
  std::vector<bool> valid;
};

}  // namespace mn::acquire
