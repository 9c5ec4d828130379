// SPDX-License-Identifier: Apache-2.0
// Hostile strides for every plane of every pixel format: 1 MiB and PTRDIFF_MAX, on
// plane 0 and on NV12's separate UV plane, refused with kInvalidArgument and a reason
// before any kernel reads a byte (the buffers here are small: a kernel that ran would
// read far outside them).
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "core/pixel_format.h"

namespace mn {
namespace {

constexpr int kW = 64, kH = 48;
constexpr std::ptrdiff_t kMiB = std::ptrdiff_t{1} << 20;

struct Buffers {
  std::vector<std::uint8_t> in = std::vector<std::uint8_t>(kW * kH * 3, 128),
                            uv = std::vector<std::uint8_t>(kW * kH / 2, 128);
  std::vector<std::uint8_t> gray = std::vector<std::uint8_t>(kW * kH), rgb = std::vector<std::uint8_t>(kW * kH * 3);
  GrayView g() { return GrayView::packed(gray.data(), kW, kH, 1); }
  RgbView c() { return RgbView::packed(rgb.data(), kW, kH, 3); }
};

FrameView Frame(PixelFormat f, Buffers& b, std::ptrdiff_t stride) {
  FrameView v;
  v.format = f;
  v.data = b.in.data();
  v.width = kW;
  v.height = kH;
  v.stride_bytes = stride;
  v.size_bytes = b.in.size();
  return v;
}

/// Both conversions refuse `v` with `want`, and check_frame says why.
void ExpectRefused(const FrameView& v, Buffers& b, Status want, const std::string& why_part) {
  EXPECT_EQ(convert_frame(v, b.g(), b.c()), want);
  EXPECT_EQ(convert_frame_reference(v, b.g(), b.c()), want);
  const char* why = "";
  EXPECT_EQ(check_frame(v, b.g(), b.c(), &why), want);
  EXPECT_NE(std::string(why).find(why_part), std::string::npos) << why;
  std::cout << "[ figure ] " << pixel_format_str(v.format) << ": " << why << "\n";
}

TEST(PixelFormatHostileStrides, PlaneZeroOfEveryFormat) {
  Buffers b;
  for (PixelFormat f :
       {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kNv12, PixelFormat::kRgb24, PixelFormat::kBgr24}) {
    SCOPED_TRACE(pixel_format_str(f));
    ExpectRefused(Frame(f, b, kMiB), b, Status::kTruncatedFrame, "size_bytes is smaller");
    ExpectRefused(Frame(f, b, PTRDIFF_MAX), b, Status::kInvalidArgument, "overflows");
  }
}

TEST(PixelFormatHostileStrides, SeparateUvPlane) {
  Buffers b;
  FrameView v = Frame(PixelFormat::kNv12, b, kW);
  v.uv_data = b.uv.data();
  v.uv_stride_bytes = kW;
  EXPECT_EQ(convert_frame(v, b.g(), b.c()), Status::kOk);  // the sane layout
  v.uv_stride_bytes = kMiB;
  ExpectRefused(v, b, Status::kInvalidArgument, "UV plane larger than twice plane 0");
  v.uv_stride_bytes = PTRDIFF_MAX;
  ExpectRefused(v, b, Status::kInvalidArgument, "UV stride overflows");
  // With the UV plane's size given, it is checked against that instead.
  v.uv_size_bytes = b.uv.size();
  v.uv_stride_bytes = kMiB;
  ExpectRefused(v, b, Status::kTruncatedFrame, "UV plane is smaller than its stride needs");
  v.uv_stride_bytes = kW + 1;  // one byte of padding needs (kH / 2 - 1) more bytes
  ExpectRefused(v, b, Status::kTruncatedFrame, "UV plane is smaller");
  v.uv_stride_bytes = kW;
  EXPECT_EQ(convert_frame(v, b.g(), b.c()), Status::kOk);
}

}  // namespace
}  // namespace mn
