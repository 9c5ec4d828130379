// SPDX-License-Identifier: Apache-2.0
// marionetted's command line and its frame loop: source -> C API tracker -> pose server.
#pragma once

namespace mn::daemon {

/// The whole daemon; returns the exit status (0 after SIGTERM or the end of a recording,
/// 2 for a bad command line or config, 1 when it cannot start).
int run_daemon(int argc, char** argv);

}  // namespace mn::daemon
