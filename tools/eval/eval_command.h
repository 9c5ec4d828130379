// SPDX-License-Identifier: Apache-2.0
// `marionette eval --gt GT.json --model MODEL.json [--poses POSES.jsonl] [--json] [--gate PX]`.
#pragma once

namespace mn::tools {
/// argv holds the arguments after "eval". Returns the exit status.
int run_eval(int argc, char** argv);
}  // namespace mn::tools
