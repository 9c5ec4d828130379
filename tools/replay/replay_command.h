// SPDX-License-Identifier: Apache-2.0
// `marionette replay INPUT --out POSES.jsonl [--model-out MODEL.json]`: the daemon's
// state machine (lib/pipeline) offline on recorded frames; every message to the file.
#pragma once

namespace mn::tools {

int run_replay(int argc, char** argv);

}  // namespace mn::tools
