// SPDX-License-Identifier: Apache-2.0
// The file names of one save of a model (docs/design.md, "Model file"): every save is a
// generation, a number above any found beside the model, and names its textures
// STEM.GEN.link<ID>.png (STEM: model.json's name without its extension) and its
// temporary model file NAME.tmp.GEN. No save writes a file a live model names, and what
// a crash leaves behind is told from the live model by name alone. Internal to
// lib/model (model_save.cpp).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/model.h"

namespace mn {

/// Why a model cannot be saved at `path` before anything is written ("" when it can):
/// no file name, or something other than a regular file (a directory) in its place.
std::string model_path_problem(const std::string& path);

/// The names of the next generation for the model at a path, chosen when made (a scan
/// of the model's directory). Two saves into one directory at once may choose one
/// generation: callers save one model at a time (the C API serialises its saves).
class GenerationNames {
 public:
  explicit GenerationNames(const std::string& model_path);

  /// The directory, for opening ("." for a bare file name).
  const std::string& dir() const { return dir_; }
  /// `name` (a file name beside the model) as a path to open.
  std::string in_dir(const std::string& name) const;
  /// This generation's texture name for link `id`.
  std::string texture(int id) const;
  /// This generation's temporary model file name.
  std::string model_temporary() const;
  std::uint64_t generation() const { return gen_; }

  /// The files beside the model that nothing live names once `saved` is in place:
  /// textures and temporary files of older generations (this stem's only), the older
  /// writer's temporary files, and the textures of the model replaced that used the
  /// older writer's names (link<ID>.png). Never a file `saved` names.
  std::vector<std::string> stale_files(const Model& saved) const;

 private:
  std::string dir_, name_, stem_;
  std::uint64_t gen_ = 1;
  std::vector<std::string> replaced_textures_;  // what the model at the path named before
};

}  // namespace mn
