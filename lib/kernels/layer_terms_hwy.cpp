// SPDX-License-Identifier: Apache-2.0
// The Highway version of the E-step's shape and colour terms (see layer_terms.h): lanes
// are pixels of a row, in double, each operation of the scalar reference done once per
// vector in the reference's order (no fused multiply-adds: this file is compiled with
// -ffp-contract=off), so that the results are the reference's bit for bit.
#include <cstddef>
#include <cstdint>

#include "kernels/layer_terms.h"
#include "kernels/layer_terms_scalar.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "kernels/layer_terms_hwy.cpp"
#include "hwy/foreach_target.h"  // IWYU pragma: keep
#include "hwy/highway.h"

HWY_BEFORE_NAMESPACE();
namespace mn::kernels {
namespace HWY_NAMESPACE {
namespace {

namespace hn = hwy::HWY_NAMESPACE;

using DD = hn::ScalableTag<double>;
using DF = hn::Rebind<float, DD>;  // as many float lanes as DD has doubles
using VD = hn::Vec<DD>;

// One row c of C^-1 times d, summed from 0 term by term as the reference does.
HWY_INLINE VD RowTimes(const double* c, VD d0, VD d1, VD d2) {
  const DD dd;
  VD s = hn::Add(hn::Zero(dd), hn::Mul(hn::Set(dd, c[0]), d0));
  s = hn::Add(s, hn::Mul(hn::Set(dd, c[1]), d1));
  return hn::Add(s, hn::Mul(hn::Set(dd, c[2]), d2));
}

void AddLayerTermsRow(const float* r, const float* g, const float* b, int y, int width, const LayerTerms& t,
                      float* out) {
  const DD dd;
  const DF df;
  const int n = static_cast<int>(hn::Lanes(dd));
  const VD half = hn::Set(dd, 0.5), two = hn::Set(dd, 2.0);
  const VD dy = hn::Sub(hn::Set(dd, static_cast<double>(y)), hn::Set(dd, t.my));
  int x = 0;
  for (; x + n <= width; x += n) {
    VD v = hn::Zero(dd);
    if (t.shape) {
      const VD dx = hn::Sub(hn::Iota(dd, static_cast<double>(x)), hn::Set(dd, t.mx));
      // ixx dx dx + 2 ixy dx dy + iyy dy dy, left to right as C++ reads it.
      const VD xx = hn::Mul(hn::Mul(hn::Set(dd, t.ixx), dx), dx);
      const VD xy = hn::Mul(hn::Mul(hn::Mul(two, hn::Set(dd, t.ixy)), dx), dy);
      const VD yy = hn::Mul(hn::Mul(hn::Set(dd, t.iyy), dy), dy);
      const VD q = hn::Add(hn::Add(xx, xy), yy);
      v = hn::Add(v, hn::Mul(hn::Set(dd, t.shape_weight), hn::Sub(hn::Set(dd, t.shape_log_norm), hn::Mul(half, q))));
    }
    if (t.colour) {
      // (Named, not an array: SVE vectors cannot be array elements.)
      const VD d0 = hn::Sub(hn::PromoteTo(dd, hn::LoadU(df, r + x)), hn::Set(dd, t.mean[0]));
      const VD d1 = hn::Sub(hn::PromoteTo(dd, hn::LoadU(df, g + x)), hn::Set(dd, t.mean[1]));
      const VD d2 = hn::Sub(hn::PromoteTo(dd, hn::LoadU(df, b + x)), hn::Set(dd, t.mean[2]));
      VD dot = hn::Add(hn::Zero(dd), hn::Mul(d0, RowTimes(t.inverse, d0, d1, d2)));
      dot = hn::Add(dot, hn::Mul(d1, RowTimes(t.inverse + 3, d0, d1, d2)));
      dot = hn::Add(dot, hn::Mul(d2, RowTimes(t.inverse + 6, d0, d1, d2)));
      v = hn::Add(v,
                  hn::Mul(hn::Set(dd, t.colour_weight), hn::Sub(hn::Set(dd, t.colour_log_norm), hn::Mul(half, dot))));
    }
    hn::StoreU(hn::Add(hn::LoadU(df, out + x), hn::DemoteTo(df, v)), df, out + x);
  }
  for (; x < width; ++x) out[x] += static_cast<float>(scalar::layer_terms_pixel(r[x], g[x], b[x], x, y, t));
}

std::int64_t CompiledTarget() { return HWY_TARGET; }

}  // namespace
}  // namespace HWY_NAMESPACE
}  // namespace mn::kernels
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace mn::kernels {

HWY_EXPORT(AddLayerTermsRow);
HWY_EXPORT(CompiledTarget);

void add_layer_terms_row(const float* r, const float* g, const float* b, int y, int width, const LayerTerms& t,
                         float* out) {
  HWY_DYNAMIC_DISPATCH(AddLayerTermsRow)(r, g, b, y, width, t, out);
}

std::int64_t layer_terms_target() { return HWY_DYNAMIC_DISPATCH(CompiledTarget)(); }

}  // namespace mn::kernels
#endif  // HWY_ONCE
