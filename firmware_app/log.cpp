// SPDX-License-Identifier: Apache-2.0
// The daemon's journald-friendly log (see log.h).
#include "log.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstring>

namespace mn::daemon {
namespace {
std::atomic<int> g_level{static_cast<int>(LogLevel::kInfo)};
}  // namespace

void set_log_level(LogLevel level) { g_level = static_cast<int>(level); }

void log(LogLevel level, const char* format, ...) {
  if (static_cast<int>(level) > g_level.load()) return;
  char line[1024];
  int n = std::snprintf(line, sizeof line, "<%d>", static_cast<int>(level));
  va_list args;
  va_start(args, format);
  const int m = std::vsnprintf(line + n, sizeof line - static_cast<std::size_t>(n) - 1, format, args);
  va_end(args);
  n = m < 0 ? n : std::min<int>(n + m, static_cast<int>(sizeof line) - 2);  // a long line is cut, not lost
  line[n++] = '\n';
  const ssize_t ignored = ::write(STDERR_FILENO, line, static_cast<std::size_t>(n));
  (void)ignored;  // nowhere to report a failing stderr
}

}  // namespace mn::daemon
