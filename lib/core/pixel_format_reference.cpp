// SPDX-License-Identifier: Apache-2.0
// convert_frame_reference(): the plain scalar definition of every conversion, written
// to read like the formulas in pixel_format.h. The Highway kernels must match it bit
// for bit; it is never the fast path.
#include <cstdint>

#include "core/pixel_format.h"

namespace mn {
namespace detail {

// Defined in pixel_format.cpp: the checks both conversion paths share.
Status check_conversion(const FrameView& src, const GrayView& gray, const RgbView& rgb);

}  // namespace detail

namespace {

// C++17 leaves >> of a negative value implementation-defined; the formulas need the
// arithmetic (flooring) shift that every compiler we build with performs.
static_assert((-1 >> 1) == -1 && (-257 >> 8) == -2, "arithmetic right shift required");

std::uint8_t clamp_u8(int v) { return static_cast<std::uint8_t>(v < 0 ? 0 : (v > 255 ? 255 : v)); }

std::uint8_t luma_of_rgb(int r, int g, int b) {
  return static_cast<std::uint8_t>((77 * r + 150 * g + 29 * b + 128) >> 8);
}

// One BT.601 limited-range pixel; rgb may be null.
void yuv_pixel(int y, int u, int v, std::uint8_t* gray, std::uint8_t* rgb) {
  const int c = y - 16;
  const int d = u - 128;
  const int e = v - 128;
  *gray = clamp_u8((298 * c + 128) >> 8);
  if (rgb == nullptr) return;
  rgb[0] = clamp_u8((298 * c + 409 * e + 128) >> 8);
  rgb[1] = clamp_u8((298 * c - 100 * d - 208 * e + 128) >> 8);
  rgb[2] = clamp_u8((298 * c + 516 * d + 128) >> 8);
}

const std::uint8_t* src_row(const std::uint8_t* base, std::ptrdiff_t stride, int y) { return base + stride * y; }

}  // namespace

Status convert_frame_reference(const FrameView& src, GrayView gray, RgbView rgb) {
  const Status status = detail::check_conversion(src, gray, rgb);
  if (status != Status::kOk) return status;

  const bool want_rgb = rgb.data != nullptr;
  // NV12's UV plane: separate, or right after plane 0 with the same stride.
  const std::uint8_t* uv = src.uv_data != nullptr ? src.uv_data : src.data + src.stride_bytes * src.height;
  const std::ptrdiff_t uv_stride = src.uv_data != nullptr ? src.uv_stride_bytes : src.stride_bytes;

  for (int y = 0; y < src.height; ++y) {
    const std::uint8_t* in = src_row(src.data, src.stride_bytes, y);
    std::uint8_t* g = gray.row(y);
    std::uint8_t* out = want_rgb ? rgb.row(y) : nullptr;
    for (int x = 0; x < src.width; ++x) {
      std::uint8_t* px = want_rgb ? out + 3 * x : nullptr;
      switch (src.format) {
        case PixelFormat::kGrey:
          g[x] = in[x];
          if (px != nullptr) px[0] = px[1] = px[2] = in[x];
          break;
        case PixelFormat::kRgb24:
        case PixelFormat::kBgr24: {
          const std::uint8_t* p = in + 3 * x;
          const bool bgr = src.format == PixelFormat::kBgr24;
          const int r = bgr ? p[2] : p[0];
          const int gr = p[1];
          const int b = bgr ? p[0] : p[2];
          g[x] = luma_of_rgb(r, gr, b);
          if (px != nullptr) {
            px[0] = static_cast<std::uint8_t>(r);
            px[1] = static_cast<std::uint8_t>(gr);
            px[2] = static_cast<std::uint8_t>(b);
          }
          break;
        }
        case PixelFormat::kYuyv: {
          const std::uint8_t* pair = in + 4 * (x / 2);  // Y0 U Y1 V
          yuv_pixel(in[2 * x], pair[1], pair[3], &g[x], px);
          break;
        }
        case PixelFormat::kNv12: {
          const std::uint8_t* uv_pair = src_row(uv, uv_stride, y / 2) + 2 * (x / 2);  // U V
          yuv_pixel(in[x], uv_pair[0], uv_pair[1], &g[x], px);
          break;
        }
        case PixelFormat::kCount: return Status::kInvalidArgument;  // unreachable: check_conversion rejects it
      }
    }
  }
  return Status::kOk;
}

}  // namespace mn
