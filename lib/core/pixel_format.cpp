// SPDX-License-Identifier: Apache-2.0
// Pixel-format names, frame sizes, and the argument checks that convert_frame() and
// convert_frame_reference() share, so both paths accept and reject exactly the same input.
//
// Choices where pixel_format.h leaves room:
// - Checks run in this order and the first failure is returned: unknown format, null
//   src.data or gray.data, width/height <= 0 -> kInvalidArgument; wrong channel count
//   (gray 1, rgb 3) -> kInvalidArgument; output width/height != src -> kSizeMismatch;
//   YUYV odd width, NV12 odd width or height -> kUnsupportedFormat; any stride smaller
//   than its row (negative strides included) -> kInvalidArgument; size_bytes too small
//   -> kTruncatedFrame.
// - NV12 with uv_data == nullptr: the UV plane starts at data + stride_bytes * height
//   and has stride_bytes too (one V4L2 buffer); uv_stride_bytes is ignored and
//   size_bytes must cover both planes. With a separate uv_data, size_bytes is checked
//   against plane 0 alone (FrameView carries one size); the caller vouches for the UV
//   plane's uv_stride_bytes * (height / 2 - 1) + width bytes.
// - Outputs must not overlap the input or each other; that is not checked.
#include "core/pixel_format.h"

#include <cstdint>

namespace mn {
namespace detail {

Status check_conversion(const FrameView& src, const GrayView& gray, const RgbView& rgb);
// Defined in pixel_format_hwy.cpp: runs the Highway kernel HWY_DYNAMIC_DISPATCH picks.
void convert_frame_hwy(const FrameView& src, const GrayView& gray, const RgbView& rgb);

}  // namespace detail

namespace {

bool format_known(PixelFormat f) {
  const int i = static_cast<int>(f);
  return i >= 0 && i < static_cast<int>(PixelFormat::kCount);
}

// Bytes of one row of plane 0.
std::ptrdiff_t row_bytes(PixelFormat f, int width) {
  const std::ptrdiff_t w = width;
  switch (f) {
    case PixelFormat::kYuyv: return 2 * w;
    case PixelFormat::kRgb24:
    case PixelFormat::kBgr24: return 3 * w;
    default:  // GREY, and NV12's Y plane
      return w;
  }
}

bool size_supported(PixelFormat f, int width, int height) {
  if (f == PixelFormat::kYuyv) return width % 2 == 0;
  if (f == PixelFormat::kNv12) return width % 2 == 0 && height % 2 == 0;
  return true;
}

}  // namespace

const char* pixel_format_str(PixelFormat f) {
  switch (f) {
    case PixelFormat::kGrey: return "GREY";
    case PixelFormat::kYuyv: return "YUYV";
    case PixelFormat::kNv12: return "NV12";
    case PixelFormat::kRgb24: return "RGB24";
    case PixelFormat::kBgr24: return "BGR24";
    case PixelFormat::kCount: break;
  }
  return "unknown";
}

std::size_t frame_bytes_needed(PixelFormat f, int width, int height, std::ptrdiff_t stride_bytes) {
  if (!format_known(f) || width <= 0 || height <= 0 || !size_supported(f, width, height)) return 0;
  const std::ptrdiff_t row = row_bytes(f, width);
  if (stride_bytes < row) return 0;
  // Every row but the very last one (NV12: the last UV row) is a full stride.
  std::size_t full_rows = static_cast<std::size_t>(height) - 1;
  if (f == PixelFormat::kNv12) full_rows += static_cast<std::size_t>(height) / 2;
  const std::size_t stride = static_cast<std::size_t>(stride_bytes);
  if (full_rows != 0 && stride > (SIZE_MAX - static_cast<std::size_t>(row)) / full_rows) return 0;
  return stride * full_rows + static_cast<std::size_t>(row);
}

namespace detail {

Status check_conversion(const FrameView& src, const GrayView& gray, const RgbView& rgb) {
  if (!format_known(src.format)) return Status::kInvalidArgument;
  if (src.data == nullptr || gray.data == nullptr) return Status::kInvalidArgument;
  if (src.width <= 0 || src.height <= 0) return Status::kInvalidArgument;

  const bool want_rgb = rgb.data != nullptr;
  if (gray.channels != 1 || (want_rgb && rgb.channels != 3)) return Status::kInvalidArgument;
  if (gray.width != src.width || gray.height != src.height) return Status::kSizeMismatch;
  if (want_rgb && (rgb.width != src.width || rgb.height != src.height)) return Status::kSizeMismatch;

  if (!size_supported(src.format, src.width, src.height)) return Status::kUnsupportedFormat;

  const std::ptrdiff_t w = src.width;
  if (src.stride_bytes < row_bytes(src.format, src.width)) return Status::kInvalidArgument;
  if (gray.stride_bytes < w) return Status::kInvalidArgument;
  if (want_rgb && rgb.stride_bytes < 3 * w) return Status::kInvalidArgument;
  const bool separate_uv = src.format == PixelFormat::kNv12 && src.uv_data != nullptr;
  if (separate_uv && src.uv_stride_bytes < w) return Status::kInvalidArgument;

  // A separate UV plane is not in size_bytes: check plane 0 alone (a GREY plane).
  const std::size_t needed = separate_uv
                                 ? frame_bytes_needed(PixelFormat::kGrey, src.width, src.height, src.stride_bytes)
                                 : frame_bytes_needed(src.format, src.width, src.height, src.stride_bytes);
  if (needed == 0) return Status::kInvalidArgument;  // only when the size overflows size_t
  if (src.size_bytes < needed) return Status::kTruncatedFrame;
  return Status::kOk;
}

}  // namespace detail

Status convert_frame(const FrameView& src, GrayView gray, RgbView rgb) {
  const Status status = detail::check_conversion(src, gray, rgb);
  if (status != Status::kOk) return status;
  detail::convert_frame_hwy(src, gray, rgb);
  return Status::kOk;
}

}  // namespace mn
