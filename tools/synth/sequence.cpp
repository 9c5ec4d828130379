// SPDX-License-Identifier: Apache-2.0
// Writing a generated sequence: render, degrade (flicker, noise, JPEG, blackout), save.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <set>
#include <stdexcept>
#include <system_error>
#include <vector>

#include "common/progress.h"
#include "core/file_io.h"
#include "model/model_io.h"
#include "synth/ground_truth.h"
#include "synth/render.h"
#include "synth/rng.h"
#include "synth/scene.h"
#include "synth/synth_command.h"

namespace mn::tools {

namespace fs = std::filesystem;
using synth::Rng;

namespace {

std::string frame_name(int index, int digits) {
  std::string n = std::to_string(index);
  if (static_cast<int>(n.size()) < digits) n.insert(0, static_cast<std::size_t>(digits) - n.size(), '0');
  return n + ".png";
}

bool all_digits(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (c < '0' || c > '9') return false;
  return true;
}

/// Writes `text` to `path` through a temporary file and a rename.
void write_text_atomic(const fs::path& path, const std::string& text) {
  std::string error;
  if (write_file_atomic(path.string(), text + "\n", &error) != Status::kOk) throw std::runtime_error(error);
}

void write_png(const fs::path& path, const cv::Mat& image) {
  bool ok = false;
  try {
    ok = cv::imwrite(path.string(), image,
                     {cv::IMWRITE_PNG_COMPRESSION, 1, cv::IMWRITE_PNG_STRATEGY, cv::IMWRITE_PNG_STRATEGY_HUFFMAN_ONLY});
  } catch (const cv::Exception& e) {
    throw std::runtime_error("cannot write " + path.string() + ": " + e.what());
  }
  if (!ok) throw std::runtime_error("cannot write " + path.string());
}

/// Flicker then sensor noise on the clean RGB frame, in place (one rounding at the end).
void degrade(cv::Mat& rgb, const SynthOptions& o, int t) {
  if (!o.flicker && o.noise <= 0.0) return;
  double gain = 1.0;
  if (o.flicker) {
    Rng r(synth::hash_combine(o.seed, 0xf11c3e7ULL));
    const double period = r.uniform(20.0, 40.0), phase = r.uniform(0.0, 6.283185307179586);
    gain = 1.0 + 0.15 * std::sin(6.283185307179586 * t / period + phase);
  }
  Rng noise(synth::hash_combine(synth::hash_combine(o.seed, 0x6e6f697365ULL), static_cast<std::uint64_t>(t)));
  for (int y = 0; y < rgb.rows; ++y) {
    std::uint8_t* p = rgb.ptr<std::uint8_t>(y);
    for (int i = 0; i < rgb.cols * 3; ++i) {
      double v = p[i] * gain;
      if (o.noise > 0.0) v += o.noise * noise.gaussian();
      p[i] = static_cast<std::uint8_t>(std::lround(std::min(255.0, std::max(0.0, v))));
    }
  }
}

void make_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw std::runtime_error("cannot create output directory " + dir.string() + (ec ? ": " + ec.message() : ""));
}

/// Removes numbered frames and model textures that the new sequence does not contain
/// (listed first, removed after, so the directory is never changed while iterated).
void remove_stale(const fs::path& frames_dir, const std::set<std::string>& keep_frames, const fs::path& dir,
                  const std::set<std::string>& keep_textures) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(frames_dir, ec))
    if (e.path().extension() == ".png" && all_digits(e.path().stem().string()) &&
        !keep_frames.count(e.path().filename().string()))
      stale.push_back(e.path());
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() == ".png" && stem.rfind("model_gt_link", 0) == 0 && all_digits(stem.substr(13)) &&
        !keep_textures.count(e.path().filename().string()))
      stale.push_back(e.path());
  }
  for (const auto& p : stale) {
    fs::remove(p, ec);
    if (ec) throw std::runtime_error("cannot remove stale " + p.string() + ": " + ec.message());
  }
}

}  // namespace

