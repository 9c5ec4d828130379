// SPDX-License-Identifier: Apache-2.0
// marionetted, the kiosk daemon: `marionetted [--config FILE] [--source SRC]
// [--listen unix:PATH] [--listen tcp:HOST:PORT] [--model FILE]` (docs/design.md, "Daemon").
#include <cstdio>

#include "core/resident_heap.h"
#include "daemon.h"

int main(int argc, char** argv) {
  // Before any thread starts: acquisition's pyramids and planes are reused, not
  // page-faulted in afresh each time (core/resident_heap.h).
  if (!mn::keep_freed_memory_resident())
    std::fprintf(stderr, "marionetted: the C library refused the heap settings; acquisition will be slower\n");
  return mn::daemon::run_daemon(argc, argv);
}
