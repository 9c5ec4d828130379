// SPDX-License-Identifier: Apache-2.0
// Frames from a directory or a video file (see frame_source.h).
#include "common/frame_source.h"

#include <cstdio>

#include "common/args.h"
#include "core/file_io.h"

#include <algorithm>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace mn::tools {
namespace fs = std::filesystem;

namespace {

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Every frame becomes 8-bit BGR, whatever the file held (grey, alpha, 16-bit).
cv::Mat to_bgr8(const cv::Mat& m) {
  cv::Mat out = m;
  if (m.depth() == CV_16U) m.convertTo(out, CV_8U, 1.0 / 257.0);
  if (out.channels() == 1) cv::cvtColor(out, out, cv::COLOR_GRAY2BGR);
  if (out.channels() == 4) cv::cvtColor(out, out, cv::COLOR_BGRA2BGR);
  return out;
}

class DirectorySource final : public FrameSource {
 public:
  explicit DirectorySource(std::vector<std::string> files) : files_(std::move(files)) {
    const cv::Mat first = cv::imread(files_[0], cv::IMREAD_UNCHANGED);
    if (first.empty()) throw std::runtime_error(files_[0] + ": cannot decode image");
    width_ = first.cols;
    height_ = first.rows;
  }
  bool next(cv::Mat* bgr) override {
    if (index_ + 1 >= static_cast<int>(files_.size())) return false;
    const std::string& f = files_[index_ + 1];
    const cv::Mat m = cv::imread(f, cv::IMREAD_UNCHANGED);
    if (m.empty()) throw std::runtime_error(f + ": cannot decode image");
    if (m.cols != width_ || m.rows != height_)
      throw std::runtime_error(f + ": frame is " + size_str(m.cols, m.rows) + " but the first frame is " +
                               size_str(width_, height_));
    *bgr = to_bgr8(m);
    ++index_;
    return true;
  }
  int index() const override { return index_; }
  int count() const override { return static_cast<int>(files_.size()); }
  int width() const override { return width_; }
  int height() const override { return height_; }

 private:
  std::vector<std::string> files_;
  int index_ = -1;
  int width_ = 0, height_ = 0;
};

class VideoSource final : public FrameSource {
 public:
  explicit VideoSource(const std::string& path) : path_(path), cap_(path) {
    if (!cap_.isOpened()) throw std::runtime_error(path + ": not a frames directory or a video OpenCV can read");
    if (!cap_.read(pending_) || pending_.empty()) throw std::runtime_error(path + ": video holds no frames");
    width_ = pending_.cols;
    height_ = pending_.rows;
  }
  bool next(cv::Mat* bgr) override {
    cv::Mat m;
    if (!pending_.empty()) {
      m = pending_;
      pending_.release();
    } else if (!cap_.read(m) || m.empty()) {
      return false;
    }
    if (m.cols != width_ || m.rows != height_)
      throw std::runtime_error(path_ + ": frame " + std::to_string(index_ + 1) + " changes size to " +
                               size_str(m.cols, m.rows));
    *bgr = to_bgr8(m);
    ++index_;
    return true;
  }
  int index() const override { return index_; }
  int count() const override { return -1; }
  int width() const override { return width_; }
  int height() const override { return height_; }

 private:
  std::string path_;
  cv::VideoCapture cap_;
  cv::Mat pending_;
  int index_ = -1;
  int width_ = 0, height_ = 0;
};

}  // namespace

std::unique_ptr<FrameSource> FrameSource::open(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    auto files = list_frame_files(frames_directory(path));  // (core/file_io.h)
    if (files.empty()) throw std::runtime_error(path + ": directory holds no *.png or *.jpg frames");
    return std::make_unique<DirectorySource>(std::move(files));
  }
  if (!fs::exists(path, ec)) throw std::runtime_error(path + ": no such file or directory");
  return std::make_unique<VideoSource>(path);
}

FrameView bgr_frame_view(const cv::Mat& bgr) {
  FrameView f;
  f.format = PixelFormat::kBgr24;
  f.data = bgr.data;
  f.width = bgr.cols;
  f.height = bgr.rows;
  f.stride_bytes = static_cast<std::ptrdiff_t>(bgr.step);
  f.size_bytes = bgr.step * bgr.rows;
  return f;
}

cv::Mat library_gray(const cv::Mat& bgr) {
  cv::Mat gray(bgr.rows, bgr.cols, CV_8UC1);
  const Status s = convert_frame(bgr_frame_view(bgr), GrayView(gray.data, gray.cols, gray.rows, 1, gray.step), {});
  if (s != Status::kOk) throw std::runtime_error(std::string("frame conversion failed: ") + status_str(s));
  return gray;
}

Reframe Reframe::from_options(const Args& args) {
  Reframe r;
  if (const auto v = args.value("size")) parse_size(*v, "size", &r.size.width, &r.size.height);
  if (const auto v = args.value("crop")) {
    char rest = 0;
    if (std::sscanf(v->c_str(), "%d,%d,%d,%d%c", &r.crop.x, &r.crop.y, &r.crop.width, &r.crop.height, &rest) != 4 ||
        r.crop.x < 0 || r.crop.y < 0 || r.crop.width < 16 || r.crop.height < 16)
      throw UsageError("--crop wants X,Y,WIDTH,HEIGHT (a rectangle of at least 16x16 inside the frame), got '" + *v +
                       "'");
  }
  return r;
}

cv::Size Reframe::framed(cv::Size source) const {
  return size.width > 0 ? size : crop.area() > 0 ? crop.size() : source;
}

cv::Mat Reframe::apply(const cv::Mat& bgr) const {
  cv::Mat out = bgr;
  if (crop.area() > 0) {
    if ((crop & cv::Rect(0, 0, out.cols, out.rows)) != crop)
      throw UsageError("--crop " + std::to_string(crop.width) + "x" + std::to_string(crop.height) + " at (" +
                       std::to_string(crop.x) + ", " + std::to_string(crop.y) + ") leaves the " +
                       std::to_string(out.cols) + "x" + std::to_string(out.rows) + " frame");
    out = out(crop).clone();
  }
  // A recording made at another size is scaled to the one the camera would deliver.
  if (size.width > 0 && out.size() != size) {
    cv::Mat scaled;
    cv::resize(out, scaled, size, 0, 0, cv::INTER_AREA);
    out = scaled;
  }
  return out;
}

}  // namespace mn::tools
