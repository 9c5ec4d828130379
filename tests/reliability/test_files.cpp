// SPDX-License-Identifier: Apache-2.0
// Shared helpers of the reliability tests (see test_files.h).
#include "test_files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <random>

namespace mn::testing {

namespace fs = std::filesystem;

fs::path ScratchDir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path dir = fs::temp_directory_path() /
                       ("mn_reliab_" + std::to_string(getpid()) + "_" + info->test_suite_name() + "_" + info->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

ModelBundle SmallModel(int links, unsigned seed) {
  std::mt19937 rng(seed);
  ModelBundle b;
  b.model.width = 160;
  b.model.height = 120;
  for (int i = 0; i < links; ++i) {
    const int w = 8 + static_cast<int>(rng() % 60), h = 8 + static_cast<int>(rng() % 60);
    b.model.links.push_back({i, i - 1, {1, 2, w, h}, {5.0, 6.0}, double(w * h), ""});
    if (i > 0) b.model.joints.push_back({i - 1, i, {3.0, 4.0}, 0.5, 0.25});
    cv::Mat t(h, w, CV_8UC4);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < 4 * w; ++x) t.ptr<std::uint8_t>(y)[x] = static_cast<std::uint8_t>(rng());
    b.textures.push_back(t);
  }
  return b;
}

bool SameModel(const ModelBundle& loaded, const ModelBundle& saved) {
  const Model &a = loaded.model, &b = saved.model;
  if (a.width != b.width || a.links.size() != b.links.size() || a.joints.size() != b.joints.size()) return false;
  if (loaded.textures.size() != saved.textures.size()) return false;
  for (std::size_t i = 0; i < a.links.size(); ++i) {
    const cv::Mat &x = loaded.textures[i], &y = saved.textures[i];
    if (a.links[i].bbox.w != b.links[i].bbox.w || x.size() != y.size() || x.type() != y.type()) return false;
    for (int r = 0; r < x.rows; ++r)
      if (std::memcmp(x.ptr(r), y.ptr(r), x.cols * x.elemSize()) != 0) return false;
  }
  return true;
}

std::set<std::string> Listing(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.insert(e.path().filename().string());
  return out;
}

std::vector<std::uint8_t> ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void WriteAll(const fs::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream(path, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace mn::testing
