// SPDX-License-Identifier: Apache-2.0
// Counting operator new (see alloc_counter.h): the bench's figure for Tracker::track()
// on a real acquired model. The tracker's unit test (tests/unit/track/tracker_alloc_test)
// counts malloc and calloc too.
#include "common/alloc_counter.h"

#include <atomic>
#include <cstdlib>
#include <new>

#if defined(__SANITIZE_ADDRESS__)
#define MN_ALLOC_COUNTER 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MN_ALLOC_COUNTER 0
#endif
#endif
#ifndef MN_ALLOC_COUNTER
#define MN_ALLOC_COUNTER 1
#endif

namespace {
std::atomic<bool> g_counting{false};
std::atomic<long> g_count{0};
}  // namespace

namespace mn::tools {
bool alloc_counting_available() { return MN_ALLOC_COUNTER != 0; }
void alloc_count_start() {
  g_count = 0;
  g_counting = true;
}
void alloc_count_stop() { g_counting = false; }
long alloc_count() { return g_count.load(); }
}  // namespace mn::tools

#if MN_ALLOC_COUNTER
// The replaced delete frees what the replaced new took from malloc: matched by
// construction, which GCC's heuristic cannot see.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

void* operator new(std::size_t n) {
  if (g_counting.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  if (g_counting.load(std::memory_order_relaxed)) g_count.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return operator new(n, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
#endif
