// SPDX-License-Identifier: Apache-2.0
// The `synth` subcommand's command line (see synth_command.h).
#include "synth/synth_command.h"

#include <cstdlib>
#include <limits>

#include "common/args.h"
#include "synth/scene.h"

namespace mn::tools {

namespace {

std::string scene_list() {
  std::string s;
  for (const auto& n : synth::Scene::names()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

/// "START:COUNT" with START >= 0, COUNT >= 1, inside [0, frames).
void parse_blank(const std::string& text, int frames, int* start, int* count) {
  const auto colon = text.find(':');
  auto number = [&](const std::string& part, long long* v) {
    if (part.empty() || part.size() > 9) return false;
    for (char c : part)
      if (c < '0' || c > '9') return false;
    *v = std::atoll(part.c_str());
    return true;
  };
  long long s = 0, c = 0;
  if (colon == std::string::npos || !number(text.substr(0, colon), &s) || !number(text.substr(colon + 1), &c))
    throw UsageError("--blank wants START:COUNT (e.g. 20:5), got '" + text + "'");
  if (c < 1) throw UsageError("--blank COUNT must be at least 1, got '" + text + "'");
  if (s + c > frames)
    throw UsageError("--blank " + text + " reaches past the last frame (" + std::to_string(frames - 1) + ")");
  *start = static_cast<int>(s);
  *count = static_cast<int>(c);
}

}  // namespace

int run_synth(int argc, char** argv) {
  const Args args(argc, argv, {"out", "frames", "seed", "size", "noise", "jpeg", "blank", "ref"},
                  {"flicker", "same-sleeve"});
  if (args.positional().empty()) throw UsageError("missing SCENE (one of: " + scene_list() + ")");
  args.expect_positional(1, "SCENE");
  SynthOptions o;
  o.scene = args.positional()[0];
  bool known = false;
  for (const auto& n : synth::Scene::names()) known = known || n == o.scene;
  if (!known) throw UsageError("unknown scene '" + o.scene + "' (valid: " + scene_list() + ")");
  o.out_dir = args.required("out");
  if (o.out_dir.empty()) throw UsageError("--out wants a directory");
  o.frames = static_cast<int>(args.integer("frames", 60, 1, 1000000));
  o.seed = static_cast<std::uint64_t>(args.integer("seed", 1, 0, std::numeric_limits<std::int64_t>::max()));
  if (auto size = args.value("size")) parse_size(*size, "size", &o.width, &o.height);
  o.noise = args.real("noise", 0.0, 0.0, 255.0);
  o.jpeg = static_cast<int>(args.integer("jpeg", 0, 1, 100));
  o.flicker = args.flag("flicker");
  o.same_sleeve = args.flag("same-sleeve");
  if (auto blank = args.value("blank")) parse_blank(*blank, o.frames, &o.blank_start, &o.blank_count);
  o.ref = static_cast<int>(args.integer("ref", 10, 0, std::numeric_limits<int>::max()));
  write_sequence(o);
  return 0;
}

}  // namespace mn::tools
