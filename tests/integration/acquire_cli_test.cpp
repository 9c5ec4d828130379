// SPDX-License-Identifier: Apache-2.0
// `marionette acquire` end to end: models from the synthetic scenes at the accuracy
// targets below, and a clear reason (one line, non-zero exit, no model written) for
// windows it cannot use.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <ostream>
#include <string>
#include <vector>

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

  // An output directory that is not there is named before any work, not after it: the
  // window that fails with "nothing moved" fails on the directory instead.
  const std::string missing = d / "no-such-dir";
  const std::string lost = missing + "/model.json";
  ExpectRefused(run_marionette({"acquire", d / "same", "--out", lost}), "directory " + missing + " does not exist",
                lost);
  for (const char* picture : {"--overlay-out", "--labels-out"})
    ExpectRefused(run_marionette({"acquire", d / "same", "--out", model, picture, missing + "/p.png"}),
                  "directory " + missing + " does not exist", model);
  ExpectRefused(run_marionette({"replay", d / "same", "--out", d / "r.jsonl", "--model-out", lost, "--quiet"}),
                "directory " + missing + " does not exist", lost);
  EXPECT_FALSE(fs::exists(d / "r.jsonl")) << "replay wrote its messages before refusing";

  const RunResult k = run_marionette({"acquire", d / "same", "--out", model, "--layers", "1"});
  EXPECT_EQ(k.exit_code, 2);
  EXPECT_NE(k.err.find("--layers"), std::string::npos) << k.err;
}

// The acquisition's accuracy targets (the paper's Table 1 is 3.2 px mean at 640x480), one
// case per scene and seed; every case is a regression test at its target's threshold, or
// a tighter one where the method reaches far better (docs/results.md has the figures).
struct SceneCase {
  const char* name;
  std::vector<std::string> synth;  // after `synth`, before `--out`
  int joints;                      // expected joints, all of them found
  double max_px;                   // every joint within this at the reference frame
  double max_mean_px;              // mean over joints (0: not asked)
  bool no_spurious;
};

void PrintTo(const SceneCase& c, std::ostream* os) { *os << c.name; }

class AcquireScene : public ::testing::TestWithParam<SceneCase> {};

