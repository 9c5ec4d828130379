// SPDX-License-Identifier: Apache-2.0
// Camera pixel formats and their conversion into the internal planes: one 8-bit
// gray plane (what tracking and motion estimation read) and one interleaved RGB
// plane (what the colour term of Eq. 6 and the link textures read).
//
// convert_frame() runs the Highway kernel for the best target this CPU supports;
// convert_frame_reference() is the plain scalar definition that every SIMD target
// must match bit for bit (tests/unit/core/pixel_format_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include "core/image.h"
#include "core/status.h"

namespace mn {

enum class PixelFormat {
  kGrey,   // 8-bit luma, full range
  kYuyv,   // packed 4:2:2, Y0 U Y1 V, BT.601 limited range; width must be even
  kNv12,   // planar Y + interleaved UV at half resolution, BT.601 limited range; width and height even
  kRgb24,  // packed R G B
  kBgr24,  // packed B G R (OpenCV's and many USB cameras' order)
  kCount
};

/// "GREY", "YUYV", "NV12", "RGB24", "BGR24"; never null.
const char* pixel_format_str(PixelFormat f);

/// A camera frame as it arrives. `data` is plane 0 with `stride_bytes` per row. For
/// NV12, `uv_data`/`uv_stride_bytes` is the UV plane; when `uv_data` is null the UV
/// plane is taken to follow plane 0 directly (data + stride_bytes * height), as in a
/// single V4L2 buffer. `size_bytes` is how many bytes the buffer really holds
/// (V4L2 bytesused), checked against what the format needs; `uv_size_bytes` what a
/// separate UV plane holds, 0 when unknown (then the UV plane may not be larger than
/// twice plane 0: a real NV12 UV plane is half of it).
struct FrameView {
  PixelFormat format = PixelFormat::kGrey;
  const std::uint8_t* data = nullptr;
  int width = 0;
  int height = 0;
  std::ptrdiff_t stride_bytes = 0;
  const std::uint8_t* uv_data = nullptr;
  std::ptrdiff_t uv_stride_bytes = 0;
  std::size_t size_bytes = 0;
  std::size_t uv_size_bytes = 0;
};

/// The fewest bytes a single contiguous buffer of this format, size and stride must
/// hold (the last row need not be padded). 0 when the arguments are invalid.
std::size_t frame_bytes_needed(PixelFormat f, int width, int height, std::ptrdiff_t stride_bytes);

/// Converts `src` into `gray` (channels 1) and, unless `rgb.data` is null, `rgb`
/// (channels 3, R G B). Both outputs must be src.width x src.height. Returns
/// kInvalidArgument / kUnsupportedFormat / kTruncatedFrame / kSizeMismatch without
/// writing anything when the input is unusable. Never allocates. Thread-safe.
///
/// Definitions (all integer, so every target agrees exactly):
///   RGB/BGR/GREY -> gray: (77 R + 150 G + 29 B + 128) >> 8; GREY -> rgb: (g, g, g).
///   YUV (BT.601 limited range) with C = Y - 16, D = U - 128, E = V - 128:
///     R = clamp((298 C + 409 E + 128) >> 8), G = clamp((298 C - 100 D - 208 E + 128) >> 8),
///     B = clamp((298 C + 516 D + 128) >> 8), gray = clamp((298 C + 128) >> 8);
///   clamp to [0, 255]; >> is an arithmetic shift. YUYV shares U, V across each pixel
///   pair; NV12 across each 2x2 block.
Status convert_frame(const FrameView& src, GrayView gray, RgbView rgb);

/// The checks convert_frame runs before any kernel, with what is wrong in *why (a static
/// string, left alone when kOk; `why` may be null): a caller can report a refused
/// frame's reason without a second set of checks. Never allocates.
Status check_frame(const FrameView& src, const GrayView& gray, const RgbView& rgb, const char** why);

/// The scalar reference with the same contract.
Status convert_frame_reference(const FrameView& src, GrayView gray, RgbView rgb);

/// Test hook: the Highway target (one HWY_* bit, e.g. HWY_AVX2; name it with
/// hwy::TargetName) that convert_frame() dispatches to right now. Tests set a target
/// with hwy::SetSupportedTargetsForTest and check here that it is the one that runs.
std::int64_t convert_frame_target();

}  // namespace mn
