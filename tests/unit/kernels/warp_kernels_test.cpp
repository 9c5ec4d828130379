// SPDX-License-Identifier: Apache-2.0
// Every compiled Highway target of the warp kernels against their scalar reference:
// odd sizes and tails, unaligned starts, padded strides, points on and past the image
// edges, NaN coordinates; plus closed-form checks of the reference itself.
#include "kernels/warp_kernels.h"

#include <gtest/gtest.h>
#include <hwy/targets.h>
#include <hwy/tests/hwy_gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "../expect_targets.h"

namespace mn::kernels {
namespace {

// A float image with `pad` floats after each row and an unaligned start.
struct Image {
  std::vector<float> store;
  PlaneF plane;
  Image(int w, int h, int pad, std::uint32_t seed) : store(static_cast<std::size_t>((w + pad) * h + 1)) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 255.0f);
    for (float& v : store) v = u(rng);
    plane = {store.data() + 1, w, h, w + pad};
  }
};

// Support points spread over and beyond the image (about a fifth land outside).
struct Points {
  std::vector<float> x, y, value, weight;
  Support support(std::size_t offset) const {
    return {x.data() + offset, y.data() + offset, value.data() + offset, weight.data() + offset, x.size() - offset};
  }
};
Points MakePoints(std::size_t n, int w, int h, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> ux(-0.1f * w, 1.1f * w), uy(-0.1f * h, 1.1f * h), u(0.0f, 255.0f),
      uw(0.0f, 1.0f);
  Points p;
  for (std::size_t i = 0; i < n; ++i) {
    p.x.push_back(ux(rng));
    p.y.push_back(uy(rng));
    p.value.push_back(u(rng));
    p.weight.push_back(uw(rng));
  }
  if (n > 3) {  // exact edges and a NaN
    p.x[0] = static_cast<float>(w - 1);
    p.y[0] = static_cast<float>(h - 1);
    p.x[1] = 0.0f;
    p.y[1] = 0.0f;
    p.x[2] = NAN;
  }
  return p;
}

const AffineF kMotion{1.02f, -0.05f, 0.04f, 0.97f, 3.3f, -2.1f};

double Rel(double a, double b) { return std::fabs(a - b) / std::max(1.0, std::max(std::fabs(a), std::fabs(b))); }

class WarpKernels : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(WarpKernels);

TEST_P(WarpKernels, DispatchesToTheTargetUnderTest) { EXPECT_EQ(warp_kernels_target(), GetParam()); }

TEST_P(WarpKernels, LoglikRowMatchesReference) {
  for (int w : {2, 3, 7, 15, 16, 17, 31, 33, 64, 65, 641})
    for (int h : {2, 5}) {
      const Image frame(w, h, 3, 11 + w);
      const Image ref(w + 2, 1, 0, 29 + w);
      for (int offset : {0, 1}) {
        std::vector<float> out_simd(w + 2, 1.5f), out_ref(w + 2, 1.5f);
        const int width = w - offset;
        gaussian_loglik_row(ref.plane.data + offset, 1, width, frame.plane, kMotion, -2.5f, 0.01f, -5.5f,
                            out_simd.data() + offset);
        gaussian_loglik_row_reference(ref.plane.data + offset, 1, width, frame.plane, kMotion, -2.5f, 0.01f, -5.5f,
                                      out_ref.data() + offset);
        for (int x = 0; x < w + 2; ++x)
          ASSERT_NEAR(out_simd[x], out_ref[x], 2e-3f * std::max(1.0f, std::fabs(out_ref[x])))
              << "w " << w << " h " << h << " offset " << offset << " x " << x;
      }
    }
}

TEST_P(WarpKernels, HuberCostMatchesReference) {
  for (std::size_t n : {1, 3, 7, 8, 9, 17, 100, 5000, 20001})
    for (std::size_t offset : {0, 1}) {
      if (offset >= n) continue;
      const Image frame(37, 23, 5, 7);
      const Points p = MakePoints(n, 37, 23, 3 + static_cast<std::uint32_t>(n));
      const CostSums a = huber_cost(p.support(offset), frame.plane, kMotion, 6.0f);
      const CostSums b = huber_cost_reference(p.support(offset), frame.plane, kMotion, 6.0f);
      EXPECT_LT(Rel(a.cost, b.cost), 1e-4) << n;
      EXPECT_LT(Rel(a.weight, b.weight), 1e-5) << n;
      EXPECT_LT(Rel(a.sq, b.sq), 1e-4) << n;
    }
}

