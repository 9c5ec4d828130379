// SPDX-License-Identifier: Apache-2.0
// The Sobel pair on every compiled Highway target against its scalar reference, bit for
// bit: widths and heights from 1 (the replicated edges alone) past a vector's length,
// padded strides; plus closed-form checks of the reference. (That the reference is
// cv::Sobel's arithmetic is tests/unit/acquire/registration_test.cpp's business.)
#include "kernels/sobel.h"

#include <gtest/gtest.h>
#include <hwy/tests/hwy_gtest.h>

#include <cstring>
#include <random>
#include <vector>

namespace mn::kernels {
namespace {

class SobelKernel : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(SobelKernel);

TEST_P(SobelKernel, DispatchesToTheTargetUnderTest) { EXPECT_EQ(sobel_target(), GetParam()); }

TEST_P(SobelKernel, MatchesReferenceBitForBit) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-300.0f, 300.0f);
  for (int w : {1, 2, 3, 4, 9, 10, 17, 18, 19, 33, 161})
    for (int h : {1, 2, 3, 7}) {
      const int stride = w + 3, out_stride = w + 1;
      std::vector<float> image(static_cast<std::size_t>(stride) * h);
      for (float& v : image) v = u(rng);
      std::vector<float> gx(static_cast<std::size_t>(out_stride) * h, 7.0f), gy = gx, rx = gx, ry = gx;
      sobel_pair(image.data(), stride, w, h, gx.data(), gy.data(), out_stride);
      sobel_pair_reference(image.data(), stride, w, h, rx.data(), ry.data(), out_stride);
      // The padding after each row included: neither writes there.
      ASSERT_EQ(std::memcmp(gx.data(), rx.data(), gx.size() * sizeof(float)), 0) << w << " x " << h;
      ASSERT_EQ(std::memcmp(gy.data(), ry.data(), gy.size() * sizeof(float)), 0) << w << " x " << h;
      for (int y = 0; y < h; ++y) ASSERT_EQ(gx[y * out_stride + w], 7.0f) << "wrote past row " << y;
    }
}

TEST(SobelReference, ARampHasItsSlopeAndFlatEdgesReplicateToHalfOfIt) {
  const int w = 6, h = 4;
  std::vector<float> image(w * h), gx(w * h), gy(w * h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) image[y * w + x] = 3.0f * x - 2.0f * y;
  sobel_pair_reference(image.data(), w, w, h, gx.data(), gy.data(), w);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Central differences over 2 px, weighted 1-2-1 (sum 4) and divided by 8: the
      // slope, halved where a replicated edge makes the difference one pixel long.
      EXPECT_FLOAT_EQ(gx[y * w + x], (x == 0 || x == w - 1) ? 1.5f : 3.0f) << x << ", " << y;
      EXPECT_FLOAT_EQ(gy[y * w + x], (y == 0 || y == h - 1) ? -1.0f : -2.0f) << x << ", " << y;
    }
}

}  // namespace
}  // namespace mn::kernels
