// SPDX-License-Identifier: Apache-2.0
// The arena: alignment, exhaustion without growth, marks, the high-water mark.
#include "core/arena.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace mn {
namespace {

TEST(Arena, AllocatesAlignedPiecesInsideItsBlock) {
  alignas(64) unsigned char block[1024];
  Arena a(block, sizeof block);
  for (std::size_t align : {1u, 2u, 8u, 16u, 64u, 256u}) {
    void* p = a.allocate(3, align);
    ASSERT_NE(p, nullptr) << "align " << align;
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(p) % align, 0u);
    EXPECT_GE(static_cast<unsigned char*>(p), block);
    EXPECT_LE(static_cast<unsigned char*>(p) + 3, block + sizeof block);
  }
}

TEST(Arena, ReturnsNullWhenExhaustedAndKeepsWorkingAfterRewind) {
  Arena a(256);
  ASSERT_TRUE(a.valid());
  EXPECT_TRUE(a.owns_memory());
  ASSERT_NE(a.allocate(200, 1), nullptr);
  EXPECT_EQ(a.allocate(100, 1), nullptr);  // does not fit: no growth
  EXPECT_EQ(a.used(), 200u);
  EXPECT_NE(a.allocate(56, 1), nullptr);  // exactly fills it
  EXPECT_EQ(a.allocate(1, 1), nullptr);
  a.reset();
  EXPECT_EQ(a.used(), 0u);
  EXPECT_NE(a.allocate(256, 1), nullptr);
}

TEST(Arena, HugeRequestsDoNotWrapAround) {
  Arena a(128);
  EXPECT_EQ(a.allocate(SIZE_MAX, 1), nullptr);
  EXPECT_EQ(a.allocate(SIZE_MAX - 8, 64), nullptr);
  EXPECT_EQ(a.allocate_array<double>(SIZE_MAX / 4), nullptr);
  EXPECT_EQ(a.used(), 0u);
}

TEST(Arena, RejectsBadAlignment) {
  Arena a(128);
  EXPECT_EQ(a.allocate(8, 3), nullptr);
  EXPECT_EQ(a.allocate(8, 0), nullptr);
  EXPECT_EQ(a.allocate(8, 8192), nullptr);
}

TEST(Arena, HighWaterMarkRemembersThePeakAcrossRewinds) {
  Arena a(4096);
  const std::size_t m = a.mark();
  ASSERT_NE(a.allocate(1000, 1), nullptr);
  const std::size_t m2 = a.mark();
  ASSERT_NE(a.allocate(500, 1), nullptr);
  a.rewind(m2);
  EXPECT_EQ(a.used(), 1000u);
  a.rewind(m);
  EXPECT_EQ(a.used(), 0u);
  EXPECT_EQ(a.high_water(), 1500u);
  a.reset_high_water();
  EXPECT_EQ(a.high_water(), 0u);
}

TEST(Arena, AllocateArrayIsUsableMemory) {
  Arena a(64 * 1024);
  float* f = a.allocate_array<float>(1000);
  ASSERT_NE(f, nullptr);
  for (int i = 0; i < 1000; ++i) f[i] = static_cast<float>(i);
  double s = 0;
  for (int i = 0; i < 1000; ++i) s += f[i];
  EXPECT_DOUBLE_EQ(s, 999.0 * 1000.0 / 2.0);
}

TEST(Arena, NullBlockIsAnEmptyArena) {
  Arena a(nullptr, 1024);
  EXPECT_FALSE(a.valid());
  EXPECT_EQ(a.capacity(), 0u);
  EXPECT_EQ(a.allocate(1, 1), nullptr);
}

}  // namespace
}  // namespace mn
