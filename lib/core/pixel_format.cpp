// SPDX-License-Identifier: Apache-2.0
// Pixel-format names, frame sizes, and the argument checks that convert_frame() and
// convert_frame_reference() share, so both paths accept and reject exactly the same input.
//
// Choices where pixel_format.h leaves room:
// - Checks run in this order and the first failure is returned: unknown format, null
//   src.data or gray.data, width/height <= 0 -> kInvalidArgument; wrong channel count
//   (gray 1, rgb 3) -> kInvalidArgument; output width/height != src -> kSizeMismatch;
//   YUYV odd width, NV12 odd width or height -> kUnsupportedFormat; any stride smaller
//   than its row (negative strides included) -> kInvalidArgument; a stride whose plane
//   size overflows -> kInvalidArgument; size_bytes too small -> kTruncatedFrame; then a
//   separate UV plane's own checks (check_uv_plane).
// - NV12 with uv_data == nullptr: the UV plane starts at data + stride_bytes * height
//   and has stride_bytes too (one V4L2 buffer); uv_stride_bytes is ignored and
//   size_bytes must cover both planes. With a separate uv_data, size_bytes is checked
//   against plane 0 alone; the UV plane's uv_stride_bytes * (height / 2 - 1) + width
//   bytes must not overflow and must fit uv_size_bytes, or, when that is 0 (the C API
//   carries no UV size), must not exceed twice plane 0's bytes.
// - Outputs must not overlap the input or each other; that is not checked.
#include "core/pixel_format.h"

#include <algorithm>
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

namespace {

/// The bytes a separate UV plane reaches from uv_data (rows of uv_stride_bytes, the last
/// one `width` bytes), or 0 when that overflows.
std::size_t uv_extent(const FrameView& src) {
  const std::size_t rows = static_cast<std::size_t>(src.height) / 2 - 1;
  const std::size_t stride = static_cast<std::size_t>(src.uv_stride_bytes);
  const std::size_t w = static_cast<std::size_t>(src.width);
  if (rows != 0 && stride > (SIZE_MAX - w) / rows) return 0;
  return stride * rows + w;
}

/// A separate UV plane's checks, after plane 0's.
Status check_uv_plane(const FrameView& src, std::size_t plane0_needed, const char** why) {
  auto refuse = [why](Status s, const char* msg) {
    if (why) *why = msg;
    return s;
  };
  if (src.uv_stride_bytes < src.width) return refuse(Status::kInvalidArgument, "UV stride is smaller than a UV row");
  const std::size_t extent = uv_extent(src);
  if (extent == 0) return refuse(Status::kInvalidArgument, "UV stride overflows the UV plane's size");
  if (src.uv_size_bytes != 0)
    return extent > src.uv_size_bytes ? refuse(Status::kTruncatedFrame, "UV plane is smaller than its stride needs")
                                      : Status::kOk;
  // No size given: NV12's UV plane is half of plane 0, whose size is known; twice plane
  // 0 leaves room for any padding of the UV rows and still refuses a hostile stride.
  if (extent - std::min(extent, plane0_needed) > plane0_needed)
    return refuse(Status::kInvalidArgument,
                  "UV stride makes the UV plane larger than twice plane 0 (uv_size_bytes unset)");
  return Status::kOk;
}

}  // namespace

Status check_frame(const FrameView& src, const GrayView& gray, const RgbView& rgb, const char** why) {
  auto refuse = [why](Status s, const char* msg) {
    if (why) *why = msg;
    return s;
  };
  if (!format_known(src.format)) return refuse(Status::kInvalidArgument, "unknown pixel format");
  if (src.data == nullptr || gray.data == nullptr) return refuse(Status::kInvalidArgument, "null data");
  if (src.width <= 0 || src.height <= 0) return refuse(Status::kInvalidArgument, "width or height not positive");
  const bool want_rgb = rgb.data != nullptr;
  if (gray.channels != 1 || (want_rgb && rgb.channels != 3))
    return refuse(Status::kInvalidArgument, "output channel count is wrong");
  if (gray.width != src.width || gray.height != src.height ||
      (want_rgb && (rgb.width != src.width || rgb.height != src.height)))
    return refuse(Status::kSizeMismatch, "output size differs from the frame's");
  if (!size_supported(src.format, src.width, src.height))
    return refuse(Status::kUnsupportedFormat, "width or height not even, as the format needs");
  const std::ptrdiff_t w = src.width;
  if (src.stride_bytes < row_bytes(src.format, src.width))
    return refuse(Status::kInvalidArgument, "stride is smaller than a row");
  if (gray.stride_bytes < w || (want_rgb && rgb.stride_bytes < 3 * w))
    return refuse(Status::kInvalidArgument, "output stride is smaller than a row");
  const bool separate_uv = src.format == PixelFormat::kNv12 && src.uv_data != nullptr;
  if (separate_uv && src.uv_stride_bytes < w)
    return refuse(Status::kInvalidArgument, "UV stride is smaller than a UV row");
  // A separate UV plane is not in size_bytes: check plane 0 alone (a GREY plane).
  const std::size_t needed = separate_uv
                                 ? frame_bytes_needed(PixelFormat::kGrey, src.width, src.height, src.stride_bytes)
                                 : frame_bytes_needed(src.format, src.width, src.height, src.stride_bytes);
  if (needed == 0) return refuse(Status::kInvalidArgument, "stride overflows the frame's size");
  if (src.size_bytes < needed) return refuse(Status::kTruncatedFrame, "size_bytes is smaller than the frame needs");
  return separate_uv ? check_uv_plane(src, needed, why) : Status::kOk;
}

namespace detail {

Status check_conversion(const FrameView& src, const GrayView& gray, const RgbView& rgb) {
  return check_frame(src, gray, rgb, nullptr);
}

}  // namespace detail

Status convert_frame(const FrameView& src, GrayView gray, RgbView rgb) {
  const Status status = detail::check_conversion(src, gray, rgb);
  if (status != Status::kOk) return status;
  detail::convert_frame_hwy(src, gray, rgb);
  return Status::kOk;
}

}  // namespace mn
