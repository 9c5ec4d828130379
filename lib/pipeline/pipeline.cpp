// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine (see pipeline.h).
#include "pipeline/pipeline.h"

#include <algorithm>
#include <cstdlib>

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

namespace {

PipelineOptions normalised(PipelineOptions c) {
  // Acquisition needs the reference frame and N_F frames on each side of it.
  c.window_frames = std::max(c.window_frames, 2 * std::max(1, c.acquire.nf) + 1);
  c.ring_frames = c.background_acquisition ? std::max(1, c.ring_frames) : 0;
  c.catch_up_per_frame = std::max(1, c.catch_up_per_frame);  // 0 would never catch up
  return c;
}

}  // namespace

Pipeline::Pipeline(const PipelineOptions& options, MessageSink sink, Arena* arena)
    : cfg_(normalised(options)), sink_(std::move(sink)), arena_(arena), smoother_(options.smoothing) {
  smoother_.set_enabled(cfg_.smooth);
  window_reference_ = acquire::reference_position(cfg_.acquire, cfg_.window_frames);
  if (cfg_.background_acquisition) worker_ = std::make_unique<AcquisitionWorker>();
}

Pipeline::~Pipeline() = default;

FrameMemory Pipeline::memory_breakdown(const PipelineOptions& options, int width, int height) {
  const PipelineOptions c = normalised(options);
  return FrameSlots::bytes_required(width, height, c.window_frames, c.ring_frames);
}

std::size_t Pipeline::memory_required(const PipelineOptions& options, int width, int height) {
  return memory_breakdown(options, width, height).total();
}

bool Pipeline::reserve(int width, int height, std::string* why) {
  if (width_ != 0) {
    if (width == width_ && height == height_) return true;
    if (why) *why = "the stream is already " + std::to_string(width_) + "x" + std::to_string(height_);
    return false;
  }
  if (width <= 0 || height <= 0) {
    if (why) *why = "a frame size of " + std::to_string(width) + "x" + std::to_string(height);
    return false;
  }
  const std::size_t bytes = memory_required(cfg_, width, height);
  if (!arena_) {
    own_arena_ = std::make_unique<Arena>(bytes);
    arena_ = own_arena_.get();
  }
  const std::size_t mark = arena_->mark();
  if (!arena_->valid() || !slots_.carve(arena_, width, height, cfg_.window_frames, cfg_.ring_frames)) {
    arena_->rewind(mark);
    slots_ = FrameSlots{};
    if (why) *why = "the arena cannot hold the frame memory (" + std::to_string(bytes) + " bytes)";
    return false;
  }
  ring_.attach(&slots_.ring_slots);
  width_ = width;
  height_ = height;
  return true;
}

void Pipeline::set_state(State s, double progress, const std::string& reason) {
  state_ = s;
  progress_ = progress;
  reason_ = reason;
  send(track::state_message(state_str(s), progress, reason));
}

void Pipeline::emit_pose(track::Pose p) {
  smoother_.smooth(&p);
  const int n = track::format_pose_message(p, counters_.poses, model_id_, line_.data(), line_.size());
  if (n < 0) return;  // cannot happen: line_ holds any pose of this model (pose_message_capacity)
  ++counters_.poses;
  last_pose_ = p;
  sink_(line_.data(), static_cast<std::size_t>(n));
}

