// SPDX-License-Identifier: Apache-2.0
// The `replay:PATH[@fast]` source: a recording (frames directory or video, read by a
// ReplayReader: replay_reader.h) played as if it were the camera. Paced, each frame is due at
// start + n / fps and is stamped with the monotonic time it was delivered, as a camera
// stamps its buffers, and frames the tracker was too slow for are skipped, as a camera
// drops them (a gap in the sequence); @fast delivers each as soon as the tracker has
// taken the last, and drops none.
// With a loop count the recording starts over, the sequence numbers running on.
#include <chrono>
#include <thread>

#include "replay_reader.h"
#include "source.h"

namespace mn::daemon {

namespace {

class ReplaySource final : public Source {
 public:
  ReplaySource(std::string path, bool fast, int loop, double fps)
      : path_(std::move(path)), fast_(fast), loop_(loop), fps_(fps) {}

  bool open(std::string* why) {
    frames_ = open_replay_reader(path_, why);
    if (!frames_) return false;
    if (!frames_->next(&pending_, why)) {
      if (why->empty()) *why = path_ + ": the recording holds no frames";
      return false;
    }
    have_pending_ = true;
    width_ = pending_.width;
    height_ = pending_.height;
    return true;
  }

  Next next(CapturedFrame* out, std::string* why) override {
    why->clear();  // (set only when a frame cannot be read)
    if (!have_pending_ && !advance(why)) return Next::kEnd;
    if (!fast_) {
      // Paced: wait for the frame's due time, in steps short enough for the frame loop.
      if (sequence_ == 0) start_us_ = monotonic_us();
      const double period_us = 1e6 / fps_;
      const std::int64_t due = start_us_ + static_cast<std::int64_t>(static_cast<double>(sequence_) * period_us);
      std::int64_t wait = due - monotonic_us();
      if (wait > 0) {
        std::this_thread::sleep_for(std::chrono::microseconds(std::min<std::int64_t>(wait, 100000)));
        if (due - monotonic_us() > 0) return Next::kRetry;
      } else if (-wait > static_cast<std::int64_t>(period_us)) {
        // Behind by more than a frame: a camera would have overwritten the frames the
        // tracker was too slow for. Skip them too (the sequence gap shows the drops).
        while (-wait > static_cast<std::int64_t>(period_us)) {
          have_pending_ = false;
          ++sequence_;
          if (!advance(why)) return Next::kEnd;
          wait += static_cast<std::int64_t>(period_us);
        }
      }
    }
    // The pending frame is delivered; its pixels stay valid while the next is read.
    have_pending_ = false;
    out->format = pending_.format;
    out->data = pending_.data;
    out->width = pending_.width;
    out->height = pending_.height;
    out->stride_bytes = pending_.stride_bytes;
    out->size_bytes = pending_.size_bytes;
    out->sequence = sequence_++;
    out->timestamp_us = monotonic_us();
    return Next::kFrame;
  }

  int width() const override { return width_; }
  int height() const override { return height_; }
  bool lossless() const override { return fast_; }
  std::string describe() const override {
    return "replay:" + path_ + (fast_ ? "@fast" : "") + " (" + std::to_string(width_) + "x" + std::to_string(height_) +
           (fast_ ? "" : ", " + std::to_string(fps_) + " fps") + ")";
  }

 private:
  // Reads the next frame into pending_ (an unreadable frame ends the recording there,
  // with *why); at the end of a pass, starts the next one when the loop count says so.
  bool advance(std::string* why) {
    if (frames_->next(&pending_, why)) return have_pending_ = true;
    if (!why->empty()) return false;
    ++passes_;
    if (loop_ != 0 && passes_ >= loop_) return false;
    frames_ = open_replay_reader(path_, why);
    return frames_ && (have_pending_ = frames_->next(&pending_, why));
  }

  std::string path_;
  bool fast_;
  int loop_;
  double fps_;
  std::unique_ptr<ReplayReader> frames_;
  ReplayFrame pending_;
  bool have_pending_ = false;
  int width_ = 0, height_ = 0, passes_ = 0;
  std::int64_t sequence_ = 0, start_us_ = 0;
};

}  // namespace

std::unique_ptr<Source> open_replay_source(const std::string& path, bool fast, const SourceOptions& o,
                                           std::string* why) {
  auto s = std::make_unique<ReplaySource>(path, fast, o.loop, o.fps);
  if (!s->open(why)) return nullptr;
  return s;
}

}  // namespace mn::daemon
