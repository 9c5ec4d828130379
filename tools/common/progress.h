// SPDX-License-Identifier: Apache-2.0
// Progress lines on stderr for long work (rendering, acquisition): a live
// "\r" counter on a terminal, a line every 10% when stderr is a file or pipe; and the
// peak memory figure that goes with such work.
#pragma once

#include <string>

namespace mn::tools {

class Progress {
 public:
  Progress(std::string what, long total);
  ~Progress();
  void update(long done);  // cheap; prints only when the shown figure changes
  void finish();

 private:
  std::string what_;
  long total_;
  int last_shown_ = -1;
  bool tty_;
  bool finished_ = false;
};

/// The process's peak resident memory so far (MiB): what long work cost at its worst.
double peak_rss_mib();

}  // namespace mn::tools
