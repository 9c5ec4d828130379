// SPDX-License-Identifier: Apache-2.0
// Pixel-format conversion: the scalar reference against values worked out by hand from
// the formulas in pixel_format.h; every compiled Highway target that this CPU runs
// against the reference, byte for byte, over many widths (vector tails), unaligned
// starts and padded strides; every error path; and gray-only conversion.
#include "core/pixel_format.h"

#include <gtest/gtest.h>
#include <hwy/highway.h>
#include <hwy/targets.h>
#include <hwy/tests/hwy_gtest.h>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "../expect_targets.h"

namespace mn {
namespace {

using Bytes = std::vector<std::uint8_t>;

int bytes_per_pixel(PixelFormat f) {
  switch (f) {
    case PixelFormat::kYuyv: return 2;
    case PixelFormat::kRgb24:
    case PixelFormat::kBgr24: return 3;
    default: return 1;
  }
}

// An output image in a buffer that holds `offset` bytes before the first pixel and
// `pad` bytes after each row but the last, all set to `fill`; the buffer ends right
// after the last pixel so that AddressSanitizer sees a write past it.
struct OutPlane {
  Bytes bytes;
  std::size_t offset = 0;
  std::ptrdiff_t stride = 0;
  int width = 0;
  int height = 0;
  int channels = 1;
  std::uint8_t fill = 0;

