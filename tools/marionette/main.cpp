// SPDX-License-Identifier: Apache-2.0
// `marionette`, the host CLI: one subcommand per job (docs/design.md, "CLI").
// Usage errors exit 2, runtime errors exit 1; both print one line on stderr that
// names the subcommand and the file or argument at fault.
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "acquire/acquire_command.h"
#include "bench/bench_command.h"
#include "common/args.h"
#include "core/resident_heap.h"
#include "eval/eval_command.h"
#include "overlay/overlay_command.h"
#include "replay/replay_command.h"
#include "synth/synth_command.h"
#include "track/track_command.h"

namespace {

struct Command {
  const char* name;
  const char* usage;
  int (*run)(int, char**);
};

const Command kCommands[] = {
    {"synth",
     "synth SCENE --out DIR [--frames N] [--seed S] [--size WxH] [--noise SIGMA] [--jpeg Q] [--flicker] "
     "[--same-sleeve] [--blank START:COUNT] [--ref N]   scenes: upper-body, walker-leg, arm, sway, zoom",
     mn::tools::run_synth},
    {"acquire",
     "acquire INPUT --out MODEL.json [--layers K|auto] [--ref N] [--frames N] [--crop X,Y,W,H] [--size WxH] "
     "[--labels-out PNG] "
     "[--overlay-out PNG] "
     "[--no-split] [--no-refine] [--verbose] [--quiet]",
     mn::tools::run_acquire},
    {"track",
     "track INPUT --model MODEL.json --out POSES.jsonl [--particles N] [--smooth] [--fps F] [--crop X,Y,W,H] "
     "[--size WxH] [--quiet]",
     mn::tools::run_track},
    {"replay",
     "replay INPUT --out POSES.jsonl [--model-out MODEL.json] [--window N] [--particles N] [--smooth] [--fps F] "
     "[--crop X,Y,W,H] [--size WxH] [--quiet]",
     mn::tools::run_replay},
    {"bench", "bench [--json]   speed and memory measured in this run, one core", mn::tools::run_bench},
    {"eval",
     "eval --gt GT.json --model MODEL.json [--poses POSES.jsonl] [--json] [--gate PX] [--supports TRUTH_MODEL.json]",
     mn::tools::run_eval},
    {"overlay",
     "overlay INPUT --poses POSES.jsonl --out OUT [--model MODEL.json] [--fps F] [--crop X,Y,W,H] [--size WxH] "
     "[--quiet]   "
     "OUT: a video (.avi, .mp4, .mkv) or a directory of PNGs",
     mn::tools::run_overlay},
};

void usage(std::FILE* to) {
  std::fprintf(to, "usage: marionette COMMAND [ARGS]\n");
  for (const auto& c : kCommands) std::fprintf(to, "  marionette %s\n", c.usage);
}

}  // namespace

int main(int argc, char** argv) {
  // As the daemon does, so that `bench` measures acquisition with the daemon's heap
  // settings (on the main thread's arena; the daemon's worker thread has its own).
  mn::keep_freed_memory_resident();
  if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h") || !std::strcmp(argv[1], "help")) {
    usage(argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string name = argv[1];
  for (const auto& c : kCommands) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 2, argv + 2);
    } catch (const mn::tools::UsageError& e) {
      std::fprintf(stderr, "marionette %s: %s\nusage: marionette %s\n", c.name, e.what(), c.usage);
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "marionette %s: %s\n", c.name, e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "marionette: unknown command '%s'\n", name.c_str());
  usage(stderr);
  return 2;
}
