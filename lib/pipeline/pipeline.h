// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine (DESIGN.md, "Data flows one way"): CALIBRATING collects
// the exercise window, ACQUIRING builds the model from it, TRACKING follows the model
// (catching up through the window's frames first, so that every frame of the window
// gets a pose too), LOST after the tracker's confidence drops, and back to CALIBRATING
// when the user stays lost. Every message (state, model, pose) goes, in order, to one
// sink as a pose-stream line (DESIGN.md, "Pose stream").
//
// This version runs acquisition on the calling thread: it is what `marionette replay`
// needs offline, where frames wait for it. The daemon (issue 5) moves acquisition off
// the capture thread behind the same interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "acquire/acquire.h"
#include "core/pixel_format.h"
#include "model/model.h"
#include "track/one_euro.h"
#include "track/tracker.h"

namespace mn::pipeline {

enum class State { kCalibrating, kAcquiring, kTracking, kLost };
const char* state_str(State s);

struct PipelineConfig {
  int window_frames = 60;           // the calibration exercise, frames
  int recalibrate_after_lost = 90;  // frames LOST before calibrating again (3 s at 30 fps)
  bool smooth = false;              // One Euro smoothing of the poses (off for evaluation)
  track::OneEuroParams smoothing;
  acquire::AcquireOptions acquire;
  track::TrackerConfig tracker;
};

/// Receives each message line (with its newline; not NUL-terminated) on the thread that
/// pushes. The bytes are only valid during the call: a pose line is formatted into the
/// pipeline's own buffer, so that sending one allocates nothing.
using MessageSink = std::function<void(const char* line, std::size_t length)>;

class Pipeline {
 public:
  Pipeline(const PipelineConfig& config, MessageSink sink);
  ~Pipeline();

  /// One frame in any of the camera formats (core/pixel_format.h) with its index and
  /// capture time (CLOCK_MONOTONIC, us), converted by the library's own conversion. The
  /// first frame fixes the size; a frame of another size, or one that does not convert
  /// (truncated, bad stride), is refused: false with the reason in *why, state unchanged.
  bool push(const FrameView& frame_view, int frame, std::int64_t t_us, std::string* why = nullptr);

  State state() const { return state_; }
  /// The latest model acquired and its link textures (CV_8UC4 RGBA), or nullptr before
  /// the first. It stays while the pipeline calibrates again, until a new one replaces it.
  const Model* model() const { return have_model_ ? &model_ : nullptr; }
  const std::vector<cv::Mat>& textures() const { return textures_; }
  int model_id() const { return model_id_; }
  long poses_sent() const { return seq_; }

 private:
  struct Buffered {
    cv::Mat gray, rgb;
    int frame;
    std::int64_t t_us;
  };
  void send(const std::string& line) { sink_(line.data(), line.size()); }
  void set_state(State s, double progress, const std::string& reason);
  void acquire_window();
  void calibrate_again(const std::string& reason);
  void emit_pose(track::Pose p);
  /// A tracked frame's pose, with the state message before it when the state changes.
  void emit_tracked(const track::Pose& p);

  PipelineConfig cfg_;
  MessageSink sink_;
  State state_ = State::kCalibrating;
  int width_ = 0, height_ = 0;
  std::vector<Buffered> window_;  // window_frames slots, allocated at the first frame
  int window_count_ = 0;          // how many hold the window being collected
  Model model_;
  bool have_model_ = false;
  std::vector<cv::Mat> textures_;
  int model_id_ = 0;
  std::unique_ptr<track::Tracker> tracker_;
  track::PoseSmoother smoother_;
  long seq_ = 0;
  int lost_frames_ = 0;
  std::vector<char> line_;
  cv::Mat gray_, rgb_;  // the current frame, converted (reused from frame to frame)
};

}  // namespace mn::pipeline
