// SPDX-License-Identifier: Apache-2.0
// Initial motion hypotheses for the layered EM from dense flow: split the reference
// frame into small blocks, fit one affine motion per block and frame to the flow,
// keep the blocks that move rigidly, and merge neighbouring blocks that move alike
// (split and merge). The regions that come out are the candidate layers, so the
// number of layers comes from the data ("--layers auto", the paper's future work).
//
// Why not only the feature-track clusters of Eq. 11: a global affine fitted to two
// small distant regions (left and right upper arm) can explain both, so a RANSAC
// consensus over the whole image merges limbs that only spatial adjacency separates.
#pragma once

#include <vector>

#include "acquire/window.h"

namespace mn::acquire {

struct HypothesisOptions {
  int block = 10;                // block side (px): a forearm is ~24 px wide
  double block_rms_px = 0.6;     // a block moves rigidly when its affine fit leaves this RMS or less
  double merge_px = 0.8;         // neighbours merge when their motions agree this well on both blocks, every frame
  double global_merge_px = 1.0;  // non-adjacent regions with equal motions (background split by an arm) merge too
  int min_blocks = 3;            // regions smaller than this are no hypothesis
  int max_hypotheses = 12;       // regions kept, largest first
  int dis_preset = 1;            // cv::DISOpticalFlow preset
};

/// One hypothesis: the region it came from and its motion to each pass frame.
struct MotionHypothesis {
  std::vector<Affine2> motion;  // per frame of `frames` (reference -> frame)
  cv::Mat support;              // CV_8U mask of the region, reference frame
  double area = 0.0;
};

/// The largest distance (px), over `pts` and every frame, between where two per-frame
/// motions carry a point: how far apart two hypotheses are on a region.
double motion_disagreement(const std::vector<Affine2>& a, const std::vector<Affine2>& b, const std::vector<Vec2>& pts);

/// Hypotheses for the reference frame against `frames` (window positions), largest first.
std::vector<MotionHypothesis> motion_hypotheses(const FrameWindow& w, int ref, const std::vector<int>& frames,
                                                const HypothesisOptions& o = {});

}  // namespace mn::acquire
