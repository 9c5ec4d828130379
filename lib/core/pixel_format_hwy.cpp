// SPDX-License-Identifier: Apache-2.0
// The Highway kernels behind convert_frame(): hwy/foreach_target.h compiles this file
// once per SIMD target and HWY_DYNAMIC_DISPATCH picks the best one the CPU runs. Every
// target must match convert_frame_reference() bit for bit; arguments arrive checked.
//
// Each format has a block that converts a fixed number of pixels (one 16-bit vector's
// lanes, or twice that for the pixel pairs of YUYV/NV12). ConvertRow runs a block along
// a row and sends the last, partial block through small stack buffers, so no load or
// store ever touches a byte outside the caller's rows, whatever the width or alignment.
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/pixel_format.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "core/pixel_format_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace mn {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

using DI16 = hn::ScalableTag<std::int16_t>;  // arithmetic: one lane per pixel (or pixel pair)
using DU16 = hn::RebindToUnsigned<DI16>;
using DU8 = hn::Rebind<std::uint8_t, DI16>;  // as many byte lanes as DI16: one channel's loads/stores
using VI16 = hn::Vec<DI16>;
using VU8 = hn::Vec<DU8>;

// No block is wider than one full vector of bytes (HWY_MAX_BYTES pixels).
constexpr std::size_t kMaxBlockPixels = HWY_MAX_BYTES;
static_assert(kMaxBlockPixels <= 256, "tail buffers live on the stack: sized for vectors up to 2048 bits");

// The rows one block reads and writes, advanced together along x.
struct Rows {
  const std::uint8_t* in[3] = {};  // input rows; NV12: Y row 0, Y row 1, their UV row
  std::size_t in_bpp[3] = {};      // bytes per pixel of each input row (NV12 UV row: 1)
  std::uint8_t* gray[2] = {};      // output rows; the second only for NV12
  std::uint8_t* rgb[2] = {};       // null when only gray is wanted

  Rows At(std::size_t x) const {
    Rows r = *this;
    for (int i = 0; i < 3; ++i) {
      if (r.in[i] != nullptr) r.in[i] += x * in_bpp[i];
    }
    for (int k = 0; k < 2; ++k) {
      if (r.gray[k] != nullptr) r.gray[k] += x;
      if (r.rgb[k] != nullptr) r.rgb[k] += 3 * x;
    }
    return r;
  }
};

// Runs Block (static Pixels() and Run(const Rows&)) over `width` pixels.
template <class Block>
void ConvertRow(const Rows& rows, std::size_t width) {
  const std::size_t step = Block::Pixels();
  std::size_t x = 0;
  for (; x + step <= width; x += step) Block::Run(rows.At(x));
  const std::size_t rest = width - x;
  if (rest == 0) return;

  // The partial block: whole-vector loads would read past the row (past the buffer, on
  // the last row) and stores would overwrite the caller's row padding. Copy the
  // remaining input into zeroed scratch, convert a whole block there, copy out `rest`.
  HWY_ALIGN std::uint8_t in[3][3 * kMaxBlockPixels];
  HWY_ALIGN std::uint8_t gray[2][kMaxBlockPixels];
  HWY_ALIGN std::uint8_t rgb[2][3 * kMaxBlockPixels];
  const Rows src = rows.At(x);
  Rows tmp = src;
  for (int i = 0; i < 3; ++i) {
    if (src.in[i] == nullptr) continue;
    std::memset(in[i], 0, step * src.in_bpp[i]);
    std::memcpy(in[i], src.in[i], rest * src.in_bpp[i]);
    tmp.in[i] = in[i];
  }
  for (int k = 0; k < 2; ++k) {
    if (src.gray[k] != nullptr) tmp.gray[k] = gray[k];
    if (src.rgb[k] != nullptr) tmp.rgb[k] = rgb[k];
  }
  Block::Run(tmp);
  for (int k = 0; k < 2; ++k) {
    if (src.gray[k] != nullptr) std::memcpy(src.gray[k], gray[k], rest);
    if (src.rgb[k] != nullptr) std::memcpy(src.rgb[k], rgb[k], 3 * rest);
  }
}

// ------------------------------------------------------------------ GREY, RGB24, BGR24

// GREY -> rgb (g, g, g). The gray plane itself is a row copy.
struct GreyToRgb {
  static std::size_t Pixels() { return hn::Lanes(hn::ScalableTag<std::uint8_t>()); }
  static void Run(const Rows& r) {
    const hn::ScalableTag<std::uint8_t> d;
    const auto g = hn::LoadU(d, r.in[0]);
    hn::StoreInterleaved3(g, g, g, d, r.rgb[0]);
  }
};

