// SPDX-License-Identifier: Apache-2.0
// Where the `replay:` source reads its frames from, built one of two ways
// (MARIONETTED_OPENCV_REPLAY):
//   ON   replay_reader_opencv.cpp: the tools' reader, any frames directory (*.png,
//        *.jpg) or any video OpenCV reads; links OpenCV's imgcodecs and videoio.
//   OFF  replay_reader_lean.cpp: frames directories only, PNG decoded by libpng and
//        JPEG handed to the tracker as MJPEG. No OpenCV I/O, so the kiosk's daemon does
//        not map imgcodecs' and videoio's libraries (GDAL, codecs, ...) and their
//        resident memory (docs/daemon.md, "Memory").
// Both list a directory the same way (tools/common/frame_source.h: DIR/frames when a
// generated sequence, files sorted by name) and refuse a frame whose size differs
// from the first's, naming the file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "marionette/marionette.h"

namespace mn::daemon {

struct ReplayFrame {
  mn_pixel_format format = MN_PIXEL_BGR24;
  const std::uint8_t* data = nullptr;
  std::size_t size_bytes = 0;
  int width = 0, height = 0;
  std::ptrdiff_t stride_bytes = 0;
};

class ReplayReader {
 public:
  virtual ~ReplayReader() = default;
  /// The next frame; its pixels stay valid until next() has been called twice more (the
  /// source reads one frame ahead of the one the tracker is given). false at the end;
  /// false with *why set when a frame cannot be read (the recording ends there).
  virtual bool next(ReplayFrame* out, std::string* why) = 0;
};

/// Opens a recording, or nullptr with the reason naming `path`.
std::unique_ptr<ReplayReader> open_replay_reader(const std::string& path, std::string* why);

}  // namespace mn::daemon
