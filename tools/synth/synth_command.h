// SPDX-License-Identifier: Apache-2.0
// `marionette synth SCENE --out DIR ...`: writes a generated sequence with exact ground truth.
//
// Output (docs/design.md, "Recorded input"): DIR/frames/NNNN.png, DIR/gt.json, and the model a
// perfect acquisition would produce at the reference frame, DIR/model_gt.json with its
// link textures DIR/model_gt_link<id>.png.
#pragma once

#include <cstdint>
#include <string>

namespace mn::tools {

struct SynthOptions {
  std::string scene;
  std::string out_dir;
  int frames = 60;
  std::uint64_t seed = 1;
  int width = 640;
  int height = 480;
  double noise = 0.0;    // Gaussian sigma per pixel and channel, 8-bit units
  int jpeg = 0;          // JPEG round-trip quality 1..100; 0 = none
  bool flicker = false;  // global gain 1 + 0.15 sin(...) per frame
  bool same_sleeve = false;
  int blank_start = 0;  // frames [blank_start, blank_start + blank_count) are black
  int blank_count = 0;
  int ref = 10;  // reference frame of model_gt.json (clamped to frames - 1)
};

/// Renders and writes the sequence; std::runtime_error naming the file on failure,
/// std::invalid_argument for an unknown scene. Shows progress on stderr.
void write_sequence(const SynthOptions& options);

/// The `synth` subcommand; argv holds only the arguments after "synth". Throws
/// UsageError for a bad command line; returns 0 on success.
int run_synth(int argc, char** argv);

}  // namespace mn::tools
