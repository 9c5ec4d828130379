// SPDX-License-Identifier: Apache-2.0
// The particle filter's template cost (Eq. 24): how badly a link's template matches the
// frame under each of many candidate poses. One call scores all candidates of one link,
// so that the template is read once per pose from cache and the weight sum once per call.
//
// Sampling is warp_kernels.h's bilinear one (same inside rule, same 2x2 footprint). The
// scalar reference (template_cost_reference.cpp) defines the result; the Highway version
// (template_cost_hwy.cpp) agrees with it to float rounding on every compiled target, and
// the targets with fused multiply-adds (AVX2, AVX-512, NEON, SVE) agree bit for bit.
// Neither allocates: the tracker calls this on its allocation-free per-frame path.
#pragma once

#include <cstddef>
#include <cstdint>

#include "kernels/warp_kernels.h"

namespace mn::kernels {

/// Eq. 24's inner term for one link under `count` candidate poses: for each pose k,
/// out[k] = sum_i w_i r_ik^2 / sum_i w_i, with r_ik = value_i - frame(poses[k](x_i, y_i))
/// when that point samples inside the frame, and r_ik = outside_residual when it does not
/// (a link pushed out of the picture must not look cheap). sum_i w_i = 0 gives out[k] = 0.
/// NaN coordinates count as outside.
void template_costs(const Support& tmpl, const PlaneF& frame, const AffineF* poses, std::size_t count,
                    float outside_residual, float* out);
void template_costs_reference(const Support& tmpl, const PlaneF& frame, const AffineF* poses, std::size_t count,
                              float outside_residual, float* out);

/// The Highway target template_costs dispatches to on this CPU (for tests).
std::int64_t template_cost_target();

}  // namespace mn::kernels
