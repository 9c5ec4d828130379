// SPDX-License-Identifier: Apache-2.0
// Table-1 scoring on hand-made ground truth: exact models score 0, a (3,4) shift
// scores 5, missing and spurious joints are counted, poses give Mean(Delta).
#include "eval/eval.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <stdexcept>

namespace mn::tools {
namespace {

GroundTruth TwoJoints() {
  GroundTruth gt;
  gt.width = 640;
  gt.height = 480;
  gt.fps = 30;
  gt.frames = 3;
  gt.links = {"torso", "upper", "fore"};
  gt.static_links = {"torso"};
  gt.joints.push_back({"shoulder", "torso", "upper", {{100, 100}, {101, 100}, {102, 100}}});
  gt.joints.push_back({"elbow", "upper", "fore", {{150, 120}, {151, 125}, {152, 130}}});
  return gt;
}

Model ModelAt(int ref, Vec2 shift) {
  Model m;
  m.width = 640;
  m.height = 480;
  m.reference_frame = ref;
  m.links = {{0, -1, {}, {}, 0, ""}, {1, 0, {}, {}, 0, ""}, {2, 1, {}, {}, 0, ""}};
  const GroundTruth gt = TwoJoints();
  m.joints.push_back({0, 1, gt.joints[0].positions[ref] + shift, 1, 0});
  m.joints.push_back({1, 2, gt.joints[1].positions[ref] + shift, 1, 0});
  return m;
}

TEST(Eval, GroundTruthModelScoresZero) {
  const EvalReport r = evaluate(TwoJoints(), ModelAt(1, {0, 0}), nullptr);
  EXPECT_EQ(r.found, 2);
  EXPECT_EQ(r.expected, 2);
  EXPECT_EQ(r.spurious, 0);
  ASSERT_TRUE(r.ref_mean_px.has_value());
  EXPECT_EQ(*r.ref_mean_px, 0.0);
  EXPECT_FALSE(r.track_mean_px.has_value());
}

TEST(Eval, ShiftOfThreeFourScoresFive) {
  const EvalReport r = evaluate(TwoJoints(), ModelAt(2, {3, 4}), nullptr);
  EXPECT_DOUBLE_EQ(*r.ref_mean_px, 5.0);
  EXPECT_DOUBLE_EQ(r.joints[1].dx, 3.0);
  EXPECT_DOUBLE_EQ(r.joints[1].dy, 4.0);
}

TEST(Eval, MissingAndSpuriousJointsAreCounted) {
  Model m = ModelAt(0, {0, 0});
  m.joints[1].position = {400, 400};  // far beyond the 30 px gate: elbow missing, this one spurious
  const EvalReport r = evaluate(TwoJoints(), m, nullptr);
  EXPECT_EQ(r.found, 1);
  EXPECT_EQ(r.spurious, 1);
  EXPECT_EQ(r.joints[1].model_joint, -1);
  const auto j = nlohmann::json::parse(report_to_json(r));
  EXPECT_TRUE(j["joints"]["elbow"]["ref_px"].is_null());
  EXPECT_EQ(j["joints"]["shoulder"]["ref_px"], 0.0);
}

TEST(Eval, MatchingIsByPositionNotByOrder) {
  Model m = ModelAt(0, {1, 0});
  std::swap(m.joints[0].position, m.joints[1].position);  // ids say the other joint; positions decide
  const EvalReport r = evaluate(TwoJoints(), m, nullptr);
  EXPECT_EQ(r.found, 2);
  EXPECT_EQ(r.joints[0].model_joint, 1);
  EXPECT_DOUBLE_EQ(*r.ref_mean_px, 1.0);
}

TEST(Eval, PosesGiveMeanDeltaOverFramesWithAPose) {
  const GroundTruth gt = TwoJoints();
  std::vector<PoseRecord> poses;
  for (int f : {0, 2}) {  // frame 1 has no pose
    PoseRecord p;
    p.frame = f;
    p.joints.push_back({0, 1, gt.joints[0].positions[f] + Vec2{0, 2}});
    if (f == 0) p.joints.push_back({1, 2, gt.joints[1].positions[f] + Vec2{6, 8}});
    poses.push_back(p);
  }
  const EvalReport r = evaluate(gt, ModelAt(0, {0, 0}), &poses);
  EXPECT_EQ(r.joints[0].frames, 2);
  EXPECT_DOUBLE_EQ(*r.joints[0].mean_px, 2.0);
  EXPECT_EQ(r.joints[1].frames, 1);
  EXPECT_DOUBLE_EQ(*r.joints[1].mean_px, 10.0);
  EXPECT_DOUBLE_EQ(*r.track_mean_px, 6.0);
  const auto j = nlohmann::json::parse(report_to_json(r));
  for (const char* k : {"found", "expected", "spurious", "ref_mean_px", "track_mean_px", "joints"})
    EXPECT_TRUE(j.contains(k)) << k;
  for (const char* k : {"dx", "dy", "ref_px", "mean_px", "frames"}) EXPECT_TRUE(j["joints"]["elbow"].contains(k)) << k;
  EXPECT_EQ(j["joints"]["elbow"].size(), 5u);
  EXPECT_EQ(j.size(), 6u);
}

TEST(Eval, RefusesFilesThatDoNotBelongTogether) {
  Model m = ModelAt(0, {0, 0});
  m.width = 320;
  EXPECT_THROW(evaluate(TwoJoints(), m, nullptr), std::runtime_error);
  m = ModelAt(0, {0, 0});
  m.reference_frame = 3;
  EXPECT_THROW(evaluate(TwoJoints(), m, nullptr), std::runtime_error);
  std::vector<PoseRecord> poses(1);
  poses[0].frame = 9;
  EXPECT_THROW(evaluate(TwoJoints(), ModelAt(0, {0, 0}), &poses), std::runtime_error);
}

TEST(Eval, TableLooksLikeTableOne) {
  const std::string t = report_to_table(evaluate(TwoJoints(), ModelAt(2, {3, 4}), nullptr));
  EXPECT_NE(t.find("Delta_x"), std::string::npos);
  EXPECT_NE(t.find("Delta(t=2)"), std::string::npos);
  EXPECT_NE(t.find("5.00"), std::string::npos);
  EXPECT_NE(t.find("joints found 2 of 2, spurious 0"), std::string::npos);
}

TEST(GroundTruthFile, RoundTripsAndNamesMissingFields) {
  const GroundTruth gt = TwoJoints();
  GroundTruth back;
  std::string err;
  ASSERT_EQ(parse_ground_truth(ground_truth_to_json(gt), &back, &err), Status::kOk) << err;
  EXPECT_EQ(back.joints[1].positions[2].y, 130);
  EXPECT_EQ(back.static_links, gt.static_links);
  std::string text = ground_truth_to_json(gt);
  text.replace(text.find("\"fps\""), 5, "\"fpz\"");
  EXPECT_EQ(parse_ground_truth(text, &back, &err), Status::kCorruptData);
  EXPECT_NE(err.find("missing field \"fps\""), std::string::npos) << err;
  GroundTruth short_pos = gt;
  short_pos.joints[0].positions.pop_back();
  EXPECT_EQ(parse_ground_truth(ground_truth_to_json(short_pos), &back, &err), Status::kCorruptData);
  EXPECT_NE(err.find("one [x, y] per frame"), std::string::npos) << err;
}

TEST(PoseLog, ParsesPosesSkipsOtherMessagesAndNamesBadLines) {
  std::vector<PoseRecord> poses;
  std::string err;
  const std::string good =
      "{\"type\":\"hello\",\"protocol\":1,\"width\":640,\"height\":480}\n"
      "{\"type\":\"pose\",\"seq\":0,\"frame\":4,\"joints\":[{\"parent\":0,\"child\":1,\"x\":1.5,\"y\":2}]}\n\n";
  ASSERT_EQ(parse_pose_log(good, &poses, &err), Status::kOk) << err;
  ASSERT_EQ(poses.size(), 1u);
  EXPECT_EQ(poses[0].frame, 4);
  EXPECT_EQ(poses[0].joints[0].position.x, 1.5);
  EXPECT_EQ(parse_pose_log(good + "{\"type\":\"pose\",\"frame\":\"x\",\"joints\":[]}\n", &poses, &err),
            Status::kCorruptData);
  EXPECT_NE(err.find("line 4"), std::string::npos) << err;
  EXPECT_EQ(parse_pose_log("garbage\n", &poses, &err), Status::kCorruptData);
  EXPECT_NE(err.find("line 1"), std::string::npos) << err;
}

}  // namespace
}  // namespace mn::tools
