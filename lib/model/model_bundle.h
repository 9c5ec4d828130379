// SPDX-License-Identifier: Apache-2.0
// A model with its link textures (docs/design.md, "Model file": model.json plus one RGBA PNG
// per link beside it), read and written by the library itself. The tools, the C API
// and the daemon all go through here, so there is one reader and one writer of the
// sidecars, and none of them needs OpenCV's imgcodecs (tools-only: docs/design.md, "Layout"):
// PNGs are coded with libpng's simplified API and the bytes go through core/file_io.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "core/status.h"
#include "model/model.h"

namespace mn {

/// A model and its textures. textures[i] belongs to model.links[i]: CV_8UC4 in R G B A
/// order, links[i].bbox.w x bbox.h, alpha the link's support in the reference frame.
struct ModelBundle {
  Model model;
  std::vector<cv::Mat> textures;
};

/// Loads `path` (model.json, through load_model) and every link's sidecar PNG, named by
/// link.texture relative to the model's directory. An 8-bit RGBA PNG (what
/// save_model_bundle writes) is read byte for byte; a PNG of another colour type or
/// depth is converted to 8-bit RGBA by libpng (which applies the file's gamma, if it
/// states one other than sRGB's). Refuses, with *error naming the file at fault:
///   kIoError      model.json or a texture cannot be read (missing, a directory, ...);
///   kCorruptData  model.json is invalid (load_model's reasons); a link has no texture
///                 or its name is absolute, contains "..", a NUL, or names a folder (all
///                 names are checked before any file is opened); a texture does not
///                 decode as PNG (not a PNG, truncated, bad CRC); a texture's size is not
///                 its link's bbox size (or exceeds the model's image);
///   kInvalidArgument  `out` is null.
/// Never half-loads: *out is written only on success. Allocates; not for a per-frame path.
/// Thread-safe (no shared state).
Status load_model_bundle(const std::string& path, ModelBundle* out, std::string* error);

/// The texture half of load_model_bundle, for a model already loaded from `model_path`:
/// reads m.links[i].texture for every link into *textures (same checks, same errors,
/// *textures written only on success).
Status load_model_textures(const std::string& model_path, const Model& m, std::vector<cv::Mat>* textures,
                           std::string* error);

/// Saves `m` as `path` with `rgba` (one texture per link, as in ModelBundle) beside it.
/// Every texture is written atomically (temporary file, fsync, rename), the directory is
/// fsynced, then model.json is written atomically last: a model file on disk never names
/// a texture that is not there, whatever the point of a crash or failure. A link with an
/// empty texture name gets "link<ID>.png", and the saved model.json records that name.
/// Checks everything before writing anything, and refuses with kInvalidArgument: an
/// invalid model (save_model's checks), a texture count other than the link count, a
/// texture that is not CV_8UC4 or not its link's bbox size (an empty box included: a PNG
/// cannot be 0 pixels wide), a bad texture name (as on load), two links sharing one name,
/// a texture named like the model file or holding ".tmp" (temporary files' names).
/// kOutOfMemory when a PNG cannot be encoded for want of memory. kIoError (with the file
/// and reason) when a write fails: textures already replaced stay replaced (so an older
/// model.json may then find a texture of another size, which its load refuses), and
/// model.json stays what it was.
/// Thread-safe for different directories; two saves into one directory race.
Status save_model_bundle(const std::string& path, const Model& m, const std::vector<cv::Mat>& rgba, std::string* error);

}  // namespace mn
