// SPDX-License-Identifier: Apache-2.0
// Real-data check of the motion estimator (the M-step's Gauss-Newton registration) on
// Middlebury optical-flow pairs with ground truth: the affine motion registered on a
// planar patch predicts the ground-truth flow there. Skips, saying so, without ../shared/data.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>

#include "acquire/registration.h"

namespace mn::acquire {
namespace {

const std::string kDir = std::string(MN_SHARED_DIR) + "/data/middlebury-flow/";

// Middlebury .flo: "PIEH" (202021.25 as float), width, height, then u, v per pixel.
cv::Mat ReadFlo(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  float tag = 0;
  int w = 0, h = 0;
  f.read(reinterpret_cast<char*>(&tag), 4);
  f.read(reinterpret_cast<char*>(&w), 4);
  f.read(reinterpret_cast<char*>(&h), 4);
  if (!f || tag != 202021.25f || w <= 0 || h <= 0 || w > 10000 || h > 10000) return {};
  cv::Mat m(h, w, CV_32FC2);
  f.read(reinterpret_cast<char*>(m.data), static_cast<std::streamsize>(m.total() * 8));
  return f ? m : cv::Mat();
}

struct Case {
  const char* name;
  int x0, y0;      // a 64x64 patch whose ground-truth flow an affine map fits to < 0.05 px RMS
  double max_epe;  // mean endpoint error allowed (px), about 1.4x what was measured
};

class MiddleburyAffine : public ::testing::TestWithParam<Case> {};

TEST_P(MiddleburyAffine, RegisteredAffineMatchesGroundTruthFlow) {
  const Case c = GetParam();
  const std::string dir = kDir + c.name;
  if (!std::filesystem::exists(dir + "/flow10.flo")) GTEST_SKIP() << dir << " is absent (../shared/data not here)";
  const cv::Mat f10 = cv::imread(dir + "/frame10.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat f11 = cv::imread(dir + "/frame11.png", cv::IMREAD_GRAYSCALE);
  const cv::Mat flow = ReadFlo(dir + "/flow10.flo");
  ASSERT_FALSE(f10.empty() || f11.empty() || flow.empty());

  const int levels = 3, size = 64;
  const auto ref = grad_pyramid(f10, levels), frame = grad_pyramid(f11, levels);
  Affine2 m = Affine2::identity();
  for (int l = levels - 1; l >= 0; --l) {
    const int s = 1 << l;
    std::vector<WeightedPixel> px;
    for (int y = c.y0 / s; y < (c.y0 + size) / s; ++y)
      for (int x = c.x0 / s; x < (c.x0 + size) / s; ++x)
        px.push_back({float(x), float(y), ref[l].image.at<float>(y, x), 1.0f});
    RegistrationOptions o;
    o.iterations = 20;
    m = affine_from_level(register_affine(px, frame[l], affine_to_level(m, l), o).motion, l);
  }
  double sum = 0.0;
  for (int y = c.y0; y < c.y0 + size; ++y)
    for (int x = c.x0; x < c.x0 + size; ++x) {
      const cv::Vec2f g = flow.at<cv::Vec2f>(y, x);
      const Vec2 p{double(x), double(y)};
      sum += norm(m.apply(p) - p - Vec2{g[0], g[1]});
    }
  const double epe = sum / (size * size);
  RecordProperty("mean_endpoint_error_px", std::to_string(epe));
  std::printf("[ %s ] patch (%d,%d): mean endpoint error %.3f px\n", c.name, c.x0, c.y0, epe);
  EXPECT_LT(epe, c.max_epe);
}

INSTANTIATE_TEST_SUITE_P(Pairs, MiddleburyAffine,
                         // Measured: Venus 0.16 and 0.26 px (6-7 px motions, the left patch at the
                         // image edge), RubberWhale 0.023, Dimetrodon 0.046.
                         ::testing::Values(Case{"Venus", 224, 0, 0.25}, Case{"Venus", 0, 32, 0.36},
                                           Case{"RubberWhale", 416, 0, 0.05}, Case{"Dimetrodon", 128, 128, 0.07}),
                         [](const ::testing::TestParamInfo<Case>& i) {
                           return std::string(i.param.name) + "_" + std::to_string(i.param.x0) + "_" +
                                  std::to_string(i.param.y0);
                         });

}  // namespace
}  // namespace mn::acquire
