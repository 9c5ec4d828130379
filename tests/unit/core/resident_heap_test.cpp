// SPDX-License-Identifier: Apache-2.0
// keep_freed_memory_resident: memory freed and allocated again is not page-faulted in
// afresh. Each case runs in a child process, since the setting is process-wide and one
// way cannot be undone for the other.
#include "core/resident_heap.h"

#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>

#if defined(__SANITIZE_ADDRESS__)
#define MN_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define MN_ASAN 1
#endif
#endif

namespace mn {
namespace {

std::size_t page_size() { return static_cast<std::size_t>(sysconf(_SC_PAGESIZE)); }

// One store on every page, through a volatile pointer so that no store (nor the
// allocation) is optimised away.
void touch_pages(void* block, std::size_t bytes) {
  volatile char* p = static_cast<char*>(block);
  for (std::size_t i = 0; i < bytes; i += page_size()) p[i] = 1;
}

// Minor page faults taken by touching a freshly allocated block after a block of the
// same size was freed, the way an image pyramid of one frame follows the last one's;
// -1 when the child fails, -2 when keep_freed_memory_resident() refused.
[[maybe_unused]] long faults_reallocating(bool resident) {  // unused under ASan, whose test skips
  int fds[2];
  if (pipe(fds) != 0) return -1;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return -1;
  }
  if (pid == 0) {
    close(fds[0]);
    long faults = -2;
    if (!resident || keep_freed_memory_resident()) {
      constexpr std::size_t kBytes = std::size_t{12} << 20;  // a 640x480 pyramid of gray and gradients is ~5 MiB
      void* first = std::malloc(kBytes);
      touch_pages(first, kBytes);
      std::free(first);
      rusage before{}, after{};
      getrusage(RUSAGE_SELF, &before);
      void* second = std::malloc(kBytes);
      touch_pages(second, kBytes);
      getrusage(RUSAGE_SELF, &after);
      faults = after.ru_minflt - before.ru_minflt;
      std::free(second);
    }
    const bool written = write(fds[1], &faults, sizeof faults) == sizeof faults;
    _exit(written ? 0 : 1);
  }
  close(fds[1]);
  long faults = -1;
  if (read(fds[0], &faults, sizeof faults) != sizeof faults) faults = -1;
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? faults : -1;
}

TEST(ResidentHeap, AReallocatedBlockIsNotFaultedInAgain) {
#if defined(MN_ASAN)
  GTEST_SKIP() << "AddressSanitizer's allocator replaces the C library's, whose settings this is";
#else
  const long by_default = faults_reallocating(false);
  const long resident = faults_reallocating(true);
  ASSERT_GE(by_default, 0);
  if (resident == -2) GTEST_SKIP() << "this C library has no such settings (keep_freed_memory_resident refused)";
  ASSERT_GE(resident, 0) << "the child failed";
  std::printf("12 MiB freed and allocated again: %ld page faults by default, %ld resident\n", by_default, resident);
  // By default nearly every page of the 12 MiB faults again (3072 of 4 KiB).
  const long pages = static_cast<long>((std::size_t{12} << 20) / page_size());
  if (by_default < pages / 3) GTEST_SKIP() << "this C library keeps freed memory by default; nothing to compare";
  EXPECT_LT(resident, by_default / 10);
#endif
}

}  // namespace
}  // namespace mn
