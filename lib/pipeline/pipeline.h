// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine (docs/design.md, "Data flows one way"): CALIBRATING collects
// the exercise window, ACQUIRING learns the model from it, TRACKING follows the model
// (catching up through the window's frames first, and through the ring of frames that
// arrived meanwhile, so that every frame gets a pose), LOST after the tracker's
// confidence drops, and back to CALIBRATING when the user stays lost. Every message
// (state, model, pose) goes, in order, to one sink as a pose-stream line (docs/design.md,
// "Pose stream"), on the thread that pushes.
//
// Acquisition runs inline (`marionette replay`: frames wait for it) or, with
// `background_acquisition`, on a worker thread while frames keep arriving into a ring
// (the C API and the daemon). Given the same frames and no ring overflow, both give the
// same messages: the tracker sees the same frames in the same order.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "acquire/acquire.h"
#include "core/arena.h"
#include "core/pixel_format.h"
#include "core/status.h"
#include "model/model.h"
#include "pipeline/acquisition_worker.h"
#include "pipeline/frame_slots.h"
#include "track/one_euro.h"
#include "track/tracker.h"

namespace mn::pipeline {

enum class State { kCalibrating, kAcquiring, kTracking, kLost };
const char* state_str(State s);

struct PipelineOptions {
  int window_frames = 60;           // the calibration exercise, frames
  int recalibrate_after_lost = 90;  // frames LOST before calibrating again (3 s at 30 fps); 0 = never
  bool smooth = false;              // One Euro smoothing of the poses (off for evaluation)
  track::OneEuroOptions smoothing;
  acquire::AcquireOptions acquire;
  track::TrackerOptions tracker;
  bool background_acquisition = false;  // learn the model on a worker thread
  int ring_frames = 90;                 // ... keeping this many frames meanwhile (3 s at 30 fps; README, Memory)
  bool ring_block = false;              // a full ring makes push() wait, instead of dropping its oldest frame
  int catch_up_per_frame = 3;           // catching up, the ring drains by this many frames a push (>= 1)
};

/// Receives each message line (with its newline; not NUL-terminated) on the thread that
/// pushes. The bytes are only valid during the call: a pose line is formatted into the
/// pipeline's own buffer, so that sending one allocates nothing.
using MessageSink = std::function<void(const char* line, std::size_t length)>;

struct PipelineCounters {
  long frames_pushed = 0;    // taken
  long frames_rejected = 0;  // refused by push()
  long frames_dropped = 0;   // lost: the ring overflowed, or the sequence had a gap
  long poses = 0;            // pose messages sent (the next seq)
};

class Pipeline {
 public:
  /// Frame memory comes from `arena` when given (it must outlive the pipeline and hold
  /// memory_required()), else from one block the pipeline allocates at the first frame.
  Pipeline(const PipelineOptions& options, MessageSink sink, Arena* arena = nullptr);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  /// The frame memory for width x height frames with these options, in bytes, and what it holds.
  static std::size_t memory_required(const PipelineOptions& options, int width, int height);
  static FrameMemory memory_breakdown(const PipelineOptions& options, int width, int height);

  /// Fixes the frame size and carves the frame memory now, rather than at the first frame.
  bool reserve(int width, int height, std::string* why);

  /// One frame in any of the camera formats (core/pixel_format.h) with its index and
  /// capture time (CLOCK_MONOTONIC, us), converted by the library's own conversion. The
  /// first frame fixes the size (unless reserve() did); a frame of another size, or one
  /// that does not convert (truncated, bad stride), is refused: false with the reason in
  /// *why, state unchanged.
  bool push(const FrameView& frame_view, int frame, std::int64_t t_us, std::string* why = nullptr);
  /// The same with the frame already converted into current_gray()/current_rgb().
  bool push_converted(int frame, std::int64_t t_us, std::string* why = nullptr);
  /// Where push_converted() reads the frame (valid after reserve() or the first push).
  const cv::Mat& current_gray() const { return slots_.current_gray; }
  const cv::Mat& current_rgb() const { return slots_.current_rgb; }

