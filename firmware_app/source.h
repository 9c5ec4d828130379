// SPDX-License-Identifier: Apache-2.0
// Where the daemon's frames come from, behind one small interface: `replay:` (a frames
// directory or a video, paced at its frame rate, or `@fast`: as fast as the tracker
// takes them, never dropping one) here; V4L2 and libcamera come with the platform
// issue behind the same interface.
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
};

struct SourceOptions {
  std::string uri;  // replay:PATH[@fast] (v4l2:, libcamera: with the platform issue)
  int loop = 1;     // replay: times through the recording; 0 = forever
  double fps = 30;  // replay pacing when not @fast
};

/// Opens `options.uri`, or nullptr with the reason (naming the URI or file) in *why.
std::unique_ptr<Source> open_source(const SourceOptions& options, std::string* why);

/// CLOCK_MONOTONIC now, in microseconds (what a V4L2 buffer's timestamp is).
std::int64_t monotonic_us();

}  // namespace mn::daemon
