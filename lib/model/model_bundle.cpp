// SPDX-License-Identifier: Apache-2.0
// model.json with its link textures (see model_bundle.h). The PNG coding is libpng's
// simplified API working on memory, so that every byte read or written goes through
// core/file_io (one place for I/O errors and limits). Saving is in model_save.cpp.
#include "model/model_bundle.h"

#include <png.h>

#include <filesystem>
#include <new>
#include <utility>

#include "core/file_io.h"
#include "model/model_io.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

std::string size_str(long w, long h) { return std::to_string(w) + "x" + std::to_string(h); }

/// The model's directory as a prefix for its sidecars ("" for a bare file name, so a
/// relative model path keeps relative texture paths, as the tools always had them).
fs::path model_dir(const std::string& model_path) { return fs::path(model_path).parent_path(); }

std::string sidecar_path(const fs::path& dir, const std::string& name) {
  return dir.empty() ? name : (dir / name).string();
}

/// Why `name` may not name a sidecar, or "" when it may. Sidecars live in the model's
/// directory or below it: an absolute name or one with ".." could make a model file read
/// or overwrite anything the process can reach. A NUL would cut the name short at the
/// system call, so the file used would not be the one checked.
std::string texture_name_problem(const std::string& name) {
  if (name.empty()) return "has no texture";
  if (name.find('\0') != std::string::npos) return "has a texture name with a NUL byte in it";
  if (name.front() == '/') return "has an absolute texture name \"" + name + "\" (it must stay beside model.json)";
  if (name.find("..") != std::string::npos)
    return "has the texture name \"" + name + "\", which contains \"..\" (it must stay beside model.json)";
  const fs::path file = fs::path(name).lexically_normal().filename();
  if (file.empty() || file == ".") return "has the texture name \"" + name + "\", which names a directory";
  return "";
}

/// Decodes a PNG held in memory into a new CV_8UC4 RGBA picture, which must be
/// want_w x want_h. kCorruptData with the reason in *why otherwise.
Status decode_rgba_png(const std::vector<std::uint8_t>& bytes, int want_w, int want_h, cv::Mat* out, std::string* why) {
  if (bytes.size() < 8 || png_sig_cmp(bytes.data(), 0, 8) != 0) {
    *why = bytes.empty() ? "not a PNG (the file is empty)" : "not a PNG (no PNG signature)";
    return Status::kCorruptData;
  }
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_memory(&img, bytes.data(), bytes.size())) {
    *why = std::string("not a readable PNG (libpng: ") + img.message + ")";
    png_image_free(&img);
    return Status::kCorruptData;
  }
  // The size check comes before any pixel is decoded: a texture's size is known from the
  // model, so a file claiming some other (perhaps enormous) size is refused unread.
  if (static_cast<long>(img.width) != want_w || static_cast<long>(img.height) != want_h) {
    *why = "texture is " + size_str(img.width, img.height) + " but the link's box is " + size_str(want_w, want_h);
    png_image_free(&img);
    return Status::kCorruptData;
  }
  img.format = PNG_FORMAT_RGBA;  // R G B A, 8 bits, not premultiplied; libpng converts other PNG types
  cv::Mat rgba;
  try {
    rgba.create(want_h, want_w, CV_8UC4);
  } catch (const std::exception&) {  // cv::Exception or std::bad_alloc: no memory for the box
    png_image_free(&img);
    *why = "no memory for a " + size_str(want_w, want_h) + " texture";
    return Status::kCorruptData;
  }
  const auto stride = static_cast<png_int_32>(rgba.step);  // in components, which are bytes here
  if (!png_image_finish_read(&img, nullptr, rgba.data, stride, nullptr)) {
    // finish_read frees the image itself, on failure as on success.
    *why = std::string("PNG does not decode (libpng: ") + img.message + ")";
    return Status::kCorruptData;
  }
  *out = std::move(rgba);
  return Status::kOk;
}

