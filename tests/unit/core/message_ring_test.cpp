// SPDX-License-Identifier: Apache-2.0
// The message ring: whole messages in order, the oldest dropped first when full,
// wrap-around at every offset, and a message longer than the ring refused alone.
#include "core/message_ring.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

namespace mn {
namespace {

std::string Pop(MessageRing* r) {
  std::string s(r->front_length(), '\0');
  r->pop(s.data());
  return s;
}

TEST(MessageRing, KeepsWholeMessagesInOrder) {
  std::vector<char> mem(64);
  MessageRing r;
  r.attach(mem.data(), mem.size());
  r.push("one\n", 4);
  r.push("two!\n", 5);
  EXPECT_EQ(r.count(), 2u);
  EXPECT_EQ(Pop(&r), "one\n");
  EXPECT_EQ(Pop(&r), "two!\n");
  EXPECT_TRUE(r.empty());
  EXPECT_EQ(r.front_length(), 0u);
  EXPECT_EQ(r.dropped(), 0);
}

TEST(MessageRing, DropsTheOldestWhenFullAndWrapsAtEveryOffset) {
  for (std::size_t cap = 24; cap < 40; ++cap) {
    std::vector<char> mem(cap);
    MessageRing r;
    r.attach(mem.data(), mem.size());
    int next = 0, expect = 0;
    for (int round = 0; round < 50; ++round) {
      const std::string m = "m" + std::to_string(next++) + "\n";
      r.push(m.data(), m.size());
      if (round % 5 == 4) {  // five messages of 8 bytes: more than the ring holds
        // Whatever was dropped, what remains is the newest, consecutive, in order.
        std::vector<int> got;
        while (!r.empty()) got.push_back(std::stoi(Pop(&r).substr(1)));
        ASSERT_FALSE(got.empty());
        EXPECT_EQ(got.back(), next - 1) << "the newest is always kept";
        for (std::size_t i = 1; i < got.size(); ++i) EXPECT_EQ(got[i], got[i - 1] + 1);
        EXPECT_GE(got.front(), expect);
        expect = next;
      }
    }
    EXPECT_GT(r.dropped(), 0) << "capacity " << cap;
  }
}

TEST(MessageRing, AMessageLongerThanTheRingIsDroppedAlone) {
  std::vector<char> mem(32);
  MessageRing r;
  r.attach(mem.data(), mem.size());
  r.push("keep\n", 5);
  const std::string big(40, 'x');
  r.push(big.data(), big.size());
  EXPECT_EQ(r.dropped(), 1);
  ASSERT_EQ(r.count(), 1u);
  EXPECT_EQ(Pop(&r), "keep\n");
  char unused;
  r.pop(&unused);  // popping an empty ring changes nothing
  EXPECT_TRUE(r.empty());
}

}  // namespace
}  // namespace mn
