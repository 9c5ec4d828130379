// SPDX-License-Identifier: Apache-2.0
// The Highway version of the template cost (see template_cost.h), compiled once per
// SIMD target by hwy/foreach_target.h and chosen at run time by HWY_DYNAMIC_DISPATCH.
//
// Lanes are template pixels. Poses go two at a time through one pass over the template,
// so that its four arrays are streamed half as often (a torso's are over a megabyte).
//
// Sampling avoids gathers where it can: consecutive template pixels mostly lie on one
// template row, which a near-rigid pose maps to a short, nearly straight run of the frame;
// a window of N + 1 columns by 3 rows around that run is loaded with plain vector loads
// and permuted into the lanes. A vector that straddles two template rows, or that a
// stretching pose spreads over more than N columns, takes a second window at its last
// lane. Lanes fitting neither (large rotations, scattered supports) gather. Every path
// reads the same four pixels with the same fractions, so the path taken does not change
// the result. The support's last partial vector goes through stack buffers; its padding
// lanes are masked out.
//
// The sums keep 16 partials whatever the vector width (pixel i adds to partial i % 16),
// so that every target with fused multiply-adds (AVX2, AVX-512, NEON, SVE) returns the
// same bits: one binary's poses do not depend on which of those targets the CPU has.
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "kernels/partial_sums.h"
#include "kernels/template_cost.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/template_cost_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace mn::kernels {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using DI = hn::RebindToSigned<DF>;
using DU = hn::RebindToUnsigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;
using MI = hn::Mask<DI>;

constexpr std::size_t kMaxLanes = HWY_MAX_BYTES / sizeof(float);

// The partial sums (partial_sums.h): pixel i of the template adds to partial i % kChunk.
// Vectors of up to kChunk lanes tile a chunk; a wider one (SVE past 512 bits, as qemu's)
// spans several chunks and adds them one after the other, as narrower vectors would.
constexpr std::size_t kChunk = kPartialSums;

// Float partial sums go to double every kFlushPixels pixels (at the same pixels on every
// target), so that templates of tens of thousands of pixels keep float-rounding accuracy.
constexpr std::size_t kFlushPixels = 1024;

// Adds w * b for the vector of pixels i .. i + N - 1 to their partials, fused (MulAdd,
// std::fma): left to itself GCC fuses a Mul and an Add where the target's intrinsics
// are plain vector arithmetic to it (NEON) and not where they are builtins (SVE).
HWY_INLINE void AddToPartials(float* partial, std::size_t i, VF w, VF b) {
  const DF df;
  const std::size_t n = hn::Lanes(df);
  if (n <= kChunk) {
    float* at = partial + (i % kChunk);
    hn::Store(hn::MulAdd(w, b, hn::Load(df, at)), df, at);
    return;
  }
  HWY_ALIGN float wl[kMaxLanes], bl[kMaxLanes];
  hn::Store(w, df, wl);
  hn::Store(b, df, bl);
  for (std::size_t c = 0; c < n; c += kChunk)
    for (std::size_t l = 0; l < kChunk; ++l) partial[l] = std::fma(wl[c + l], bl[c + l], partial[l]);
}

// The template's last partial vector, zero-padded (the padding lanes are masked out).
struct Tail {
  HWY_ALIGN float x[kMaxLanes] = {}, y[kMaxLanes] = {}, value[kMaxLanes] = {}, weight[kMaxLanes] = {};
  Tail(const Support& s, std::size_t i) {
    const std::size_t rest = s.n - i;
    std::memcpy(x, s.x + i, rest * sizeof(float));
    std::memcpy(y, s.y + i, rest * sizeof(float));
    std::memcpy(value, s.value + i, rest * sizeof(float));
    std::memcpy(weight, s.weight + i, rest * sizeof(float));
  }
};

HWY_INLINE VF Bilinear(VF fx, VF fy, VF v00, VF v01, VF v10, VF v11) {
  const VF top = hn::MulAdd(fx, hn::Sub(v01, v00), v00);
  const VF bottom = hn::MulAdd(fx, hn::Sub(v11, v10), v10);
  return hn::MulAdd(fy, hn::Sub(bottom, top), top);
}

