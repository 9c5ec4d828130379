// SPDX-License-Identifier: Apache-2.0
// Per-pixel scalar pieces shared by the reference kernels and by the edges and tails
// of the SIMD ones, so that both compute exactly the same thing there.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "kernels/warp_kernels.h"

namespace mn::kernels::scalar {

inline float warp_x(const AffineF& m, float x, float y) { return std::fma(m.a11, x, std::fma(m.a12, y, m.tx)); }
inline float warp_y(const AffineF& m, float x, float y) { return std::fma(m.a21, x, std::fma(m.a22, y, m.ty)); }

/// Bilinear sample (see warp_kernels.h) of a PlaneF or a PlaneU8; false outside
/// [0, w-1] x [0, h-1]. On a plane one pixel wide or high, the nearest pixel (the
/// kernels send such planes here).
template <class Plane>
inline bool sample(const Plane& p, float x, float y, float* out) {
  if (!(x >= 0.0f && y >= 0.0f && x <= static_cast<float>(p.width - 1) && y <= static_cast<float>(p.height - 1)))
    return false;
  if (p.width < 2 || p.height < 2) {
    *out = static_cast<float>(p.data[static_cast<std::ptrdiff_t>(std::lround(y)) * p.stride + std::lround(x)]);
    return true;
  }
  const int x0 = std::min(static_cast<int>(x), p.width - 2), y0 = std::min(static_cast<int>(y), p.height - 2);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const auto* r0 = p.data + y0 * p.stride + x0;
  const auto* r1 = r0 + p.stride;
  const float v00 = static_cast<float>(r0[0]), v01 = static_cast<float>(r0[1]);
  const float v10 = static_cast<float>(r1[0]), v11 = static_cast<float>(r1[1]);
  const float top = std::fma(fx, v01 - v00, v00);
  const float bottom = std::fma(fx, v11 - v10, v10);
  *out = std::fma(fy, bottom - top, top);
  return true;
}

/// One pixel of residual_row_u8.
inline void residual_pixel(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int x, float cx, float cy,
                           const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                           float* count) {
  if (!mask_row[x]) return;
  const float fx = static_cast<float>(x);
  float v;
  if (!sample(frame, std::fma(m.a11, fx, cx), std::fma(m.a21, fx, cy), &v)) return;
  const float r = std::fabs(static_cast<float>(ref_row[x]) - v);
  cost[x] += std::min(r, cap);
  fails[x] += r > tau ? 1.0f : 0.0f;
  count[x] += 1.0f;
}

inline float huber(float r, float c) {
  const float a = std::fabs(r);
  return a <= c ? 0.5f * r * r : c * (a - 0.5f * c);
}

/// One pixel of a mean-field sweep (see mean_field_row).
inline void mean_field_pixel(const LabelPlanes& p, int y, int x, float beta) {
  float a[kMaxLabels];
  float best = -INFINITY;
  const std::ptrdiff_t at = y * p.stride + x;
  for (int k = 0; k < p.labels; ++k) {
    const float* q = p.q[k] + at;
    float nb = 0.0f;
    if (x > 0) nb += q[-1];
    if (x + 1 < p.width) nb += q[1];
    if (y > 0) nb += q[-p.stride];
    if (y + 1 < p.height) nb += q[p.stride];
    a[k] = std::fma(beta, nb, p.loglik[k][at]);
    best = std::max(best, a[k]);
  }
  float z = 0.0f;
  for (int k = 0; k < p.labels; ++k) z += (a[k] = std::exp(a[k] - best));
  for (int k = 0; k < p.labels; ++k) p.out[k][x] = a[k] / z;
}

}  // namespace mn::kernels::scalar
