// SPDX-License-Identifier: Apache-2.0
// One printf-style line to an optional log callback: how the acquisition stages say
// why they decided what they did (`marionette acquire --verbose` prints it).
#pragma once

#include <cstdio>
#include <functional>

namespace mn::acquire {

using TraceFn = std::function<void(const char* line)>;

template <typename... A>
void tracef(const TraceFn& trace, const char* fmt, A... args) {
  if (!trace) return;
  char line[256];
  std::snprintf(line, sizeof line, fmt, args...);
  trace(line);
}

}  // namespace mn::acquire
