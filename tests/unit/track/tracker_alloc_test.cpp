// SPDX-License-Identifier: Apache-2.0
// The tracker's per-frame path makes no heap allocation (docs/design.md, "Real-time and memory rules"): this
// binary replaces malloc, calloc, realloc and every operator new with counting versions
// and tracks 300 frames after a warm-up. Its own binary, since the replacements are
// process-wide. Under AddressSanitizer the sanitizer owns malloc, so only operator new
// is counted there (std::vector, std::string and OpenCV's C++ paths all go through it).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "scene.h"
#include "track/pose_stream.h"
#include "track/tracker.h"

// The replaced operator delete frees what the replaced operator new took from malloc:
// matched by construction, which GCC's heuristic cannot see.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"

namespace {
std::atomic<long> g_allocations{0};
std::atomic<bool> g_counting{false};
void note() {
  if (g_counting.load(std::memory_order_relaxed)) g_allocations.fetch_add(1, std::memory_order_relaxed);
}
}  // namespace

#if defined(__SANITIZE_ADDRESS__)
#define MN_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MN_COUNT_MALLOC 0
#endif
#endif
#ifndef MN_COUNT_MALLOC
#define MN_COUNT_MALLOC 1
#endif

#if MN_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
void* calloc(std::size_t a, std::size_t b) {
  note();
  return __libc_calloc(a, b);
}
void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
}
// operator new below counts itself; its malloc must not count a second time.
static void* uncounted_malloc(std::size_t n) { return __libc_malloc(n); }
#else
static void* uncounted_malloc(std::size_t n) { return std::malloc(n); }
#endif

void* operator new(std::size_t n) {
  note();
  if (void* p = uncounted_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return uncounted_malloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return operator new(n, std::nothrow); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

namespace mn::track {
namespace {

using testing::ArmScene;

TEST(TrackerAllocations, NoneAcross300TrackedFrames) {
  ArmScene s;
  std::string why;
  auto t = Tracker::create(s.model, s.templates, {}, &why);
  ASSERT_TRUE(t) << why;
  // 60 distinct frames rendered up front (rendering allocates; tracking must not).
  std::vector<std::vector<std::uint8_t>> frames;
  for (int f = 0; f < 60; ++f) frames.push_back(s.render(ArmScene::motion(f)));
  char line[pose_message_capacity(kMaxLinks)];
  for (int f = 1; f <= 5; ++f) t->track(frames[f].data(), ArmScene::kW, f, 0);  // warm-up

  // The counter itself must see an allocation when there is one.
  volatile std::size_t probe_size = 16;
  g_counting = true;
  {
    std::vector<int> probe(probe_size);
    volatile int* keep = probe.data();  // the allocation must happen, not be elided
    keep[0] = 1;
  }
  g_counting = false;
  ASSERT_EQ(g_allocations.load(), 1) << "the counting operator new is not in use";
  g_allocations = 0;

  g_counting = true;
  int bytes = 0;
  for (int f = 6; f < 306; ++f) {
    const Pose& p = t->track(frames[f % 60].data(), ArmScene::kW, f, f * 33333);
    bytes += format_pose_message(p, f, 1, line, sizeof line);
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0) << "heap allocations in 300 tracked frames";
  EXPECT_GT(bytes, 300 * 100);  // the poses were really formatted
}

}  // namespace
}  // namespace mn::track
