// SPDX-License-Identifier: Apache-2.0
// The CLI end to end: synth writes a sequence, eval scores models against its ground
// truth (0.00 px for the ground-truth model, 5.00 px for a (3,4) shift; its supports
// against the ground-truth model's), and broken
// inputs give one clear line on stderr and a non-zero exit, never a crash.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace mn::testing {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

int LineCount(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A crash (signal) shows up as exit >= 128; a clean refusal is 1 or 2 with one line.
void ExpectCleanRefusal(const RunResult& r, const std::string& must_name) {
  EXPECT_TRUE(r.exit_code == 1 || r.exit_code == 2) << "exit " << r.exit_code << "\n" << r.err;
  EXPECT_NE(r.err.find(must_name), std::string::npos) << r.err;
  EXPECT_GE(LineCount(r.err), 1);
  EXPECT_LE(LineCount(r.err), 2) << r.err;  // the message, plus a usage line for usage errors
}

class CliOnSequence : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new TempDir("cli");
    const RunResult r = run_marionette({"synth", "upper-body", "--out", *dir_ / "seq", "--frames", "20"});
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }
  static std::string Seq(const std::string& name) { return *dir_ / ("seq/" + name); }
  static TempDir* dir_;
};
TempDir* CliOnSequence::dir_ = nullptr;

TEST_F(CliOnSequence, SynthWritesTheContractLayout) {
  EXPECT_TRUE(fs::exists(Seq("frames/0000.png")));
  EXPECT_TRUE(fs::exists(Seq("frames/0019.png")));
  EXPECT_FALSE(fs::exists(Seq("frames/0020.png")));
  const json gt = json::parse(read_file(Seq("gt.json")));
  EXPECT_EQ(gt["frames"], 20);
  EXPECT_EQ(gt["joints"].size(), 4u);
  EXPECT_EQ(gt["static_links"], json::array({"torso"}));
}

TEST_F(CliOnSequence, GroundTruthModelScoresZero) {
  const RunResult r = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["found"], 4);
  EXPECT_EQ(j["expected"], 4);
  EXPECT_EQ(j["spurious"], 0);
  EXPECT_NEAR(j["ref_mean_px"].get<double>(), 0.0, 1e-9);
  EXPECT_TRUE(j["track_mean_px"].is_null());
  const RunResult table = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json")});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("joints found 4 of 4, spurious 0; mean Delta(t=ref) 0.00 px"), std::string::npos)
      << table.out;
}

// Rewrites model_gt.json with every joint moved by (dx, dy); returns the new path.
std::string ShiftedModel(const std::string& model_path, const std::string& out, double dx, double dy) {
  json m = json::parse(read_file(model_path));
  for (auto& j : m["joints"]) {
    j["x"] = j["x"].get<double>() + dx;
    j["y"] = j["y"].get<double>() + dy;
  }
  write_file(out, m.dump());
  return out;
}

TEST_F(CliOnSequence, ShiftByThreeFourScoresFive) {
  const std::string shifted = ShiftedModel(Seq("model_gt.json"), *dir_ / "shifted.json", 3, 4);
  const RunResult r = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", shifted, "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["found"], 4);
  EXPECT_NEAR(j["ref_mean_px"].get<double>(), 5.0, 1e-9);
  for (const auto& [name, s] : j["joints"].items()) {
    EXPECT_NEAR(s["dx"].get<double>(), 3.0, 1e-9) << name;
    EXPECT_NEAR(s["dy"].get<double>(), 4.0, 1e-9) << name;
  }
}

TEST_F(CliOnSequence, MissingAndSpuriousJointsAreCounted) {
  json m = json::parse(read_file(Seq("model_gt.json")));
  m["joints"][0]["x"] = m["joints"][0]["x"].get<double>() + 200;  // gated out: one missing, one spurious
  write_file(*dir_ / "moved.json", m.dump());
  const RunResult r = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", *dir_ / "moved.json", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_EQ(j["found"], 3);
  EXPECT_EQ(j["spurious"], 1);
}

