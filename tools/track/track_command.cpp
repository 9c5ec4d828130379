// SPDX-License-Identifier: Apache-2.0
// `marionette track` (see track_command.h).
//
// The model's pose is known at its reference frame (the identity of every link), so the
// track starts there and runs forward to the end; the frames before it are tracked
// backward from it with a second pass, so that every frame gets a pose. The file holds
// hello, model, then one pose per frame in frame order.
#include "track/track_command.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "common/args.h"
#include "common/frame_source.h"
#include "common/progress.h"
#include "model/model_bundle.h"
#include "model/model_io.h"
#include "track/from_textures.h"
#include "track/one_euro.h"
#include "track/pose_stream.h"

namespace mn::tools {

std::vector<cv::Mat> load_link_textures(const std::string& model_path, const Model& m) {
  // The library's reader, so the CLI, the C API and the daemon take the same files.
  std::vector<cv::Mat> out;
  std::string error;
  if (load_model_textures(model_path, m, &out, &error) != Status::kOk) throw std::runtime_error(error);
  return out;
}

std::unique_ptr<track::Tracker> make_tracker(const Model& m, const std::vector<cv::Mat>& textures,
                                             const track::TrackerOptions& config) {
  std::string why;
  auto tracker = track::tracker_for(m, textures, config, &why);
  if (!tracker) throw std::runtime_error("cannot track this model: " + why);
  return tracker;
}

namespace {

cv::Mat to_gray(const cv::Mat& bgr) { return library_gray(bgr); }

}  // namespace

int run_track(int argc, char** argv) {
  const Args args(argc, argv, {"model", "out", "particles", "fps", "crop", "size"}, {"quiet", "smooth"});
  args.expect_positional(1, "INPUT (a frames directory or a video file)");
  const std::string input = args.positional()[0];
  const std::string model_path = args.required("model");
  const std::string out_path = args.required("out");
  track::TrackerOptions cfg;
  cfg.particles = static_cast<int>(args.integer("particles", cfg.particles, 2, 100000));
  const double fps = args.real("fps", 30.0, 1.0, 1000.0);

  Model m;
  std::string error;
  if (load_model(model_path, &m, &error) != Status::kOk) throw std::runtime_error(error);
  const std::vector<cv::Mat> textures = load_link_textures(model_path, m);
  const Reframe reframe = Reframe::from_options(args);
  auto src = FrameSource::open(input);
  // The frames as the model saw them: reframed as for acquisition.
  const cv::Size framed = reframe.framed({src->width(), src->height()});
  if (framed.width != m.width || framed.height != m.height)
    throw std::runtime_error(input + ": frames are " + std::to_string(framed.width) + "x" +
                             std::to_string(framed.height) + " but the model is " + std::to_string(m.width) + "x" +
                             std::to_string(m.height) + (reframe.active() ? "" : " (see --crop and --size)"));
  auto tracker = make_tracker(m, textures, cfg);
  track::PoseSmoother smoother;
  smoother.set_enabled(args.flag("smooth"));

  std::ofstream out(out_path, std::ios::binary | std::ios::trunc);
  if (!out) throw std::runtime_error(out_path + ": cannot write the poses");
  out << track::hello_message(m.width, m.height) << track::model_message(m, 1);
  std::vector<char> line(track::pose_message_capacity(static_cast<int>(m.links.size())));
  long seq = 0, lost = 0, tracked = 0;
  double track_seconds = 0;
  auto emit = [&](track::Pose p) {
    smoother.smooth(&p);
    const int n = track::format_pose_message(p, seq++, 1, line.data(), line.size());
    if (n < 0) throw std::runtime_error("a pose message did not fit its buffer (a bug)");
    out.write(line.data(), n);
    lost += p.state == track::TrackState::kLost;
  };
  auto timed_track = [&](const cv::Mat& gray, int frame) {
    const auto t0 = std::chrono::steady_clock::now();
    const track::Pose& p = tracker->track(gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(gray.step), frame,
                                          static_cast<std::int64_t>(std::llround(frame * 1e6 / fps)));
    track_seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++tracked;
    return p;
  };

  // Frames up to the reference are kept: the backward pass needs them once it is reached.
  const int ref = m.reference_frame;
  std::vector<cv::Mat> before;
  Progress progress("track", src->count() > 0 ? src->count() : 0);
  cv::Mat bgr;
  int frames = 0;
  while (src->next(&bgr)) {
    bgr = reframe.apply(bgr);
    const int f = src->index();
    ++frames;
    if (!args.flag("quiet")) progress.update(frames);
    if (f < ref) {
      before.push_back(to_gray(bgr));
      continue;
    }
    const cv::Mat gray = to_gray(bgr);
    if (f == ref) {
      // Backward from the reference over the kept frames, emitted in frame order.
      std::vector<track::Pose> back(before.size());
      tracker->reset();
      tracker->track(gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(gray.step), f, 0);
      for (int b = static_cast<int>(before.size()) - 1; b >= 0; --b) back[b] = timed_track(before[b], b);
      before.clear();
      for (const track::Pose& p : back) emit(p);
      tracker->reset();
    }
    emit(timed_track(gray, f));
  }
  progress.finish();
  if (frames <= ref)
    throw std::runtime_error(input + ": has " + std::to_string(frames) +
                             " frames, but the model's reference frame is " + std::to_string(ref));
  out.flush();
  if (!out) throw std::runtime_error(out_path + ": write failed");
  std::printf("track: %ld frames, %ld lost, %.0f frames/s tracking (%d particles)\n", tracked, lost,
              tracked / std::max(track_seconds, 1e-9), cfg.particles);
  std::printf("track: poses written to %s\n", out_path.c_str());
  return 0;
}

}  // namespace mn::tools
