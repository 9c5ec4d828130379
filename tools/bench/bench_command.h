// SPDX-License-Identifier: Apache-2.0
// `marionette bench [--json]`: speed and memory, each measured in this run on one core,
// kernels as ratios against a baseline measured in the same run (docs/design.md, "Bench keys").
#pragma once

namespace mn::tools {
/// argv holds the arguments after "bench". Returns the exit status.
int run_bench(int argc, char** argv);
}  // namespace mn::tools
