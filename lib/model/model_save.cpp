// SPDX-License-Identifier: Apache-2.0
// save_model_bundle (see model_bundle.h): each save is a new generation of files, so
// that nothing a live model.json names is ever written, and the rename of model.json
// is the one moment the model changes. The names and the clean-up are in
// model_generation.h; this file is the order of the steps.
#include <png.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <new>
#include <utility>

#include "core/file_io.h"
#include "model/model_bundle.h"
#include "model/model_generation.h"
#include "model/model_io.h"

namespace mn {
namespace {

std::atomic<SaveFaultHook> g_hook{nullptr};
std::atomic<void*> g_hook_user{nullptr};

std::string size_str(long w, long h) { return std::to_string(w) + "x" + std::to_string(h); }

/// Encodes one CV_8UC4 RGBA picture as an 8-bit RGBA PNG in memory.
Status encode_rgba_png(const cv::Mat& rgba, std::vector<std::uint8_t>* png, std::string* why) {
  png_image img{};
  img.version = PNG_IMAGE_VERSION;
  img.width = static_cast<png_uint_32>(rgba.cols);
  img.height = static_cast<png_uint_32>(rgba.rows);
  img.format = PNG_FORMAT_RGBA;
  // Textures are read back by this library only, at every model load: favour speed
  // (libpng's own advice for such files), which matters on a kiosk's small ARM core.
  img.flags = PNG_IMAGE_FLAG_FAST;
  // One pass into a buffer of the worst-case size (libpng's bound), then trimmed, rather
  // than compressing twice to learn the size first.
  png_alloc_size_t size = PNG_IMAGE_PNG_SIZE_MAX(img);
  std::vector<std::uint8_t> buf;
  try {
    buf.resize(size);
  } catch (const std::bad_alloc&) {
    *why = "no memory to encode a " + size_str(rgba.cols, rgba.rows) + " texture";
    return Status::kOutOfMemory;
  }
  if (!png_image_write_to_memory(&img, buf.data(), &size, 0, rgba.data, static_cast<png_int_32>(rgba.step), nullptr)) {
    *why = std::string("PNG encoding failed (libpng: ") + img.message + ")";
    png_image_free(&img);
    return Status::kInvalidArgument;
  }
  buf.resize(size);
  *png = std::move(buf);
  return Status::kOk;
}

/// The checks that need no file: "" when `m` and `rgba` can be saved.
std::string save_problem(const Model& m, const std::vector<cv::Mat>& rgba) {
  if (std::string why = validate_model(m); !why.empty()) return "refusing to write an invalid model: " + why;
  if (rgba.size() != m.links.size())
    return "refusing to write " + std::to_string(rgba.size()) + " textures for " + std::to_string(m.links.size()) +
           " links";
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const ModelLink& l = m.links[i];
    const std::string who = "link " + std::to_string(l.id);
    const cv::Mat& t = rgba[i];
    if (l.bbox.w <= 0 || l.bbox.h <= 0)
      return who + " has an empty box (" + size_str(l.bbox.w, l.bbox.h) + "): a PNG cannot be empty";
    if (t.cols != l.bbox.w || t.rows != l.bbox.h)
      return who + "'s texture is " + size_str(t.cols, t.rows) + " but its box is " + size_str(l.bbox.w, l.bbox.h);
    if (t.type() != CV_8UC4) return who + "'s texture is not 8-bit RGBA (CV_8UC4)";
  }
  return "";
}

/// One save in progress: the files it has made so far, removed again if it fails
/// before model.json is renamed into place.
class SaveRun {
 public:
  SaveRun(const std::string& path, std::string* error) : path_(path), names_(path), error_(error) {}

