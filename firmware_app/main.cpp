// SPDX-License-Identifier: Apache-2.0
// marionetted, the kiosk daemon: `marionetted [--config FILE] [--source SRC]
// [--listen unix:PATH] [--listen tcp:HOST:PORT] [--model FILE]` (DESIGN.md).
#include "daemon.h"

int main(int argc, char** argv) { return mn::daemon::run_daemon(argc, argv); }
