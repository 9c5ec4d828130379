// SPDX-License-Identifier: Apache-2.0
// Generation names and the files a save leaves stale (see model_generation.h).
#include "model/model_generation.h"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>

#include "model/model_io.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

/// The longest generation number read: more digits could overflow, and no folder
/// reaches it by saving.
constexpr std::size_t kMaxGenDigits = 18;

/// Reads the decimal number at s[*pos], moving *pos past it; false when there is none.
bool read_number(const std::string& s, std::size_t* pos, std::uint64_t* value) {
  std::size_t end = *pos;
  while (end < s.size() && std::isdigit(static_cast<unsigned char>(s[end]))) ++end;
  if (end == *pos || end - *pos > kMaxGenDigits) return false;
  *value = std::stoull(s.substr(*pos, end - *pos));
  *pos = end;
  return true;
}

bool eat(const std::string& s, std::size_t* pos, const std::string& part) {
  if (s.compare(*pos, part.size(), part) != 0) return false;
  *pos += part.size();
  return true;
}

/// The generation of `file` when it is one of ours: STEM.GEN.link<ID>.png or NAME.tmp.GEN.
bool generation_of(const std::string& file, const std::string& stem, const std::string& name, std::uint64_t* gen) {
  std::size_t pos = 0;
  std::uint64_t id = 0;
  if (eat(file, &pos, stem + ".") && read_number(file, &pos, gen) && eat(file, &pos, ".link") &&
      read_number(file, &pos, &id) && eat(file, &pos, ".png"))
    return pos == file.size();
  pos = 0;
  return eat(file, &pos, name + ".tmp.") && read_number(file, &pos, gen) && pos == file.size();
}

/// link<ID>.png: the older writer's texture names.
bool legacy_texture(const std::string& file) {
  std::size_t pos = 0;
  std::uint64_t id = 0;
  return eat(file, &pos, "link") && read_number(file, &pos, &id) && eat(file, &pos, ".png") && pos == file.size();
}

/// BASE.tmp.XXXXXX (mkstemp's six characters) for BASE the model file or a legacy texture:
/// the older writer's temporary files.
bool legacy_temporary(const std::string& file, const std::string& name) {
  const std::size_t at = file.rfind(".tmp.");
  if (at == std::string::npos || file.size() - at != 11) return false;
  const std::string base = file.substr(0, at);
  return base == name || legacy_texture(base);
}

/// The regular files directly in `dir`, by name.
std::vector<std::string> regular_files(const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->symlink_status(ec).type() == fs::file_type::regular) out.push_back(it->path().filename().string());
  return out;
}

}  // namespace

std::string model_path_problem(const std::string& path) {
  const fs::path p(path);
  const std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") return "names no model file";
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return "";  // nothing there yet (or a folder that is missing: fails later)
  if (S_ISDIR(st.st_mode)) return "is a directory";
  if (!S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode)) return "is not a regular file";
  return "";
}

GenerationNames::GenerationNames(const std::string& model_path) {
  const fs::path p(model_path);
  dir_ = p.parent_path().empty() ? "." : p.parent_path().string();
  name_ = p.filename().string();
  stem_ = p.stem().string();
  std::uint64_t top = 0;
  for (const std::string& f : regular_files(dir_)) {
    std::uint64_t g = 0;
    if (generation_of(f, stem_, name_, &g)) top = std::max(top, g);
  }
  gen_ = top + 1;
  Model replaced;
  if (load_model(model_path, &replaced, nullptr) == Status::kOk)
    for (const ModelLink& l : replaced.links) replaced_textures_.push_back(l.texture);
}

std::string GenerationNames::in_dir(const std::string& name) const { return (fs::path(dir_) / name).string(); }

std::string GenerationNames::texture(int id) const {
  return stem_ + "." + std::to_string(gen_) + ".link" + std::to_string(id) + ".png";
}

std::string GenerationNames::model_temporary() const { return name_ + ".tmp." + std::to_string(gen_); }

std::vector<std::string> GenerationNames::stale_files(const Model& saved) const {
  std::set<std::string> live;
  for (const ModelLink& l : saved.links) live.insert(l.texture);
  const std::set<std::string> replaced(replaced_textures_.begin(), replaced_textures_.end());
  std::vector<std::string> out;
  for (const std::string& f : regular_files(dir_)) {
    if (live.count(f) || f == name_) continue;
    std::uint64_t g = 0;
    // A newer generation than ours can only be another save's, still under way.
    const bool ours = generation_of(f, stem_, name_, &g) && g < gen_;
    const bool legacy = (replaced.count(f) && legacy_texture(f)) || legacy_temporary(f, name_);
    if (ours || legacy) out.push_back(f);
  }
  return out;
}

}  // namespace mn