  OutPlane(int w, int h, int c, std::size_t off, std::size_t pad, std::uint8_t f)
      : offset(off), stride(static_cast<std::ptrdiff_t>(w * c + pad)), width(w), height(h), channels(c), fill(f) {
    bytes.assign(off + static_cast<std::size_t>(stride) * (h - 1) + static_cast<std::size_t>(w * c), f);
  }
  ImageView<std::uint8_t> view() {
    return ImageView<std::uint8_t>(bytes.data() + offset, width, height, channels, stride);
  }
  std::uint8_t at(int x, int y, int c) const { return bytes[offset + stride * y + x * channels + c]; }
  bool untouched() const {
    for (std::uint8_t b : bytes) {
      if (b != fill) return false;
    }
    return true;
  }
};

// The bytes of `plane` outside its pixels (before the first, row padding) that differ
// from its fill value.
testing::AssertionResult padding_untouched(const OutPlane& p) {
  for (std::size_t i = 0; i < p.bytes.size(); ++i) {
    const bool before = i < p.offset;
    const std::size_t in_row = before ? 0 : (i - p.offset) % static_cast<std::size_t>(p.stride);
    const bool padding = before || in_row >= static_cast<std::size_t>(p.width * p.channels);
    if (padding && p.bytes[i] != p.fill) {
      return testing::AssertionFailure() << "byte " << i << " outside the image was written (" << int(p.bytes[i])
                                         << ")";
    }
  }
  return testing::AssertionSuccess();
}

// The pixels of `a` and `b` (filled with different values before the conversion, so a
// pixel one side never wrote shows up) are equal.
testing::AssertionResult same_pixels(const OutPlane& a, const OutPlane& b) {
  for (int y = 0; y < a.height; ++y) {
    for (int x = 0; x < a.width; ++x) {
      for (int c = 0; c < a.channels; ++c) {
        if (a.at(x, y, c) != b.at(x, y, c)) {
          return testing::AssertionFailure() << "pixel (" << x << ", " << y << ") channel " << c << ": "
                                             << int(a.at(x, y, c)) << " vs reference " << int(b.at(x, y, c));
        }
      }
    }
  }
  return testing::AssertionSuccess();
}

// A camera frame in buffers no larger than the format needs (plus `offset` bytes
// before the first pixel), so AddressSanitizer sees a read past the end.
struct Frame {
  Bytes bytes;
  Bytes uv_bytes;  // NV12 with a separate UV plane
  FrameView view;
};

enum class UvLayout { kContiguous, kSeparate };

// Random bytes, a quarter of them from the values where the formulas clamp or turn.
void fill_random(Bytes& b, std::mt19937& rng) {
  static constexpr std::uint8_t kEdges[] = {0, 1, 15, 16, 17, 127, 128, 129, 234, 235, 236, 239, 240, 254, 255};
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> edge(0, sizeof(kEdges) - 1);
  for (auto& v : b) v = (byte(rng) % 4 == 0) ? kEdges[edge(rng)] : static_cast<std::uint8_t>(byte(rng));
}

Frame make_frame(PixelFormat f, int w, int h, std::size_t offset, std::size_t pad, UvLayout uv, std::mt19937& rng) {
  Frame fr;
  const std::ptrdiff_t stride = static_cast<std::ptrdiff_t>(w * bytes_per_pixel(f) + pad);
  const bool separate = f == PixelFormat::kNv12 && uv == UvLayout::kSeparate;
  const std::size_t needed = frame_bytes_needed(separate ? PixelFormat::kGrey : f, w, h, stride);
  fr.bytes.resize(offset + needed);
  fill_random(fr.bytes, rng);
  fr.view.format = f;
  fr.view.data = fr.bytes.data() + offset;
  fr.view.width = w;
  fr.view.height = h;
  fr.view.stride_bytes = stride;
  fr.view.size_bytes = needed;
  if (separate) {
    const std::size_t uv_offset = (offset + 1) % 4;
    const std::ptrdiff_t uv_stride = static_cast<std::ptrdiff_t>(w + (pad + 3) % 8);
    fr.uv_bytes.resize(uv_offset + static_cast<std::size_t>(uv_stride) * (h / 2 - 1) + static_cast<std::size_t>(w));
    fill_random(fr.uv_bytes, rng);
    fr.view.uv_data = fr.uv_bytes.data() + uv_offset;
    fr.view.uv_stride_bytes = uv_stride;
  }
  return fr;
}

// A frame built from given plane-0 rows, tightly packed.
FrameView frame_of(PixelFormat f, const Bytes& bytes, int w, int h) {
  FrameView v;
  v.format = f;
  v.data = bytes.data();
  v.width = w;
  v.height = h;
  v.stride_bytes = w * bytes_per_pixel(f);
  v.size_bytes = bytes.size();
  return v;
}

struct Converted {
  Bytes gray;
  Bytes rgb;
};

using ConvertFn = Status (*)(const FrameView&, GrayView, RgbView);

Converted convert_packed(ConvertFn fn, const FrameView& src) {
  Converted out;
  out.gray.assign(static_cast<std::size_t>(src.width * src.height), 0xEE);
  out.rgb.assign(static_cast<std::size_t>(src.width * src.height * 3), 0xEE);
  const Status s = fn(src, GrayView::packed(out.gray.data(), src.width, src.height, 1),
                      RgbView::packed(out.rgb.data(), src.width, src.height, 3));
  EXPECT_EQ(s, Status::kOk);
  return out;
}

// Both entry points, so hand-worked values pin the fast path too.
struct Impl {
  const char* name;
  ConvertFn fn;
};
const Impl kImpls[] = {{"reference", &convert_frame_reference}, {"convert_frame", &convert_frame}};

// ------------------------------------------------------------------ names and sizes

TEST(PixelFormat, Names) {
  EXPECT_STREQ(pixel_format_str(PixelFormat::kGrey), "GREY");
  EXPECT_STREQ(pixel_format_str(PixelFormat::kYuyv), "YUYV");
  EXPECT_STREQ(pixel_format_str(PixelFormat::kNv12), "NV12");
  EXPECT_STREQ(pixel_format_str(PixelFormat::kRgb24), "RGB24");
  EXPECT_STREQ(pixel_format_str(PixelFormat::kBgr24), "BGR24");
  EXPECT_NE(pixel_format_str(PixelFormat::kCount), nullptr);
  EXPECT_NE(pixel_format_str(static_cast<PixelFormat>(-1)), nullptr);
}

TEST(PixelFormat, FrameBytesNeeded) {
  // (height - 1) full strides, then one unpadded row.
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, 3, 4), 12u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, 3, 6), 16u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kYuyv, 4, 3, 8), 24u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kYuyv, 4, 3, 10), 28u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kRgb24, 5, 2, 15), 30u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kBgr24, 5, 2, 16), 31u);
  // NV12: the Y plane, then height / 2 UV rows of `width` bytes at the same stride.
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kNv12, 4, 2, 4), 12u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kNv12, 4, 2, 6), 16u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kNv12, 640, 480, 640), 640u * 480u * 3u / 2u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kYuyv, 640, 480, 1280), 640u * 480u * 2u);

  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 0, 3, 4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, 0, 4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, -1, 4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kRgb24, 4, 3, 11), 0u);  // stride < row
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, 3, -4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kYuyv, 3, 2, 6), 0u);  // odd width
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kNv12, 3, 2, 4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kNv12, 4, 3, 4), 0u);  // odd height
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kCount, 4, 3, 4), 0u);
  EXPECT_EQ(frame_bytes_needed(PixelFormat::kGrey, 4, 3, PTRDIFF_MAX), 0u);  // overflows size_t
}