HWY_INLINE VF SampleByGathers(const PlaneF& p, VI x0, VI y0, VF fx, VF fy) {
  const DF df;
  const DI di;
  const VI index = hn::Add(hn::Mul(y0, hn::Set(di, static_cast<std::int32_t>(p.stride))), x0);
  const float* r0 = p.data;
  const float* r1 = p.data + p.stride;
  return Bilinear(fx, fy, hn::GatherIndex(df, r0, index), hn::GatherIndex(df, r0 + 1, index),
                  hn::GatherIndex(df, r1, index), hn::GatherIndex(df, r1 + 1, index));
}

// A window of the frame: rows yb .. yb + 2 at columns [xb, xb + N]. A lane fits it when
// its top-left pixel is in columns [xb, xb + N) and rows {yb, yb + 1}.
HWY_INLINE MI Fits(std::int32_t xb, std::int32_t yb, VI x0, VI y0) {
  const DI di;
  const DU du;
  const std::uint32_t n = static_cast<std::uint32_t>(hn::Lanes(di));
  // 0 <= x0 - xb < N and 0 <= y0 - yb < 2, as unsigned compares.
  const auto in_columns = hn::Lt(hn::BitCast(du, hn::Sub(x0, hn::Set(di, xb))), hn::Set(du, n));
  const auto in_rows = hn::Lt(hn::BitCast(du, hn::Sub(y0, hn::Set(di, yb))), hn::Set(du, 2u));
  return hn::RebindMask(di, hn::And(in_columns, in_rows));
}

// The bilinear samples of the lanes that fit the window (others get some pixel of it).
// Requires 0 <= xb, xb + N <= w - 1 and 0 <= yb <= h - 2, so that no load leaves the frame.
HWY_INLINE VF SampleWindow(const PlaneF& p, std::int32_t xb, std::int32_t yb, MI fits, VI x0, VI y0, VF fx, VF fy) {
  const DF df;
  const DI di;
  const auto lookup = hn::IndicesFromVec(df, hn::IfThenElseZero(fits, hn::Sub(x0, hn::Set(di, xb))));
  const float* r0 = p.data + static_cast<std::ptrdiff_t>(yb) * p.stride + xb;
  const float* r1 = r0 + p.stride;
  // Row yb + 2 is only read for lanes with y0 = yb + 1 <= h - 2; when it is past the
  // frame no lane needs it, and row yb + 1 stands in.
  const float* r2 = yb + 2 <= p.height - 1 ? r1 + p.stride : r1;
  const VF a0 = hn::TableLookupLanes(hn::LoadU(df, r0), lookup);
  const VF b0 = hn::TableLookupLanes(hn::LoadU(df, r0 + 1), lookup);
  const VF a1 = hn::TableLookupLanes(hn::LoadU(df, r1), lookup);
  const VF b1 = hn::TableLookupLanes(hn::LoadU(df, r1 + 1), lookup);
  const VF a2 = hn::TableLookupLanes(hn::LoadU(df, r2), lookup);
  const VF b2 = hn::TableLookupLanes(hn::LoadU(df, r2 + 1), lookup);
  const MF down = hn::RebindMask(df, hn::Eq(y0, hn::Set(di, yb + 1)));
  return Bilinear(fx, fy, hn::IfThenElse(down, a1, a0), hn::IfThenElse(down, b1, b0), hn::IfThenElse(down, a2, a1),
                  hn::IfThenElse(down, b2, b1));
}

