// SPDX-License-Identifier: Apache-2.0
// The 3x3 Sobel pair of a float image, scaled to a per-pixel derivative (1/8), with the
// image's edges replicated: what cv::Sobel(image, CV_32F, 1, 0 | 0, 1, 3, 1.0 / 8.0, 0,
// BORDER_REPLICATE) gives, bit for bit (tests/unit/acquire/registration_test.cpp), in
// one pass and without OpenCV's per-call set-up, which dominated on the small crops
// the link walk registers on.
//
// Separable, as OpenCV computes it: gx = column [1 2 1] / 8 of the row difference
// I(x+1) - I(x-1); gy = column difference of the row smoothing (I(x-1) + I(x+1)) / 8 +
// I(x) / 4. Every product is by a power of two, hence exact, so that fusing a multiply
// into an add changes nothing: every target rounds alike.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mn::kernels {

/// gx and gy of a w x h image (strides in floats; w, h >= 1).
void sobel_pair(const float* image, std::ptrdiff_t stride, int w, int h, float* gx, float* gy,
                std::ptrdiff_t out_stride);
void sobel_pair_reference(const float* image, std::ptrdiff_t stride, int w, int h, float* gx, float* gy,
                          std::ptrdiff_t out_stride);

/// The Highway target sobel_pair dispatches to on this CPU (for tests).
std::int64_t sobel_target();

}  // namespace mn::kernels