  /// Why the last refused frame was refused (kOk before any).
  Status last_rejection() const { return last_rejection_; }
  /// Counts frame `frame`, refused before it reached push() (an undecodable MJPEG, say).
  /// It was seen, so the next frame's sequence does not count it as dropped too.
  void note_rejected(Status why, int frame) {
    ++counters_.frames_rejected;
    last_rejection_ = why;
    if (frame > last_frame_) last_frame_ = frame;
  }

  /// Tracks `m` from now on (its textures CV_8UC4 RGBA, one per link), skipping
  /// calibration; a model being learnt is abandoned. False with the reason when the
  /// model is for another frame size or cannot be tracked; nothing changes then.
  bool load_model(const Model& m, const std::vector<cv::Mat>& textures, std::string* why);

  /// The end of the input: waits for a model being learnt, then tracks every frame
  /// still in the ring, so that every frame pushed has had its pose sent.
  void finish();

  /// One Euro smoothing on or off from the next pose.
  void set_smoothing(bool enabled) { smoother_.set_enabled(enabled); }

  /// Drops the model being tracked and calibrates again from the next frame.
  void recalibrate(const std::string& reason);

  State state() const { return state_; }
  double progress() const { return progress_; }
  const std::string& reason() const { return reason_; }
  /// The latest model and its link textures (CV_8UC4 RGBA), or nullptr before the
  /// first. It stays while the pipeline calibrates again, until a new one replaces it.
  const Model* model() const { return have_model_ ? &model_ : nullptr; }
  const std::vector<cv::Mat>& textures() const { return textures_; }
  int model_id() const { return model_id_; }
  long poses_sent() const { return counters_.poses; }
  const PipelineCounters& counters() const { return counters_; }
  /// The last pose sent (smoothed as sent), or nullptr before the first.
  const track::Pose* latest_pose() const { return counters_.poses > 0 ? &last_pose_ : nullptr; }
  /// The frames the ring still takes before it must drop (or block) one. Only while
  /// learning() does a full ring lose frames: once the model is ready, the next push
  /// starts catching up and tracks the oldest to make room.
  int ring_free() const { return ring_.capacity() - ring_.size(); }
  /// Whether a model is being learnt on the worker right now (not yet finished).
  bool learning() const { return worker_ && worker_->busy() && !worker_->finished(); }
  int width() const { return width_; }
  int height() const { return height_; }

 private:
  void send(const std::string& line) { sink_(line.data(), line.size()); }
  void set_state(State s, double progress, const std::string& reason);
  void begin_acquisition();
  void adopt(AcquisitionResult r);
  void poll_worker(bool wait);
  void abandon_job();
  void discard_ring();
  void calibrate_again(const std::string& reason);
  void start_tracking(Model m, std::vector<cv::Mat> textures, std::unique_ptr<track::Tracker> tracker);
  void emit_pose(track::Pose p);
  /// A tracked frame's pose, with the state message before it when the state changes.
  void emit_tracked(const track::Pose& p);
  void track_slot(const cv::Mat& gray, int frame, std::int64_t t_us);
  void track_ring_front();
  void collect(int frame, std::int64_t t_us);
  void keep_in_ring(int frame, std::int64_t t_us);

  PipelineOptions cfg_;
  MessageSink sink_;
  Arena* arena_ = nullptr;
  std::unique_ptr<Arena> own_arena_;
  FrameSlots slots_;
  FrameRing ring_;
  State state_ = State::kCalibrating;
  double progress_ = 0;
  std::string reason_;
  int width_ = 0, height_ = 0;
  bool hello_sent_ = false;
  int window_count_ = 0;      // how many window slots hold the window being collected
  int window_reference_ = 0;  // the slot whose colour acquisition reads (frame_slots.h)
  double window_motion_ = 0;  // the largest share of the picture changed since its first frame
  long last_frame_ = -1;
  Model model_;
  bool have_model_ = false;
  std::vector<cv::Mat> textures_;
  int model_id_ = 0;
  std::unique_ptr<track::Tracker> tracker_;
  std::unique_ptr<AcquisitionWorker> worker_;
  bool abandon_job_ = false;  // the running job's result is no longer wanted
  track::PoseSmoother smoother_;
  PipelineCounters counters_;
  Status last_rejection_ = Status::kOk;
  track::Pose last_pose_;
  int lost_frames_ = 0;
  std::vector<char> line_;
};

}  // namespace mn::pipeline