// RGB24 / BGR24 -> gray (and rgb in R G B order).
template <bool kBgr>
struct PackedRgb {
  static std::size_t Pixels() { return hn::Lanes(DI16()); }
  static void Run(const Rows& r) {
    const DU8 d8;
    const DU16 d16;
    VU8 c0, c1, c2;
    hn::LoadInterleaved3(d8, r.in[0], c0, c1, c2);
    const VU8 red = kBgr ? c2 : c0;
    const VU8 blue = kBgr ? c0 : c2;
    // 77 R + 150 G + 29 B + 128 <= 65408: exact in unsigned 16-bit lanes.
    auto sum = hn::Mul(hn::PromoteTo(d16, red), hn::Set(d16, 77));
    sum = hn::Add(sum, hn::Mul(hn::PromoteTo(d16, c1), hn::Set(d16, 150)));
    sum = hn::Add(sum, hn::Mul(hn::PromoteTo(d16, blue), hn::Set(d16, 29)));
    const auto luma = hn::ShiftRight<8>(hn::Add(sum, hn::Set(d16, 128)));  // <= 255
    hn::StoreU(hn::DemoteTo(d8, hn::BitCast(DI16(), luma)), d8, r.gray[0]);
    if (r.rgb[0] != nullptr) hn::StoreInterleaved3(red, c1, blue, d8, r.rgb[0]);
  }
};

// ------------------------------------------------------------------ YUV (BT.601)
//
// The definition (298 C + 409 E + 128) >> 8 needs 18 bits, more than an int16 lane.
// Taking the multiples of 256 out of the shift keeps it exact in 16 bits, because
// floor((256 k + r) / 256) = k + floor(r / 256):
//   R    = C + E   + ((42 C + 153 E + 128) >> 8)
//   G    = C - E   + ((42 C - 100 D + 48 E + 128) >> 8)
//   B    = C + 2 D + ((42 C + 4 D + 128) >> 8)
//   gray = C       + ((42 C + 128) >> 8)
// Over all 2^24 (Y, U, V) every term stays within [-20128, 29597] and the results equal
// the 32-bit formulas (checked exhaustively when this was written). The saturating
// DemoteTo to uint8 is the clamp to [0, 255].

VI16 LumaC(VU8 y) { return hn::Sub(hn::PromoteTo(DI16(), y), hn::Set(DI16(), 16)); }

VI16 GrayOfC(VI16 c) {
  const DI16 d;
  return hn::Add(c, hn::ShiftRight<8>(hn::Add(hn::Mul(c, hn::Set(d, 42)), hn::Set(d, 128))));
}

// One channel: whole + C + ((42 C + frac) >> 8), with 42 C precomputed.
VI16 Channel(VI16 c, VI16 c42, VI16 whole, VI16 frac) {
  return hn::Add(hn::Add(c, whole), hn::ShiftRight<8>(hn::Add(c42, frac)));
}

#if HWY_TARGET != HWY_SCALAR
// Clamps two channel vectors to [0, 255], puts the even pixel in the low byte and the
// odd pixel in the high byte of each 16-bit lane, and reads the lanes back as bytes: on
// Highway's (all little-endian) targets that is the 2N values in pixel order.
hn::Vec<hn::Repartition<std::uint8_t, DI16>> InterleavePixels(VI16 even, VI16 odd) {
  const DI16 d;
  const DU16 du;
  const auto e = hn::BitCast(du, hn::Min(hn::Max(even, hn::Zero(d)), hn::Set(d, 255)));
  const auto o = hn::BitCast(du, hn::Min(hn::Max(odd, hn::Zero(d)), hn::Set(d, 255)));
  return hn::BitCast(hn::Repartition<std::uint8_t, DI16>(), hn::Or(e, hn::ShiftLeft<8>(o)));
}
#endif

