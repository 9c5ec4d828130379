// SPDX-License-Identifier: Apache-2.0
// What the reliability tests share: a scratch folder per test, a small model with
// random textures, and a whole-model comparison (a load is "whole" when it is exactly
// one of the models saved).
#pragma once

#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "model/model_bundle.h"

namespace mn::testing {

/// A fresh folder under the temporary directory, named after the running test.
std::filesystem::path ScratchDir();

/// A chain of `links` links in a 160x120 model with random textures; `seed` varies the
/// boxes and pixels so two models differ in both.
ModelBundle SmallModel(int links, unsigned seed);

/// True when `loaded` is `saved` (model fields, and every texture byte).
bool SameModel(const ModelBundle& loaded, const ModelBundle& saved);

/// The names of the entries in `dir`.
std::set<std::string> Listing(const std::filesystem::path& dir);

/// The bytes of `path`, or of a file to be written there.
std::vector<std::uint8_t> ReadAll(const std::filesystem::path& path);
void WriteAll(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes);

}  // namespace mn::testing
