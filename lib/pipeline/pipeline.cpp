// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine (see pipeline.h).
#include "pipeline/pipeline.h"

#include <algorithm>
#include <exception>

#include "core/status.h"
#include "track/from_textures.h"
#include "track/pose_stream.h"

namespace mn::pipeline {

const char* state_str(State s) {
  switch (s) {
    case State::kCalibrating: return "calibrating";
    case State::kAcquiring: return "acquiring";
    case State::kTracking: return "tracking";
    case State::kLost: return "lost";
  }
  return "unknown";
}

Pipeline::Pipeline(const PipelineConfig& config, MessageSink sink)
    : cfg_(config), sink_(std::move(sink)), smoother_(config.smoothing) {
  smoother_.set_enabled(config.smooth);
  // Acquisition needs the reference frame and N_F frames on each side of it.
  cfg_.window_frames = std::max(cfg_.window_frames, 2 * std::max(1, cfg_.acquire.nf) + 1);
}

Pipeline::~Pipeline() = default;

void Pipeline::set_state(State s, double progress, const std::string& reason) {
  state_ = s;
  send(track::state_message(state_str(s), progress, reason));
}

void Pipeline::emit_pose(track::Pose p) {
  smoother_.smooth(&p);
  const int n = track::format_pose_message(p, seq_, model_id_, line_.data(), line_.size());
  if (n < 0) return;  // cannot happen: line_ holds any pose of this model (pose_message_capacity)
  ++seq_;
  sink_(line_.data(), static_cast<std::size_t>(n));
}

bool Pipeline::push(const FrameView& v, int frame, std::int64_t t_us, std::string* why) {
  if (width_ != 0 && (v.width != width_ || v.height != height_)) {
    if (why)
      *why = "frame " + std::to_string(frame) + " is " + std::to_string(v.width) + "x" + std::to_string(v.height) +
             ", the stream is " + std::to_string(width_) + "x" + std::to_string(height_);
    return false;
  }
  if (v.width <= 0 || v.height <= 0) {
    if (why) *why = "frame " + std::to_string(frame) + " has no pixels";
    return false;
  }
  gray_.create(v.height, v.width, CV_8UC1);
  rgb_.create(v.height, v.width, CV_8UC3);
  const Status s = convert_frame(v, GrayView(gray_.data, gray_.cols, gray_.rows, 1, gray_.step),
                                 RgbView(rgb_.data, rgb_.cols, rgb_.rows, 3, rgb_.step));
  if (s != Status::kOk) {
    if (why) *why = "frame " + std::to_string(frame) + ": " + status_str(s);
    return false;
  }
  if (width_ == 0) {
    width_ = v.width;
    height_ = v.height;
    send(track::hello_message(width_, height_));
    set_state(State::kCalibrating, 0.0, "");
  }
  if (state_ == State::kCalibrating) {
    // The window's frames live in slots allocated once, at the first frame: collecting
    // a window copies pixels, it does not allocate.
    if (window_.empty()) {
      window_.resize(static_cast<std::size_t>(cfg_.window_frames));
      for (Buffered& b : window_) {
        b.gray.create(height_, width_, CV_8UC1);
        b.rgb.create(height_, width_, CV_8UC3);
      }
    }
    // A window is consecutive frames: a gap (a dropped frame) starts it again.
    if (window_count_ > 0 && frame != window_[static_cast<std::size_t>(window_count_ - 1)].frame + 1) window_count_ = 0;
    Buffered& b = window_[static_cast<std::size_t>(window_count_++)];
    gray_.copyTo(b.gray);
    rgb_.copyTo(b.rgb);
    b.frame = frame;
    b.t_us = t_us;
    const int n = window_count_;
    if (n % 10 == 0 && n < cfg_.window_frames)
      set_state(State::kCalibrating, static_cast<double>(n) / cfg_.window_frames, "");
    if (n >= cfg_.window_frames) acquire_window();
    return true;
  }
  if (!tracker_) {  // cannot happen: every way out of ACQUIRING without one goes back to calibrating
    calibrate_again("no model to track");
    return true;
  }
  emit_tracked(tracker_->track(gray_.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(gray_.step), frame, t_us));
  return true;
}

void Pipeline::emit_tracked(const track::Pose& p) {
  // The state message comes before the first pose in the new state, in frame order.
  const State now = p.state == track::TrackState::kLost ? State::kLost : State::kTracking;
  if (now != state_) set_state(now, -1.0, now == State::kLost ? "lost the user" : "");
  emit_pose(p);
  lost_frames_ = now == State::kLost ? lost_frames_ + 1 : 0;
  if (lost_frames_ >= cfg_.recalibrate_after_lost) calibrate_again("lost the user for too long: calibrating again");
}

void Pipeline::calibrate_again(const std::string& reason) {
  lost_frames_ = 0;
  tracker_.reset();
  window_count_ = 0;
  set_state(State::kCalibrating, 0.0, reason);
}

void Pipeline::acquire_window() {
  set_state(State::kAcquiring, 1.0, "");
  acquire::FrameWindow w;
  w.first_index = window_.front().frame;
  for (int i = 0; i < window_count_; ++i) {
    const Buffered& b = window_[static_cast<std::size_t>(i)];
    w.gray.push_back(b.gray);
    w.rgb.push_back(b.rgb);
  }
  acquire::AcquireResult r;
  std::string why;
  try {
    r = acquire::acquire_model(w, cfg_.acquire);
    if (r.ok())
      tracker_ = track::tracker_for(r.model, r.textures, cfg_.tracker, &why);
    else
      why = r.reason;
  } catch (const std::exception& e) {
    // The stages throw only on inputs they cannot take; the stream goes on regardless.
    tracker_.reset();
    why = std::string("acquisition failed: ") + e.what();
  }
  if (!tracker_) {
    // Try again with a fresh window: the user hears why.
    calibrate_again(why);
    return;
  }
  model_ = r.model;
  textures_ = r.textures;
  have_model_ = true;
  ++model_id_;
  line_.assign(track::pose_message_capacity(static_cast<int>(model_.links.size())), '\0');
  send(track::model_message(model_, model_id_));
  set_state(State::kTracking, -1.0, "");

  // Catch up through the window: backward from the reference frame, then forward, so
  // that every frame of the window has a pose; they go out in frame order.
  const int ref = model_.reference_frame - w.first_index;
  std::vector<track::Pose> poses(static_cast<std::size_t>(window_count_));
  auto track_at = [&](int i) {
    const Buffered& b = window_[static_cast<std::size_t>(i)];
    return tracker_->track(b.gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(b.gray.step), b.frame, b.t_us);
  };
  track_at(ref);
  for (int i = ref - 1; i >= 0; --i) poses[static_cast<std::size_t>(i)] = track_at(i);
  tracker_->reset();
  for (int i = ref; i < window_count_; ++i) poses[static_cast<std::size_t>(i)] = track_at(i);
  window_count_ = 0;
  for (const track::Pose& p : poses)
    if (state_ != State::kCalibrating) emit_tracked(p);
}

}  // namespace mn::pipeline