// Writes N pixel pairs, given as the even pixels' (r0, g0, b0) and the odd pixels'
// (r1, g1, b1), to rgb as 6N bytes in pixel order.
void StoreRgbPairs(VI16 r0, VI16 g0, VI16 b0, VI16 r1, VI16 g1, VI16 b1, std::uint8_t* rgb) {
#if HWY_TARGET == HWY_SCALAR
  // One lane holds a single pair (no byte reinterpretation possible): store its two
  // pixels one after the other.
  const DU8 d8;
  hn::StoreInterleaved3(hn::DemoteTo(d8, r0), hn::DemoteTo(d8, g0), hn::DemoteTo(d8, b0), d8, rgb);
  hn::StoreInterleaved3(hn::DemoteTo(d8, r1), hn::DemoteTo(d8, g1), hn::DemoteTo(d8, b1), d8, rgb + 3);
#else
  const hn::Repartition<std::uint8_t, DI16> d8x2;
  hn::StoreInterleaved3(InterleavePixels(r0, r1), InterleavePixels(g0, g1), InterleavePixels(b0, b1), d8x2, rgb);
#endif
}

// 2N pixels given as N even lumas y0, N odd lumas y1 and the N chroma pairs (u, v) they
// share: writes 2N gray bytes and 6N rgb bytes.
void YuvPairs(VU8 y0, VU8 y1, VU8 u, VU8 v, std::uint8_t* gray, std::uint8_t* rgb) {
  const DI16 d;
  const DU8 d8;
  const VI16 c0 = LumaC(y0);
  const VI16 c1 = LumaC(y1);
  const VI16 c0x42 = hn::Mul(c0, hn::Set(d, 42));
  const VI16 c1x42 = hn::Mul(c1, hn::Set(d, 42));
  const VI16 k128 = hn::Set(d, 128);
  const VI16 g0 = hn::Add(c0, hn::ShiftRight<8>(hn::Add(c0x42, k128)));
  const VI16 g1 = hn::Add(c1, hn::ShiftRight<8>(hn::Add(c1x42, k128)));
  hn::StoreInterleaved2(hn::DemoteTo(d8, g0), hn::DemoteTo(d8, g1), d8, gray);

  // Chroma terms, shared by both pixels of each pair.
  const VI16 dd = hn::Sub(hn::PromoteTo(d, u), k128);
  const VI16 ee = hn::Sub(hn::PromoteTo(d, v), k128);
  const VI16 r_frac = hn::Add(hn::Mul(ee, hn::Set(d, 153)), k128);
  const VI16 g_frac = hn::Add(hn::Sub(hn::Mul(ee, hn::Set(d, 48)), hn::Mul(dd, hn::Set(d, 100))), k128);
  const VI16 b_frac = hn::Add(hn::ShiftLeft<2>(dd), k128);
  const VI16 g_whole = hn::Neg(ee);
  const VI16 b_whole = hn::Add(dd, dd);
  StoreRgbPairs(Channel(c0, c0x42, ee, r_frac), Channel(c0, c0x42, g_whole, g_frac),
                Channel(c0, c0x42, b_whole, b_frac), Channel(c1, c1x42, ee, r_frac),
                Channel(c1, c1x42, g_whole, g_frac), Channel(c1, c1x42, b_whole, b_frac), rgb);
}

// Gray only, one pixel per lane.
void LumaToGray(VU8 y, std::uint8_t* gray) {
  const DU8 d8;
  hn::StoreU(hn::DemoteTo(d8, GrayOfC(LumaC(y))), d8, gray);
}

// YUYV (Y0 U Y1 V) -> gray and rgb.
struct YuyvPairs {
  static std::size_t Pixels() { return 2 * hn::Lanes(DI16()); }
  static void Run(const Rows& r) {
    VU8 y0, u, y1, v;
    hn::LoadInterleaved4(DU8(), r.in[0], y0, u, y1, v);
    YuvPairs(y0, y1, u, v, r.gray[0], r.rgb[0]);
  }
};

// YUYV -> gray: de-interleaving by two gives the lumas in pixel order.
struct YuyvGray {
  static std::size_t Pixels() { return hn::Lanes(DI16()); }
  static void Run(const Rows& r) {
    VU8 y, chroma;
    hn::LoadInterleaved2(DU8(), r.in[0], y, chroma);
    LumaToGray(y, r.gray[0]);
  }
};

// NV12: two Y rows and the UV row (U V U V ...) they share -> two gray and rgb rows.
struct Nv12Pairs {
  static std::size_t Pixels() { return 2 * hn::Lanes(DI16()); }
  static void Run(const Rows& r) {
    const DU8 d8;
    VU8 u, v, y0, y1;
    hn::LoadInterleaved2(d8, r.in[2], u, v);
    for (int k = 0; k < 2; ++k) {
      hn::LoadInterleaved2(d8, r.in[k], y0, y1);
      YuvPairs(y0, y1, u, v, r.gray[k], r.rgb[k]);
    }
  }
};

