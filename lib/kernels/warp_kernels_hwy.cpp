// SPDX-License-Identifier: Apache-2.0
// The Highway versions of the warp kernels (see warp_kernels.h): hwy/foreach_target.h
// compiles this file once per SIMD target and HWY_DYNAMIC_DISPATCH picks the best one
// the CPU runs.
//
// Lanes are pixels. Every target runs at most 16 lanes (kChunk), and the sums over a
// support are kept in 16 partial sums whatever the target's width (pixel i goes to
// partial i % 16, vectors narrower than 16 lanes take turns): with the same fused
// multiply-adds on every FMA target (AVX2, AVX-512; NEON, SVE), every kernel's result is
// the same bit for bit on all of them, so the model one binary learns does not depend on
// which of them the CPU has (WarpKernelsTargets.EveryFmaTargetGivesTheSameBits). (An x86
// and an arm64 build can still differ: the scalar code around the kernels is compiled
// for each architecture's baseline, and GCC fuses its multiply-adds only on arm64.)
// GCC's contraction stays on in this file, where it can fuse only the rows' constant
// terms (cx, cy: a12 y + tx), alike on every FMA target; turning it off, which only
// perturbs last digits, reshuffled the scene matrix's marginal cases from 25 to 21 of 28.
// A lane samples by gathering its 2x2 neighbourhood, or, when the
// lanes' neighbourhoods lie side by side in a row, by loading them (the same pixels, so
// the same result); lanes outside the frame read pixel (0, 0) and are masked out of
// every result. A support's last partial chunk and a row's last partial vector in the
// E-step run through small stack buffers padded with harmless values (weight 0), so no
// load or store touches memory past the caller's arrays. The scalar pixel code does the
// residual maps' row tail (its explicit std::fma is the vector lanes' arithmetic) and
// mean_field_row's first and last pixel of a row (scalar on every target).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "kernels/partial_sums.h"
#include "kernels/warp_kernels.h"
#include "kernels/warp_kernels_scalar.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/warp_kernels_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"
// After highway.h, once per target (clang-format would sort it first).
#include "hwy/contrib/math/math-inl.h"  // NOLINT

