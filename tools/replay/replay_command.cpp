// SPDX-License-Identifier: Apache-2.0
// `marionette replay` (see replay_command.h): calibrate on the first window, acquire,
// catch up through the window's frames, then track the rest, exactly as the daemon
// would with this input as its camera; the messages go to the file in order.
#include "replay/replay_command.h"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string_view>

#include "acquire/acquire_command.h"
#include "common/args.h"
#include "common/frame_source.h"
#include "common/progress.h"
#include "pipeline/pipeline.h"

namespace mn::tools {

int run_replay(int argc, char** argv) {
  const Args args(argc, argv, {"out", "model-out", "window", "fps", "particles", "crop", "size"}, {"quiet", "smooth"});
  args.expect_positional(1, "INPUT (a frames directory or a video file)");
  const std::string input = args.positional()[0];
  const std::string out_path = args.required("out");
  if (const auto model_out = args.value("model-out")) require_output_directory(*model_out);
  pipeline::PipelineOptions cfg;
  cfg.window_frames = static_cast<int>(args.integer("window", cfg.window_frames, 9, 100000));
  cfg.tracker.particles = static_cast<int>(args.integer("particles", cfg.tracker.particles, 2, 100000));
  cfg.smooth = args.flag("smooth");
  const double fps = args.real("fps", 30.0, 1.0, 1000.0);

  const Reframe reframe = Reframe::from_options(args);
  auto src = FrameSource::open(input);
  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(out_path + ": cannot write the messages");
  long lines = 0;
  std::string last_reason;
  pipeline::Pipeline p(cfg, [&](const char* data, std::size_t length) {
    out.write(data, static_cast<std::streamsize>(length));
    ++lines;
    // A calibration that failed says why; the user of the CLI should see it too.
    const std::string_view line(data, length);
    if (line.find("\"state\":\"calibrating\"") != std::string_view::npos &&
        line.find("\"reason\"") != std::string_view::npos)
      last_reason = std::string(line);
  });
  Progress progress("replay", src->count() > 0 ? src->count() : 0);
  cv::Mat bgr;
  int frames = 0;
  while (src->next(&bgr)) {
    bgr = reframe.apply(bgr);
    std::string why;
    if (!p.push(bgr_frame_view(bgr), src->index(), static_cast<std::int64_t>(std::llround(src->index() * 1e6 / fps)),
                &why))
      throw std::runtime_error(input + ": " + why);
    ++frames;
    if (!args.flag("quiet")) progress.update(frames);
  }
  progress.finish();
  out.flush();
  if (!out) throw std::runtime_error(out_path + ": write failed");
  if (const auto model_out = args.value("model-out")) {
    if (!p.model()) throw std::runtime_error(input + ": no model was acquired, so none written to " + *model_out);
    save_model_with_textures(*model_out, *p.model(), p.textures());
  }
  std::printf("replay: %d frames, %ld messages, %ld poses, final state %s\n", frames, lines, p.poses_sent(),
              pipeline::state_str(p.state()));
  if (!p.model() && !last_reason.empty()) std::printf("replay: calibration did not succeed: %s", last_reason.c_str());
  return 0;
}

}  // namespace mn::tools