bool Pipeline::push(const FrameView& v, int frame, std::int64_t t_us, std::string* why) {
  if (width_ != 0 && (v.width != width_ || v.height != height_)) {
    if (why)
      *why = "frame " + std::to_string(frame) + " is " + std::to_string(v.width) + "x" + std::to_string(v.height) +
             ", the stream is " + std::to_string(width_) + "x" + std::to_string(height_);
    note_rejected(Status::kSizeMismatch, frame);
    return false;
  }
  if (v.width <= 0 || v.height <= 0) {
    if (why) *why = "frame " + std::to_string(frame) + " has no pixels";
    note_rejected(Status::kInvalidArgument, frame);
    return false;
  }
  // The first frame fixes the size; its conversion is checked before anything is kept.
  if (width_ == 0 && frame_bytes_needed(v.format, v.width, v.height, v.stride_bytes) == 0) {
    if (why) *why = "frame " + std::to_string(frame) + ": " + status_str(Status::kInvalidArgument);
    note_rejected(Status::kInvalidArgument, frame);
    return false;
  }
  if (width_ == 0 && !reserve(v.width, v.height, why)) {
    note_rejected(Status::kOutOfMemory, frame);
    return false;
  }
  const cv::Mat& g = slots_.current_gray;
  const cv::Mat& c = slots_.current_rgb;
  const Status s = convert_frame(v, GrayView(g.data, g.cols, g.rows, 1, static_cast<std::ptrdiff_t>(g.step)),
                                 RgbView(c.data, c.cols, c.rows, 3, static_cast<std::ptrdiff_t>(c.step)));
  if (s != Status::kOk) {
    if (why) *why = "frame " + std::to_string(frame) + ": " + status_str(s);
    note_rejected(s, frame);
    return false;
  }
  return push_converted(frame, t_us, why);
}

bool Pipeline::push_converted(int frame, std::int64_t t_us, std::string* why) {
  if (width_ == 0) {
    if (why) *why = "no frame size yet: reserve() or push() first";
    note_rejected(Status::kInvalidArgument, frame);
    return false;
  }
  if (last_frame_ >= 0 && frame <= last_frame_) {
    // Frame numbers are the capture's sequence: one more a frame, a gap is a drop. One
    // that does not grow (a caller leaving it 0, say) would make every window a gap.
    if (why) *why = "frame " + std::to_string(frame) + " does not follow frame " + std::to_string(last_frame_);
    note_rejected(Status::kInvalidArgument, frame);
    return false;
  }
  ++counters_.frames_pushed;
  if (last_frame_ >= 0 && frame > last_frame_ + 1) counters_.frames_dropped += frame - last_frame_ - 1;
  last_frame_ = frame;
  if (!hello_sent_) {
    hello_sent_ = true;
    send(track::hello_message(width_, height_));
    set_state(State::kCalibrating, 0.0, "");
  }
  poll_worker(false);

  switch (state_) {
    case State::kCalibrating:
      // The window's slots are the running job's input until it ends (an abandoned one).
      if (!(worker_ && worker_->busy())) collect(frame, t_us);
      break;
    case State::kAcquiring:
      if (ring_.full() && cfg_.ring_block) {
        poll_worker(true);  // waits for the model: nothing is lost
        if (state_ == State::kTracking || state_ == State::kLost) {
          keep_in_ring(frame, t_us);
          break;
        }
        if (state_ == State::kCalibrating) collect(frame, t_us);
        break;
      }
      keep_in_ring(frame, t_us);
      break;
    case State::kTracking:
    case State::kLost:
      if (!tracker_) {  // cannot happen: every way into TRACKING brings a tracker
        calibrate_again("no model to track");
        break;
      }
      if (ring_.empty()) {
        track_slot(slots_.current_gray, frame, t_us);
        break;
      }
      // Catching up: this frame queues behind the ring's, and a few of those are tracked.
      keep_in_ring(frame, t_us);
      // (The pushed frame joins the ring, then 1 + N leave it: the ring drains by N a push.)
      for (int k = 0; k <= cfg_.catch_up_per_frame && !ring_.empty() && tracker_; ++k) track_ring_front();
      break;
  }
  return true;
}