TEST_P(WarpKernels, GaussNewtonSumsMatchReference) {
  for (std::size_t n : {1, 5, 8, 16, 33, 4097, 12000})
    for (std::size_t offset : {0, 3}) {
      if (offset >= n) continue;
      const Image image(41, 29, 2, 1), gx(41, 29, 2, 2), gy(41, 29, 2, 3);
      const Points p = MakePoints(n, 41, 29, 17 + static_cast<std::uint32_t>(n));
      NormalEquations a, b;
      gauss_newton_sums(p.support(offset), image.plane, gx.plane, gy.plane, kMotion, 6.0f, &a);
      gauss_newton_sums_reference(p.support(offset), image.plane, gx.plane, gy.plane, kMotion, 6.0f, &b);
      // Relative to the largest entry: sums of mixed signs may cancel to near zero.
      double scale = 1.0;
      for (double v : b.h) scale = std::max(scale, std::fabs(v));
      for (int k = 0; k < 21; ++k) EXPECT_LT(std::fabs(a.h[k] - b.h[k]) / scale, 1e-5) << "n " << n << " h" << k;
      double gscale = 1.0;
      for (double v : b.g) gscale = std::max(gscale, std::fabs(v));
      for (int k = 0; k < 6; ++k) EXPECT_LT(std::fabs(a.g[k] - b.g[k]) / gscale, 1e-5) << "n " << n << " g" << k;
    }
}

// Runs of a row under a near-translation: the lanes' neighbourhoods lie side by side
// and the kernels load them instead of gathering (warp_kernels_hwy.cpp: Sample); the
// runs cross the image's edges, so that some vectors take each path.
TEST_P(WarpKernels, RowRunsUnderATranslationMatchReference) {
  const int w = 45, h = 21;
  const Image image(w, h, 3, 5), gx(w, h, 3, 6), gy(w, h, 3, 7);
  Points p;
  for (int y = -2; y < h + 2; ++y)
    for (int x = -5; x < w + 5; ++x) {
      p.x.push_back(static_cast<float>(x));
      p.y.push_back(static_cast<float>(y));
      p.value.push_back(static_cast<float>((x * 37 + y * 11) % 251));
      p.weight.push_back(0.25f + static_cast<float>((x + y) & 3) * 0.25f);
    }
  for (const AffineF& m : {AffineF{1, 0, 0, 1, 0.37f, -0.61f}, AffineF{1, 0, 0, 1, -3.0f, 2.0f},
                           AffineF{1.001f, 0.002f, -0.003f, 0.999f, 1.25f, 0.5f}}) {
    const CostSums a = huber_cost(p.support(0), image.plane, m, 6.0f);
    const CostSums b = huber_cost_reference(p.support(0), image.plane, m, 6.0f);
    EXPECT_LT(Rel(a.cost, b.cost), 1e-4);
    EXPECT_EQ(a.weight, b.weight);
    EXPECT_LT(Rel(a.sq, b.sq), 1e-4);
    NormalEquations na, nb;
    gauss_newton_sums(p.support(0), image.plane, gx.plane, gy.plane, m, 6.0f, &na);
    gauss_newton_sums_reference(p.support(0), image.plane, gx.plane, gy.plane, m, 6.0f, &nb);
    double scale = 1.0;
    for (double v : nb.h) scale = std::max(scale, std::fabs(v));
    for (int k = 0; k < 21; ++k) EXPECT_LT(std::fabs(na.h[k] - nb.h[k]) / scale, 1e-5) << "h" << k;
    for (int k = 0; k < 6; ++k) EXPECT_LT(std::fabs(na.g[k] - nb.g[k]) / scale, 1e-5) << "g" << k;
    const Image ref(w + 8, 1, 0, 3);
    for (int y : {0, 7, h - 1}) {
      std::vector<float> out_simd(w + 8, 0.5f), out_ref(w + 8, 0.5f);
      gaussian_loglik_row(ref.plane.data, y, w + 8, image.plane, m, -2.5f, 0.01f, -5.5f, out_simd.data());
      gaussian_loglik_row_reference(ref.plane.data, y, w + 8, image.plane, m, -2.5f, 0.01f, -5.5f, out_ref.data());
      for (int x = 0; x < w + 8; ++x)
        ASSERT_NEAR(out_simd[x], out_ref[x], 2e-3f * std::max(1.0f, std::fabs(out_ref[x]))) << "y " << y << " x " << x;
    }
  }
}