// ------------------------------------------------------------------ hand-worked values

TEST(PixelFormatValues, Grey) {
  const Bytes in = {0, 77, 255, 16};
  for (const Impl& impl : kImpls) {
    SCOPED_TRACE(impl.name);
    const Converted out = convert_packed(impl.fn, frame_of(PixelFormat::kGrey, in, 2, 2));
    EXPECT_EQ(out.gray, in);
    EXPECT_EQ(out.rgb, (Bytes{0, 0, 0, 77, 77, 77, 255, 255, 255, 16, 16, 16}));
  }
}

TEST(PixelFormatValues, Rgb24AndBgr24) {
  // gray = (77 R + 150 G + 29 B + 128) >> 8:
  //   white 65408 >> 8 = 255; red 19763 >> 8 = 77; green 38378 >> 8 = 149;
  //   blue 7523 >> 8 = 29; (10, 20, 30) 4768 >> 8 = 18; (200, 100, 50) 31878 >> 8 = 124.
  const Bytes rgb = {255, 255, 255, 255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30, 200, 100, 50};
  const Bytes gray = {255, 77, 149, 29, 18, 124};
  Bytes bgr = rgb;
  for (std::size_t i = 0; i < bgr.size(); i += 3) std::swap(bgr[i], bgr[i + 2]);
  for (const Impl& impl : kImpls) {
    SCOPED_TRACE(impl.name);
    const Converted a = convert_packed(impl.fn, frame_of(PixelFormat::kRgb24, rgb, 3, 2));
    EXPECT_EQ(a.gray, gray);
    EXPECT_EQ(a.rgb, rgb);
    const Converted b = convert_packed(impl.fn, frame_of(PixelFormat::kBgr24, bgr, 3, 2));
    EXPECT_EQ(b.gray, gray);
    EXPECT_EQ(b.rgb, rgb);  // always R G B out
  }
}

TEST(PixelFormatValues, Yuyv) {
  // C = Y - 16, D = U - 128, E = V - 128; R = (298 C + 409 E + 128) >> 8,
  // G = (298 C - 100 D - 208 E + 128) >> 8, B = (298 C + 516 D + 128) >> 8,
  // gray = (298 C + 128) >> 8, each clamped to [0, 255].
  const Bytes in = {
      16, 128, 235, 128,  // black; Y 235: 298 * 219 + 128 = 65390 -> 255 (white)
      0, 128, 255, 128,   // Y 0: -4640 >> 8 = -19 -> 0; Y 255: 71350 >> 8 = 278 -> 255
      81, 90, 255, 240,   // C 65 D -38 E 112: R 65306 -> 255, G 2 -> 0, B -110 -> -1 -> 0, gray 76;
                          // C 239: R 117158 -> 255, G 51854 -> 202, B 51742 -> 202
      128, 100, 50, 150,  // C 112 D -28 E 22: R 42502 -> 166, G 31728 -> 123, B 19056 -> 74, gray 130;
                          // C 34: R 19258 -> 75, G 8484 -> 33, B -4188 -> 0, gray 40
      0, 255, 255, 255,   // C -16 D 127 E 127: R 47303 -> 184, G -43756 -> 0, B 60892 -> 237;
                          // C 239: R 123293 -> 255, G 32234 -> 125, B 136882 -> 255
      255, 0, 0, 0,       // C 239 D -128 E -128: R 18998 -> 74, G 110774 -> 255, B 5302 -> 20;
                          // C -16: R -56992 -> 0, G 34784 -> 135, B -70688 -> 0
  };
  const Bytes gray = {0, 255, 0, 255, 76, 255, 130, 40, 0, 255, 255, 0};
  const Bytes rgb = {0,   0,   0,  255, 255, 255, 0,   0, 0,   255, 255, 255, 255, 0,   0,  255, 202, 202,
                     166, 123, 74, 75,  33,  0,   184, 0, 237, 255, 125, 255, 74,  255, 20, 0,   135, 0};
  for (const Impl& impl : kImpls) {
    SCOPED_TRACE(impl.name);
    const Converted out = convert_packed(impl.fn, frame_of(PixelFormat::kYuyv, in, 6, 2));
    EXPECT_EQ(out.gray, gray);
    EXPECT_EQ(out.rgb, rgb);
  }
}

