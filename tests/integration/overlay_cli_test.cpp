// SPDX-License-Identifier: Apache-2.0
// `marionette overlay` end to end on a generated sequence and a hand-written pose
// stream: one output frame per input frame at the input's size, drawing where the
// poses say, frames without a pose untouched but for their "no pose" caption, a video
// when OUT says so, and clear refusals (exit 1 naming the bad line, 2 for a bad option).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/videoio.hpp>
#include <string>

#include "cli_runner.h"

namespace mn::testing {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

constexpr int kFrames = 8;
// The caption sits in the top-left corner, well inside this many pixels at 640x480.
const cv::Rect kCaptionArea(0, 0, 200, 40);

class OverlayCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("overlay");
    const RunResult r =
        run_marionette({"synth", "upper-body", "--frames", std::to_string(kFrames), "--out", *dir_ / "seq"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Path(const std::string& name) { return *dir_ / name; }
  static cv::Mat InputFrame(int i) { return cv::imread(Path("seq/frames/" + FrameName(i)), cv::IMREAD_COLOR); }
  static std::string FrameName(int i) {
    char name[16];
    std::snprintf(name, sizeof name, "%04d.png", i);
    return name;
  }
  static TempDir* dir_;
};
TempDir* OverlayCli::dir_ = nullptr;

// A pose line as docs/design.md, "Pose stream" shows it: every link of the model at its reference pose
// shifted by `dx`, one joint at `joint` and one tip at `tip`.
std::string PoseLine(int seq, int frame, const json& model, double dx, cv::Point joint, cv::Point tip) {
  json links = json::array();
  for (const auto& l : model["links"])
    links.push_back({{"id", l["id"]},
                     {"x", l["centroid"][0].get<double>() + dx},
                     {"y", l["centroid"][1]},
                     {"angle", 0.0},
                     {"scale", 1.0}});
  const json j = {{"type", "pose"},
                  {"seq", seq},
                  {"frame", frame},
                  {"t_us", 1000000 + frame * 33333},
                  {"model_id", 1},
                  {"state", "tracking"},
                  {"confidence", 0.9},
                  {"links", links},
                  {"joints", {{{"parent", 0}, {"child", 1}, {"x", joint.x}, {"y", joint.y}}}},
                  {"tips", {{{"link", 1}, {"x", tip.x}, {"y", tip.y}}}}};
  return j.dump() + "\n";
}

const cv::Point kJoint(300, 200), kTip(360, 260);

// 255 where any channel of a and b differs.
cv::Mat ChangedPixels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat diff, channels[3];
  cv::absdiff(a, b, diff);
  cv::split(diff, channels);
  return cv::max(cv::max(channels[0], channels[1]), channels[2]) > 0;
}

// Poses for frames 0, 2 and 3; frames 1 and 4-7 have none.
std::string PoseStream(const json& model) {
  return "{\"type\":\"hello\",\"protocol\":1,\"width\":640,\"height\":480}\n" + PoseLine(0, 0, model, 0, kJoint, kTip) +
         "{\"type\":\"state\",\"state\":\"tracking\"}\n" + PoseLine(1, 2, model, 5, kJoint, kTip) +
         PoseLine(2, 3, model, -5, kJoint, kTip);
}

TEST_F(OverlayCli, EveryFrameIsWrittenDrawnWherePosedAndUntouchedElsewhere) {
  const json model = json::parse(read_file(Path("seq/model_gt.json")));
  write_file(Path("poses.jsonl"), PoseStream(model));
  const RunResult r = run_marionette({"overlay", Path("seq/frames"), "--poses", Path("poses.jsonl"), "--out",
                                      Path("out"), "--model", Path("seq/model_gt.json")});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("overlay: 8/8 (100%)"), std::string::npos) << "no progress shown: " << r.err;
  EXPECT_FALSE(fs::exists(Path("out/" + FrameName(kFrames))));
  for (int i = 0; i < kFrames; ++i) {
    const cv::Mat in = InputFrame(i), out = cv::imread(Path("out/" + FrameName(i)), cv::IMREAD_COLOR);
    ASSERT_FALSE(out.empty()) << FrameName(i) << " missing";
    EXPECT_EQ(out.size(), in.size()) << FrameName(i);
  }

  const cv::Mat posed_in = InputFrame(2), posed = cv::imread(Path("out/" + FrameName(2)), cv::IMREAD_COLOR);
  EXPECT_NE(posed.at<cv::Vec3b>(kJoint), posed_in.at<cv::Vec3b>(kJoint)) << "no joint drawn";
  EXPECT_NE(posed.at<cv::Vec3b>(kTip), posed_in.at<cv::Vec3b>(kTip)) << "no tip drawn";
  // The drawing reaches beyond the caption: the chain between the joint and the tip.
  const cv::Point between = (kJoint + kTip) / 2;
  EXPECT_NE(posed.at<cv::Vec3b>(between), posed_in.at<cv::Vec3b>(between)) << "no chain drawn";