HWY_BEFORE_NAMESPACE();
namespace mn::kernels {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

// The sums' fixed width (partial_sums.h): the lanes of one chunk of support pixels.
constexpr std::size_t kChunk = kPartialSums;
using DF = hn::CappedTag<float, kChunk>;
using DI = hn::RebindToSigned<DF>;
using VF = hn::Vec<DF>;
using VI = hn::Vec<DI>;
using MF = hn::Mask<DF>;

constexpr std::size_t kMaxLanes = kChunk;  // DF never has more

// Where a vector of points falls in a plane: the 2x2 neighbourhood's top-left index,
// the fractions, and which lanes are inside. Out-parameters, not a struct: SVE vectors
// and masks are sizeless and cannot be members.
HWY_INLINE void Locate(const PlaneF& p, VF qx, VF qy, VI* index, VF* fx, VF* fy, MF* inside_out) {
  const DF df;
  const DI di;
  const VF zero = hn::Zero(df);
  const MF inside = hn::And(hn::And(hn::Ge(qx, zero), hn::Ge(qy, zero)),
                            hn::And(hn::Le(qx, hn::Set(df, static_cast<float>(p.width - 1))),
                                    hn::Le(qy, hn::Set(df, static_cast<float>(p.height - 1)))));
  // Outside lanes (NaN included) are moved to (0, 0) before the integer conversion.
  qx = hn::IfThenElseZero(inside, qx);
  qy = hn::IfThenElseZero(inside, qy);
  const VI x0 = hn::Min(hn::ConvertTo(di, qx), hn::Set(di, p.width - 2));
  const VI y0 = hn::Min(hn::ConvertTo(di, qy), hn::Set(di, p.height - 2));
  *fx = hn::Sub(qx, hn::ConvertTo(df, x0));
  *fy = hn::Sub(qy, hn::ConvertTo(df, y0));
  *index = hn::Add(hn::Mul(y0, hn::Set(di, static_cast<std::int32_t>(p.stride))), x0);
  *inside_out = inside;
}

// The bilinear blend of a 2x2 neighbourhood (v_yx), in scalar::sample's order.
HWY_INLINE VF Blend(VF v00, VF v01, VF v10, VF v11, VF fx, VF fy) {
  const VF top = hn::MulAdd(fx, hn::Sub(v01, v00), v00);
  const VF bottom = hn::MulAdd(fx, hn::Sub(v11, v10), v10);
  return hn::MulAdd(fy, hn::Sub(bottom, top), top);
}

// Whether the lanes' neighbourhoods lie side by side in one row (lane i's index is the
// first lane's + i: a near-translation warping a run of a row, the usual case); then
// plain loads from *first read the very pixels the gathers would, at a fraction of
// their cost.
HWY_INLINE bool SideBySide(VI index, std::int32_t* first) {
  const DI di;
  *first = hn::GetLane(index);
  return hn::AllTrue(di, hn::Eq(index, hn::Add(hn::Iota(di, 0), hn::Set(di, *first))));
}

HWY_INLINE VF Sample(const PlaneF& p, VI index, VF fx, VF fy) {
  const DF df;
  const float* r0 = p.data;
  const float* r1 = p.data + p.stride;
  std::int32_t first;
  if (SideBySide(index, &first)) {
    const VF v00 = hn::LoadU(df, r0 + first), v01 = hn::LoadU(df, r0 + first + 1);
    const VF v10 = hn::LoadU(df, r1 + first), v11 = hn::LoadU(df, r1 + first + 1);
    return Blend(v00, v01, v10, v11, fx, fy);
  }
  const VF v00 = hn::GatherIndex(df, r0, index), v01 = hn::GatherIndex(df, r0 + 1, index);
  const VF v10 = hn::GatherIndex(df, r1, index), v11 = hn::GatherIndex(df, r1 + 1, index);
  return Blend(v00, v01, v10, v11, fx, fy);
}

// ------------------------------------------------------------------ E-step residual term

// Locate for the vector of row pixels starting at x0, whose warp's constant terms are
// cx = a12 y + tx and cy = a22 y + ty (the reference's own).
HWY_INLINE void LocateRow(const PlaneF& p, const AffineF& m, float x0, float cx, float cy, VI* index, VF* fx, VF* fy,
                          MF* inside) {
  const DF df;
  const VF x = hn::Add(hn::Iota(df, 0.0f), hn::Set(df, x0));
  Locate(p, hn::MulAdd(hn::Set(df, m.a11), x, hn::Set(df, cx)), hn::MulAdd(hn::Set(df, m.a21), x, hn::Set(df, cy)),
         index, fx, fy, inside);
}

HWY_INLINE void LoglikBlock(const float* ref, float x0, float cx, float cy, const PlaneF& frame, const AffineF& m,
                            float log_norm, float inv2s2, float outlier_log, float* out) {
  const DF df;
  VI index;
  VF fx, fy;
  MF inside;
  LocateRow(frame, m, x0, cx, cy, &index, &fx, &fy, &inside);
  const VF r = hn::Sub(hn::LoadU(df, ref), Sample(frame, index, fx, fy));
  const VF ll = hn::NegMulAdd(hn::Set(df, inv2s2), hn::Mul(r, r), hn::Set(df, log_norm));
  const VF add = hn::IfThenElse(inside, ll, hn::Set(df, outlier_log));
  hn::StoreU(hn::Add(hn::LoadU(df, out), add), df, out);
}

void GaussianLoglikRow(const float* ref_row, int y, int width, const PlaneF& frame, const AffineF& m, float log_norm,
                       float inv2s2, float outlier_log, float* out) {
  const DF df;
  const int n = static_cast<int>(hn::Lanes(df));
  // The same constant terms as the reference: a12 y + tx, a22 y + ty.
  const float cx = m.a12 * static_cast<float>(y) + m.tx, cy = m.a22 * static_cast<float>(y) + m.ty;
  int x = 0;
  for (; x + n <= width; x += n)
    LoglikBlock(ref_row + x, static_cast<float>(x), cx, cy, frame, m, log_norm, inv2s2, outlier_log, out + x);
  if (x < width) {
    HWY_ALIGN float ref_tail[kMaxLanes] = {}, out_tail[kMaxLanes] = {};
    const std::size_t rest = static_cast<std::size_t>(width - x);
    std::memcpy(ref_tail, ref_row + x, rest * sizeof(float));
    std::memcpy(out_tail, out + x, rest * sizeof(float));
    LoglikBlock(ref_tail, static_cast<float>(x), cx, cy, frame, m, log_norm, inv2s2, outlier_log, out_tail);
    std::memcpy(out + x, out_tail, rest * sizeof(float));
  }
}

// ------------------------------------------------------------------ sums over a support

// A support's last partial chunk, padded with weight-0 pixels at (0, 0).
struct Tail {
  HWY_ALIGN float x[kChunk] = {}, y[kChunk] = {}, value[kChunk] = {}, weight[kChunk] = {};
  Tail(const Support& s, std::size_t i) {
    const std::size_t rest = s.n - i;
    std::memcpy(x, s.x + i, rest * sizeof(float));
    std::memcpy(y, s.y + i, rest * sizeof(float));
    std::memcpy(value, s.value + i, rest * sizeof(float));
    std::memcpy(weight, s.weight + i, rest * sizeof(float));
  }
};

// Float partial sums are flushed into double totals every kFlushChunks chunks to keep
// their precision over supports of many thousand pixels.
constexpr std::size_t kFlushChunks = 64;

// Adds w * a * b to the partial sums at `acc` (a vector's lanes of one sum).
HWY_INLINE void Accumulate(float* acc, VF wa, VF b) {
  const DF df;
  hn::Store(hn::MulAdd(wa, b, hn::Load(df, acc)), df, acc);
}

// Runs step(x, y, value, weight, lane offset) over a support, chunk by chunk, each
// chunk's vectors in turn with their lane offset in the chunk; the last partial chunk
// is padded (Tail). flush() after every kFlushChunks chunks and at the end.
template <class Step, class FlushFn>
HWY_INLINE void ForEachChunk(const Support& s, const Step& step, const FlushFn& flush) {
  const DF df;
  const std::size_t n = hn::Lanes(df);
  std::size_t i = 0, since_flush = 0;
  for (; i + kChunk <= s.n; i += kChunk) {
    for (std::size_t j = 0; j < kChunk; j += n)
      step(hn::LoadU(df, s.x + i + j), hn::LoadU(df, s.y + i + j), hn::LoadU(df, s.value + i + j),
           hn::LoadU(df, s.weight + i + j), j);
    if (++since_flush == kFlushChunks) {
      flush();
      since_flush = 0;
    }
  }
  if (i < s.n) {
    const Tail t(s, i);
    for (std::size_t j = 0; j < kChunk; j += n)
      step(hn::Load(df, t.x + j), hn::Load(df, t.y + j), hn::Load(df, t.value + j), hn::Load(df, t.weight + j), j);
  }
  flush();
}

HWY_INLINE void Warp(const AffineF& m, VF x, VF y, VF* qx, VF* qy) {
  const DF df;
  *qx = hn::MulAdd(hn::Set(df, m.a11), x, hn::MulAdd(hn::Set(df, m.a12), y, hn::Set(df, m.tx)));
  *qy = hn::MulAdd(hn::Set(df, m.a21), x, hn::MulAdd(hn::Set(df, m.a22), y, hn::Set(df, m.ty)));
}

// cost, weight and sq: each sum's partials for this vector's lanes.
HWY_INLINE void HuberStep(const PlaneF& frame, const AffineF& m, float c, VF x, VF y, VF value, VF w, float* cost,
                          float* weight, float* sq) {
  const DF df;
  VF qx, qy;
  Warp(m, x, y, &qx, &qy);
  VI index;
  VF fx, fy;
  MF inside;
  Locate(frame, qx, qy, &index, &fx, &fy, &inside);
  const VF r = hn::Sub(value, Sample(frame, index, fx, fy));
  const VF a = hn::Abs(r);
  const VF vc = hn::Set(df, c);
  const VF quad = hn::Mul(hn::Set(df, 0.5f), hn::Mul(r, r));
  const VF lin = hn::Mul(vc, hn::NegMulAdd(hn::Set(df, 0.5f), vc, a));
  const VF wi = hn::IfThenElseZero(inside, w);
  Accumulate(cost, wi, hn::IfThenElse(hn::Le(a, vc), quad, lin));
  hn::Store(hn::Add(hn::Load(df, weight), wi), df, weight);
  Accumulate(sq, wi, hn::Mul(r, r));
}

CostSums HuberCost(const Support& s, const PlaneF& frame, const AffineF& m, float c) {
  CostSums total;
  HWY_ALIGN float partial[3 * kChunk] = {};  // cost, weight, sq
  ForEachChunk(
      s,
      [&](VF x, VF y, VF value, VF w, std::size_t j) {
        HuberStep(frame, m, c, x, y, value, w, partial + j, partial + kChunk + j, partial + 2 * kChunk + j);
      },
      [&]() {
        total.cost += flush_partial_sums(partial);
        total.weight += flush_partial_sums(partial + kChunk);
        total.sq += flush_partial_sums(partial + 2 * kChunk);
      });
  return total;
}

HWY_INLINE void NormalStep(const PlaneF& image, const PlaneF& gx, const PlaneF& gy, const AffineF& m, float c, VF x,
                           VF y, VF value, VF w, float* partial) {
  // partial: this vector's lanes of the first sum; sum k's are k chunks further on.
  const DF df;
  VF qx, qy;
  Warp(m, x, y, &qx, &qy);
  VI index;
  VF fx, fy;
  MF inside;
  Locate(image, qx, qy, &index, &fx, &fy, &inside);
  const VF r = hn::Sub(value, Sample(image, index, fx, fy));
  const VF dx = Sample(gx, index, fx, fy), dy = Sample(gy, index, fx, fy);
  const VF a = hn::Abs(r);
  const VF vc = hn::Set(df, c);
  // min(1, c / |r|), never dividing by zero.
  const VF irls = hn::IfThenElse(hn::Le(a, vc), hn::Set(df, 1.0f), hn::Div(vc, hn::Max(a, vc)));
  const VF wi = hn::IfThenElseZero(inside, hn::Mul(w, irls));
  // Outside lanes may hold any coordinate (NaN too): zeroed, so that 0 weight stays 0.
  x = hn::IfThenElseZero(inside, x);
  y = hn::IfThenElseZero(inside, y);
  // J = (dx x, dx y, dy x, dy y, dx, dy); H's lower triangle row by row, then g.
  const VF j0 = hn::Mul(dx, x), j1 = hn::Mul(dx, y), j2 = hn::Mul(dy, x), j3 = hn::Mul(dy, y);
  const VF w0 = hn::Mul(wi, j0), w1 = hn::Mul(wi, j1), w2 = hn::Mul(wi, j2), w3 = hn::Mul(wi, j3);
  const VF w4 = hn::Mul(wi, dx), w5 = hn::Mul(wi, dy);
  Accumulate(partial + 0 * kChunk, w0, j0);
  Accumulate(partial + 1 * kChunk, w1, j0);
  Accumulate(partial + 2 * kChunk, w1, j1);
  Accumulate(partial + 3 * kChunk, w2, j0);
  Accumulate(partial + 4 * kChunk, w2, j1);
  Accumulate(partial + 5 * kChunk, w2, j2);
  Accumulate(partial + 6 * kChunk, w3, j0);
  Accumulate(partial + 7 * kChunk, w3, j1);
  Accumulate(partial + 8 * kChunk, w3, j2);
  Accumulate(partial + 9 * kChunk, w3, j3);
  Accumulate(partial + 10 * kChunk, w4, j0);
  Accumulate(partial + 11 * kChunk, w4, j1);
  Accumulate(partial + 12 * kChunk, w4, j2);
  Accumulate(partial + 13 * kChunk, w4, j3);
  Accumulate(partial + 14 * kChunk, w4, dx);
  Accumulate(partial + 15 * kChunk, w5, j0);
  Accumulate(partial + 16 * kChunk, w5, j1);
  Accumulate(partial + 17 * kChunk, w5, j2);
  Accumulate(partial + 18 * kChunk, w5, j3);
  Accumulate(partial + 19 * kChunk, w5, dx);
  Accumulate(partial + 20 * kChunk, w5, dy);
  Accumulate(partial + 21 * kChunk, w0, r);
  Accumulate(partial + 22 * kChunk, w1, r);
  Accumulate(partial + 23 * kChunk, w2, r);
  Accumulate(partial + 24 * kChunk, w3, r);
  Accumulate(partial + 25 * kChunk, w4, r);
  Accumulate(partial + 26 * kChunk, w5, r);
}

void GaussNewtonSums(const Support& s, const PlaneF& image, const PlaneF& gx, const PlaneF& gy, const AffineF& m,
                     float c, NormalEquations* out) {
  *out = NormalEquations{};
  HWY_ALIGN float partial[27 * kChunk] = {};  // H's 21 entries, then g's 6
  ForEachChunk(
      s,
      [&](VF x, VF y, VF value, VF w, std::size_t j) { NormalStep(image, gx, gy, m, c, x, y, value, w, partial + j); },
      [&]() {
        for (int k = 0; k < 21; ++k) out->h[k] += flush_partial_sums(partial + k * kChunk);
        for (int k = 0; k < 6; ++k) out->g[k] += flush_partial_sums(partial + (21 + k) * kChunk);
      });
}

// ------------------------------------------------------------------ mean field

void MeanFieldRow(const LabelPlanes& p, int y, float beta) {
  const DF df;
  const int n = static_cast<int>(hn::Lanes(df));
  const int w = p.width;
  // (A row too short for a chunk is the scalar code's on every target alike.)
  if (w < static_cast<int>(kChunk) + 2 || p.labels > kMaxLabels) {
    for (int x = 0; x < w; ++x) scalar::mean_field_pixel(p, y, x, beta);
    return;
  }
  const bool up = y > 0, down = y + 1 < p.height;
  const std::ptrdiff_t row = y * p.stride;
  const VF vbeta = hn::Set(df, beta);
  HWY_ALIGN float a[kMaxLabels * kMaxLanes];
  scalar::mean_field_pixel(p, y, 0, beta);
  int x = 1;
  // Interior blocks: both horizontal neighbours exist; the last one is shifted left to
  // end at w - 2 so that no lane reads past the row (overlapping lanes are recomputed
  // from the same inputs, since the output rows are not the planes read).
  for (;;) {
    const int bx = std::min(x, w - 1 - n);
    VF best = hn::Set(df, -HUGE_VALF);
    for (int k = 0; k < p.labels; ++k) {
      const float* q = p.q[k] + row + bx;
      VF nb = hn::Add(hn::LoadU(df, q - 1), hn::LoadU(df, q + 1));
      if (up) nb = hn::Add(nb, hn::LoadU(df, q - p.stride));
      if (down) nb = hn::Add(nb, hn::LoadU(df, q + p.stride));
      const VF ak = hn::MulAdd(vbeta, nb, hn::LoadU(df, p.loglik[k] + row + bx));
      hn::Store(ak, df, a + k * n);
      best = hn::Max(best, ak);
    }
    VF z = hn::Zero(df);
    for (int k = 0; k < p.labels; ++k) {
      const VF e = hn::Exp(df, hn::Sub(hn::Load(df, a + k * n), best));
      hn::Store(e, df, a + k * n);
      z = hn::Add(z, e);
    }
    for (int k = 0; k < p.labels; ++k) hn::StoreU(hn::Div(hn::Load(df, a + k * n), z), df, p.out[k] + bx);
    if (bx + n >= w - 1) break;
    x = bx + n;
  }
  scalar::mean_field_pixel(p, y, w - 1, beta);
}

// ------------------------------------------------------------------ residual maps on 8-bit frames

// A vector of 8-bit pixels as float lanes.
HWY_INLINE VF LoadBytes(const std::uint8_t* p) {
  const DF df;
  const DI di;
  const hn::Rebind<std::uint8_t, DI> d8;
  return hn::ConvertTo(df, hn::PromoteTo(di, hn::LoadU(d8, p)));
}

// Bilinear sample of an 8-bit plane at Locate's index (a byte offset, as the stride is
// in bytes): the top pair is the low two bytes of the 32-bit word at the index, the
// bottom pair the high two of the word two bytes before the next row's (so that
// neither word reaches past the plane's last byte).
HWY_INLINE VF SampleBytes(const PlaneU8& p, VI index, VF fx, VF fy) {
  static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "the byte order of the words read");
  const DF df;
  const DI di;
  std::int32_t first;
  if (SideBySide(index, &first)) {  // plain loads of the same bytes
    const std::uint8_t* r0 = p.data + first;
    const std::uint8_t* r1 = r0 + p.stride;
    return Blend(LoadBytes(r0), LoadBytes(r0 + 1), LoadBytes(r1), LoadBytes(r1 + 1), fx, fy);
  }
  const auto* base = reinterpret_cast<const std::int32_t*>(p.data);
  const VI top_word = hn::GatherOffset(di, base, index);
  const VI bottom_word =
      hn::GatherOffset(di, base, hn::Add(index, hn::Set(di, static_cast<std::int32_t>(p.stride - 2))));
  const VI byte = hn::Set(di, 0xFF);
  const VF v00 = hn::ConvertTo(df, hn::And(top_word, byte));
  const VF v01 = hn::ConvertTo(df, hn::And(hn::ShiftRight<8>(top_word), byte));
  const VF v10 = hn::ConvertTo(df, hn::And(hn::ShiftRight<16>(bottom_word), byte));
  const VF v11 = hn::ConvertTo(df, hn::And(hn::ShiftRight<24>(bottom_word), byte));
  return Blend(v00, v01, v10, v11, fx, fy);
}