void write_sequence(const SynthOptions& o) {
  if (o.frames < 1) throw std::invalid_argument("frames must be at least 1");
  if (!(o.noise >= 0.0)) throw std::invalid_argument("noise must be >= 0");
  if (o.jpeg < 0 || o.jpeg > 100) throw std::invalid_argument("jpeg quality must be in 1..100 (0 = none)");
  if (o.blank_count < 0 || o.blank_start < 0 || (o.blank_count > 0 && o.blank_start + o.blank_count > o.frames))
    throw std::invalid_argument("blank range outside the sequence");
  if (o.width < 16 || o.height < 16) throw std::invalid_argument("image size must be at least 16x16");
  synth::SceneOptions so;
  so.width = o.width;
  so.height = o.height;
  so.seed = o.seed;
  so.same_sleeve = o.same_sleeve;
  const synth::Scene scene = synth::Scene::build(o.scene, so);
  const int ref = std::max(0, std::min(o.ref, o.frames - 1));

  const fs::path dir(o.out_dir), frames_dir = dir / "frames";
  make_dir(frames_dir);

  int digits = 4;
  for (long long n = 10000; o.frames - 1 >= n; n *= 10) ++digits;

  synth::Renderer renderer(scene);
  cv::Mat rgb(o.height, o.width, CV_8UC3), bgr, ref_clean;
  cv::Mat labels(o.height, o.width, CV_16SC1);
  const RgbView rgb_view(rgb.data, o.width, o.height, 3, static_cast<std::ptrdiff_t>(rgb.step));
  const ImageView<std::int16_t> label_view(labels.ptr<std::int16_t>(), o.width, o.height, 1,
                                           static_cast<std::ptrdiff_t>(labels.step));
  std::set<std::string> written;
  Progress progress("synth: rendering", o.frames);
  for (int t = 0; t < o.frames; ++t) {
    const bool is_ref = t == ref;
    renderer.render(t, rgb_view, is_ref ? label_view : ImageView<std::int16_t>{});
    if (is_ref) ref_clean = rgb.clone();
    degrade(rgb, o, t);
    cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
    if (o.jpeg > 0) {
      std::vector<std::uint8_t> buf;
      cv::imencode(".jpg", bgr, buf, {cv::IMWRITE_JPEG_QUALITY, o.jpeg});
      bgr = cv::imdecode(buf, cv::IMREAD_COLOR);
    }
    if (t >= o.blank_start && t < o.blank_start + o.blank_count) bgr.setTo(cv::Scalar::all(0));
    const std::string name = frame_name(t, digits);
    write_png(frames_dir / name, bgr);
    written.insert(name);
    progress.update(t + 1);
  }
  progress.finish();

  write_text_atomic(dir / "gt.json", tools::ground_truth_to_json(synth::ground_truth(scene, o.frames)));

  std::vector<synth::LinkTexture> textures;
  const ConstRgbView clean_view(ref_clean.data, o.width, o.height, 3, static_cast<std::ptrdiff_t>(ref_clean.step));
  const ImageView<const std::int16_t> labels_c = label_view;
  const Model model = synth::gt_model(scene, ref, clean_view, labels_c, &textures);
  std::set<std::string> kept_textures;
  for (const ModelLink& l : model.links) {
    const synth::LinkTexture& tex = textures[l.id];
    if (l.texture.empty()) continue;
    cv::Mat rgba(tex.height, tex.width, CV_8UC4, const_cast<std::uint8_t*>(tex.rgba.data())), bgra;
    cv::cvtColor(rgba, bgra, cv::COLOR_RGBA2BGRA);
    write_png(dir / l.texture, bgra);
    kept_textures.insert(l.texture);
  }
  std::string error;
  if (save_model((dir / "model_gt.json").string(), model, &error) != Status::kOk) throw std::runtime_error(error);
  remove_stale(frames_dir, written, dir, kept_textures);

  std::cout << "synth: wrote " << o.frames << " frames of '" << o.scene << "' (" << o.width << "x" << o.height
            << ") to " << frames_dir.string() << ", ground truth to " << (dir / "gt.json").string()
            << ", reference model (frame " << ref << ") to " << (dir / "model_gt.json").string() << std::endl;
}

}  // namespace mn::tools
