// SPDX-License-Identifier: Apache-2.0
// The E-step's shape and colour terms on every compiled Highway target against their
// scalar reference, bit for bit (odd widths and tails, each term alone and both, a
// singular-looking and a skewed covariance); plus closed-form checks of the reference.
#include "kernels/layer_terms.h"

#include <gtest/gtest.h>
#include <hwy/tests/hwy_gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <vector>

namespace mn::kernels {
namespace {

LayerTerms Terms(bool shape, bool colour, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  LayerTerms t;
  t.shape = shape;
  t.shape_weight = 0.5;
  t.mx = 120.3 + 40 * u(rng);
  t.my = 61.7 + 20 * u(rng);
  t.ixx = 1.0 / (400 + 100 * u(rng));
  t.iyy = 1.0 / (900 + 100 * u(rng));
  t.ixy = 1e-4 * u(rng);
  t.shape_log_norm = -9.1 + u(rng);
  t.colour = colour;
  t.colour_weight = 0.5;
  t.colour_log_norm = -12.4 + u(rng);
  for (double& m : t.mean) m = 128 + 100 * u(rng);
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k <= i; ++k) t.inverse[i * 3 + k] = t.inverse[k * 3 + i] = (i == k ? 0.02 : 0.003) * (1.5 + u(rng));
  return t;
}

class LayerTermsKernel : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(LayerTermsKernel);

TEST_P(LayerTermsKernel, DispatchesToTheTargetUnderTest) { EXPECT_EQ(layer_terms_target(), GetParam()); }

TEST_P(LayerTermsKernel, RowMatchesReferenceBitForBit) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> c(0.0f, 255.0f), o(-300.0f, 0.0f);
  for (int width : {1, 2, 3, 5, 8, 9, 17, 161, 640})
    for (const auto& [shape, colour] : {std::pair{true, true}, std::pair{true, false}, std::pair{false, true}})
      for (int y : {0, 13, 479}) {
        const LayerTerms t = Terms(shape, colour, static_cast<std::uint32_t>(width * 7 + y));
        std::vector<float> r(width), g(width), b(width), simd(width + 1), ref(width + 1);
        for (int x = 0; x < width; ++x) {
          r[x] = c(rng);
          g[x] = c(rng);
          b[x] = c(rng);
          simd[x] = ref[x] = o(rng);
        }
        simd[width] = ref[width] = 42.0f;  // must stay untouched
        add_layer_terms_row(r.data(), g.data(), b.data(), y, width, t, simd.data());
        add_layer_terms_row_reference(r.data(), g.data(), b.data(), y, width, t, ref.data());
        ASSERT_EQ(std::memcmp(simd.data(), ref.data(), sizeof(float) * (width + 1)), 0)
            << "width " << width << " y " << y << " shape " << shape << " colour " << colour;
      }
}

TEST(LayerTermsReference, AtTheMeansTheTermsAreTheirLogNorms) {
  LayerTerms t = Terms(true, true, 3);
  t.mx = 4;
  t.my = 2;
  const float r = static_cast<float>(t.mean[0] = 10), g = static_cast<float>(t.mean[1] = 20),
              b = static_cast<float>(t.mean[2] = 30);
  float out = 1.0f;
  add_layer_terms_row_reference(&r, &g, &b, 2, 0, t, &out);  // width 0: nothing added
  EXPECT_EQ(out, 1.0f);
  std::vector<float> rr(5, r), gg(5, g), bb(5, b), row(5, 0.0f);
  add_layer_terms_row_reference(rr.data(), gg.data(), bb.data(), 2, 5, t, row.data());
  EXPECT_NEAR(row[4], 0.5 * t.shape_log_norm + 0.5 * t.colour_log_norm, 1e-5);
  // One pixel to the left: the shape term falls by shape_weight * ixx / 2.
  EXPECT_NEAR(row[3], row[4] - 0.5 * 0.5 * t.ixx, 1e-5);
}

TEST(LayerTermsReference, ColourTermIsTheMahalanobisDistance) {
  LayerTerms t;
  t.colour = true;
  t.colour_weight = 1.0;
  t.colour_log_norm = 0.0;
  t.inverse[0] = 1.0 / 4, t.inverse[4] = 1.0 / 9, t.inverse[8] = 1.0 / 16;  // sigmas 2, 3, 4
  const float r = 2, g = 3, b = 4;                                          // one sigma off in each
  float out = 0.0f;
  add_layer_terms_row_reference(&r, &g, &b, 0, 1, t, &out);
  EXPECT_FLOAT_EQ(out, -1.5f);
}

}  // namespace
}  // namespace mn::kernels