void ResidualRowU8(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int y, int x_begin, int x_end,
                   const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                   float* count) {
  const DF df;
  const int n = static_cast<int>(hn::Lanes(df));
  const float cx = m.a12 * static_cast<float>(y) + m.tx, cy = m.a22 * static_cast<float>(y) + m.ty;
  const PlaneF dims{nullptr, frame.width, frame.height, frame.stride};  // Locate reads only the size
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), vtau = hn::Set(df, tau), vcap = hn::Set(df, cap);
  int x = x_begin;
  for (; x + n <= x_end; x += n) {
    const MF in_mask = hn::Ne(LoadBytes(mask_row + x), zero);
    if (hn::AllFalse(df, in_mask)) continue;
    VI index;
    VF fx, fy;
    MF inside;
    LocateRow(dims, m, static_cast<float>(x), cx, cy, &index, &fx, &fy, &inside);
    const MF valid = hn::And(in_mask, inside);
    const VF r = hn::Abs(hn::Sub(LoadBytes(ref_row + x), SampleBytes(frame, index, fx, fy)));
    hn::StoreU(hn::Add(hn::LoadU(df, cost + x), hn::IfThenElseZero(valid, hn::Min(r, vcap))), df, cost + x);
    hn::StoreU(hn::Add(hn::LoadU(df, fails + x), hn::IfThenElseZero(hn::And(valid, hn::Gt(r, vtau)), one)), df,
               fails + x);
    hn::StoreU(hn::Add(hn::LoadU(df, count + x), hn::IfThenElseZero(valid, one)), df, count + x);
  }
  for (; x < x_end; ++x) scalar::residual_pixel(ref_row, mask_row, x, cx, cy, frame, m, tau, cap, cost, fails, count);
}