// The gather-free sample (see the top of the file). The first window is placed at lane
// 0: its column, and its row or the one above when the pose's rows descend (a21 < 0);
// the second at the last lane likewise. Lanes outside the frame need no sample. False
// when some lane fits neither window.
HWY_INLINE bool SampleByLoads(const PlaneF& p, bool rows_descend, MF inside, VI x0, VI y0, VF fx, VF fy, VF* v) {
  const DI di;
  const std::int32_t n = static_cast<std::int32_t>(hn::Lanes(di));
  const std::int32_t last_column = p.width - 1 - n, last_row = p.height - 2;
  const MI no_sample = hn::RebindMask(di, hn::Not(inside));
  const std::int32_t xa = hn::GetLane(x0);
  const std::int32_t ya = std::min(last_row, std::max(0, hn::GetLane(y0) - (rows_descend ? 1 : 0)));
  MI fits_a = hn::FirstN(di, 0);
  if (xa <= last_column) {
    fits_a = Fits(xa, ya, x0, y0);
    if (hn::AllTrue(di, hn::Or(fits_a, no_sample))) {
      *v = SampleWindow(p, xa, ya, fits_a, x0, y0, fx, fy);
      return true;
    }
  }
  const std::int32_t xb = std::max(0, hn::GetLane(hn::Reverse(di, x0)) - (n - 1));
  const std::int32_t yb = std::min(last_row, std::max(0, hn::GetLane(hn::Reverse(di, y0)) - (rows_descend ? 0 : 1)));
  if (xb > last_column) return false;
  const MI fits_b = Fits(xb, yb, x0, y0);
  if (!hn::AllTrue(di, hn::Or(hn::Or(fits_a, fits_b), no_sample))) return false;
  *v = SampleWindow(p, xb, yb, fits_b, x0, y0, fx, fy);
  if (!hn::AllFalse(di, fits_a))
    *v = hn::IfThenElse(hn::RebindMask(DF(), fits_a), SampleWindow(p, xa, ya, fits_a, x0, y0, fx, fy), *v);
  return true;
}

// Adds w r^2 of one vector of template pixels (i .. i + N - 1) under pose m to the
// partials; lanes past `valid` (the tail's padding) add nothing.
template <bool kTail>
HWY_INLINE void CostStep(const PlaneF& frame, const AffineF& m, VF outside, VF x, VF y, VF value, VF w,
                         std::size_t valid, std::size_t i, float* partial) {
  const DF df;
  const DI di;
  const VF qx = hn::MulAdd(hn::Set(df, m.a11), x, hn::MulAdd(hn::Set(df, m.a12), y, hn::Set(df, m.tx)));
  const VF qy = hn::MulAdd(hn::Set(df, m.a21), x, hn::MulAdd(hn::Set(df, m.a22), y, hn::Set(df, m.ty)));
  const VF zero = hn::Zero(df);
  const MF inside = hn::And(hn::And(hn::Ge(qx, zero), hn::Ge(qy, zero)),
                            hn::And(hn::Le(qx, hn::Set(df, static_cast<float>(frame.width - 1))),
                                    hn::Le(qy, hn::Set(df, static_cast<float>(frame.height - 1)))));
  // Outside lanes (NaN included) are moved to (0, 0) before the integer conversion.
  const VF sx = hn::IfThenElseZero(inside, qx), sy = hn::IfThenElseZero(inside, qy);
  const VI x0 = hn::Min(hn::ConvertTo(di, sx), hn::Set(di, frame.width - 2));
  const VI y0 = hn::Min(hn::ConvertTo(di, sy), hn::Set(di, frame.height - 2));
  const VF fx = hn::Sub(sx, hn::ConvertTo(df, x0)), fy = hn::Sub(sy, hn::ConvertTo(df, y0));
  VF v;
  if (!SampleByLoads(frame, m.a21 < 0.0f, inside, x0, y0, fx, fy, &v)) v = SampleByGathers(frame, x0, y0, fx, fy);
  const VF r = hn::IfThenElse(inside, hn::Sub(value, v), outside);
  if (kTail) w = hn::IfThenElseZero(hn::FirstN(df, valid), w);
  AddToPartials(partial, i, w, hn::Mul(r, r));
}

double WeightSum(const Support& s) {
  const DF df;
  const std::size_t n = hn::Lanes(df);
  double total = 0.0;
  HWY_ALIGN float partial[kChunk] = {};
  std::size_t i = 0;
  for (; i + n <= s.n; i += n) {
    AddToPartials(partial, i, hn::LoadU(df, s.weight + i), hn::Set(df, 1.0f));
    if ((i + n) % kFlushPixels == 0) total += flush_partial_sums(partial);
  }
  if (i < s.n) {
    HWY_ALIGN float rest[kMaxLanes] = {};
    std::memcpy(rest, s.weight + i, (s.n - i) * sizeof(float));
    AddToPartials(partial, i, hn::Load(df, rest), hn::Set(df, 1.0f));
  }
  return total + flush_partial_sums(partial);
}