namespace {

// The calibration exercise needs motion. A coarse look at how much of the picture has
// changed since the window's first frame (one pixel in 8x8, changed by more than
// kChangedLevels: 5 sigma of a noisy camera's noise) tells the user to move long before
// acquisition could say so, and spares an acquisition of a window where nothing moved.
constexpr int kChangedLevels = 30;
constexpr double kLittleMotionShare = 0.01;  // below this: ask the user to move
constexpr double kNoMotionShare = 0.001;     // below this over a whole window: do not acquire
constexpr const char* kMoveRequest = "raise both arms and move your elbows";

double changed_share(const cv::Mat& a, const cv::Mat& b) {
  long changed = 0, seen = 0;
  for (int y = 4; y < a.rows; y += 8) {
    const std::uint8_t* pa = a.ptr<std::uint8_t>(y);
    const std::uint8_t* pb = b.ptr<std::uint8_t>(y);
    for (int x = 4; x < a.cols; x += 8, ++seen) changed += std::abs(int(pa[x]) - int(pb[x])) > kChangedLevels;
  }
  return seen ? static_cast<double>(changed) / static_cast<double>(seen) : 0.0;
}

}  // namespace

void Pipeline::collect(int frame, std::int64_t t_us) {
  // A window is consecutive frames: a gap (a dropped frame) starts it again.
  if (window_count_ > 0 && frame != slots_.window[static_cast<std::size_t>(window_count_ - 1)].frame + 1) {
    window_count_ = 0;
    set_state(State::kCalibrating, 0.0, "frames were lost: the calibration starts again");
  }
  FrameSlot& b = slots_.window[static_cast<std::size_t>(window_count_)];
  slots_.current_gray.copyTo(b.gray);
  // Acquisition reads colour at the reference frame alone: the others keep their gray.
  if (window_count_ == window_reference_) slots_.current_rgb.copyTo(slots_.reference_rgb);
  ++window_count_;
  b.frame = frame;
  b.t_us = t_us;
  const int n = window_count_;
  window_motion_ = n == 1 ? 0.0 : std::max(window_motion_, changed_share(b.gray, slots_.window.front().gray));
  if (n % 10 == 0 && n < cfg_.window_frames)
    set_state(State::kCalibrating, static_cast<double>(n) / cfg_.window_frames,
              window_motion_ < kLittleMotionShare ? kMoveRequest : "");
  if (n < cfg_.window_frames) return;
  if (window_motion_ < kNoMotionShare) {
    calibrate_again(std::string("nothing moved: ") + kMoveRequest);
    return;
  }
  begin_acquisition();
}

void Pipeline::keep_in_ring(int frame, std::int64_t t_us) {
  if (ring_.full()) {
    if (tracker_) {
      track_ring_front();  // catching up: make room by tracking the oldest rather than losing it
      if (state_ == State::kCalibrating) {
        collect(frame, t_us);  // that frame lost the user for good: this one starts a window
        return;
      }
    } else {
      ++counters_.frames_dropped;  // a live camera keeps the newest frames
      ring_.pop();
    }
  }
  FrameSlot& s = ring_.back_slot();
  slots_.current_gray.copyTo(s.gray);
  s.frame = frame;
  s.t_us = t_us;
  ring_.push_commit();
}

void Pipeline::track_ring_front() {
  const FrameSlot& f = ring_.front();
  track_slot(f.gray, f.frame, f.t_us);
  if (!ring_.empty()) ring_.pop();  // (tracking may have lost the user for good and cleared the ring)
}

void Pipeline::track_slot(const cv::Mat& gray, int frame, std::int64_t t_us) {
  emit_tracked(tracker_->track(gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(gray.step), frame, t_us));
}

void Pipeline::emit_tracked(const track::Pose& p) {
  // The state message comes before the first pose in the new state, in frame order.
  const State now = p.state == track::TrackState::kLost ? State::kLost : State::kTracking;
  if (now != state_) set_state(now, -1.0, now == State::kLost ? "lost the user" : "");
  emit_pose(p);
  lost_frames_ = now == State::kLost ? lost_frames_ + 1 : 0;
  if (cfg_.recalibrate_after_lost > 0 && lost_frames_ >= cfg_.recalibrate_after_lost)
    calibrate_again("lost the user for too long: calibrating again");
}

