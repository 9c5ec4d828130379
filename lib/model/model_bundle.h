// SPDX-License-Identifier: Apache-2.0
// A model with its link textures (docs/design.md, "Model file": model.json plus one RGBA PNG
// per link beside it), read and written by the library itself. The tools, the C API
// and the daemon all go through here, so there is one reader and one writer of the
// sidecars (saving: model_save.cpp), and none of them needs OpenCV's imgcodecs (tools-only: docs/design.md, "Layout"):
// PNGs are coded with libpng's simplified API and the bytes go through core/file_io.
#pragma once

#include <cstddef>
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
///   kIoError      model.json or a texture cannot be read: missing, not a regular file
///                 (a directory, FIFO or device: never waited on or read), larger than
///                 kModelMaxFileBytes or kTextureMaxFileBytes, or a texture that is a
///                 symbolic link or lies in a folder outside the model's through one.
///                 Textures are refused as symlinks rather than followed when inside:
///                 the library writes regular files only, so a link is someone else's
///                 doing, and O_NOFOLLOW refuses it atomically where a check of where it
///                 leads could be raced by swapping it;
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

/// Saves `m` as `path` with `rgba` (one texture per link, as in ModelBundle) beside it,
/// as a new generation (docs/design.md, "Model file"): the textures under names no file
/// beside the model has (STEM.GEN.link<ID>.png, GEN above every generation there), each
/// fsynced, the directory fsynced, model.json written and renamed into place last, the
/// directory fsynced again, then the files no longer named removed (older generations,
/// temporary files and orphans a crash left, the replaced model's link<ID>.png). The
/// texture names in `m` are not used; the saved model.json records the chosen ones.
/// Whatever the point of a crash, the path holds the old model whole or the new one
/// whole; a save that fails before the rename removes what it wrote and touches nothing
/// that existed. Refuses before writing anything: kInvalidArgument for an invalid model
/// (save_model's checks), a texture count other than the link count, a texture that is
/// not CV_8UC4 or not its link's bbox size (an empty box included: a PNG cannot be 0
/// pixels wide); kIoError when `path` names no file ("", "dir/") or a directory.
/// kOutOfMemory when a PNG cannot be encoded for want of memory. kIoError (with the file
/// and reason) when a write fails; after the rename only a failed directory fsync can
/// return it, with the new model in place. Two model files of one stem in one folder
/// (model.json, model.txt) share texture names and must not be saved both.
/// Thread-safe for different directories; saves into one directory must not overlap.
Status save_model_bundle(const std::string& path, const Model& m, const std::vector<cv::Mat>& rgba, std::string* error);

/// The largest texture file read; a texture's pixels are bounded by its box, and this
/// bounds the bytes read before the PNG header is seen.
inline constexpr std::size_t kTextureMaxFileBytes = std::size_t{64} << 20;

/// The steps of save_model_bundle, in order, after each of which the test hook is asked.
enum class SaveStep {
  kTextureWritten,   // index: the link's position; written and fsynced
  kTexturesSynced,   // the directory fsynced after the textures
  kModelWritten,     // the temporary model file written and fsynced
  kModelRenamed,     // model.json replaced: the new model is live
  kDirectorySynced,  // the rename made durable
  kOldFileRemoved,   // index: the stale file's position in the clean-up
};

/// What the hook makes of a step: go on, stop as a crash would (leaving every file as
/// it is), or fail as an I/O error would (the save's own clean-up runs).
enum class SaveFault { kNone, kCrash, kFail };

using SaveFaultHook = SaveFault (*)(SaveStep step, std::size_t index, void* user);

/// Test hook: `hook` (nullptr for none) is called after each SaveStep of every save in
/// the process; a save it stops returns kIoError. For fault-injection tests only.
void set_save_fault_hook(SaveFaultHook hook, void* user);

}  // namespace mn
