// SPDX-License-Identifier: Apache-2.0
// The fixed-width partial sums the Highway kernels sum a support into, so that every
// target with fused multiply-adds returns the same bits whatever its vector width:
// pixel i adds to partial i % kPartialSums (narrower vectors take turns, a wider one
// adds its 16-lane pieces in order), and the partials are added up in lane order, in
// double, at the same pixels on every target.
#pragma once

#include <algorithm>
#include <cstddef>

namespace mn::kernels {

inline constexpr std::size_t kPartialSums = 16;  // a power of two: every target's vectors tile it

/// The kPartialSums partials at `partial`, added in lane order in double; then zeroed.
inline double flush_partial_sums(float* partial) {
  double total = 0.0;
  for (std::size_t l = 0; l < kPartialSums; ++l) total += static_cast<double>(partial[l]);
  std::fill(partial, partial + kPartialSums, 0.0f);
  return total;
}

}  // namespace mn::kernels
