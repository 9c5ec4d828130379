// SPDX-License-Identifier: Apache-2.0
// Colour-homogeneous parts of a link's support: candidates for the split stage where
// the residuals cannot point at them (beyond the paper).
//
// A plain sleeve leaves no residual inside itself under any motion, so a forearm that
// EM put in its upper arm's layer fails the upper arm's motion only along its outline,
// too thinly for the split stage's failing-pixel regions. Yet the two are often of
// different cloth, or one is skin: a part of one colour is then a better guess at a
// rigid piece than anything the residuals give. These parts are only candidates; the
// split stage still keeps one only if its own motion over the window explains it far
// better than the link's and carries it apart from the link.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace mn::acquire {

struct ColourPartOptions {
  int clusters = 3;                  // colour classes within one support (k-means in Lab)
  int iterations = 8;                // k-means rounds (farthest-point start: deterministic)
  int sample_step = 2;               // every this many pixels (each way) seed the classes
  double max_share = 0.8;            // a part holding more of the support than this is the link itself
  int max_parts = 4;                 // largest first
  double min_class_distance = 12.0;  // Lab units: closer classes are one colour (noise, shading)
};

/// Connected regions of one colour class inside `mask` (CV_8U, 255 on the support) of
/// `rgb` (CV_8UC3, RGB order), each at least `min_area` pixels and at most
/// max_share of the support, largest first. Empty when the support is one colour.
std::vector<cv::Mat> colour_parts(const cv::Mat& rgb, const cv::Mat& mask, int min_area,
                                  const ColourPartOptions& o = {});

}  // namespace mn::acquire