TEST_P(AcquireScene, MeetsTheIssueTarget) {
  const SceneCase& c = GetParam();
  TempDir d(std::string("acq_") + c.name);
  std::vector<std::string> synth = {"synth"};
  synth.insert(synth.end(), c.synth.begin(), c.synth.end());
  synth.insert(synth.end(), {"--out", d / "seq"});
  ASSERT_EQ(run_marionette(synth).exit_code, 0);
  const RunResult a = run_marionette({"acquire", d / "seq", "--out", d / "model.json", "--quiet"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_TRUE(fs::exists(d / "model.1.link0.png"));  // a first save: generation 1
  const RunResult e = run_marionette({"eval", "--gt", d / "seq/gt.json", "--model", d / "model.json", "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  EXPECT_EQ(j["found"].get<int>(), c.joints) << e.out;
  EXPECT_EQ(j["expected"].get<int>(), c.joints) << e.out;
  if (c.no_spurious) {
    EXPECT_EQ(j["spurious"].get<int>(), 0) << e.out;
  }
  if (c.max_mean_px > 0) {
    EXPECT_LE(j["ref_mean_px"].get<double>(), c.max_mean_px) << e.out;
  }
  for (const auto& [name, s] : j["joints"].items()) {
    ASSERT_FALSE(s["ref_px"].is_null()) << name << " not found: " << e.out;
    EXPECT_LE(s["ref_px"].get<double>(), c.max_px) << name << ": " << e.out;
  }
}

// upper-body: 4 of 4, none spurious, mean <= 1.5 px, worst <= 3 px. walker-leg: the knee
// <= 2 px. arm: shoulder and elbow <= 2 px. sway: the 4 arm joints and no joint between
// torso and background. zoom: <= 3 px. Noise sigma 6 + JPEG 70 on upper-body: 4 of 4, <= 2.5 px.
INSTANTIATE_TEST_SUITE_P(
    Scenes, AcquireScene,
    ::testing::Values(
        // The target is a mean of 1.5 px; 0.3 px holds what the joints from the supports'
        // insides, the pinned middle links and the supports with what no motion explains
        // set aside reach.
        SceneCase{"upper_body_seed1", {"upper-body"}, 4, 3.0, 0.3, true},
        SceneCase{"upper_body_seed2", {"upper-body", "--seed", "2"}, 4, 3.0, 0.3, true},
        SceneCase{"upper_body_seed3", {"upper-body", "--seed", "3"}, 4, 3.0, 0.3, true},
        SceneCase{"upper_body_seed4", {"upper-body", "--seed", "4"}, 4, 3.0, 0.3, true},
        // Same sleeve: 4 of 4 is the target; 3 px keeps the joints honest.
        SceneCase{"same_sleeve_seed1", {"upper-body", "--same-sleeve"}, 4, 3.0, 0, false},
        SceneCase{"same_sleeve_seed2", {"upper-body", "--same-sleeve", "--seed", "2"}, 4, 3.0, 0, false},
        // The left upper arm held a triangle of the tile below it, which it covers as it
        // swings down, and the shoulder end of its sleeve was the background's: the
        // shoulder was pruned until that triangle was set aside (RefineOptions).
        SceneCase{"same_sleeve_seed3", {"upper-body", "--same-sleeve", "--seed", "3"}, 4, 3.0, 0, false},
        SceneCase{"same_sleeve_seed4", {"upper-body", "--same-sleeve", "--seed", "4"}, 4, 3.0, 0, false},
        SceneCase{"walker_leg_seed1", {"walker-leg"}, 1, 2.0, 0, false},
        SceneCase{"walker_leg_seed2", {"walker-leg", "--seed", "2"}, 1, 2.0, 0, false},
        SceneCase{"walker_leg_seed3", {"walker-leg", "--seed", "3"}, 1, 2.0, 0, false},
        SceneCase{"walker_leg_seed4", {"walker-leg", "--seed", "4"}, 1, 2.0, 0, false},
        SceneCase{"arm_seed1", {"arm"}, 2, 2.0, 0, false},
        SceneCase{"arm_seed2", {"arm", "--seed", "2"}, 2, 2.0, 0, false},
        SceneCase{"arm_seed3", {"arm", "--seed", "3"}, 2, 2.0, 0, false},
        SceneCase{"arm_seed4", {"arm", "--seed", "4"}, 2, 2.0, 0, false},
        SceneCase{"sway_seed1", {"sway"}, 4, 30.0, 0, true},
        SceneCase{"sway_seed2", {"sway", "--seed", "2"}, 4, 30.0, 0, true},
        SceneCase{"sway_seed3", {"sway", "--seed", "3"}, 4, 30.0, 0, true},
        SceneCase{"sway_seed4", {"sway", "--seed", "4"}, 4, 30.0, 0, true},
        SceneCase{"zoom_seed1", {"zoom"}, 2, 3.0, 0, false},
        SceneCase{"zoom_seed2", {"zoom", "--seed", "2"}, 2, 3.0, 0, false},
        SceneCase{"zoom_seed3", {"zoom", "--seed", "3"}, 2, 3.0, 0, false},
        SceneCase{"zoom_seed4", {"zoom", "--seed", "4"}, 2, 3.0, 0, false},
        SceneCase{"noisy_upper_body_seed1", {"upper-body", "--noise", "6", "--jpeg", "70"}, 4, 2.5, 0, false},
        // The right upper arm slides along its plain sleeve here: its elbow needs the arm
        // held at the shoulder (pinned_joints.h), and its shoulder the slips set aside
        // (the joints' min_outlier_px).
        SceneCase{
            "noisy_upper_body_seed2", {"upper-body", "--noise", "6", "--jpeg", "70", "--seed", "2"}, 4, 2.5, 0, false},
        SceneCase{
            "noisy_upper_body_seed3", {"upper-body", "--noise", "6", "--jpeg", "70", "--seed", "3"}, 4, 2.5, 0, false},
        // The left elbow turns little here: registered with the supports' rims it misses 2.5 px.
        SceneCase{
            "noisy_upper_body_seed4", {"upper-body", "--noise", "6", "--jpeg", "70", "--seed", "4"}, 4, 2.5, 0, false}),
    [](const ::testing::TestParamInfo<SceneCase>& i) { return std::string(i.param.name); });

// The real recording of ../shared/data (NTU RGB+D sample A001, a person raising a cup,
// 1920x1080): cut to a 640x480 kiosk framing around the person, the window of the
// drinking motion gives either a model or one line saying why not, never a crash, a
// hang or a half-written model. What it finds is not scored: there is no ground truth.
TEST(AcquireCli, RealRecordingGivesAModelOrAReason) {
  const std::string video = std::string(MN_SHARED_DIR) + "/data/video/ntu-rgbd-sample/S001C001P001R001A001_rgb.avi";
  if (!fs::exists(video)) GTEST_SKIP() << video << " is absent (../shared/data not here)";
  TempDir d("acq_ntu");
  const std::string model = d / "model.json";
  const RunResult a = run_marionette({"acquire", video, "--crop", "730,300,640,480", "--frames", "103", "--ref", "45",
                                      "--out", model, "--overlay-out", d / "overlay.png", "--quiet"});
  ASSERT_TRUE(a.exit_code == 0 || a.exit_code == 1) << a.err;
  if (a.exit_code == 0) {
    EXPECT_TRUE(fs::exists(model));
    EXPECT_NE(a.out.find("model written"), std::string::npos) << a.out;
  } else {
    EXPECT_FALSE(fs::exists(model));
    EXPECT_NE(a.err.find("acquisition failed: "), std::string::npos) << a.err;
  }
  EXPECT_TRUE(fs::exists(d / "overlay.png"));
  // A crop outside the frame is a usage error naming the option.
  const RunResult bad = run_marionette({"acquire", video, "--crop", "1800,0,640,480", "--out", model});
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--crop"), std::string::npos) << bad.err;
}

}  // namespace
}  // namespace mn::testing
