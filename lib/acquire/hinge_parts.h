// SPDX-License-Identifier: Apache-2.0
// Hinge candidates for the split stage: the far end of an elongated link, cut across
// its length (beyond the paper).
//
// An arm in one sleeve, whose elbow happened not to bend near the reference, lands in
// one EM layer. Over the window its forearm does move apart, but a plain or finely
// patterned sleeve leaves too few failing pixels to outline it, and one colour gives
// the colour candidates nothing. What is left is the shape: a limb is long and bends
// at a joint somewhere along its length. So the support is cut across (by default at
// half its length, measured inside the support in 8-connected steps, so that a bent arm
// is cut near its bend, not across both halves), and each far piece is offered to the
// split stage, which keeps one only if its own motion over the window explains it far
// better than the link's and carries it apart from the link.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

namespace mn::acquire {

struct HingePartOptions {
  double min_elongation = 2.0;  // length over width (from the moments) of a limb
  // Where to cut, as fractions of the length inside the support: one cut, since more
  // cost time and won nothing.
  std::vector<double> cuts = {0.5};
};

/// The far pieces of `mask` (CV_8U, 255 on the support) when it is elongated: the
/// pixels whose distance inside the support from one end of its long axis exceeds
/// each cut's share of the longest such distance, each at least `min_area` pixels,
/// leaving at least `min_area`. Empty for a compact support.
std::vector<cv::Mat> hinge_parts(const cv::Mat& mask, int min_area, const HingePartOptions& o = {});

}  // namespace mn::acquire