/// Why the folder that `path` (a texture) is in is not inside the model's folder `dir`,
/// or "". Only names with a folder in them can leave it (through a symlinked folder):
/// O_NOFOLLOW covers the file itself.
std::string folder_escape(const fs::path& dir, const std::string& path) {
  const fs::path folder = fs::path(path).parent_path();
  if (folder == dir) return "";
  std::error_code ec1, ec2;
  const fs::path real_dir = fs::canonical(dir.empty() ? "." : dir, ec1);
  const fs::path real = fs::canonical(folder, ec2);
  if (ec1 || ec2) return "";  // the open reports a missing folder itself
  const auto rel = real.lexically_relative(real_dir);
  if (!rel.empty() && *rel.begin() != "..") return "";
  return "is in a folder outside the model's (through a symbolic link)";
}

/// Reads one texture's bytes: a regular file, no symbolic link, at most
/// kTextureMaxFileBytes, in the model's folder. kIoError with the reason in *why.
Status read_texture(const fs::path& dir, const std::string& path, std::vector<std::uint8_t>* bytes, std::string* why) {
  if (std::string escape = folder_escape(dir, path); !escape.empty()) {
    *why = escape;
    return Status::kIoError;
  }
  const Status s = read_regular_file(path, {kTextureMaxFileBytes, false}, bytes, why);
  if (s != Status::kOk && why->rfind(path + ": ", 0) == 0) why->erase(0, path.size() + 2);  // the path leads ours
  return s;
}

}  // namespace

Status load_model_textures(const std::string& model_path, const Model& m, std::vector<cv::Mat>* textures,
                           std::string* error) {
  auto refuse = [&](Status s, const std::string& msg) {
    if (error) *error = msg;
    return s;
  };
  if (!textures) return refuse(Status::kInvalidArgument, model_path + ": no place to put the textures");
  // Every name is judged before any file is opened: a model naming a file outside its
  // folder is refused as such, whatever else is wrong with it.
  for (const ModelLink& l : m.links)
    if (std::string why = texture_name_problem(l.texture); !why.empty())
      return refuse(Status::kCorruptData, model_path + ": link " + std::to_string(l.id) + " " + why);
  const fs::path dir = model_dir(model_path);
  std::vector<cv::Mat> out;
  out.reserve(m.links.size());
  for (const ModelLink& l : m.links) {
    const std::string who = "link " + std::to_string(l.id);
    const std::string path = sidecar_path(dir, l.texture);
    // A box no larger than the frame it is cut from: anything else is a damaged model,
    // and refusing it here bounds what a texture may make us allocate.
    if (l.bbox.w <= 0 || l.bbox.h <= 0 || l.bbox.w > m.width || l.bbox.h > m.height)
      return refuse(Status::kCorruptData, path + ": " + who + "'s box " + size_str(l.bbox.w, l.bbox.h) +
                                              " cannot hold a texture in a " + size_str(m.width, m.height) + " model");
    std::vector<std::uint8_t> bytes;
    std::string why;
    if (read_texture(dir, path, &bytes, &why) != Status::kOk)
      return refuse(Status::kIoError, path + ": cannot read " + who + "'s texture: " + why);
    cv::Mat rgba;
    if (const Status s = decode_rgba_png(bytes, l.bbox.w, l.bbox.h, &rgba, &why); s != Status::kOk)
      return refuse(s, path + ": " + who + "'s texture: " + why);
    out.push_back(std::move(rgba));
  }
  *textures = std::move(out);
  return Status::kOk;
}

Status load_model_bundle(const std::string& path, ModelBundle* out, std::string* error) {
  if (!out) {
    if (error) *error = path + ": no place to put the model";
    return Status::kInvalidArgument;
  }
  ModelBundle b;
  if (const Status s = load_model(path, &b.model, error); s != Status::kOk) return s;
  if (const Status s = load_model_textures(path, b.model, &b.textures, error); s != Status::kOk) return s;
  *out = std::move(b);
  return Status::kOk;
}

}  // namespace mn
