// SPDX-License-Identifier: Apache-2.0
// The Sobel pair's per-pixel pieces (see sobel.h), shared by the reference and by the
// ends of the SIMD rows, so that both compute exactly the same thing there.
#pragma once

#include <algorithm>
#include <cstddef>

namespace mn::kernels::scalar {

// Row filters at x of a row w wide, its ends replicated.
inline float row_difference(const float* in, int x, int w) {
  return in[std::min(x + 1, w - 1)] - in[std::max(x - 1, 0)];
}
inline float row_smoothing(const float* in, int x, int w) {
  return (in[std::max(x - 1, 0)] + in[std::min(x + 1, w - 1)]) * 0.125f + in[x] * 0.25f;
}
// Column filters of three row-filtered rows (above, here, below).
inline float column_smoothing(float up, float here, float down) { return (up + down) * 0.125f + here * 0.25f; }
inline float column_difference(float up, float down) { return down - up; }

}  // namespace mn::kernels::scalar
