// SPDX-License-Identifier: Apache-2.0
// The scalar definition of the template cost (see template_cost.h): a plain loop over
// the template per pose, in the float arithmetic of the SIMD version, summed in double.
#include <cstddef>

#include "kernels/template_cost.h"
#include "kernels/warp_kernels_scalar.h"

namespace mn::kernels {

void template_costs_reference(const Support& tmpl, const PlaneF& frame, const AffineF* poses, std::size_t count,
                              float outside_residual, float* out) {
  double weight_sum = 0.0;
  for (std::size_t i = 0; i < tmpl.n; ++i) weight_sum += tmpl.weight[i];
  for (std::size_t k = 0; k < count; ++k) {
    if (weight_sum == 0.0) {
      out[k] = 0.0f;
      continue;
    }
    const AffineF& m = poses[k];
    double cost = 0.0;
    for (std::size_t i = 0; i < tmpl.n; ++i) {
      float v;
      const bool inside =
          scalar::sample(frame, scalar::warp_x(m, tmpl.x[i], tmpl.y[i]), scalar::warp_y(m, tmpl.x[i], tmpl.y[i]), &v);
      const float r = inside ? tmpl.value[i] - v : outside_residual;
      cost += tmpl.weight[i] * (r * r);
    }
    out[k] = static_cast<float>(cost / weight_sum);
  }
}

}  // namespace mn::kernels