  const cv::Mat bare_in = InputFrame(1), bare = cv::imread(Path("out/" + FrameName(1)), cv::IMREAD_COLOR);
  cv::Mat changed = ChangedPixels(bare, bare_in);
  EXPECT_GT(cv::countNonZero(changed(kCaptionArea)), 0) << "no \"no pose\" caption";
  changed(kCaptionArea).setTo(0);
  EXPECT_EQ(cv::countNonZero(changed), 0) << "a frame without a pose changed outside its caption";
}

TEST_F(OverlayCli, APosePastTheInputsEndIsReportedAndSkipped) {
  const json model = json::parse(read_file(Path("seq/model_gt.json")));
  write_file(Path("late.jsonl"), PoseStream(model) + PoseLine(3, 20, model, 0, kJoint, kTip));
  const RunResult r =
      run_marionette({"overlay", Path("seq/frames"), "--poses", Path("late.jsonl"), "--out", Path("late"), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("late.jsonl: 1 pose is for frames past the end"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("line 6 (frame 20)"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("(100%)"), std::string::npos) << "--quiet still shows progress: " << r.err;
  EXPECT_TRUE(fs::exists(Path("late/" + FrameName(kFrames - 1))));
}

TEST_F(OverlayCli, AVideoOutHoldsEveryFrame) {
  const json model = json::parse(read_file(Path("seq/model_gt.json")));
  write_file(Path("video.jsonl"), PoseStream(model));
  const RunResult r = run_marionette(
      {"overlay", Path("seq/frames"), "--poses", Path("video.jsonl"), "--out", Path("overlay.avi"), "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  cv::VideoCapture video(Path("overlay.avi"));
  ASSERT_TRUE(video.isOpened());
  int frames = 0;
  for (cv::Mat f; video.read(f); ++frames) EXPECT_EQ(f.size(), InputFrame(0).size());
  EXPECT_EQ(frames, kFrames);

  const RunResult nowhere = run_marionette(
      {"overlay", Path("seq/frames"), "--poses", Path("video.jsonl"), "--out", Path("missing/overlay.avi")});
  EXPECT_EQ(nowhere.exit_code, 1) << nowhere.err;
  EXPECT_NE(nowhere.err.find("missing/overlay.avi: directory"), std::string::npos) << nowhere.err;
  EXPECT_EQ(std::count(nowhere.err.begin(), nowhere.err.end(), '\n'), 1) << "not one line: " << nowhere.err;
}

TEST_F(OverlayCli, BadInputExitsOneNamingTheFileAndLine) {
  const json model = json::parse(read_file(Path("seq/model_gt.json")));
  write_file(Path("broken.jsonl"), "{\"type\":\"hello\",\"protocol\":1}\n" + PoseLine(0, 0, model, 0, kJoint, kTip) +
                                       "{\"type\":\"pose\",\n");
  RunResult r =
      run_marionette({"overlay", Path("seq/frames"), "--poses", Path("broken.jsonl"), "--out", Path("broken")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("broken.jsonl: line 3"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "not one line: " << r.err;
  EXPECT_FALSE(fs::exists(Path("broken"))) << "output written despite the bad poses file";

  write_file(Path("badlink.jsonl"), "{\"type\":\"pose\",\"frame\":0,\"joints\":[],\"links\":[{\"id\":1}]}\n");
  r = run_marionette({"overlay", Path("seq/frames"), "--poses", Path("badlink.jsonl"), "--out", Path("broken")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("badlink.jsonl: line 1: pose link needs"), std::string::npos) << r.err;

  write_file(Path("ok.jsonl"), PoseStream(model));
  r = run_marionette({"overlay", Path("no-such-dir"), "--poses", Path("ok.jsonl"), "--out", Path("broken")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no-such-dir"), std::string::npos) << r.err;

  r = run_marionette({"overlay", Path("seq/frames"), "--poses", Path("ok.jsonl"), "--out", Path("broken"), "--model",
                      Path("missing_model.json")});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("missing_model.json"), std::string::npos) << r.err;
}

TEST_F(OverlayCli, BadCommandLinesExitTwoNamingTheArgument) {
  RunResult r = run_marionette({"overlay", Path("seq/frames"), "--poses", "p.jsonl", "--out", "o", "--bogus"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--bogus"), std::string::npos) << r.err;
  r = run_marionette({"overlay", Path("seq/frames"), "--out", "o"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--poses"), std::string::npos) << r.err;
  r = run_marionette({"overlay", "--poses", "p.jsonl", "--out", "o"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("INPUT"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace mn::testing
