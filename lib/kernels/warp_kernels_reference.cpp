// SPDX-License-Identifier: Apache-2.0
// The scalar definitions of the warp kernels (see warp_kernels.h). Plain loops in the
// float arithmetic the SIMD versions use, so that the two differ only by rounding.
#include <algorithm>
#include <cmath>

#include "kernels/warp_kernels.h"
#include "kernels/warp_kernels_scalar.h"

namespace mn::kernels {

void gaussian_loglik_row_reference(const float* ref_row, int y, int width, const PlaneF& frame, const AffineF& m,
                                   float log_norm, float inv_two_sigma2, float outlier_log, float* out) {
  const float cx = m.a12 * static_cast<float>(y) + m.tx, cy = m.a22 * static_cast<float>(y) + m.ty;
  for (int x = 0; x < width; ++x) {
    const float fx = static_cast<float>(x);
    float v;
    if (scalar::sample(frame, std::fma(m.a11, fx, cx), std::fma(m.a21, fx, cy), &v)) {
      const float r = ref_row[x] - v;
      out[x] += log_norm - inv_two_sigma2 * r * r;
    } else {
      out[x] += outlier_log;
    }
  }
}

void residual_row_u8_reference(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int y, int x_begin, int x_end,
                               const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                               float* count) {
  const float cx = m.a12 * static_cast<float>(y) + m.tx, cy = m.a22 * static_cast<float>(y) + m.ty;
  for (int x = x_begin; x < x_end; ++x)
    scalar::residual_pixel(ref_row, mask_row, x, cx, cy, frame, m, tau, cap, cost, fails, count);
}

CostSums huber_cost_reference(const Support& s, const PlaneF& frame, const AffineF& m, float c) {
  CostSums t;
  for (std::size_t i = 0; i < s.n; ++i) {
    float v;
    if (!scalar::sample(frame, scalar::warp_x(m, s.x[i], s.y[i]), scalar::warp_y(m, s.x[i], s.y[i]), &v)) continue;
    const float r = s.value[i] - v;
    t.cost += s.weight[i] * scalar::huber(r, c);
    t.weight += s.weight[i];
    t.sq += s.weight[i] * (r * r);
  }
  return t;
}

void gauss_newton_sums_reference(const Support& s, const PlaneF& image, const PlaneF& gx, const PlaneF& gy,
                                 const AffineF& m, float c, NormalEquations* out) {
  *out = NormalEquations{};
  for (std::size_t i = 0; i < s.n; ++i) {
    const float qx = scalar::warp_x(m, s.x[i], s.y[i]), qy = scalar::warp_y(m, s.x[i], s.y[i]);
    float v, dx = 0.0f, dy = 0.0f;
    if (!scalar::sample(image, qx, qy, &v)) continue;
    scalar::sample(gx, qx, qy, &dx);
    scalar::sample(gy, qx, qy, &dy);
    const float r = s.value[i] - v;
    const float a = std::fabs(r);
    const float w = s.weight[i] * (a <= c ? 1.0f : c / a);
    const float j[6] = {dx * s.x[i], dx * s.y[i], dy * s.x[i], dy * s.y[i], dx, dy};
    int k = 0;
    for (int row = 0; row < 6; ++row) {
      const float wj = w * j[row];
      for (int col = 0; col <= row; ++col) out->h[k++] += wj * j[col];
      out->g[row] += wj * r;
    }
  }
}

void mean_field_row_reference(const LabelPlanes& p, int y, float beta) {
  for (int x = 0; x < p.width; ++x) scalar::mean_field_pixel(p, y, x, beta);
}

}  // namespace mn::kernels
