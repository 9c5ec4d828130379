// SPDX-License-Identifier: Apache-2.0
// Whole-file reads and crash-safe writes, shared by every file format (model.json,
// gt.json, pose logs): one place that gets errors and atomicity right.
#pragma once

#include <string>

#include "core/status.h"

namespace mn {

/// Reads all of `path` into *text. kIoError with "PATH: cannot open (reason)" in *error.
Status read_text_file(const std::string& path, std::string* text, std::string* error);

/// Writes `text` to `path` atomically: a temporary file beside it, fsync, rename. A
/// crash leaves either the old file or the new one, never half of one. kIoError with
/// the path and reason in *error.
Status write_file_atomic(const std::string& path, const std::string& text, std::string* error);

}  // namespace mn