// A plane of lumas (NV12's Y) -> gray.
struct YPlaneGray {
  static std::size_t Pixels() { return hn::Lanes(DI16()); }
  static void Run(const Rows& r) { LumaToGray(hn::LoadU(DU8(), r.in[0]), r.gray[0]); }
};

// Rows of one input row in, one gray row (and rgb row) out.
Rows SingleRow(const std::uint8_t* in, std::size_t bpp, std::uint8_t* gray, std::uint8_t* rgb) {
  Rows r;
  r.in[0] = in;
  r.in_bpp[0] = bpp;
  r.gray[0] = gray;
  r.rgb[0] = rgb;
  return r;
}

}  // namespace

// Arguments were checked by detail::check_conversion.
void ConvertFrameKernel(const FrameView& src, const GrayView& gray, const RgbView& rgb) {
  const std::size_t width = static_cast<std::size_t>(src.width);
  const bool want_rgb = rgb.data != nullptr;
  const auto in_row = [&](int y) { return src.data + src.stride_bytes * y; };
  const auto rgb_row = [&](int y) { return want_rgb ? rgb.row(y) : nullptr; };

  switch (src.format) {
    case PixelFormat::kGrey:
      for (int y = 0; y < src.height; ++y) {
        std::memcpy(gray.row(y), in_row(y), width);
        if (want_rgb) ConvertRow<GreyToRgb>(SingleRow(in_row(y), 1, nullptr, rgb.row(y)), width);
      }
      break;
    case PixelFormat::kRgb24:
      for (int y = 0; y < src.height; ++y)
        ConvertRow<PackedRgb<false>>(SingleRow(in_row(y), 3, gray.row(y), rgb_row(y)), width);
      break;
    case PixelFormat::kBgr24:
      for (int y = 0; y < src.height; ++y)
        ConvertRow<PackedRgb<true>>(SingleRow(in_row(y), 3, gray.row(y), rgb_row(y)), width);
      break;
    case PixelFormat::kYuyv:
      for (int y = 0; y < src.height; ++y) {
        if (want_rgb) {
          ConvertRow<YuyvPairs>(SingleRow(in_row(y), 2, gray.row(y), rgb.row(y)), width);
        } else {
          ConvertRow<YuyvGray>(SingleRow(in_row(y), 2, gray.row(y), nullptr), width);
        }
      }
      break;
    case PixelFormat::kNv12: {
      if (!want_rgb) {
        for (int y = 0; y < src.height; ++y)
          ConvertRow<YPlaneGray>(SingleRow(in_row(y), 1, gray.row(y), nullptr), width);
        break;
      }
      // Without uv_data the UV plane follows plane 0, with plane 0's stride.
      const std::uint8_t* uv = src.uv_data != nullptr ? src.uv_data : src.data + src.stride_bytes * src.height;
      const std::ptrdiff_t uv_stride = src.uv_data != nullptr ? src.uv_stride_bytes : src.stride_bytes;
      for (int y = 0; y < src.height; y += 2) {
        Rows r;
        r.in[0] = in_row(y);
        r.in[1] = in_row(y + 1);
        r.in[2] = uv + uv_stride * (y / 2);
        r.in_bpp[0] = r.in_bpp[1] = r.in_bpp[2] = 1;  // a UV pair covers two pixels
        r.gray[0] = gray.row(y);
        r.gray[1] = gray.row(y + 1);
        r.rgb[0] = rgb.row(y);
        r.rgb[1] = rgb.row(y + 1);
        ConvertRow<Nv12Pairs>(r, width);
      }
      break;
    }
    case PixelFormat::kCount: break;
  }
}

// The target this compilation pass is for (test hook, see convert_frame_target).
std::int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace HWY_NAMESPACE
}  // namespace mn
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mn {

HWY_EXPORT(ConvertFrameKernel);
HWY_EXPORT(CompiledTarget);

namespace detail {

// Declared in pixel_format.cpp, which checks the arguments first.
void convert_frame_hwy(const FrameView& src, const GrayView& gray, const RgbView& rgb);
void convert_frame_hwy(const FrameView& src, const GrayView& gray, const RgbView& rgb) {
  HWY_DYNAMIC_DISPATCH(ConvertFrameKernel)(src, gray, rgb);
}

}  // namespace detail

std::int64_t convert_frame_target() { return HWY_DYNAMIC_DISPATCH(CompiledTarget)(); }

}  // namespace mn
#endif  // HWY_ONCE
