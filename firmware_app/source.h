// SPDX-License-Identifier: Apache-2.0
// Where the daemon's frames come from, behind one small interface: `replay:` (a frames
// directory or a video, paced at its frame rate, or `@fast`: as fast as the tracker
// takes them, never dropping one; replay_source.cpp) and `v4l2:` (a camera, mmap
// streaming with its faults handled in place; v4l2/).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "marionette/marionette.h"

namespace mn::daemon {

/// One captured frame; its pixels belong to the source until the next call to next().
struct CapturedFrame {
  mn_pixel_format format = MN_PIXEL_BGR24;
  const std::uint8_t* data = nullptr;
  std::size_t size_bytes = 0;
  int width = 0, height = 0;
  std::ptrdiff_t stride_bytes = 0;
  const std::uint8_t* uv_data = nullptr;  // NV12: the UV plane (nullptr: right after the Y plane)
  std::ptrdiff_t uv_stride_bytes = 0;
  std::int64_t sequence = 0;      // frames since the source opened (a gap is a dropped frame)
  std::int64_t timestamp_us = 0;  // CLOCK_MONOTONIC
};

class Source {
 public:
  enum class Next {
    kFrame,  // *out holds a frame
    kEnd,    // a recording ended (a camera never ends)
    kRetry,  // nothing this time (a timeout, a transient fault): call again
  };
  virtual ~Source() = default;
  /// The next frame. Blocks for at most about 100 ms, so that the frame loop can answer
  /// signals and the watchdog; *why says what went wrong on kRetry/kEnd when it is a fault.
  virtual Next next(CapturedFrame* out, std::string* why) = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
  /// Whether the daemon should wait for the tracker rather than let frames go (a
  /// recording replayed @fast: no frame is ever dropped).
  virtual bool lossless() const = 0;
  virtual std::string describe() const = 0;
  /// Writes the `stats` message's members about the source (`"capture":{...}`, NUL-
  /// terminated) into buf, without allocating; "" when it has none (a recording).
  virtual void stats_json(char* buf, std::size_t size) const {
    if (size) buf[0] = 0;
  }
};

struct SourceOptions {
  std::string uri;                // replay:PATH[@fast] or v4l2:/dev/videoN
  int loop = 1;                   // replay: times through the recording; 0 = forever
  double fps = 30;                // replay pacing when not @fast; the camera's frame rate (S_PARM)
  std::string format = "auto";    // v4l2: YUYV, NV12, GREY, MJPEG or auto (the first of those offered)
  int width = 640, height = 480;  // v4l2: asked for; the driver's answer is used
  int buffers = 4;                // v4l2: mmap buffers asked for (the driver may give fewer, >= 2)
};

/// Opens `options.uri`, or nullptr with the reason (naming the URI or file) in *why.
std::unique_ptr<Source> open_source(const SourceOptions& options, std::string* why);

/// The sources open_source chooses from: replay_source.cpp and v4l2/v4l2_source.cpp.
std::unique_ptr<Source> open_replay_source(const std::string& path, bool fast, const SourceOptions& options,
                                           std::string* why);
std::unique_ptr<Source> open_v4l2_source(const std::string& device, const SourceOptions& options, std::string* why);

/// CLOCK_MONOTONIC now, in microseconds (what a V4L2 buffer's timestamp is).
std::int64_t monotonic_us();

}  // namespace mn::daemon