TEST_P(WarpKernels, MeanFieldRowMatchesReference) {
  for (int labels : {2, 5, 13})
    for (int w : {3, 9, 17, 18, 19, 40, 161}) {
      const int h = 4;
      const int stride = w + 3;
      std::mt19937 rng(labels * 100 + w);
      std::uniform_real_distribution<float> ll(-40.0f, 0.0f), q(0.0f, 1.0f);
      std::vector<std::vector<float>> lls(labels), qs(labels), a(labels), b(labels);
      std::vector<const float*> llp, qp;
      std::vector<float*> ap, bp;
      for (int k = 0; k < labels; ++k) {
        lls[k].resize(stride * h);
        qs[k].resize(stride * h);
        for (float& v : lls[k]) v = ll(rng);
        for (float& v : qs[k]) v = q(rng);
        a[k].assign(stride * h, -1.0f);
        b[k].assign(stride * h, -1.0f);
        llp.push_back(lls[k].data());
        qp.push_back(qs[k].data());
        ap.push_back(a[k].data());
        bp.push_back(b[k].data());
      }
      // Each row's result into that row of a and b (padding left untouched, and checked).
      for (int y = 0; y < h; ++y) {
        std::vector<float*> arow(labels), brow(labels);
        for (int k = 0; k < labels; ++k) {
          arow[k] = ap[k] + y * stride;
          brow[k] = bp[k] + y * stride;
        }
        mean_field_row({llp.data(), qp.data(), arow.data(), labels, w, h, stride}, y, 1.2f);
        mean_field_row_reference({llp.data(), qp.data(), brow.data(), labels, w, h, stride}, y, 1.2f);
      }
      for (int k = 0; k < labels; ++k)
        for (int i = 0; i < stride * h; ++i) {
          ASSERT_NEAR(a[k][i], b[k][i], 2e-6f) << "labels " << labels << " w " << w << " k " << k << " i " << i;
          if (i % stride >= w) {
            ASSERT_EQ(a[k][i], -1.0f) << "wrote past the row: k " << k << " i " << i;
          }
        }
    }
}

// An 8-bit frame in a buffer exactly as long as its rows need (the last row unpadded),
// so that a read past it is caught by AddressSanitizer on the targets whose gathers are
// plain loads (SSSE3, SSE4, EMU128, scalar; AVX2's gather instruction is not instrumented).
struct Bytes {
  std::vector<std::uint8_t> store;
  PlaneU8 plane;
  Bytes(int w, int h, int pad, std::uint32_t seed) : store(static_cast<std::size_t>((w + pad) * (h - 1) + w)) {
    std::mt19937 rng(seed);
    std::uniform_int_distribution<int> u(0, 255);
    for (std::uint8_t& v : store) v = static_cast<std::uint8_t>(u(rng));
    plane = {store.data(), w, h, w + pad};
  }
};

TEST_P(WarpKernels, ResidualRowU8MatchesReference) {
  for (int w : {2, 3, 7, 15, 16, 17, 33, 65, 641})
    for (int h : {2, 5})
      for (int pad : {0, 1, 3}) {
        const Bytes frame(w, h, pad, 7 + w + pad);
        const Bytes ref(w + 2, 1, 0, 31 + w);
        std::vector<std::uint8_t> mask(w + 2);
        for (int x = 0; x < w + 2; ++x) mask[x] = (x * 7) % 5 ? 255 : 0;
        // kMotion (points on and off the frame), the identity on the last row, whose
        // 2x2 neighbourhoods end at the frame's last byte, and a subpixel shift (both
        // loaded side by side, not gathered, where a row's run stays inside).
        for (const auto& [m, y] :
             {std::pair{kMotion, 1}, std::pair{AffineF{}, h - 1}, std::pair{AffineF{1, 0, 0, 1, 0.4f, 0.3f}, 0}})
          for (int begin : {0, 1}) {
            std::vector<float> simd[3], scalar[3];
            for (int k = 0; k < 3; ++k) simd[k] = scalar[k] = std::vector<float>(w + 2, 0.5f * k);
            residual_row_u8(ref.store.data(), mask.data(), y, begin, w, frame.plane, m, 10.37f, 40.0f, simd[0].data(),
                            simd[1].data(), simd[2].data());
            residual_row_u8_reference(ref.store.data(), mask.data(), y, begin, w, frame.plane, m, 10.37f, 40.0f,
                                      scalar[0].data(), scalar[1].data(), scalar[2].data());
            for (int x = 0; x < w + 2; ++x) {
              ASSERT_NEAR(simd[0][x], scalar[0][x], 1e-3f) << "w " << w << " h " << h << " pad " << pad << " x " << x;
              ASSERT_EQ(simd[1][x], scalar[1][x]) << "w " << w << " h " << h << " pad " << pad << " x " << x;
              ASSERT_EQ(simd[2][x], scalar[2][x]) << "w " << w << " h " << h << " pad " << pad << " x " << x;
            }
          }
      }
}

