// SPDX-License-Identifier: Apache-2.0
// Image views: strides in bytes, sub-views, const conversion.
#include "core/image.h"

#include <gtest/gtest.h>

#include <vector>

namespace mn {
namespace {

TEST(ImageView, RowsFollowTheByteStride) {
  std::vector<std::uint8_t> buf(10 * 7, 0);
  GrayView v(buf.data(), 8, 7, 1, 10);  // 2 bytes of padding per row
  v.at(3, 2) = 42;
  EXPECT_EQ(buf[2 * 10 + 3], 42);
  EXPECT_EQ(v.row(6), buf.data() + 60);
}

TEST(ImageView, SubViewSharesMemoryAndStride) {
  std::vector<std::uint8_t> buf(3 * 16 * 9, 0);
  RgbView v = RgbView::packed(buf.data(), 16, 9, 3);
  EXPECT_EQ(v.stride_bytes, 48);
  RgbView s = v.sub(4, 5, 3, 2);
  s.at(1, 1, 2) = 7;
  EXPECT_EQ(v.at(5, 6, 2), 7);
  EXPECT_EQ(s.stride_bytes, v.stride_bytes);
  EXPECT_EQ(s.width, 3);
}

TEST(ImageView, FloatStrideIsInBytesToo) {
  std::vector<float> buf(5 * 4, 0.f);
  FloatView f(buf.data(), 4, 4, 1, 5 * sizeof(float));
  f.at(2, 3) = 1.5f;
  EXPECT_EQ(buf[3 * 5 + 2], 1.5f);
  ConstFloatView c = f;
  EXPECT_EQ(c.at(2, 3), 1.5f);
}

TEST(ImageView, EmptyViews) {
  EXPECT_TRUE(GrayView().empty());
  std::uint8_t px = 0;
  EXPECT_FALSE(GrayView::packed(&px, 1, 1).empty());
  EXPECT_TRUE(GrayView::packed(&px, 0, 1).empty());
}

}  // namespace
}  // namespace mn
