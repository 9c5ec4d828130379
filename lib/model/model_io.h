// SPDX-License-Identifier: Apache-2.0
// Reading and writing model.json (docs/design.md, "Model file", format "marionette-model",
// version 1). Writes are atomic (temporary file, fsync, rename) so that a crash
// never leaves a half-written model; reads refuse foreign, newer or invalid files
// with a reason instead of half-loading them.
#pragma once

#include <string>

#include "core/status.h"
#include "model/model.h"

namespace mn {

/// Parses model JSON text. On failure returns kCorruptData and puts the reason in *error.
Status parse_model_json(const std::string& text, Model* out, std::string* error);

/// The JSON text of a model (no trailing newline).
std::string model_to_json(const Model& m);

/// Loads `path`. kIoError when unreadable, kCorruptData when it does not parse or is
/// invalid; *error then names the file and the problem.
Status load_model(const std::string& path, Model* out, std::string* error);

/// Validates and writes `path` atomically. Sidecar textures are the caller's to write.
Status save_model(const std::string& path, const Model& m, std::string* error);

}  // namespace mn
