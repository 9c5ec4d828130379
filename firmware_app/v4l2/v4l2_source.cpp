// SPDX-License-Identifier: Apache-2.0
// The `v4l2:/dev/videoN` source: the daemon's Source over a v4l2::Capture on the real
// kernel device, its events sent to the daemon's log and its counters to `stats`.
#include <linux/videodev2.h>

#include "log.h"
#include "source.h"
#include "v4l2/v4l2_capture.h"

namespace mn::daemon {
namespace {

LogLevel log_level_of(v4l2::Capture::Level level) {
  switch (level) {
    case v4l2::Capture::Level::kError: return LogLevel::kErr;
    case v4l2::Capture::Level::kWarning: return LogLevel::kWarning;
    case v4l2::Capture::Level::kNotice: return LogLevel::kNotice;
    default: return LogLevel::kInfo;
  }
}

class V4l2Source final : public Source {
 public:
  explicit V4l2Source(v4l2::CaptureOptions options)
      : capture_(v4l2::make_kernel_device(), std::move(options),
                 [](v4l2::Capture::Level level, const std::string& text) {
                   log(log_level_of(level), "v4l2: %s", text.c_str());
                 }) {}

  bool open(std::string* why) { return capture_.open(why); }
  Next next(CapturedFrame* out, std::string* why) override { return capture_.next(out, why); }
  int width() const override { return capture_.negotiated().width; }
  int height() const override { return capture_.negotiated().height; }
  bool lossless() const override { return false; }  // a camera does not wait
  std::string describe() const override {
    const v4l2::Negotiated& n = capture_.negotiated();
    return "v4l2:" + capture_.options().device + " (" + v4l2::fourcc_name(n.fourcc) + " " + std::to_string(n.width) +
           "x" + std::to_string(n.height) + ", " + std::to_string(n.buffers) + " buffers)";
  }
  void stats_json(char* buf, std::size_t size) const override { capture_.stats_json(buf, size); }

 private:
  v4l2::Capture capture_;
};

}  // namespace

std::unique_ptr<Source> open_v4l2_source(const std::string& device, const SourceOptions& o, std::string* why) {
  v4l2::CaptureOptions s;
  s.device = device;
  if (!v4l2::parse_capture_format(o.format, &s.fourcc)) {
    *why = "[source] format: " + o.format + " is not one of auto, YUYV, NV12, GREY, MJPEG";
    return nullptr;
  }
  s.width = o.width;
  s.height = o.height;
  s.fps = o.fps;
  s.buffers = o.buffers;
  auto source = std::make_unique<V4l2Source>(std::move(s));
  if (!source->open(why)) return nullptr;
  return source;
}

}  // namespace mn::daemon
