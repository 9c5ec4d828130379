// SPDX-License-Identifier: Apache-2.0
// The scalar reference of the Sobel pair (see sobel.h).
#include <algorithm>
#include <vector>

#include "kernels/sobel.h"
#include "kernels/sobel_scalar.h"

namespace mn::kernels {

void sobel_pair_reference(const float* image, std::ptrdiff_t stride, int w, int h, float* gx, float* gy,
                          std::ptrdiff_t out_stride) {
  std::vector<float> diff(static_cast<std::size_t>(w) * h), smooth(static_cast<std::size_t>(w) * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      diff[static_cast<std::size_t>(y) * w + x] = scalar::row_difference(image + y * stride, x, w);
      smooth[static_cast<std::size_t>(y) * w + x] = scalar::row_smoothing(image + y * stride, x, w);
    }
  for (int y = 0; y < h; ++y) {
    const std::size_t up = static_cast<std::size_t>(std::max(y - 1, 0)) * w, here = static_cast<std::size_t>(y) * w,
                      down = static_cast<std::size_t>(std::min(y + 1, h - 1)) * w;
    for (int x = 0; x < w; ++x) {
      gx[y * out_stride + x] = scalar::column_smoothing(diff[up + x], diff[here + x], diff[down + x]);
      gy[y * out_stride + x] = scalar::column_difference(smooth[up + x], smooth[down + x]);
    }
  }
}

}  // namespace mn::kernels
