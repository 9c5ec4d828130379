// SPDX-License-Identifier: Apache-2.0
// Sparse feature tracks over a window (paper Sect. 3.2, refs [45, 46]): Shi-Tomasi
// corners in the reference frame, followed by pyramidal Lucas-Kanade to both ends.
#pragma once

#include "acquire/window.h"

namespace mn::acquire {

struct FeatureOptions {
  // Detection runs per cell of a grid_cols x grid_rows grid, each cell with its own
  // threshold (cell_quality times the cell's own strongest response): one global
  // threshold leaves plain sleeves next to a busy background without any feature
  // (docs/design.md, Pitfalls already measured on real-looking footage). 8x6 gives
  // 80x80 px cells at 640x480, about a forearm.
  int grid_cols = 8;  // cells across
  int grid_rows = 6;  // cells down
  // Cap per cell (corners) so that busy cells cannot crowd out the rest.
  int max_corners_per_cell = 40;
  // Relative to the cell's own best corner, as goodFeaturesToTrack's qualityLevel: a
  // lower one adds edge-like corners that drift; the floor below does more for plain
  // clothing on real footage.
  double cell_quality = 0.05;
  // Absolute floor on the Shi-Tomasi response (cv::cornerMinEigenVal units for 8-bit
  // input, block_size 3, Sobel 3): 6e-5 is a gradient of 1 gray level/px in the weaker
  // direction, 2e-5 about 0.6, the level of mild sensor noise. Flat cells stay empty;
  // the corners this admits on noise rarely survive the forward-backward check, while
  // it finds many more tracks on a person in a plain room.
  double min_eigenvalue = 2e-5;
  // Corner covariance window (px).
  int block_size = 3;
  // Minimum distance between two corners (px), enforced across cell boundaries too.
  double min_distance = 7.0;
  // Corners closer than this to the image border are not used: LK needs its window.
  int border_px = 8;

  // Lucas-Kanade window (square side, px). 15 keeps it fast; pyramid levels carry
  // large motions (3 levels: ~8x the window's capture range).
  int lk_window = 15;
  int pyramid_levels = 3;  // LK pyramid levels
  // LK stops after this many iterations or a step under lk_epsilon (px): the tests'
  // sub-0.1 px median holds, faster than a stricter stop.
  int lk_max_iterations = 10;
  double lk_epsilon = 0.03;
  // Passed to calcOpticalFlowPyrLK (its own normalisation; OpenCV's default).
  double lk_min_eigenvalue = 1e-4;
  // Maximum LK error (mean absolute gray difference over the window) for a step to
  // count; loose, since the FB check is the real filter.
  double lk_max_error = 30.0;
  // Forward-backward check per frame step: track t -> t+1 -> t and drop the track if
  // it misses its start by more than this (px).
  double fb_max_px = 0.5;
  // Start each step from the track's previous velocity (constant-velocity guess),
  // which helps fast limbs; the first step starts at zero motion.
  bool predict_velocity = true;
};

/// Tracks corners found in frame `ref` forward to `t1` and backward to `t0` (window
/// positions, t0 <= ref <= t1). Only tracks that survive every step are returned, so
/// each has a point at every frame of [t0, t1]. Frames must be CV_8UC1 of equal size.
/// Deterministic; uses OpenCV's thread pool (cv::setNumThreads governs it).
/// Throws std::invalid_argument on an empty window or an out-of-range t0/ref/t1.
TrackSet track_features(const FrameWindow& w, int ref, int t0, int t1, const FeatureOptions& o = {});

/// The detection step alone: per-cell adaptive Shi-Tomasi corners in `gray`.
std::vector<Vec2> detect_corners(const cv::Mat& gray, const FeatureOptions& o = {});

}  // namespace mn::acquire