// The cost sums of pose m0 and, when kPair, of m1 too, in one pass over the template.
template <bool kPair>
void PoseCosts(const Support& s, const PlaneF& frame, const AffineF& m0, const AffineF& m1, VF outside, double* cost0,
               double* cost1) {
  const DF df;
  const std::size_t n = hn::Lanes(df);
  double total0 = 0.0, total1 = 0.0;
  HWY_ALIGN float partial0[kChunk] = {}, partial1[kChunk] = {};
  std::size_t i = 0;
  for (; i + n <= s.n; i += n) {
    const VF x = hn::LoadU(df, s.x + i), y = hn::LoadU(df, s.y + i);
    const VF value = hn::LoadU(df, s.value + i), w = hn::LoadU(df, s.weight + i);
    CostStep<false>(frame, m0, outside, x, y, value, w, n, i, partial0);
    if (kPair) CostStep<false>(frame, m1, outside, x, y, value, w, n, i, partial1);
    if ((i + n) % kFlushPixels == 0) {
      total0 += flush_partial_sums(partial0);
      if (kPair) total1 += flush_partial_sums(partial1);
    }
  }
  if (i < s.n) {
    const Tail t(s, i);
    const VF x = hn::Load(df, t.x), y = hn::Load(df, t.y), value = hn::Load(df, t.value), w = hn::Load(df, t.weight);
    CostStep<true>(frame, m0, outside, x, y, value, w, s.n - i, i, partial0);
    if (kPair) CostStep<true>(frame, m1, outside, x, y, value, w, s.n - i, i, partial1);
  }
  *cost0 = total0 + flush_partial_sums(partial0);
  if (kPair) *cost1 = total1 + flush_partial_sums(partial1);
}

void TemplateCosts(const Support& tmpl, const PlaneF& frame, const AffineF* poses, std::size_t count,
                   float outside_residual, float* out) {
  const double weight_sum = WeightSum(tmpl);
  if (weight_sum == 0.0) {
    std::fill(out, out + count, 0.0f);
    return;
  }
  const VF outside = hn::Set(DF(), outside_residual);
  double c0 = 0.0, c1 = 0.0;
  std::size_t k = 0;
  for (; k + 2 <= count; k += 2) {
    PoseCosts<true>(tmpl, frame, poses[k], poses[k + 1], outside, &c0, &c1);
    out[k] = static_cast<float>(c0 / weight_sum);
    out[k + 1] = static_cast<float>(c1 / weight_sum);
  }
  if (k < count) {
    PoseCosts<false>(tmpl, frame, poses[k], poses[k], outside, &c0, &c1);
    out[k] = static_cast<float>(c0 / weight_sum);
  }
}

std::int64_t TemplateCostTarget() { return HWY_TARGET; }

}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace mn::kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mn::kernels {

HWY_EXPORT(TemplateCosts);
HWY_EXPORT(TemplateCostTarget);

void template_costs(const Support& tmpl, const PlaneF& frame, const AffineF* poses, std::size_t count,
                    float outside_residual, float* out) {
  // Gathers index with 32-bit offsets: frames too large for that use the reference.
  const bool gather_ok = frame.width >= 2 && frame.height >= 2 &&
                         frame.stride * static_cast<std::ptrdiff_t>(frame.height) < (1LL << 31) - 1;
  if (!gather_ok) return template_costs_reference(tmpl, frame, poses, count, outside_residual, out);
  HWY_DYNAMIC_DISPATCH(TemplateCosts)(tmpl, frame, poses, count, outside_residual, out);
}

std::int64_t template_cost_target() { return HWY_DYNAMIC_DISPATCH(TemplateCostTarget)(); }

}  // namespace mn::kernels
#endif  // HWY_ONCE