// ------------------------------------------------------------------ one result on every FMA target

// What every kernel returns on one input set, as raw bits to compare.
std::vector<std::uint64_t> KernelOutputs() {
  std::vector<std::uint64_t> out;
  const auto put = [&out](double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, sizeof bits);
    out.push_back(bits);
  };
  const auto put_all = [&out](const std::vector<float>& v) {
    for (float f : v) {
      std::uint32_t bits;
      std::memcpy(&bits, &f, sizeof bits);
      out.push_back(bits);
    }
  };
  const Image image(53, 31, 3, 41), gx(53, 31, 3, 42), gy(53, 31, 3, 43);
  for (std::size_t n : {1, 7, 16, 17, 100, 1023, 1025, 20001}) {
    const Points p = MakePoints(n, 53, 31, 5 + static_cast<std::uint32_t>(n));
    const CostSums c = huber_cost(p.support(0), image.plane, kMotion, 6.0f);
    put(c.cost), put(c.weight), put(c.sq);
    NormalEquations ne;
    gauss_newton_sums(p.support(0), image.plane, gx.plane, gy.plane, kMotion, 6.0f, &ne);
    for (double v : ne.h) put(v);
    for (double v : ne.g) put(v);
  }
  const Image ref(60, 1, 0, 44);
  for (int w : {17, 53}) {
    std::vector<float> row(w, 0.25f);
    gaussian_loglik_row(ref.plane.data, 5, w, image.plane, kMotion, -2.5f, 0.01f, -5.5f, row.data());
    put_all(row);
  }
  for (int w : {9, 17, 18, 19, 40, 161}) {
    const int labels = 3, h = 3;
    std::mt19937 rng(w);
    std::uniform_real_distribution<float> ll(-40.0f, 0.0f), q(0.0f, 1.0f);
    std::vector<std::vector<float>> lls(labels), qs(labels), res(labels);
    std::vector<const float*> llp, qp;
    std::vector<float*> rp;
    for (int k = 0; k < labels; ++k) {
      for (int i = 0; i < w * h; ++i) lls[k].push_back(ll(rng)), qs[k].push_back(q(rng));
      res[k].assign(w, 0.0f);
      llp.push_back(lls[k].data());
      qp.push_back(qs[k].data());
      rp.push_back(res[k].data());
    }
    mean_field_row({llp.data(), qp.data(), rp.data(), labels, w, h, w}, 1, 1.2f);
    for (const auto& r : res) put_all(r);
  }
  return out;
}

// The kernels' results must not depend on which SIMD target runs (a model an x86 build
// learns on an AVX2 host must be the one it learns on an AVX-512 host, and an arm64
// build's on NEON the one on SVE): every target with fused multiply-adds gives the
// same bits. (The targets without, mn::test::unfused_targets, are held only to the
// reference.)
TEST(WarpKernelsTargets, EveryFmaTargetGivesTheSameBits) {
  mn::test::expect_same_bits_on_fma_targets([](std::int64_t target) {
    EXPECT_EQ(warp_kernels_target(), target);
    return KernelOutputs();
  });
}

// ------------------------------------------------------------------ the reference itself