TEST(PixelFormatValues, Nv12) {
  // 4x2: the left 2x2 block has neutral chroma, the right one U 90 V 240.
  const Bytes y_plane = {16, 235, 81,  255,  // row 0
                         0,  255, 128, 50};  // row 1
  const Bytes uv_plane = {128, 128, 90, 240};
  Bytes single = y_plane;  // one V4L2 buffer: UV right after Y, same stride
  single.insert(single.end(), uv_plane.begin(), uv_plane.end());

  // Right block, C 112 and C 34 with D -38 E 112: R 79312 -> 255, G 14008 -> 54, B 13896 -> 54;
  // R 56068 -> 219, G -9236 -> 0, B -9348 -> 0.
  const Bytes gray = {0, 255, 76, 255, 0, 255, 130, 40};
  const Bytes rgb = {0, 0, 0, 255, 255, 255, 255, 0, 0, 255, 202, 202, 0, 0, 0, 255, 255, 255, 255, 54, 54, 219, 0, 0};
  for (const Impl& impl : kImpls) {
    SCOPED_TRACE(impl.name);
    const Converted a = convert_packed(impl.fn, frame_of(PixelFormat::kNv12, single, 4, 2));
    EXPECT_EQ(a.gray, gray);
    EXPECT_EQ(a.rgb, rgb);

    FrameView separate = frame_of(PixelFormat::kNv12, y_plane, 4, 2);
    separate.uv_data = uv_plane.data();
    separate.uv_stride_bytes = 4;
    const Converted b = convert_packed(impl.fn, separate);
    EXPECT_EQ(b.gray, gray);
    EXPECT_EQ(b.rgb, rgb);
  }
}

// ------------------------------------------------------------------ every target vs the reference

const PixelFormat kFormats[] = {PixelFormat::kGrey, PixelFormat::kYuyv, PixelFormat::kNv12, PixelFormat::kRgb24,
                                PixelFormat::kBgr24};

// Widths around vector lengths (16/32/64 bytes and their 16-bit halves) and one large odd one.
std::vector<int> widths_for(PixelFormat f) {
  if (f == PixelFormat::kYuyv || f == PixelFormat::kNv12) return {2, 4, 6, 14, 18, 34, 62, 66, 642};
  return {1, 2, 3, 5, 7, 15, 16, 17, 31, 33, 63, 64, 65, 641};
}
std::vector<int> heights_for(PixelFormat f) {
  if (f == PixelFormat::kNv12) return {2, 6, 10};  // odd numbers of 2-row blocks
  return {1, 3, 5};
}

struct Layout {
  std::size_t offset;  // bytes before the first pixel: unaligned starts
  std::size_t pad;     // bytes after each row
};

// Runs convert_frame (on the target under test) and the reference on `src` into
// outputs with fresh unaligned, padded layouts, and compares.
void expect_matches_reference(const FrameView& src, bool with_rgb, Layout out) {
  const int w = src.width;
  const int h = src.height;
  OutPlane gray_simd(w, h, 1, out.offset, out.pad, 0xA5);
  OutPlane gray_ref(w, h, 1, out.offset, out.pad, 0x5A);
  OutPlane rgb_simd(w, h, 3, (out.offset + 2) % 4, (out.pad + 5) % 8, 0xA5);
  OutPlane rgb_ref(w, h, 3, (out.offset + 2) % 4, (out.pad + 5) % 8, 0x5A);
  const RgbView no_rgb;
  ASSERT_EQ(convert_frame(src, gray_simd.view(), with_rgb ? rgb_simd.view() : no_rgb), Status::kOk);
  ASSERT_EQ(convert_frame_reference(src, gray_ref.view(), with_rgb ? rgb_ref.view() : no_rgb), Status::kOk);
  EXPECT_TRUE(same_pixels(gray_simd, gray_ref)) << "gray";
  EXPECT_TRUE(padding_untouched(gray_simd)) << "gray";
  EXPECT_TRUE(padding_untouched(gray_ref)) << "gray (reference)";
  if (with_rgb) {
    EXPECT_TRUE(same_pixels(rgb_simd, rgb_ref)) << "rgb";
    EXPECT_TRUE(padding_untouched(rgb_simd)) << "rgb";
    EXPECT_TRUE(padding_untouched(rgb_ref)) << "rgb (reference)";
  } else {
    EXPECT_TRUE(rgb_simd.untouched());
  }
}

