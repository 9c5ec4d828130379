// SPDX-License-Identifier: Apache-2.0
// The Highway version of the Sobel pair (see sobel.h): each row is filtered once into a
// ring of three row buffers, lanes along the row (the first and last pixel, whose
// neighbours are replicated, by the scalar pieces), and the column filters combine the
// ring's rows; vector tails are recomputed by shifting the last vector left.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "kernels/sobel.h"
#include "kernels/sobel_scalar.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/sobel_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace mn::kernels {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

using DF = hn::ScalableTag<float>;
using VF = hn::Vec<DF>;

// The row filters of one row into diff and smooth.
void FilterRow(const float* in, int w, float* diff, float* smooth) {
  const DF df;
  const int n = static_cast<int>(hn::Lanes(df));
  diff[0] = scalar::row_difference(in, 0, w);
  smooth[0] = scalar::row_smoothing(in, 0, w);
  if (w > 1) {
    diff[w - 1] = scalar::row_difference(in, w - 1, w);
    smooth[w - 1] = scalar::row_smoothing(in, w - 1, w);
  }
  if (w - 2 < n) {
    for (int x = 1; x + 1 < w; ++x) {
      diff[x] = scalar::row_difference(in, x, w);
      smooth[x] = scalar::row_smoothing(in, x, w);
    }
    return;
  }
  const VF eighth = hn::Set(df, 0.125f), quarter = hn::Set(df, 0.25f);
  // Interior pixels 1 .. w-2; the last vector is shifted left to end at w-2.
  for (int x = 1;;) {
    const int bx = std::min(x, w - 1 - n);
    const VF left = hn::LoadU(df, in + bx - 1), right = hn::LoadU(df, in + bx + 1);
    hn::StoreU(hn::Sub(right, left), df, diff + bx);
    hn::StoreU(hn::Add(hn::Mul(hn::Add(left, right), eighth), hn::Mul(hn::LoadU(df, in + bx), quarter)), df,
               smooth + bx);
    if (bx + n >= w - 1) break;
    x = bx + n;
  }
}

// The column filters of rows up, here, down into one output row each.
void CombineRows(const float* du, const float* dc, const float* dd, const float* su, const float* sd, int w, float* gx,
                 float* gy) {
  const DF df;
  const int n = static_cast<int>(hn::Lanes(df));
  if (w < n) {
    for (int x = 0; x < w; ++x) {
      gx[x] = scalar::column_smoothing(du[x], dc[x], dd[x]);
      gy[x] = scalar::column_difference(su[x], sd[x]);
    }
    return;
  }
  const VF eighth = hn::Set(df, 0.125f), quarter = hn::Set(df, 0.25f);
  for (int x = 0;;) {
    const int bx = std::min(x, w - n);
    const VF s = hn::Add(hn::LoadU(df, du + bx), hn::LoadU(df, dd + bx));
    hn::StoreU(hn::Add(hn::Mul(s, eighth), hn::Mul(hn::LoadU(df, dc + bx), quarter)), df, gx + bx);
    hn::StoreU(hn::Sub(hn::LoadU(df, sd + bx), hn::LoadU(df, su + bx)), df, gy + bx);
    if (bx + n >= w) break;
    x = bx + n;
  }
}

void SobelPair(const float* image, std::ptrdiff_t stride, int w, int h, float* gx, float* gy,
               std::ptrdiff_t out_stride) {
  // Row r's filtered rows in slot r % 3.
  std::vector<float> diff(3 * static_cast<std::size_t>(w)), smooth(3 * static_cast<std::size_t>(w));
  auto slot = [w](std::vector<float>& v, int r) { return v.data() + static_cast<std::size_t>(r % 3) * w; };
  FilterRow(image, w, slot(diff, 0), slot(smooth, 0));
  for (int y = 0; y < h; ++y) {
    if (y + 1 < h) FilterRow(image + (y + 1) * stride, w, slot(diff, y + 1), slot(smooth, y + 1));
    const int up = std::max(y - 1, 0), down = std::min(y + 1, h - 1);
    CombineRows(slot(diff, up), slot(diff, y), slot(diff, down), slot(smooth, up), slot(smooth, down), w,
                gx + y * out_stride, gy + y * out_stride);
  }
}

std::int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace mn::kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mn::kernels {

HWY_EXPORT(SobelPair);
HWY_EXPORT(CompiledTarget);

void sobel_pair(const float* image, std::ptrdiff_t stride, int w, int h, float* gx, float* gy,
                std::ptrdiff_t out_stride) {
  if (w < 1 || h < 1) return;
  HWY_DYNAMIC_DISPATCH(SobelPair)(image, stride, w, h, gx, gy, out_stride);
}

std::int64_t sobel_target() { return HWY_DYNAMIC_DISPATCH(CompiledTarget)(); }

}  // namespace mn::kernels
#endif  // HWY_ONCE
