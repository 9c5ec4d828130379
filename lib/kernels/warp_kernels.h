// SPDX-License-Identifier: Apache-2.0
// The hot loops of motion estimation, fused: an affine warp of reference pixels into a
// frame, a bilinear sample there, the residual, and what each caller sums of it.
//
// - gaussian_loglik_row: the E-step's residual term (Eq. 3) for one row of I_0;
// - huber_cost: the M-step's robust cost (what the line search compares);
// - gauss_newton_sums: the M-step's normal equations J^T W J, J^T W r (Eq. 10, IRLS);
// - mean_field_row: one mean-field sweep of the MRF posterior (the E-step's prior);
// - residual_row_u8: a motion's residuals over the window on 8-bit frames (what the
//   split stage and the support refinement judge a link's motion by).
//
// Each has a scalar reference (`*_reference`, warp_kernels_reference.cpp) that defines
// it, in the same float arithmetic; the Highway versions (warp_kernels_hwy.cpp) run on
// the best target this CPU has and are compared with the reference on every compiled
// target (tests/unit/kernels). They agree to float rounding, not bit for bit: the SIMD
// code fuses multiply-adds and sums in another order. Among themselves the targets with
// fused multiply-adds (AVX2, AVX-512, NEON, SVE) agree bit for bit: the sums keep 16
// partials whatever the vector width, so the model a binary learns does not depend on
// which of those targets the CPU has (an x86 and an arm64 build may still differ: the
// scalar code around the kernels is compiled for each architecture's baseline).
//
// Bilinear sampling is the one of registration.h: a point samples when it lies in
// [0, w-1] x [0, h-1] and reads the 2x2 pixels whose top-left is (min(floor x, w-2),
// min(floor y, h-2)). Images must be at least 2x2.
#pragma once

#include <cstddef>
#include <cstdint>

namespace mn::kernels {

/// A single-channel float image; `stride` in floats.
struct PlaneF {
  const float* data = nullptr;
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
};

/// A single-channel 8-bit image; `stride` in bytes. Its rows lie in one buffer: the
/// kernels read a 2x2 neighbourhood as two 32-bit words, the top one running up to two
/// bytes into the next row, the bottom one starting two bytes before its own.
struct PlaneU8 {
  const std::uint8_t* data = nullptr;
  int width = 0, height = 0;
  std::ptrdiff_t stride = 0;
};

/// x' = a11 x + a12 y + tx, y' = a21 x + a22 y + ty, in float.
struct AffineF {
  float a11 = 1, a12 = 0, a21 = 0, a22 = 1, tx = 0, ty = 0;
};

/// Reference pixels taking part in a registration, as parallel arrays of n entries.
struct Support {
  const float* x = nullptr;
  const float* y = nullptr;
  const float* value = nullptr;   // I_0 at (x, y)
  const float* weight = nullptr;  // e.g. the layer posterior lambda
  std::size_t n = 0;
};

/// out[x] += inside ? log_norm - inv_two_sigma2 * r^2 : outlier_log, r = ref_row[x] -
/// frame(m(x, y)), for x in [0, width).
void gaussian_loglik_row(const float* ref_row, int y, int width, const PlaneF& frame, const AffineF& m, float log_norm,
                         float inv_two_sigma2, float outlier_log, float* out);
void gaussian_loglik_row_reference(const float* ref_row, int y, int width, const PlaneF& frame, const AffineF& m,
                                   float log_norm, float inv_two_sigma2, float outlier_log, float* out);

/// Sums over the support pixels that sample inside the frame: weight * huber(r), weight,
/// weight * r^2, with r = value - frame(m(x, y)) and huber(r) = r^2 / 2 up to |r| = c.
struct CostSums {
  double cost = 0, weight = 0, sq = 0;
};
CostSums huber_cost(const Support& s, const PlaneF& frame, const AffineF& m, float c);
CostSums huber_cost_reference(const Support& s, const PlaneF& frame, const AffineF& m, float c);

/// The Gauss-Newton normal equations of the affine registration with Huber IRLS
/// weights w = weight * min(1, c / |r|): J = (gx x, gx y, gy x, gy y, gx, gy) at each
/// support pixel that samples inside, H = sum w J J^T (lower triangle, row-major:
/// h[i (i + 1) / 2 + j] for j <= i), g = sum w r J.
struct NormalEquations {
  double h[21] = {};
  double g[6] = {};
};
void gauss_newton_sums(const Support& s, const PlaneF& image, const PlaneF& gx, const PlaneF& gy, const AffineF& m,
                       float c, NormalEquations* out);
void gauss_newton_sums_reference(const Support& s, const PlaneF& image, const PlaneF& gx, const PlaneF& gy,
                                 const AffineF& m, float c, NormalEquations* out);

/// One mean-field sweep on row y of `labels` label planes (each `width` x `height`,
/// stride `stride` floats): out_k(x) = softmax_k(loglik_k(x) + beta * (sum of the
/// 4-neighbours' q_k)), neighbours outside the image counted as 0. The result goes to
/// one row per label (`out`, `width` floats each), so that a sweep needs no second set
/// of planes: the caller writes row y back once row y + 1 has been computed.
struct LabelPlanes {
  const float* const* loglik = nullptr;  // [labels] planes
  const float* const* q = nullptr;       // [labels] current posteriors
  float* const* out = nullptr;           // [labels] rows receiving row y's result
  int labels = 0, width = 0, height = 0;
  std::ptrdiff_t stride = 0;
};
void mean_field_row(const LabelPlanes& p, int y, float beta);
void mean_field_row_reference(const LabelPlanes& p, int y, float beta);

/// One row of a motion's residual maps: for x in [x_begin, x_end) with mask_row[x] != 0
/// whose m(x, y) samples inside the frame, r = |ref_row[x] - frame(m(x, y))| adds
/// min(r, cap) to cost[x], 1 to fails[x] when r > tau, and 1 to count[x].
void residual_row_u8(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int y, int x_begin, int x_end,
                     const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                     float* count);
void residual_row_u8_reference(const std::uint8_t* ref_row, const std::uint8_t* mask_row, int y, int x_begin, int x_end,
                               const PlaneU8& frame, const AffineF& m, float tau, float cap, float* cost, float* fails,
                               float* count);

/// The Highway target the kernels above dispatch to on this CPU (for tests).
std::int64_t warp_kernels_target();

/// Most labels mean_field_row takes (its per-pixel scratch lives on the stack).
constexpr int kMaxLabels = 32;

}  // namespace mn::kernels