class PixelFormatSimd : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(PixelFormatSimd);

TEST_P(PixelFormatSimd, DispatchesToTheTargetUnderTest) {
  // Otherwise the tests below could silently run another target (e.g. if the kernel's
  // translation unit were built for different targets than this one).
  EXPECT_EQ(convert_frame_target(), GetParam()) << hwy::TargetName(convert_frame_target());
}

TEST_P(PixelFormatSimd, MatchesReference) {
  ASSERT_EQ(convert_frame_target(), GetParam());
  std::mt19937 rng(1234);
  std::size_t n = 0;
  for (PixelFormat f : kFormats) {
    for (int w : widths_for(f)) {
      for (int h : heights_for(f)) {
        // Tight and packed, then unaligned starts (1..3) with padded strides (1..7).
        const Layout in_layouts[] = {{0, 0}, {1 + n % 3, 1 + (3 * n) % 7}};
        for (const Layout& in : in_layouts) {
          for (UvLayout uv : {UvLayout::kContiguous, UvLayout::kSeparate}) {
            if (uv == UvLayout::kSeparate && f != PixelFormat::kNv12) continue;
            const Frame fr = make_frame(f, w, h, in.offset, in.pad, uv, rng);
            const Layout out = {n % 4, (5 * n) % 8};
            for (bool with_rgb : {true, false}) {
              SCOPED_TRACE(testing::Message() << pixel_format_str(f) << " " << w << "x" << h << " offset " << in.offset
                                              << " pad " << in.pad << (uv == UvLayout::kSeparate ? " separate UV" : "")
                                              << (with_rgb ? " gray+rgb" : " gray only"));
              expect_matches_reference(fr.view, with_rgb, out);
              if (HasFailure()) return;  // one detailed failure beats thousands
            }
            ++n;
          }
        }
      }
    }
  }
}

// Gray-only conversion (rgb.data == nullptr) takes its own kernels: its gray must be
// the gray of a full conversion.
TEST_P(PixelFormatSimd, GrayOnlyEqualsGrayOfFullConversion) {
  std::mt19937 rng(99);
  for (PixelFormat f : kFormats) {
    for (int w : {widths_for(f).front(), widths_for(f)[4], widths_for(f).back()}) {
      const int h = heights_for(f)[1];
      SCOPED_TRACE(testing::Message() << pixel_format_str(f) << " " << w << "x" << h);
      const Frame fr = make_frame(f, w, h, 1, 3, UvLayout::kContiguous, rng);
      Bytes gray_only(static_cast<std::size_t>(w * h), 0);
      ASSERT_EQ(convert_frame(fr.view, GrayView::packed(gray_only.data(), w, h), RgbView()), Status::kOk);
      const Converted full = convert_packed(&convert_frame_reference, fr.view);
      EXPECT_EQ(gray_only, full.gray);
    }
  }
}

// Which targets this build compiled and which of them this CPU ran; fails if the
// kernel has a target the parameterised tests above do not visit.
TEST(PixelFormatTargets, CompiledAndExercised) {
  std::string compiled;
  std::string exercised;
  for (std::int64_t bits = HWY_TARGETS; bits != 0; bits &= bits - 1) {
    compiled += std::string(" ") + hwy::TargetName(bits & -bits);
  }
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) exercised += std::string(" ") + hwy::TargetName(t);
  for (std::int64_t bits = hwy::SupportedTargets(); bits != 0; bits &= bits - 1) {
    const std::int64_t t = bits & -bits;
    hwy::SetSupportedTargetsForTest(t);
    const bool dispatched = convert_frame_target() == t;
    EXPECT_EQ(dispatched, (HWY_TARGETS & t) != 0) << hwy::TargetName(t);
  }
  hwy::SetSupportedTargetsForTest(0);
  std::printf("[ targets  ] compiled:%s\n[ targets  ] exercised on this CPU:%s\n[ targets  ] convert_frame uses: %s\n",
              compiled.c_str(), exercised.c_str(), hwy::TargetName(convert_frame_target()));
  RecordProperty("compiled_targets", compiled);
  RecordProperty("exercised_targets", exercised);
  EXPECT_FALSE(exercised.empty());
  mn::test::expect_exercised_targets(exercised);
}

