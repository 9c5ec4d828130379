// SPDX-License-Identifier: Apache-2.0
// `marionette acquire` end to end: a model from the upper-body sequence, and a clear
// reason (one line, non-zero exit, no model written) for windows it cannot use.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"

namespace mn::testing {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// A frames directory of `n` copies of one picture.
void WriteFrames(const std::string& dir, int n, const cv::Mat& picture) {
  fs::create_directories(dir);
  for (int i = 0; i < n; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "/%04d.png", i);
    cv::imwrite(dir + name, picture);
  }
}

void ExpectRefused(const RunResult& r, const std::string& reason, const std::string& model) {
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(reason), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(model)) << "a model was written despite the failure";
}

TEST(AcquireCli, BadWindowsGiveAReasonAndNoModel) {
  TempDir d("acq_bad");
  const std::string model = d / "model.json";
  cv::Mat textured(120, 160, CV_8UC3);
  cv::randu(textured, 0, 255);

  WriteFrames(d / "one", 1, textured);
  ExpectRefused(run_marionette({"acquire", d / "one", "--out", model}), "too few frames", model);
  WriteFrames(d / "same", 12, textured);
  ExpectRefused(run_marionette({"acquire", d / "same", "--out", model}), "nothing moved", model);
  WriteFrames(d / "black", 12, cv::Mat(120, 160, CV_8UC3, cv::Scalar(2, 2, 2)));
  ExpectRefused(run_marionette({"acquire", d / "black", "--out", model}), "too dark", model);
  WriteFrames(d / "white", 12, cv::Mat(120, 160, CV_8UC3, cv::Scalar(255, 255, 255)));
  ExpectRefused(run_marionette({"acquire", d / "white", "--out", model}), "saturated", model);

  WriteFrames(d / "sizes", 12, textured);
  cv::imwrite(d / "sizes/0005.png", cv::Mat(100, 160, CV_8UC3, cv::Scalar(9, 9, 9)));
  ExpectRefused(run_marionette({"acquire", d / "sizes", "--out", model}), "0005.png: frame is 160x100", model);

  const RunResult k = run_marionette({"acquire", d / "same", "--out", model, "--layers", "1"});
  EXPECT_EQ(k.exit_code, 2);
  EXPECT_NE(k.err.find("--layers"), std::string::npos) << k.err;
}

// The target on the default seed of upper-body (paper Fig. 5 / Table 1): all 4
// joints, none spurious, mean Delta(t=ref) <= 1.5 px, worst joint <= 3 px. (Other seeds
// do not reach it yet: see the issue notes.)
TEST(AcquireCli, UpperBodyDefaultSeedFindsAllFourJoints) {
  TempDir d("acq_ub");
  ASSERT_EQ(run_marionette({"synth", "upper-body", "--out", d / "seq"}).exit_code, 0);
  const RunResult a = run_marionette({"acquire", d / "seq", "--out", d / "model.json", "--quiet"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_TRUE(fs::exists(d / "link0.png"));
  const RunResult e = run_marionette({"eval", "--gt", d / "seq/gt.json", "--model", d / "model.json", "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["found"].get<int>(), 4) << e.out;
  EXPECT_EQ(j["spurious"].get<int>(), 0) << e.out;
  EXPECT_LE(j["ref_mean_px"].get<double>(), 1.5) << e.out;
  for (const auto& [name, s] : j["joints"].items()) {
    ASSERT_FALSE(s["ref_px"].is_null()) << name;
    EXPECT_LE(s["ref_px"].get<double>(), 3.0) << name;
  }
}

// The target for walker-leg (paper Fig. 3: a leg walking across and away): the
// knee within 2 px.
TEST(AcquireCli, WalkerLegFindsTheKnee) {
  TempDir d("acq_walker");
  ASSERT_EQ(run_marionette({"synth", "walker-leg", "--out", d / "seq"}).exit_code, 0);
  const RunResult a = run_marionette({"acquire", d / "seq", "--out", d / "model.json", "--quiet"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  const RunResult e = run_marionette({"eval", "--gt", d / "seq/gt.json", "--model", d / "model.json", "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["found"].get<int>(), 1) << e.out;
  ASSERT_FALSE(j["joints"]["knee"]["ref_px"].is_null()) << e.out;
  EXPECT_LE(j["joints"]["knee"]["ref_px"].get<double>(), 2.0) << e.out;
}

}  // namespace
}  // namespace mn::testing
