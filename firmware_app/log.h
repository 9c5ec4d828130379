// SPDX-License-Identifier: Apache-2.0
// The daemon's log: one line per event on stderr, prefixed with its syslog priority
// as "<N>" so that journald files each line at the right level (sd-daemon(3)) while a
// terminal still reads it plainly. One write() per line, so lines from the frame loop
// and the pose server never interleave.
#pragma once

#include "config.h"  // LogLevel: the config's [log] level

namespace mn::daemon {

/// Lines above `level` (less important) are not written. Thread-safe.
void set_log_level(LogLevel level);

/// printf-style. Thread-safe; never allocates for lines under 1 KiB.
void log(LogLevel level, const char* format, ...) __attribute__((format(printf, 2, 3)));

}  // namespace mn::daemon