TEST_F(CliOnSequence, PosesFromGroundTruthScoreZeroOverEveryFrame) {
  const json gt = json::parse(read_file(Seq("gt.json")));
  const json model = json::parse(read_file(Seq("model_gt.json")));
  std::string lines = "{\"type\":\"hello\",\"protocol\":1,\"width\":640,\"height\":480}\n";
  const auto& names = gt["links"];
  auto id_of = [&](const std::string& n) {
    return static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
  };
  for (int f = 0; f < 20; ++f) {
    json p = {{"type", "pose"}, {"seq", f}, {"frame", f}, {"joints", json::array()}};
    for (const auto& j : gt["joints"]) {
      const auto& xy = gt["positions"][j["name"].get<std::string>()][f];
      p["joints"].push_back({{"parent", id_of(j["parent"])}, {"child", id_of(j["child"])}, {"x", xy[0]}, {"y", xy[1]}});
    }
    lines += p.dump() + "\n";
  }
  write_file(*dir_ / "poses.jsonl", lines);
  const RunResult r = run_marionette(
      {"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--poses", *dir_ / "poses.jsonl", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  EXPECT_NEAR(j["track_mean_px"].get<double>(), 0.0, 1e-9);
  for (const auto& [name, s] : j["joints"].items()) EXPECT_EQ(s["frames"], 20) << name;
  (void)model;
}

// --supports: the ground-truth model covers itself exactly, link for link; a model
// whose one link is the torso's box leaves every limb to it or to no link; a
// ground-truth model without its textures is refused by name.
TEST_F(CliOnSequence, SupportsOfTheGroundTruthModelCoverThemselves) {
  const RunResult r = run_marionette(
      {"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--supports", Seq("model_gt.json"), "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  const json gt = json::parse(read_file(Seq("gt.json")));
  ASSERT_EQ(j["supports"].size(), gt["links"].size());
  for (std::size_t i = 0; i < j["supports"].size(); ++i) {
    const json& s = j["supports"][i];
    EXPECT_EQ(s["name"], gt["links"][i]);
    EXPECT_EQ(s["link"], static_cast<int>(i));
    EXPECT_GT(s["area"].get<int>(), 100);
    EXPECT_DOUBLE_EQ(s["coverage"].get<double>(), 1.0) << s;
    EXPECT_DOUBLE_EQ(s["purity"].get<double>(), 1.0) << s;
    EXPECT_DOUBLE_EQ(s["unassigned"].get<double>(), 0.0) << s;
  }
  const RunResult table = run_marionette(
      {"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--supports", Seq("model_gt.json")});
  ASSERT_EQ(table.exit_code, 0) << table.err;
  EXPECT_NE(table.out.find("coverage"), std::string::npos) << table.out;
  EXPECT_NE(table.out.find("l_upper"), std::string::npos) << table.out;

  // One link, the torso's support alone: the torso is covered, the limbs are not.
  json one = json::parse(read_file(Seq("model_gt.json")));
  one["links"] = json::array({one["links"][0]});
  one["joints"] = json::array();
  write_file(Seq("torso_only.json"), one.dump());
  const RunResult t = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", Seq("torso_only.json"), "--supports",
                                      Seq("model_gt.json"), "--json"});
  ASSERT_EQ(t.exit_code, 0) << t.err;
  const json tj = json::parse(t.out);
  EXPECT_DOUBLE_EQ(tj["supports"][0]["coverage"].get<double>(), 1.0);
  for (std::size_t i = 1; i < tj["supports"].size(); ++i) {
    const json& s = tj["supports"][i];
    EXPECT_NEAR(s["coverage"].get<double>() + s["elsewhere"].get<double>() + s["unassigned"].get<double>(), 1.0, 1e-12);
    EXPECT_GT(s["unassigned"].get<double>(), 0.5) << s;  // a limb lies mostly off the torso
  }

  // Without its textures the ground-truth model cannot say where its links are.
  write_file(*dir_ / "no_textures.json", read_file(Seq("model_gt.json")));
  ExpectCleanRefusal(run_marionette({"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--supports",
                                     *dir_ / "no_textures.json"}),
                     "model_gt_link0.png");
}

TEST_F(CliOnSequence, BrokenGroundTruthAndModelFilesAreRefusedByName) {
  json gt = json::parse(read_file(Seq("gt.json")));
  gt.erase("positions");
  write_file(*dir_ / "gt_missing.json", gt.dump());
  RunResult r = run_marionette({"eval", "--gt", *dir_ / "gt_missing.json", "--model", Seq("model_gt.json")});
  ExpectCleanRefusal(r, "gt_missing.json");
  EXPECT_NE(r.err.find("positions"), std::string::npos) << r.err;

  write_file(*dir_ / "model_trunc.json", read_file(Seq("model_gt.json")).substr(0, 50));
  r = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", *dir_ / "model_trunc.json"});
  ExpectCleanRefusal(r, "model_trunc.json");

  r = run_marionette({"eval", "--gt", Seq("gt.json"), "--model", *dir_ / "does_not_exist.json"});
  ExpectCleanRefusal(r, "does_not_exist.json");

  write_file(*dir_ / "poses_bad.jsonl", "{\"type\":\"pose\",\"frame\":1,\"joints\":[{}]}\n");
  r = run_marionette(
      {"eval", "--gt", Seq("gt.json"), "--model", Seq("model_gt.json"), "--poses", *dir_ / "poses_bad.jsonl"});
  ExpectCleanRefusal(r, "poses_bad.jsonl");
}

TEST(Cli, BadCommandLinesNameTheArgument) {
  ExpectCleanRefusal(run_marionette({"eval", "--model", "m.json"}), "--gt");
  ExpectCleanRefusal(run_marionette({"eval", "--gt", "a", "--model", "b", "--bogus"}), "--bogus");
  ExpectCleanRefusal(run_marionette({"synth", "no-such-scene", "--out", "/tmp/x"}), "no-such-scene");
  ExpectCleanRefusal(run_marionette({"synth", "arm", "--out", "/tmp/x", "--frames", "zero"}), "--frames");
  ExpectCleanRefusal(run_marionette({"synth", "arm", "--out", "/tmp/x", "--jpeg", "101"}), "--jpeg");
  ExpectCleanRefusal(run_marionette({"synth", "arm", "--out", "/proc/forbidden/seq", "--frames", "2"}),
                     "/proc/forbidden/seq");
  const RunResult unknown = run_marionette({"frobnicate"});
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_NE(unknown.err.find("unknown command 'frobnicate'"), std::string::npos);
  EXPECT_EQ(run_marionette({"--help"}).exit_code, 0);
}

}  // namespace
}  // namespace mn::testing
