// SPDX-License-Identifier: Apache-2.0
// MJPEG frames through TurboJPEG (see mjpeg.h).
//
// The frame is decoded into the decoder's own RGB buffer and only then handed to
// convert_frame as an RGB24 frame, which writes gray and rgb in one pass. Two reasons:
// a frame that fails half-way (libjpeg has written rows by then) leaves the caller's
// planes untouched, and gray comes from the very kernel an RGB24 camera frame goes
// through, so the two paths agree by construction rather than by a second copy of the
// formula. The extra pass costs one read of the frame.
#include "core/mjpeg.h"

#include <turbojpeg.h>

#include <new>
#include <utility>

#include "core/pixel_format.h"

namespace mn {
namespace {

// TurboJPEG takes sizes as unsigned long: on every target we build for it holds a size_t.
static_assert(sizeof(unsigned long) >= sizeof(std::size_t), "TurboJPEG's jpegSize cannot hold a size_t");

tjhandle as_tj(void* h) { return static_cast<tjhandle>(h); }

std::string size_str(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

/// A JPEG that ends with its EOI marker, allowing zero bytes after it (UVC drivers
/// report the whole buffer for some cameras, padding included). Without EOI the frame
/// was cut short in transfer, whatever libjpeg would make of it.
bool ends_with_eoi(const std::uint8_t* data, std::size_t size) {
  while (size > 0 && data[size - 1] == 0) --size;
  return size >= 4 && data[size - 2] == 0xFF && data[size - 1] == 0xD9;
}

Status fail(std::string* why, Status s, std::string text) {
  if (why) *why = std::move(text);
  return s;
}

// The caller's mistakes, in convert_frame's order, so both paths refuse alike.
Status check_planes(const std::uint8_t* data, std::size_t size, const GrayView& gray, const RgbView& rgb,
                    std::string* why) {
  if (data == nullptr || size == 0) return fail(why, Status::kInvalidArgument, "no JPEG data");
  if (gray.data == nullptr || gray.width <= 0 || gray.height <= 0)
    return fail(why, Status::kInvalidArgument, "no gray plane to decode into");
  const bool want_rgb = rgb.data != nullptr;
  if (gray.channels != 1 || (want_rgb && rgb.channels != 3))
    return fail(why, Status::kInvalidArgument, "gray needs 1 channel and rgb 3");
  if (want_rgb && (rgb.width != gray.width || rgb.height != gray.height))
    return fail(why, Status::kInvalidArgument,
                "rgb is " + size_str(rgb.width, rgb.height) + " but gray is " + size_str(gray.width, gray.height));
  const int w = gray.width;
  if (gray.stride_bytes < w || (want_rgb && rgb.stride_bytes < 3 * static_cast<std::ptrdiff_t>(w)))
    return fail(why, Status::kInvalidArgument, "a plane's stride is smaller than its row");
  return Status::kOk;
}

// The data: not a JPEG at all, or one cut short.
Status check_markers(const std::uint8_t* data, std::size_t size, std::string* why) {
  if (size < 2 || data[0] != 0xFF || data[1] != 0xD8)
    return fail(why, Status::kCorruptData, "not a JPEG (no SOI marker at the start)");
  if (!ends_with_eoi(data, size))
    return fail(why, Status::kTruncatedFrame,
                "JPEG ends early (" + std::to_string(size) + " bytes, no EOI marker at the end)");
  return Status::kOk;
}

}  // namespace

MjpegDecoder::MjpegDecoder() : handle_(tjInitDecompress()) {}

MjpegDecoder::~MjpegDecoder() { reset(); }

MjpegDecoder::MjpegDecoder(MjpegDecoder&& other) noexcept
    : handle_(std::exchange(other.handle_, nullptr)), rgb_(std::move(other.rgb_)) {}

MjpegDecoder& MjpegDecoder::operator=(MjpegDecoder&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = std::exchange(other.handle_, nullptr);
    rgb_ = std::move(other.rgb_);
  }
  return *this;
}

// libjpeg-turbo 2.1's tjDecompressHeader3 leaves its decompressor mid-header after a
// fatal error, and every later frame then fails with that error (seen on bookworm's
// 2.1.5; tests/unit/core/mjpeg_test.cpp, GoodFrameAfterEveryKindOfBadOne). So after any
// failure the handle is thrown away and made anew at the next frame: one allocation on
// the failure path, never on the good one.
void MjpegDecoder::reset() {
  if (handle_) tjDestroy(as_tj(handle_));
  handle_ = nullptr;
}

Status MjpegDecoder::decode(const std::uint8_t* data, std::size_t size, GrayView gray, RgbView rgb, std::string* why) {
  if (const Status s = check_planes(data, size, gray, rgb, why); s != Status::kOk) return s;
  if (const Status s = check_markers(data, size, why); s != Status::kOk) return s;
  if (!handle_) handle_ = tjInitDecompress();  // after a failure, or when the constructor ran out of memory
  if (!handle_) return fail(why, Status::kOutOfMemory, "cannot create a TurboJPEG decompressor");
  const int w = gray.width, h = gray.height;
  if (const Status s = read_header(data, size, w, h, why); s != Status::kOk) return s;
  if (const Status s = decompress(data, size, w, h, why); s != Status::kOk) return s;
  FrameView f;
  f.format = PixelFormat::kRgb24;
  f.data = rgb_.data();
  f.width = w;
  f.height = h;
  f.stride_bytes = 3 * static_cast<std::ptrdiff_t>(w);
  f.size_bytes = rgb_.size();
  // Every argument was checked above against the same rules, so this cannot fail; if it
  // ever did, the status says so rather than being dropped.
  if (const Status s = convert_frame(f, gray, rgb); s != Status::kOk)
    return fail(why, s, std::string("RGB24 conversion failed: ") + status_str(s));
  return Status::kOk;
}

Status MjpegDecoder::read_header(const std::uint8_t* data, std::size_t size, int w, int h, std::string* why) {
  tjhandle tj = as_tj(handle_);
  int jw = 0, jh = 0, subsamp = 0, colorspace = 0;
  if (tjDecompressHeader3(tj, data, static_cast<unsigned long>(size), &jw, &jh, &subsamp, &colorspace) != 0) {
    const std::string msg = tjGetErrorStr2(tj);  // read before the handle goes
    reset();
    return fail(why, Status::kCorruptData, "JPEG header does not decode (libjpeg: " + msg + ")");
  }
  // TurboJPEG also takes a tables-only stream (no frame at all) and reports 0x0 for it;
  // so does libjpeg for bytes between SOI and EOI that hold no marker.
  if (jw <= 0 || jh <= 0) return fail(why, Status::kCorruptData, "JPEG holds no image (no frame header)");
  if (colorspace == TJCS_CMYK || colorspace == TJCS_YCCK)
    return fail(why, Status::kUnsupportedFormat, "CMYK/YCCK JPEG (a camera frame is YCbCr or grayscale)");
  if (jw != w || jh != h)
    return fail(why, Status::kSizeMismatch, "JPEG is " + size_str(jw, jh) + ", expected " + size_str(w, h));
  return Status::kOk;
}

Status MjpegDecoder::decompress(const std::uint8_t* data, std::size_t size, int w, int h, std::string* why) {
  const std::size_t bytes = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * 3;
  if (rgb_.size() != bytes) {
    try {
      rgb_.resize(bytes);
    } catch (const std::bad_alloc&) {
      rgb_.clear();
      return fail(why, Status::kOutOfMemory, "no memory for a " + size_str(w, h) + " RGB frame");
    }
  }
  // Stop at the first warning: libjpeg "recovers" from damaged data by filling gray or
  // by guessing, and a half-guessed frame would pull the tracker off the person. The
  // first warning is also the only one TurboJPEG keeps the words of. LIMITSCANS bounds
  // the work a hostile progressive JPEG can cause.
  tjhandle tj = as_tj(handle_);
  const int flags = TJFLAG_STOPONWARNING | TJFLAG_LIMITSCANS;
  if (tjDecompress2(tj, data, static_cast<unsigned long>(size), rgb_.data(), w, 3 * w, h, TJPF_RGB, flags) == 0)
    return Status::kOk;
  const std::string msg = tjGetErrorStr2(tj);
  const bool warning = tjGetErrorCode(tj) == TJERR_WARNING;
  // libjpeg's JWRN_EXTRANEOUS_DATA before EOI (0xd9), as the first warning: stray bytes
  // between the scan and EOI, which many UVC cameras put in every frame. libjpeg only
  // looks for EOI in jpeg_finish_decompress, after every row was decoded without a
  // warning, so the frame is whole (tests/unit/core/mjpeg_test.cpp checks this).
  if (warning && msg.find("extraneous bytes before marker 0xd9") != std::string::npos) return Status::kOk;
  reset();
  // JWRN_JPEG_EOF ("Premature end of JPEG file") and JWRN_HIT_MARKER ("premature end
  // of data segment"): the scan's data ran out before its last block.
  if (warning && (msg.find("Premature end") != std::string::npos || msg.find("premature end") != std::string::npos))
    return fail(why, Status::kTruncatedFrame, "JPEG ends early (libjpeg: " + msg + ")");
  return fail(why, Status::kCorruptData, "JPEG does not decode cleanly (libjpeg: " + msg + ")");
}

}  // namespace mn