// ------------------------------------------------------------------ errors

// A valid conversion set up in buffers filled with a marker, which one mutation breaks.
struct ErrorCase {
  const char* what;
  PixelFormat format;
  std::function<void(FrameView&, GrayView&, RgbView&)> mutate;
  Status expected;
};

void expect_rejected(const ErrorCase& c) {
  SCOPED_TRACE(c.what);
  const int w = 6;
  const int h = 4;
  std::mt19937 rng(7);
  for (const Impl& impl : kImpls) {
    SCOPED_TRACE(impl.name);
    Frame fr = make_frame(c.format, w, h, 0, 2, UvLayout::kContiguous, rng);
    OutPlane gray(w, h, 1, 1, 3, 0xC3);
    OutPlane rgb(w, h, 3, 2, 5, 0xC3);
    FrameView src = fr.view;
    GrayView g = gray.view();
    RgbView r = rgb.view();
    c.mutate(src, g, r);
    EXPECT_EQ(impl.fn(src, g, r), c.expected);
    EXPECT_TRUE(gray.untouched());
    EXPECT_TRUE(rgb.untouched());
  }
}

TEST(PixelFormatErrors, EveryErrorReturnsItsStatusAndWritesNothing) {
  using F = PixelFormat;
  using S = Status;
  const ErrorCase cases[] = {
      {"unknown format", F::kRgb24, [](FrameView& s, GrayView&, RgbView&) { s.format = F::kCount; },
       S::kInvalidArgument},
      {"negative format", F::kRgb24, [](FrameView& s, GrayView&, RgbView&) { s.format = static_cast<F>(-1); },
       S::kInvalidArgument},
      {"null src", F::kRgb24, [](FrameView& s, GrayView&, RgbView&) { s.data = nullptr; }, S::kInvalidArgument},
      {"null gray", F::kRgb24, [](FrameView&, GrayView& g, RgbView&) { g.data = nullptr; }, S::kInvalidArgument},
      {"zero width", F::kGrey, [](FrameView& s, GrayView&, RgbView&) { s.width = 0; }, S::kInvalidArgument},
      {"zero height", F::kGrey, [](FrameView& s, GrayView&, RgbView&) { s.height = 0; }, S::kInvalidArgument},
      {"negative width", F::kYuyv, [](FrameView& s, GrayView&, RgbView&) { s.width = -6; }, S::kInvalidArgument},
      {"gray with 3 channels", F::kRgb24, [](FrameView&, GrayView& g, RgbView&) { g.channels = 3; },
       S::kInvalidArgument},
      {"rgb with 1 channel", F::kRgb24, [](FrameView&, GrayView&, RgbView& r) { r.channels = 1; }, S::kInvalidArgument},
      {"gray too wide", F::kRgb24, [](FrameView&, GrayView& g, RgbView&) { g.width += 1; }, S::kSizeMismatch},
      {"gray too short", F::kNv12, [](FrameView&, GrayView& g, RgbView&) { g.height -= 1; }, S::kSizeMismatch},
      {"rgb too narrow", F::kYuyv, [](FrameView&, GrayView&, RgbView& r) { r.width -= 2; }, S::kSizeMismatch},
      {"rgb too tall", F::kGrey, [](FrameView&, GrayView&, RgbView& r) { r.height += 1; }, S::kSizeMismatch},
      {"YUYV odd width", F::kYuyv, [](FrameView& s, GrayView& g, RgbView& r) { s.width = g.width = r.width = 5; },
       S::kUnsupportedFormat},
      {"NV12 odd width", F::kNv12, [](FrameView& s, GrayView& g, RgbView& r) { s.width = g.width = r.width = 5; },
       S::kUnsupportedFormat},
      {"NV12 odd height", F::kNv12, [](FrameView& s, GrayView& g, RgbView& r) { s.height = g.height = r.height = 3; },
       S::kUnsupportedFormat},
      {"src stride < row", F::kRgb24, [](FrameView& s, GrayView&, RgbView&) { s.stride_bytes = 3 * 6 - 1; },
       S::kInvalidArgument},
      {"YUYV stride < row", F::kYuyv, [](FrameView& s, GrayView&, RgbView&) { s.stride_bytes = 2 * 6 - 1; },
       S::kInvalidArgument},
      {"negative src stride", F::kGrey, [](FrameView& s, GrayView&, RgbView&) { s.stride_bytes = -8; },
       S::kInvalidArgument},
      {"gray stride < row", F::kGrey, [](FrameView&, GrayView& g, RgbView&) { g.stride_bytes = 5; },
       S::kInvalidArgument},
      {"rgb stride < row", F::kBgr24, [](FrameView&, GrayView&, RgbView& r) { r.stride_bytes = 17; },
       S::kInvalidArgument},
      {"UV stride < row", F::kNv12,
       [](FrameView& s, GrayView&, RgbView&) {
         s.uv_data = s.data;  // any readable bytes: it is rejected before being read
         s.uv_stride_bytes = 5;
       },
       S::kInvalidArgument},
      {"GREY truncated", F::kGrey, [](FrameView& s, GrayView&, RgbView&) { s.size_bytes -= 1; }, S::kTruncatedFrame},
      {"YUYV truncated", F::kYuyv, [](FrameView& s, GrayView&, RgbView&) { s.size_bytes -= 1; }, S::kTruncatedFrame},
      {"RGB24 truncated", F::kRgb24, [](FrameView& s, GrayView&, RgbView&) { s.size_bytes -= 1; }, S::kTruncatedFrame},
      {"BGR24 empty", F::kBgr24, [](FrameView& s, GrayView&, RgbView&) { s.size_bytes = 0; }, S::kTruncatedFrame},
      {"NV12 truncated", F::kNv12, [](FrameView& s, GrayView&, RgbView&) { s.size_bytes -= 1; }, S::kTruncatedFrame},
      {"NV12 without its UV plane", F::kNv12,
       [](FrameView& s, GrayView&, RgbView&) { s.size_bytes = static_cast<std::size_t>(s.stride_bytes) * 3 + 6; },
       S::kTruncatedFrame},
      {"NV12 separate UV, plane 0 truncated", F::kNv12,
       [](FrameView& s, GrayView&, RgbView&) {
         s.uv_data = s.data;
         s.uv_stride_bytes = 6;
         s.size_bytes = static_cast<std::size_t>(s.stride_bytes) * 3 + 5;
       },
       S::kTruncatedFrame},
  };
  for (const ErrorCase& c : cases) expect_rejected(c);
}

