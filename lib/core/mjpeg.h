// SPDX-License-Identifier: Apache-2.0
// MJPEG camera frames (what most USB cameras send at 640x480 and above) into the
// library's gray + RGB planes, so that a JPEG frame enters the pipeline exactly as the
// RGB24 frame it decodes to would through convert_frame (core/pixel_format.h).
//
// Memory: the decoder keeps one RGB buffer, sized at the first frame (and again only
// if the frame size changes). libjpeg-turbo itself allocates and frees its working
// memory inside every decode (its memory pools and TurboJPEG's row pointers), so an
// MJPEG source is not on the zero-allocation path of docs/design.md, "Real-time and
// memory rules", which holds for the raw formats of pixel_format.h; the number of
// allocations per frame is bounded and independent of the frame's content, and none
// is ours.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/image.h"
#include "core/status.h"

namespace mn {

/// One TurboJPEG decompressor, reused frame after frame. Not thread-safe: one per
/// pipeline (or per thread). Movable, not copyable.
class MjpegDecoder {
 public:
  MjpegDecoder();
  ~MjpegDecoder();
  MjpegDecoder(const MjpegDecoder&) = delete;
  MjpegDecoder& operator=(const MjpegDecoder&) = delete;
  MjpegDecoder(MjpegDecoder&& other) noexcept;
  MjpegDecoder& operator=(MjpegDecoder&& other) noexcept;

  /// Decodes one JPEG (a camera's MJPEG frame: baseline, 4:4:4 / 4:2:2 / 4:2:0 / 4:4:0 /
  /// 4:1:1 subsampling or grayscale) of exactly gray.width x gray.height into `gray`
  /// (channels 1) and, unless rgb.data is null, `rgb` (channels 3, R G B, same size).
  /// gray is (77 R + 150 G + 29 B + 128) >> 8 of the decoded RGB, convert_frame's
  /// RGB24 -> gray, so an MJPEG frame looks to the pipeline like the RGB24 frame it
  /// decodes to. Zero bytes after the EOI marker (padding some drivers leave in the
  /// buffer) are allowed. Returns, writing nothing to either plane on failure:
  ///   kInvalidArgument   null data, size 0, null gray, a non-positive size, wrong
  ///                      channel counts, rgb not gray's size, strides smaller than a row;
  ///   kCorruptData       data that is not a JPEG (no SOI marker), does not decode, or
  ///                      decodes with a libjpeg warning (e.g. "Corrupt JPEG data: bad
  ///                      Huffman code"; libjpeg's words in *why): libjpeg would fill in
  ///                      the damage, and a guessed frame misleads the tracker. The one
  ///                      warning accepted is stray bytes just before EOI, which many UVC
  ///                      cameras send in every frame and which cannot touch a pixel;
  ///   kTruncatedFrame    a JPEG that ends early: no EOI marker, or libjpeg's "premature
  ///                      end of JPEG file" / "premature end of data segment";
  ///   kSizeMismatch      the header's size is not gray's (both sizes in *why);
  ///   kUnsupportedFormat a CMYK/YCCK JPEG;
  ///   kOutOfMemory       no TurboJPEG handle or buffer could be allocated.
  /// `why` may be null.
  Status decode(const std::uint8_t* data, std::size_t size, GrayView gray, RgbView rgb, std::string* why);

 private:
  void reset();  // drops the TurboJPEG handle after a failure (see mjpeg.cpp)
  // decode's steps once the arguments hold: the header against the expected w x h, then
  // the pixels into rgb_.
  Status read_header(const std::uint8_t* data, std::size_t size, int w, int h, std::string* why);
  Status decompress(const std::uint8_t* data, std::size_t size, int w, int h, std::string* why);

  void* handle_ = nullptr;         // tjhandle; void* keeps turbojpeg.h out of this header
  std::vector<std::uint8_t> rgb_;  // the decoded frame, packed R G B
};

}  // namespace mn
