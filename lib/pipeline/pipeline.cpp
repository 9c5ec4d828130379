// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine (see pipeline.h).
#include "pipeline/pipeline.h"

#include "core/status.h"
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
  if (cfg_.window_frames < 3) cfg_.window_frames = 3;
}

Pipeline::~Pipeline() = default;

void Pipeline::set_state(State s, double progress, const std::string& reason) {
  state_ = s;
  send(track::state_message(state_str(s), progress, reason));
}

void Pipeline::emit_pose(track::Pose p) {
  smoother_.smooth(&p);
  const int n = track::format_pose_message(p, seq_, model_id_, line_.data(), line_.size());
  if (n < 0) return;  // cannot happen: line_ is sized for the model (pose_message_capacity)
  ++seq_;
  sink_(std::string(line_.data(), static_cast<std::size_t>(n)));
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
    // A window is consecutive frames: a gap (a dropped frame) starts it again.
    if (!window_.empty() && frame != window_.back().frame + 1) window_.clear();
    Buffered b;
    b.gray = gray_.clone();
    b.rgb = rgb_.clone();
    b.frame = frame;
    b.t_us = t_us;
    window_.push_back(std::move(b));
    const int n = static_cast<int>(window_.size());
    if (n % 10 == 0 && n < cfg_.window_frames)
      set_state(State::kCalibrating, static_cast<double>(n) / cfg_.window_frames, "");
    if (n >= cfg_.window_frames) acquire_window();
    return true;
  }
  const track::Pose& p =
      tracker_->track(gray_.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(gray_.step), frame, t_us);
  const State now = p.state == track::TrackState::kLost ? State::kLost : State::kTracking;
  if (now != state_) set_state(now, -1.0, now == State::kLost ? "lost the user" : "");
  emit_pose(p);
  lost_frames_ = now == State::kLost ? lost_frames_ + 1 : 0;
  if (lost_frames_ >= cfg_.recalibrate_after_lost) {
    lost_frames_ = 0;
    tracker_.reset();
    set_state(State::kCalibrating, 0.0, "lost the user for too long: calibrating again");
  }
  return true;
}

void Pipeline::acquire_window() {
  set_state(State::kAcquiring, 1.0, "");
  acquire::FrameWindow w;
  w.first_index = window_.front().frame;
  for (const Buffered& b : window_) {
    w.gray.push_back(b.gray);
    w.rgb.push_back(b.rgb);
  }
  acquire::AcquireResult r = acquire::acquire_model(w, cfg_.acquire);
  std::string why;
  if (r.ok()) {
    std::vector<const std::uint8_t*> px;
    std::vector<std::ptrdiff_t> strides;
    for (const cv::Mat& t : r.textures) {
      px.push_back(t.ptr<std::uint8_t>());
      strides.push_back(static_cast<std::ptrdiff_t>(t.step));
    }
    std::vector<track::LinkTemplate> templates;
    why = track::make_templates(r.model, px, strides, cfg_.tracker.max_template_pixels, &templates);
    if (why.empty()) tracker_ = track::Tracker::create(r.model, templates, cfg_.tracker, &why);
  } else {
    why = r.reason;
  }
  if (!tracker_) {
    // Try again with a fresh window: the user hears why.
    window_.clear();
    set_state(State::kCalibrating, 0.0, why);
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
  std::vector<track::Pose> poses(window_.size());
  auto track_at = [&](int i) {
    const Buffered& b = window_[static_cast<std::size_t>(i)];
    return tracker_->track(b.gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(b.gray.step), b.frame, b.t_us);
  };
  track_at(ref);
  for (int i = ref - 1; i >= 0; --i) poses[static_cast<std::size_t>(i)] = track_at(i);
  tracker_->reset();
  for (int i = ref; i < static_cast<int>(window_.size()); ++i) poses[static_cast<std::size_t>(i)] = track_at(i);
  for (const track::Pose& p : poses) emit_pose(p);
  window_.clear();
  if (tracker_->pose().state == track::TrackState::kLost) set_state(State::kLost, -1.0, "lost the user");
}

}  // namespace mn::pipeline