std::int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace mn::kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mn::kernels {

HWY_EXPORT(GaussianLoglikRow);
HWY_EXPORT(HuberCost);
HWY_EXPORT(GaussNewtonSums);
HWY_EXPORT(MeanFieldRow);
HWY_EXPORT(ResidualRowU8);
HWY_EXPORT(CompiledTarget);

namespace {
// Gathers index with 32-bit offsets: planes too large for that use the reference.
bool gather_ok(const PlaneF& p) {
  return p.width >= 2 && p.height >= 2 && p.stride * static_cast<std::ptrdiff_t>(p.height) < (1LL << 31) - 1;
}
}  // namespace

void gaussian_loglik_row(const float* ref_row, int y, int width, const PlaneF& frame, const AffineF& m, float log_norm,
                         float inv_two_sigma2, float outlier_log, float* out) {
  if (!gather_ok(frame))
    return gaussian_loglik_row_reference(ref_row, y, width, frame, m, log_norm, inv_two_sigma2, outlier_log, out);
  HWY_DYNAMIC_DISPATCH(GaussianLoglikRow)(ref_row, y, width, frame, m, log_norm, inv_two_sigma2, outlier_log, out);
}

CostSums huber_cost(const Support& s, const PlaneF& frame, const AffineF& m, float c) {
  if (!gather_ok(frame)) return huber_cost_reference(s, frame, m, c);
  return HWY_DYNAMIC_DISPATCH(HuberCost)(s, frame, m, c);
}

void gauss_newton_sums(const Support& s, const PlaneF& image, const PlaneF& gx, const PlaneF& gy, const AffineF& m,
                       float c, NormalEquations* out) {
  const bool same_layout = gx.stride == image.stride && gy.stride == image.stride && gx.width == image.width &&
                           gy.width == image.width && gx.height == image.height && gy.height == image.height;
  if (!gather_ok(image) || !same_layout) return gauss_newton_sums_reference(s, image, gx, gy, m, c, out);
  HWY_DYNAMIC_DISPATCH(GaussNewtonSums)(s, image, gx, gy, m, c, out);
}

void mean_field_row(const LabelPlanes& p, int y, float beta) { HWY_DYNAMIC_DISPATCH(MeanFieldRow)(p, y, beta); }

void residual_row_u8(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int y, int x_begin, int x_end,
                     const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                     float* count) {
  // The words read need two rows and 32-bit byte offsets.
  if (frame.width < 2 || frame.height < 2 || frame.stride < frame.width ||
      frame.stride * static_cast<std::ptrdiff_t>(frame.height) >= (1LL << 31) - 1)
    return residual_row_u8_reference(ref_row, mask_row, y, x_begin, x_end, frame, m, tau, cap, cost, fails, count);
  HWY_DYNAMIC_DISPATCH(ResidualRowU8)(ref_row, mask_row, y, x_begin, x_end, frame, m, tau, cap, cost, fails, count);
}

std::int64_t warp_kernels_target() { return HWY_DYNAMIC_DISPATCH(CompiledTarget)(); }

}  // namespace mn::kernels
#endif  // HWY_ONCE
