// SPDX-License-Identifier: Apache-2.0
// Non-owning, stride-aware image views: the one way pixels are passed between stages.
//
// A view never allocates or frees; whoever made the buffer (the arena, a capture
// buffer, a cv::Mat in a tool) owns it and must outlive the view. Strides are in
// bytes so that views onto driver buffers with padded lines (V4L2 bytesperline)
// and onto sub-rectangles work without copying.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>

namespace mn {

/// A view of `height` rows of `width` pixels, each pixel `channels` values of T,
/// rows `stride_bytes` apart. Interleaved channels (RGB24 is channels = 3).
template <typename T>
struct ImageView {
  T* data = nullptr;
  int width = 0;
  int height = 0;
  int channels = 1;
  std::ptrdiff_t stride_bytes = 0;

  ImageView() = default;
  ImageView(T* d, int w, int h, int c, std::ptrdiff_t stride)
      : data(d), width(w), height(h), channels(c), stride_bytes(stride) {}

  /// A tightly packed view (stride = width * channels * sizeof(T)).
  static ImageView packed(T* d, int w, int h, int c = 1) {
    return ImageView(d, w, h, c, static_cast<std::ptrdiff_t>(w) * c * static_cast<std::ptrdiff_t>(sizeof(T)));
  }

  bool empty() const { return data == nullptr || width <= 0 || height <= 0; }

  T* row(int y) const {
    using Byte = std::conditional_t<std::is_const_v<T>, const unsigned char, unsigned char>;
    return reinterpret_cast<T*>(reinterpret_cast<Byte*>(data) + static_cast<std::ptrdiff_t>(y) * stride_bytes);
  }
  T& at(int x, int y, int c = 0) const { return row(y)[static_cast<std::ptrdiff_t>(x) * channels + c]; }

  /// The sub-rectangle [x, x+w) x [y, y+h); the caller keeps it inside the image.
  ImageView sub(int x, int y, int w, int h) const {
    return ImageView(row(y) + static_cast<std::ptrdiff_t>(x) * channels, w, h, channels, stride_bytes);
  }

  /// The read-only form of this view.
  operator ImageView<const T>() const { return ImageView<const T>(data, width, height, channels, stride_bytes); }
};

using GrayView = ImageView<std::uint8_t>;
using ConstGrayView = ImageView<const std::uint8_t>;
using RgbView = ImageView<std::uint8_t>;  // channels == 3, R G B order
using ConstRgbView = ImageView<const std::uint8_t>;
using FloatView = ImageView<float>;
using ConstFloatView = ImageView<const float>;

}  // namespace mn
