// SPDX-License-Identifier: Apache-2.0
// Layered EM motion segmentation of the reference frame I_0 against N_F frames on
// one side of it (paper Sect. 3.1, Eq. 1-10), and the forward/backward intersection
// of Sect. 3.3.
//
// Each layer i has one affine motion theta_if per frame f (reference -> frame f) and
// parameters Psi_i = (sigma_i, mu_i, Sigma_i, mu_i^C, Sigma_i^C) (Eq. 7). The E-step
// combines the residual (Eq. 3-4), shape (Eq. 5) and colour (Eq. 6) likelihoods with
// an MRF smoothness prior by mean-field iterations, plus an outlier class; the M-step
// minimises Eq. 10 per layer and frame by Gauss-Newton with line search. It runs
// coarse to fine over an image pyramid so that large limb motions converge.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "acquire/window.h"

namespace mn::acquire {

struct LayerOptions {
  int levels = 3;                           // pyramid levels (0 = full resolution)
  std::vector<int> iterations = {1, 3, 6};  // EM iterations at level 0, 1, 2, ... (coarse runs longest)
  int mrf_iterations = 4;                   // mean-field sweeps per E-step
  double mrf_beta = 1.2;                    // strength of the smoothness prior (per agreeing 4-neighbour)
  double outlier_residual = 1.0 / 255.0;    // uniform residual density of the outlier class, per frame
  double min_sigma = 2.0;                   // floor for sigma_i (gray levels): noise-free video must not collapse it
  double color_floor = 36.0;                // added to Sigma_i^C's diagonal (RGB levels^2)
  double shape_floor = 4.0;                 // added to Sigma_i's diagonal (pixels^2 at full resolution)
  bool use_shape = true;                    // Eq. 5
  bool use_color = true;                    // Eq. 6
  // Exponents on the shape and colour likelihoods. At 1 (the plain product of Eq. 2) a
  // compact layer of one colour can outbid the residual evidence of N_F frames for a
  // region its motion does not explain at all; the residuals must stay in charge.
  double shape_weight = 0.5;
  double color_weight = 0.5;
  int gn_iterations = 4;     // Gauss-Newton steps per M-step
  double min_weight = 0.05;  // pixels with lambda below this do not enter a layer's M-step
};

/// The outcome of one pass (forward or backward).
struct LayerPass {
  int width = 0, height = 0;
  std::vector<cv::Mat> lambda;               // per layer CV_32F posterior at full resolution; last = outliers
  std::vector<std::vector<Affine2>> motion;  // [layer][k] motion to frames[k]
  std::vector<double> sigma;                 // per layer residual sigma (gray levels)
  std::vector<int> frames;                   // window positions used
};

/// Runs EM for the reference frame `ref` against `frames` (window positions), starting
/// from `init[layer][k]` (motion to frames[k]). With `init_lambda` (full-resolution
/// posteriors of another pass, outliers last) the first E-step is replaced by it, so
/// that a region keeps its layer index from one pass to the other.
LayerPass segment_layers(const FrameWindow& w, int ref, const std::vector<int>& frames,
                         const std::vector<std::vector<Affine2>>& init, const LayerOptions& o,
                         const std::vector<cv::Mat>* init_lambda = nullptr);

/// The final labels (Sect. 3.3): a pixel belongs to layer i when both passes give it
/// their highest posterior, or when one does and the other calls it an outlier (it was
/// occluded in that pass's frames); passes naming different layers make it an outlier
/// (-1). CV_32S.
cv::Mat intersect_passes(const LayerPass& forward, const LayerPass& backward);

/// The same rule on two label images (CV_32S, -1 = outlier).
cv::Mat combine_labels(const cv::Mat& forward_labels, const cv::Mat& backward_labels);

/// The labels of one pass alone (argmax, -1 for the outlier class).
cv::Mat pass_labels(const LayerPass& pass);

}  // namespace mn::acquire