TEST(PixelFormatErrors, NullRgbSkipsTheRgbChecks) {
  // With rgb.data null the rgb view's other fields do not matter.
  std::mt19937 rng(3);
  const Frame fr = make_frame(PixelFormat::kYuyv, 4, 2, 0, 0, UvLayout::kContiguous, rng);
  Bytes gray(8, 0);
  const RgbView junk(nullptr, 17, -3, 2, 1);
  for (const Impl& impl : kImpls) {
    EXPECT_EQ(impl.fn(fr.view, GrayView::packed(gray.data(), 4, 2), junk), Status::kOk) << impl.name;
  }
}

TEST(PixelFormatErrors, SeparateUvPlaneIsNotCountedInSizeBytes) {
  // The documented choice: with uv_data set, size_bytes covers plane 0 only.
  const Bytes y_plane(8, 100);
  const Bytes uv_plane(4, 128);
  FrameView src = frame_of(PixelFormat::kNv12, y_plane, 4, 2);
  src.uv_data = uv_plane.data();
  src.uv_stride_bytes = 4;
  ASSERT_EQ(src.size_bytes, 8u);
  Bytes gray(8, 0);
  for (const Impl& impl : kImpls) {
    EXPECT_EQ(impl.fn(src, GrayView::packed(gray.data(), 4, 2), RgbView()), Status::kOk) << impl.name;
  }
}

}  // namespace
}  // namespace mn
