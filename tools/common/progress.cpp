// SPDX-License-Identifier: Apache-2.0
// Progress reporting (see progress.h).
#include "common/progress.h"

#include <sys/resource.h>

#include <unistd.h>

#include <cstdio>

namespace mn::tools {

Progress::Progress(std::string what, long total)
    : what_(std::move(what)), total_(total > 0 ? total : 1), tty_(isatty(STDERR_FILENO) != 0) {}

Progress::~Progress() { finish(); }

void Progress::update(long done) {
  const int pct = static_cast<int>(100 * done / total_);
  const int shown = tty_ ? pct : pct / 10 * 10;
  if (shown == last_shown_) return;
  last_shown_ = shown;
  if (tty_)
    std::fprintf(stderr, "\r%s: %ld/%ld (%d%%)", what_.c_str(), done, total_, pct);
  else
    std::fprintf(stderr, "%s: %ld/%ld (%d%%)\n", what_.c_str(), done, total_, pct);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  if (tty_ && last_shown_ >= 0) std::fprintf(stderr, "\n");
}

double peak_rss_mib() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux reports KiB
}

}  // namespace mn::tools
