// SPDX-License-Identifier: Apache-2.0
// `marionette track` and `replay` end to end on generated sequences: the tracking
// accuracy targets (300 frames, the model acquired from the first 60), LOST and
// recovery across blanked frames, a pose for every frame from replay, and clear errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.h"

namespace mn::testing {
namespace {

using json = nlohmann::json;

std::vector<json> ReadLines(const std::string& path) {
  std::vector<json> out;
  std::istringstream in(read_file(path));
  for (std::string line; std::getline(in, line);) out.push_back(json::parse(line));
  return out;
}

// Synthesizes SCENE (300 frames unless told), acquires from its first 60 frames and
// tracks all of them; returns the directory's pose file.
struct Tracked {
  std::string poses, model, gt;
};
Tracked SynthAcquireTrack(const TempDir& d, std::vector<std::string> synth_args) {
  std::vector<std::string> synth = {"synth"};
  synth.insert(synth.end(), synth_args.begin(), synth_args.end());
  synth.insert(synth.end(), {"--out", d / "seq"});
  EXPECT_EQ(run_marionette(synth).exit_code, 0);
  const RunResult a = run_marionette({"acquire", d / "seq", "--out", d / "model.json", "--quiet"});
  EXPECT_EQ(a.exit_code, 0) << a.err;
  const RunResult t =
      run_marionette({"track", d / "seq", "--model", d / "model.json", "--out", d / "poses.jsonl", "--quiet"});
  EXPECT_EQ(t.exit_code, 0) << t.err;
  return {d / "poses.jsonl", d / "model.json", d / "seq/gt.json"};
}

int CountState(const std::vector<json>& lines, const std::string& state) {
  int n = 0;
  for (const json& l : lines)
    if (l["type"] == "pose" && l["state"] == state) ++n;
  return n;
}

struct TrackCase {
  const char* name;
  std::vector<std::string> synth;
  double max_mean_px;  // Mean(Delta) over every tracked frame, for every joint
};
void PrintTo(const TrackCase& c, std::ostream* os) { *os << c.name; }
class TrackScene : public ::testing::TestWithParam<TrackCase> {};

TEST_P(TrackScene, MeetsTheIssueTarget) {
  const TrackCase& c = GetParam();
  TempDir d(std::string("track_") + c.name);
  const Tracked t = SynthAcquireTrack(d, c.synth);
  const std::vector<json> lines = ReadLines(t.poses);
  ASSERT_GE(lines.size(), 302u);
  EXPECT_EQ(lines[0]["type"], "hello");
  EXPECT_EQ(lines[1]["type"], "model");
  EXPECT_EQ(CountState(lines, "tracking"), 300) << "every frame tracked, never LOST";
  const RunResult e = run_marionette({"eval", "--gt", t.gt, "--model", t.model, "--poses", t.poses, "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  for (const auto& [name, s] : j["joints"].items()) {
    ASSERT_FALSE(s["mean_px"].is_null()) << name << " not tracked: " << e.out;
    EXPECT_LE(s["mean_px"].get<double>(), c.max_mean_px) << name << ": " << e.out;
    EXPECT_EQ(s["frames"].get<int>(), 300) << name;
  }
}

// upper-body and arm: Mean(Delta) <= 2.5 px for every joint, never LOST; zoom (camera
// zoom and pan) and walker-leg: <= 4 px.
INSTANTIATE_TEST_SUITE_P(Scenes, TrackScene,
                         ::testing::Values(TrackCase{"upper_body", {"upper-body", "--frames", "300"}, 2.5},
                                           TrackCase{"arm", {"arm", "--frames", "300"}, 2.5},
                                           TrackCase{"zoom", {"zoom", "--frames", "300"}, 4.0},
                                           // The forearm hung on the background at its elbow
                                           // until the tree's rule for a joint seen from two
                                           // parents (same_joint_px).
                                           TrackCase{"zoom_seed2", {"zoom", "--frames", "300", "--seed", "2"}, 4.0},
                                           TrackCase{"walker_leg", {"walker-leg", "--frames", "300"}, 4.0}),
                         [](const ::testing::TestParamInfo<TrackCase>& i) { return std::string(i.param.name); });

// Frames [first, first + count) of a 300-frame upper-body recording are blanked: the
// tracker must report LOST during the blank, and be back within 30 frames of its end,
// to <= 2 px mean joint error over the frames of those 30 it tracks (the target is 4 px).
// The frames it is still LOST in are not counted: their pose is the last good one while
// the arms move on by 2 px a frame, so counting them measured how many frames the
// search took to find the arm, a matter of its random draws that a change of a hundredth
// of a pixel in a joint moves, not where the tracker put the joints once back.
void ExpectLostAndBackAfterBlank(int first, int count) {
  TempDir d("track_blank_" + std::to_string(first) + "_" + std::to_string(count));
  const int end = first + count;
  const Tracked t = SynthAcquireTrack(
      d, {"upper-body", "--frames", "300", "--blank", std::to_string(first) + ":" + std::to_string(count)});
  const std::vector<json> lines = ReadLines(t.poses);
  const json gt = json::parse(read_file(t.gt));
  const json model = json::parse(read_file(t.model));
  const int ref = model["reference_frame"].get<int>();
  // Each model joint stands for the ground-truth joint nearest to it at the reference frame.
  std::map<std::pair<int, int>, std::string> truth_of;
  for (const json& mj : model["joints"]) {
    double best = 30.0;
    for (const auto& [name, track] : gt["positions"].items()) {
      const double dist = std::hypot(mj["x"].get<double>() - track[ref][0].get<double>(),
                                     mj["y"].get<double>() - track[ref][1].get<double>());
      if (dist < best) {
        best = dist;
        truth_of[{mj["parent"].get<int>(), mj["child"].get<int>()}] = name;
      }
    }
  }
  ASSERT_EQ(truth_of.size(), 4u);
  int lost_in_blank = 0, back_at = -1;
  std::map<std::string, double> err_sum;  // over the tracked frames of the 30 after the blank
  int err_frames = 0;
  for (const json& l : lines) {
    if (l["type"] != "pose") continue;
    const int f = l["frame"].get<int>();
    if (f < first) {
      EXPECT_EQ(l["state"], "tracking") << "frame " << f;
    }
    if (f >= first && f < end && l["state"] == "lost") ++lost_in_blank;
    if (f >= end && back_at < 0 && l["state"] == "tracking") back_at = f;
    if (f < end || f >= end + 30 || l["state"] != "tracking") continue;
    ++err_frames;
    for (const json& j : l["joints"]) {
      const auto it = truth_of.find({j["parent"].get<int>(), j["child"].get<int>()});
      ASSERT_NE(it, truth_of.end());
      const json& p = gt["positions"][it->second][f];
      err_sum[it->second] +=
          std::hypot(j["x"].get<double>() - p[0].get<double>(), j["y"].get<double>() - p[1].get<double>());
    }
  }
  EXPECT_GE(lost_in_blank, count / 2) << "LOST must be reported while the frames are blank";
  ASSERT_GT(back_at, 0) << "never recovered";
  ASSERT_LT(back_at, end + 30);
  std::printf("back at frame %d, %d frames after the blank\n", back_at, back_at - end);
  EXPECT_EQ(err_frames, end + 30 - back_at) << "LOST again after coming back";
  ASSERT_EQ(err_sum.size(), 4u);
  for (const auto& [name, sum] : err_sum) EXPECT_LE(sum / err_frames, 2.0) << name << " after the blank";
}

TEST(Track, ReportsLostOnBlankedFramesAndIsBackWithin30) { ExpectLostAndBackAfterBlank(150, 10); }

// A longer blank, and a later one (the arms have moved further from the last good pose
// when the frames come back): before the tracker refined a search that had found every
// link's inlier share but not its usual cost, instead of searching widely again, these
// came back pixels off.
TEST(Track, IsBackWithin30AfterALongerBlank) { ExpectLostAndBackAfterBlank(150, 15); }
TEST(Track, IsBackWithin30AfterALaterBlank) { ExpectLostAndBackAfterBlank(200, 8); }

TEST(Replay, GivesAPoseForEveryFrameTheCalibrationWindowIncluded) {
  TempDir d("replay");
  ASSERT_EQ(run_marionette({"synth", "upper-body", "--frames", "90", "--out", d / "seq"}).exit_code, 0);
  const RunResult r =
      run_marionette({"replay", d / "seq", "--out", d / "messages.jsonl", "--model-out", d / "model.json", "--quiet"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::vector<json> lines = ReadLines(d / "messages.jsonl");
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0]["type"], "hello");
  // The states in order: calibrating (with progress), acquiring, then tracking.
  std::vector<std::string> states;
  for (const json& l : lines)
    if (l["type"] == "state") states.push_back(l["state"]);
  ASSERT_GE(states.size(), 3u);
  EXPECT_EQ(states.front(), "calibrating");
  const auto acq = std::find(states.begin(), states.end(), "acquiring");
  ASSERT_NE(acq, states.end());
  ASSERT_NE(acq + 1, states.end());
  EXPECT_EQ(*(acq + 1), "tracking");
  long seq = 0;
  int frame = 0;
  bool model_seen = false;
  for (const json& l : lines) {
    if (l["type"] == "model") model_seen = true;
    if (l["type"] != "pose") continue;
    EXPECT_TRUE(model_seen) << "a pose before the model";
    EXPECT_EQ(l["seq"].get<long>(), seq++) << "seq has a gap";
    EXPECT_EQ(l["frame"].get<int>(), frame++) << "poses out of frame order";
  }
  EXPECT_EQ(frame, 90) << "one pose per frame, the 60 calibration frames included";
  // The pipeline keeps its window in gray with the reference frame's colour alone
  // (pipeline/frame_slots.h); acquisition given all 60 frames in colour learns the same
  // model, byte for byte, textures included.
  std::filesystem::create_directories(d / "acq");
  const RunResult a = run_marionette({"acquire", d / "seq", "--out", d / "acq/model.json", "--quiet"});
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_EQ(read_file(d / "acq/model.json"), read_file(d / "model.json"));
  const json saved = json::parse(read_file(d / "model.json"));
  ASSERT_FALSE(saved["links"].empty());
  for (const json& l : saved["links"]) {
    const std::string tex = l["texture"].get<std::string>();  // the same name in both: model.json is equal
    EXPECT_EQ(read_file(d / ("acq/" + tex)), read_file(d / tex)) << tex;
  }
  const RunResult e = run_marionette(
      {"eval", "--gt", d / "seq/gt.json", "--model", d / "model.json", "--poses", d / "messages.jsonl", "--json"});
  ASSERT_EQ(e.exit_code, 0) << e.err;
  const json j = json::parse(e.out);
  for (const auto& [name, s] : j["joints"].items()) {
    ASSERT_FALSE(s["mean_px"].is_null()) << name;
    EXPECT_LE(s["mean_px"].get<double>(), 2.5) << name << ": " << e.out;
    EXPECT_EQ(s["frames"].get<int>(), 90) << name;
  }
}

TEST(Track, BadInputGivesAClearError) {
  TempDir d("track_bad");
  ASSERT_EQ(run_marionette({"synth", "arm", "--frames", "12", "--out", d / "seq"}).exit_code, 0);
  // The ground-truth model synth writes is a valid model with its textures.
  const RunResult ok =
      run_marionette({"track", d / "seq", "--model", d / "seq/model_gt.json", "--out", d / "p.jsonl", "--quiet"});
  EXPECT_EQ(ok.exit_code, 0) << ok.err;

  const RunResult missing = run_marionette({"track", d / "seq", "--model", d / "nope.json", "--out", d / "p.jsonl"});
  EXPECT_EQ(missing.exit_code, 1);
  EXPECT_NE(missing.err.find("nope.json"), std::string::npos) << missing.err;

  write_file(d / "broken.json", "{\"format\":\"marionette-model\",\"version\":1,");
  const RunResult broken = run_marionette({"track", d / "seq", "--model", d / "broken.json", "--out", d / "p.jsonl"});
  EXPECT_EQ(broken.exit_code, 1);
  EXPECT_NE(broken.err.find("broken.json"), std::string::npos) << broken.err;

  ASSERT_EQ(run_marionette({"synth", "arm", "--frames", "12", "--size", "320x240", "--out", d / "small"}).exit_code, 0);
  const RunResult size =
      run_marionette({"track", d / "small", "--model", d / "seq/model_gt.json", "--out", d / "p.jsonl", "--quiet"});
  EXPECT_EQ(size.exit_code, 1);
  EXPECT_NE(size.err.find("320x240"), std::string::npos) << size.err;

  // Reframed input: a crop that keeps the model's framing works, one that leaves the
  // frame or a size that differs from the model's is refused, naming what is wrong.
  const RunResult cropped = run_marionette({"track", d / "seq", "--model", d / "seq/model_gt.json", "--out",
                                            d / "p.jsonl", "--crop", "0,0,640,480", "--quiet"});
  EXPECT_EQ(cropped.exit_code, 0) << cropped.err;
  const RunResult outside = run_marionette({"track", d / "seq", "--model", d / "seq/model_gt.json", "--out",
                                            d / "p.jsonl", "--crop", "600,0,640,480", "--size", "640x480"});
  EXPECT_EQ(outside.exit_code, 2) << outside.err;
  EXPECT_NE(outside.err.find("--crop"), std::string::npos) << outside.err;
  const RunResult resized = run_marionette(
      {"track", d / "seq", "--model", d / "seq/model_gt.json", "--out", d / "p.jsonl", "--size", "320x240"});
  EXPECT_EQ(resized.exit_code, 1);
  EXPECT_NE(resized.err.find("320x240"), std::string::npos) << resized.err;

  const RunResult particles = run_marionette(
      {"track", d / "seq", "--model", d / "seq/model_gt.json", "--out", d / "p.jsonl", "--particles", "1"});
  EXPECT_EQ(particles.exit_code, 2) << particles.err;
}

}  // namespace
}  // namespace mn::testing