void Pipeline::discard_ring() {
  counters_.frames_dropped += ring_.size();  // taken, never posed
  ring_.clear();
}

void Pipeline::calibrate_again(const std::string& reason) {
  lost_frames_ = 0;
  tracker_.reset();
  window_count_ = 0;
  discard_ring();
  set_state(State::kCalibrating, 0.0, reason);
}

void Pipeline::finish() {
  poll_worker(true);
  while (!ring_.empty() && tracker_ && (state_ == State::kTracking || state_ == State::kLost)) track_ring_front();
}

void Pipeline::abandon_job() {
  if (!worker_ || !worker_->busy()) return;
  abandon_job_ = true;
  worker_->cancel();
}

void Pipeline::recalibrate(const std::string& reason) {
  abandon_job();
  if (!hello_sent_) return;  // nothing has started: the first frame begins calibrating anyway
  calibrate_again(reason);
}

void Pipeline::begin_acquisition() {
  set_state(State::kAcquiring, 1.0, "");
  discard_ring();  // (empty: every way into CALIBRATING empties it; kept so by construction)
  AcquisitionJob job;
  for (int i = 0; i < window_count_; ++i) job.window.push_back(&slots_.window[static_cast<std::size_t>(i)]);
  job.reference_rgb = slots_.reference_rgb;
  job.acquire = cfg_.acquire;
  job.tracker = cfg_.tracker;
  window_count_ = 0;
  if (worker_) {
    abandon_job_ = false;
    worker_->start(std::move(job));
  } else {
    adopt(run_acquisition(job));
  }
}

void Pipeline::poll_worker(bool wait) {
  if (!worker_ || !worker_->busy()) return;
  if (!wait && !worker_->finished()) return;
  AcquisitionResult r = worker_->take();
  if (abandon_job_) {
    abandon_job_ = false;  // recalibrated or given a model meanwhile: not wanted
    return;
  }
  adopt(std::move(r));
}

void Pipeline::adopt(AcquisitionResult r) {
  if (!r.ok()) {
    // Try again with a fresh window: the user hears why.
    calibrate_again(r.why);
    return;
  }
  start_tracking(std::move(r.model), std::move(r.textures), std::move(r.tracker));
  for (const track::Pose& p : r.window_poses)
    if (state_ != State::kCalibrating) emit_tracked(p);
}

void Pipeline::start_tracking(Model m, std::vector<cv::Mat> textures, std::unique_ptr<track::Tracker> tracker) {
  model_ = std::move(m);
  textures_ = std::move(textures);
  tracker_ = std::move(tracker);
  have_model_ = true;
  ++model_id_;
  lost_frames_ = 0;
  smoother_.reset();
  line_.assign(track::pose_message_capacity(static_cast<int>(model_.links.size())), '\0');
  send(track::model_message(model_, model_id_));
  set_state(State::kTracking, -1.0, "");
}

bool Pipeline::load_model(const Model& m, const std::vector<cv::Mat>& textures, std::string* why) {
  if (width_ != 0 && (m.width != width_ || m.height != height_)) {
    if (why)
      *why = "the model is for " + std::to_string(m.width) + "x" + std::to_string(m.height) +
             " frames, the stream is " + std::to_string(width_) + "x" + std::to_string(height_);
    return false;
  }
  std::string reason;
  std::unique_ptr<track::Tracker> t = track::tracker_for(m, textures, cfg_.tracker, &reason);
  if (!t) {
    if (why) *why = reason;
    return false;
  }
  if (width_ == 0 && !reserve(m.width, m.height, why)) return false;
  abandon_job();
  if (!hello_sent_) {
    hello_sent_ = true;
    send(track::hello_message(width_, height_));
  }
  discard_ring();
  window_count_ = 0;
  start_tracking(m, textures, std::move(t));
  return true;
}

}  // namespace mn::pipeline
