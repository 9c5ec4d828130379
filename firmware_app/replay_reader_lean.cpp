// SPDX-License-Identifier: Apache-2.0
// replay: frames directories without OpenCV (see replay_reader.h): PNG frames decoded
// by libpng into RGB24, JPEG frames passed on whole as MJPEG for the tracker to decode
// (TurboJPEG reads only their header here, for the size).
// Each frame is read into one of two buffers in turn, sized at the first frame.
#include <png.h>
#include <turbojpeg.h>

#include <filesystem>
#include <vector>

#include "core/file_io.h"
#include "replay_reader.h"

namespace mn::daemon {
namespace {

std::string size_text(long w, long h) { return std::to_string(w) + "x" + std::to_string(h); }

bool is_png(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".png";
}

class LeanReplayReader final : public ReplayReader {
 public:
  explicit LeanReplayReader(std::vector<std::string> files) : files_(std::move(files)) {}
  ~LeanReplayReader() override {
    if (decoder_) tjDestroy(decoder_);
  }
  LeanReplayReader(const LeanReplayReader&) = delete;
  LeanReplayReader& operator=(const LeanReplayReader&) = delete;

  bool next(ReplayFrame* out, std::string* why) override {
    if (index_ >= files_.size()) return false;
    const std::string& file = files_[index_++];
    Slot& slot = slots_[turn_ ^= 1];  // two slots: the frame before stays valid
    std::string error;
    if (read_file_bytes(file, &slot.bytes, &error) != Status::kOk) {
      *why = error;
      return false;
    }
    if (!is_png(file)) return jpeg(file, slot, out, why);
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_memory(&img, slot.bytes.data(), slot.bytes.size())) {
      *why = file + ": cannot decode image (libpng: " + img.message + ")";
      png_image_free(&img);
      return false;
    }
    const int w = static_cast<int>(img.width), h = static_cast<int>(img.height);
    if (!check_size(file, w, h, why)) {
      png_image_free(&img);
      return false;
    }
    img.format = PNG_FORMAT_RGB;  // 8-bit R G B whatever the file holds (grey, alpha, 16-bit)
    slot.pixels.resize(static_cast<std::size_t>(w) * 3 * static_cast<std::size_t>(h));
    if (!png_image_finish_read(&img, nullptr, slot.pixels.data(), w * 3, nullptr)) {
      *why = file + ": cannot decode image (libpng: " + img.message + ")";
      return false;  // (finish_read frees the image on failure too)
    }
    out->format = MN_PIXEL_RGB24;
    out->data = slot.pixels.data();
    out->size_bytes = slot.pixels.size();
    out->width = w;
    out->height = h;
    out->stride_bytes = static_cast<std::ptrdiff_t>(w) * 3;
    return true;
  }

 private:
  struct Slot {
    std::vector<std::uint8_t> bytes, pixels;
  };

  // A JPEG is passed on whole (the tracker decodes MJPEG); only its header is read here.
  bool jpeg(const std::string& file, const Slot& slot, ReplayFrame* out, std::string* why) {
    int w = 0, h = 0, subsampling = 0, colourspace = 0;
    if (!decoder_) decoder_ = tjInitDecompress();
    if (!decoder_ || tjDecompressHeader3(decoder_, slot.bytes.data(), static_cast<unsigned long>(slot.bytes.size()), &w,
                                         &h, &subsampling, &colourspace) != 0) {
      *why = file + ": cannot decode image (not a JPEG)";
      return false;
    }
    if (!check_size(file, w, h, why)) return false;
    out->format = MN_PIXEL_MJPEG;
    out->data = slot.bytes.data();
    out->size_bytes = slot.bytes.size();
    out->width = w;
    out->height = h;
    out->stride_bytes = 0;
    return true;
  }

  bool check_size(const std::string& file, int w, int h, std::string* why) {
    if (width_ == 0) width_ = w, height_ = h;
    if (w == width_ && h == height_) return true;
    *why = file + ": frame is " + size_text(w, h) + " but the first frame is " + size_text(width_, height_);
    return false;
  }
  std::vector<std::string> files_;
  std::size_t index_ = 0;
  Slot slots_[2];
  int turn_ = 0;
  int width_ = 0, height_ = 0;
  tjhandle decoder_ = nullptr;
};

}  // namespace

std::unique_ptr<ReplayReader> open_replay_reader(const std::string& path, std::string* why) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) {
    *why = path + ": no such file or directory";
    return nullptr;
  }
  if (!std::filesystem::is_directory(path, ec)) {
    *why = path +
           ": this marionetted replays frames directories only (it is built without OpenCV's video "
           "reader, MARIONETTED_OPENCV_REPLAY=OFF)";
    return nullptr;
  }
  std::vector<std::string> files = list_frame_files(frames_directory(path));
  if (files.empty()) {
    *why = path + ": directory holds no *.png or *.jpg frames";
    return nullptr;
  }
  return std::make_unique<LeanReplayReader>(std::move(files));
}

}  // namespace mn::daemon
