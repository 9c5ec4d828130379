// SPDX-License-Identifier: Apache-2.0
// replay: frames through the tools' FrameSource (OpenCV imgcodecs and videoio): any
// frames directory or video (see replay_reader.h).
#include <exception>
#include <opencv2/core.hpp>

#include "common/frame_source.h"
#include "replay_reader.h"

namespace mn::daemon {
namespace {

class OpencvReplayReader final : public ReplayReader {
 public:
  explicit OpencvReplayReader(std::unique_ptr<tools::FrameSource> frames) : frames_(std::move(frames)) {}

  bool next(ReplayFrame* out, std::string* why) override {
    try {
      cv::Mat& m = slots_[turn_ ^= 1];  // two slots: the frame before stays valid
      if (!frames_->next(&m)) return false;
      out->format = MN_PIXEL_BGR24;
      out->data = m.data;
      out->width = m.cols;
      out->height = m.rows;
      out->stride_bytes = static_cast<std::ptrdiff_t>(m.step);
      out->size_bytes = m.step * static_cast<std::size_t>(m.rows);
      return true;
    } catch (const std::exception& e) {
      *why = e.what();
      return false;
    }
  }

 private:
  std::unique_ptr<tools::FrameSource> frames_;
  cv::Mat slots_[2];
  int turn_ = 0;
};

}  // namespace

std::unique_ptr<ReplayReader> open_replay_reader(const std::string& path, std::string* why) {
  try {
    return std::make_unique<OpencvReplayReader>(tools::FrameSource::open(path));
  } catch (const std::exception& e) {
    *why = e.what();
    return nullptr;
  }
}

}  // namespace mn::daemon
