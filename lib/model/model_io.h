// SPDX-License-Identifier: Apache-2.0
// Reading and writing model.json (docs/design.md, "Model file", format "marionette-model",
// version 1). Writes are atomic (temporary file, fsync, rename) so that a crash
// never leaves a half-written model; reads refuse foreign, newer or invalid files
// with a reason instead of half-loading them.
#pragma once

#include <cstddef>
#include <string>

#include "core/status.h"
#include "model/model.h"

namespace mn {

/// The largest model.json read: far above any real model, small enough that a hostile
/// or mistaken file (a device, a huge sparse file) cannot exhaust a kiosk's memory.
inline constexpr std::size_t kModelMaxFileBytes = std::size_t{16} << 20;
/// The deepest nesting of arrays and objects parsed (a model needs four levels).
inline constexpr std::size_t kModelMaxDepth = 16;

/// Parses model JSON text, refusing nesting deeper than kModelMaxDepth and a key given
/// twice in one object. On failure returns kCorruptData and puts the reason in *error.
Status parse_model_json(const std::string& text, Model* out, std::string* error);

/// The JSON text of a model (no trailing newline).
std::string model_to_json(const Model& m);

/// Loads `path`, which must be a regular file of at most kModelMaxFileBytes (read with
/// read_regular_file, so a FIFO or device is refused, never waited on or read without
/// end). kIoError when unreadable, not a regular file or too large, kCorruptData when it does not parse or is
/// invalid; *error then names the file and the problem.
Status load_model(const std::string& path, Model* out, std::string* error);

/// Validates and writes `path` atomically. Sidecar textures are the caller's to write.
Status save_model(const std::string& path, const Model& m, std::string* error);

}  // namespace mn
