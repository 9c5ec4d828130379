// SPDX-License-Identifier: Apache-2.0
// Recorded input (docs/design.md, "Recorded input"): a directory of frames (sorted *.png / *.jpg / *.jpeg)
// or any video file OpenCV reads, delivered one BGR frame at a time with its
// 0-based index. Problems (an empty directory, an unreadable frame, a frame whose
// size differs from the first) are errors that name the file, never a crash.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/pixel_format.h"

namespace mn::tools {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  /// Opens a directory or a video; throws std::runtime_error naming `path` when it
  /// holds no frames or cannot be opened.
  static std::unique_ptr<FrameSource> open(const std::string& path);

  /// The next frame (8-bit, 3 channels, BGR) into *bgr; false at the end. Throws
  /// std::runtime_error naming the frame when it cannot be decoded or its size
  /// differs from the first frame's.
  virtual bool next(cv::Mat* bgr) = 0;
  /// Index of the frame the last next() returned.
  virtual int index() const = 0;
  /// Frame count when known up front (directories), else -1.
  virtual int count() const = 0;
  virtual int width() const = 0;
  virtual int height() const = 0;
};

/// How recorded frames are fitted to the camera's framing before use: cut to `crop`
/// (when it has an area), then scaled to `size` (when given). For recordings framed
/// unlike the kiosk camera (a 1920x1080 clip of a person far away, say).
struct Reframe {
  cv::Rect crop;
  cv::Size size;
  /// From the --crop X,Y,W,H and --size WxH options (either may be absent); throws
  /// UsageError naming the option on a malformed value.
  static Reframe from_options(const class Args& args);
  /// `bgr` cut and scaled; throws UsageError when the crop leaves the frame.
  cv::Mat apply(const cv::Mat& bgr) const;
  /// The size apply() gives frames of `source` size.
  cv::Size framed(cv::Size source) const;
  /// Whether it changes anything.
  bool active() const { return crop.area() > 0 || size.width > 0; }
};

/// A BGR frame (CV_8UC3, as FrameSource delivers it) as the library's FrameView.
FrameView bgr_frame_view(const cv::Mat& bgr);

/// The library's own BGR24 -> gray conversion (core/pixel_format), the one acquisition
/// and the pipeline see, so that every tool feeds the tracker the same gray levels.
cv::Mat library_gray(const cv::Mat& bgr);

}  // namespace mn::tools
