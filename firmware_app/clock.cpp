// SPDX-License-Identifier: Apache-2.0
// The daemon's one clock: CLOCK_MONOTONIC, the clock V4L2 stamps its buffers with.
#include <time.h>

#include "source.h"

namespace mn::daemon {

std::int64_t monotonic_us() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000 + ts.tv_nsec / 1000;
}

}  // namespace mn::daemon