TEST(WarpKernelsReference, ResidualRowOfAShiftedFrameAddsOnlyWhereItSamples) {
  // frame(x, y) = ref(x - 2) + 30 on every row: under the motion x' = x + 2 each pixel
  // whose x + 2 lies in the frame sees residual 30 exactly; the others add nothing.
  const int w = 12, h = 3;
  std::vector<std::uint8_t> ref(w), mask(w, 255), frame(w * h);
  for (int x = 0; x < w; ++x) ref[x] = static_cast<std::uint8_t>(10 + 9 * x);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) frame[y * w + x] = static_cast<std::uint8_t>(x >= 2 ? ref[x - 2] + 30 : 0);
  mask[4] = 0;
  std::vector<float> cost(w), fails(w), count(w);
  AffineF shift;
  shift.tx = 2.0f;
  residual_row_u8_reference(ref.data(), mask.data(), 1, 0, w, {frame.data(), w, h, w}, shift, 20.0f, 25.0f, cost.data(),
                            fails.data(), count.data());
  for (int x = 0; x < w; ++x) {
    const bool sampled = x != 4 && x + 2 <= w - 1;
    EXPECT_EQ(count[x], sampled ? 1.0f : 0.0f) << x;
    EXPECT_EQ(cost[x], sampled ? 25.0f : 0.0f) << x;  // 30, capped at 25
    EXPECT_EQ(fails[x], sampled ? 1.0f : 0.0f) << x;  // 30 > tau = 20
  }
}

TEST(WarpKernelsReference, SamplesALinearRampExactly) {
  // I(x, y) = 2x + 3y: bilinear sampling reproduces it anywhere inside, edges included.
  std::vector<float> img(6 * 4);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) img[y * 6 + x] = 2.0f * x + 3.0f * y;
  const PlaneF p{img.data(), 6, 4, 6};
  const float xs[] = {0.0f, 2.25f, 5.0f, 4.5f}, ys[] = {0.0f, 1.5f, 3.0f, 0.75f};
  const float vals[] = {0, 0, 0, 0}, wts[] = {1, 1, 1, 1};
  const CostSums s = huber_cost_reference({xs, ys, vals, wts, 4}, p, AffineF{}, 1e9f);
  double expect = 0;
  for (int i = 0; i < 4; ++i) expect += std::pow(2.0 * xs[i] + 3.0 * ys[i], 2);
  EXPECT_NEAR(s.sq, expect, 1e-3);
  EXPECT_DOUBLE_EQ(s.weight, 4.0);
  // Just outside the last column: not sampled.
  const float out_x[] = {5.001f}, out_y[] = {1.0f};
  EXPECT_EQ(huber_cost_reference({out_x, out_y, vals, wts, 1}, p, AffineF{}, 1.0f).weight, 0.0);
}

TEST(WarpKernelsReference, GaussNewtonOfATranslationIsTheGradientOuterProduct) {
  // Constant gradients (gx, gy) = (1, 2) and identity warp: H's translation block is
  // sum w (1, 2)(1, 2)^T and g's is sum w r (1, 2).
  std::vector<float> img(8 * 8, 10.0f), gx(8 * 8, 1.0f), gy(8 * 8, 2.0f);
  const PlaneF pi{img.data(), 8, 8, 8}, px{gx.data(), 8, 8, 8}, py{gy.data(), 8, 8, 8};
  const float xs[] = {1, 2, 3}, ys[] = {1, 1, 4}, vals[] = {12, 11, 10}, wts[] = {1, 0.5f, 2};
  NormalEquations ne;
  gauss_newton_sums_reference({xs, ys, vals, wts, 3}, pi, px, py, AffineF{}, 100.0f, &ne);
  EXPECT_NEAR(ne.h[14], 3.5, 1e-6);       // (4, 4): sum w gx gx
  EXPECT_NEAR(ne.h[19], 7.0, 1e-6);       // (5, 4): sum w gy gx
  EXPECT_NEAR(ne.h[20], 14.0, 1e-6);      // (5, 5): sum w gy gy
  EXPECT_NEAR(ne.g[4], 2.0 + 0.5, 1e-6);  // sum w r gx: r = 2, 1, 0
  EXPECT_NEAR(ne.g[5], 2 * 2.5, 1e-6);
}

TEST(WarpKernelsTargets, CompiledAndExercised) {
  std::string compiled, exercised;
  for (std::int64_t bits = HWY_TARGETS; bits != 0; bits &= bits - 1)
    compiled += std::string(" ") + hwy::TargetName(bits & -bits);
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) exercised += std::string(" ") + hwy::TargetName(t);
  RecordProperty("compiled", compiled);
  RecordProperty("exercised", exercised);
  std::printf("[ targets  ] compiled:%s\n[ targets  ] exercised on this CPU:%s\n", compiled.c_str(), exercised.c_str());
  EXPECT_FALSE(exercised.empty());
  mn::test::expect_exercised_targets(exercised);
}

}  // namespace
}  // namespace mn::kernels
