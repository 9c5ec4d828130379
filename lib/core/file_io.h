// SPDX-License-Identifier: Apache-2.0
// Whole-file reads and crash-safe writes, shared by every file format (model.json,
// gt.json, pose logs, link textures): one place that gets errors and atomicity right.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/status.h"

namespace mn {

/// Reads all of `path` into *text. kIoError with "PATH: cannot open (reason)" in *error.
Status read_text_file(const std::string& path, std::string* text, std::string* error);

/// Reads all of `path` into *bytes, byte for byte (binary files: PNG sidecars). kIoError
/// with "PATH: cannot open (reason)" or "PATH: read failed (reason)" in *error (a
/// directory is a read failure, not an empty file). *bytes is only written on success.
Status read_file_bytes(const std::string& path, std::vector<std::uint8_t>* bytes, std::string* error);

/// How read_regular_file opens a file.
struct ReadLimits {
  std::size_t max_bytes = 0;   // a file larger than this is refused unread
  bool follow_symlink = true;  // false: a symbolic link as the last name is refused
};

/// Reads all of `path` into *bytes, for input that must be a regular file of bounded
/// size (model files, textures, the daemon's config): refuses a directory, FIFO, socket
/// or device with a reason naming what it is, and a file above limits.max_bytes, before
/// reading a byte. Opens with O_NONBLOCK so that a FIFO cannot block the open, then
/// judges the open file (fstat), so a name swapped between check and read changes
/// nothing. Reads at most max_bytes + 1 bytes: a file that grows while read, or that
/// lies about its size (/proc), is refused as too large. kIoError with "PATH: reason" in
/// *error; *bytes is only written on success.
Status read_regular_file(const std::string& path, const ReadLimits& limits, std::vector<std::uint8_t>* bytes,
                         std::string* error);

/// The same into a string (text formats: model.json, config files).
Status read_regular_file(const std::string& path, const ReadLimits& limits, std::string* text, std::string* error);

/// Writes `path` (which must not exist yet: O_EXCL) with `size` bytes and fsyncs it, for
/// a file whose name is new to each write, so that no rename is needed to be atomic. A
/// failure removes what it wrote. kIoError with the path and reason in *error.
Status write_new_file(const std::string& path, const void* data, std::size_t size, std::string* error);

/// Writes `text` to `path` atomically: a temporary file beside it, fsync, rename. A
/// crash leaves either the old file or the new one, never half of one. kIoError with
/// the path and reason in *error.
Status write_file_atomic(const std::string& path, const std::string& text, std::string* error);

/// The same for `size` bytes at `data` (binary files); `data` may be null when size is 0.
Status write_file_atomic(const std::string& path, const void* data, std::size_t size, std::string* error);

/// fsyncs the directory `dir` ("" is the current one), so that the renames done in it
/// so far reach the disk before any later one: what makes "textures before model.json"
/// hold across a power cut, not only across a crash of the process. kIoError with the
/// reason in *error; a file system that cannot fsync a directory (EINVAL) counts as done.
Status sync_directory(const std::string& dir, std::string* error);

/// A recording's frames directory (docs/design.md, "Recorded input"): the image files
/// (*.png, *.jpg, *.jpeg, any case) directly in `dir`, sorted by name; [] when none or
/// when `dir` cannot be read.
std::vector<std::string> list_frame_files(const std::string& dir);

/// Where a recording at `path` keeps its frames: PATH/frames when that holds frames (a
/// generated sequence keeps textures and gt.json beside it), else PATH itself.
std::string frames_directory(const std::string& path);

}  // namespace mn