  /// The hook's say after `step`: kOk to go on, else the status to return with.
  Status after(SaveStep step, std::size_t index) {
    const SaveFaultHook hook = g_hook.load();
    const SaveFault f = hook ? hook(step, index, g_hook_user.load()) : SaveFault::kNone;
    if (f == SaveFault::kNone) return Status::kOk;
    if (f == SaveFault::kFail) undo();  // as a failure of the step would: remove what is new
    if (error_) *error_ = path_ + ": stopped by the save fault hook";
    return Status::kIoError;
  }
  /// Removes the files this save made (before the commit only: after it they are live).
  void undo() {
    if (committed_) return;
    for (const std::string& f : made_) ::unlink(f.c_str());
    made_.clear();
  }
  Status fail(Status s) {
    undo();
    return s;
  }
  Status write_textures(Model* named, const std::vector<std::vector<std::uint8_t>>& pngs);
  Status write_model(const Model& named);

 private:
  std::string path_;
  GenerationNames names_;
  std::string* error_;
  std::vector<std::string> made_;
  bool committed_ = false;
};

Status SaveRun::write_textures(Model* named, const std::vector<std::vector<std::uint8_t>>& pngs) {
  for (std::size_t i = 0; i < pngs.size(); ++i) {
    ModelLink& l = named->links[i];
    l.texture = names_.texture(l.id);
    const std::string file = names_.in_dir(l.texture);
    if (const Status s = write_new_file(file, pngs[i].data(), pngs[i].size(), error_); s != Status::kOk) return fail(s);
    made_.push_back(file);
    if (const Status s = after(SaveStep::kTextureWritten, i); s != Status::kOk) return s;
  }
  // The textures reach the disk before the model that names them (see sync_directory).
  if (const Status s = sync_directory(names_.dir(), error_); s != Status::kOk) return fail(s);
  return after(SaveStep::kTexturesSynced, 0);
}

Status SaveRun::write_model(const Model& named) {
  const std::string text = model_to_json(named) + "\n";
  const std::string tmp = names_.in_dir(names_.model_temporary());
  if (const Status s = write_new_file(tmp, text.data(), text.size(), error_); s != Status::kOk) return fail(s);
  made_.push_back(tmp);
  if (const Status s = after(SaveStep::kModelWritten, 0); s != Status::kOk) return s;
  if (::rename(tmp.c_str(), path_.c_str()) != 0) {
    if (error_) *error_ = path_ + ": rename failed (" + std::strerror(errno) + ")";
    return fail(Status::kIoError);
  }
  committed_ = true;  // from here on the new model is the live one
  if (const Status s = after(SaveStep::kModelRenamed, 0); s != Status::kOk) return s;
  if (const Status s = sync_directory(names_.dir(), error_); s != Status::kOk) return s;
  if (const Status s = after(SaveStep::kDirectorySynced, 0); s != Status::kOk) return s;
  const std::vector<std::string> stale = names_.stale_files(named);
  for (std::size_t i = 0; i < stale.size(); ++i) {
    ::unlink(names_.in_dir(stale[i]).c_str());  // best effort: the next save tries again
    if (const Status s = after(SaveStep::kOldFileRemoved, i); s != Status::kOk) return s;
  }
  return Status::kOk;
}

}  // namespace

void set_save_fault_hook(SaveFaultHook hook, void* user) {
  g_hook_user.store(user);
  g_hook.store(hook);
}

Status save_model_bundle(const std::string& path, const Model& m, const std::vector<cv::Mat>& rgba,
                         std::string* error) {
  auto refuse = [&](Status s, const std::string& msg) {
    if (error) *error = path + ": " + msg;
    return s;
  };
  if (std::string why = save_problem(m, rgba); !why.empty()) return refuse(Status::kInvalidArgument, why);
  if (std::string why = model_path_problem(path); !why.empty()) return refuse(Status::kIoError, why);
  // Every PNG is encoded before the first write, so an encoding failure touches no file.
  std::vector<std::vector<std::uint8_t>> pngs(rgba.size());
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    std::string why;
    if (const Status s = encode_rgba_png(rgba[i], &pngs[i], &why); s != Status::kOk)
      return refuse(s, "link " + std::to_string(m.links[i].id) + "'s texture: " + why);
  }
  SaveRun run(path, error);
  Model named = m;
  if (const Status s = run.write_textures(&named, pngs); s != Status::kOk) return s;
  return run.write_model(named);
}

}  // namespace mn
