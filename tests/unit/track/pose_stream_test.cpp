// SPDX-License-Identifier: Apache-2.0
// The pose stream's lines (docs/design.md, "Pose stream"): every one valid JSON whatever
// the numbers, the fields the contract names, a buffer too small refused whole.
#include "track/pose_stream.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <vector>

namespace mn::track {
namespace {

using json = nlohmann::json;

Pose FullPose(double v) {
  Pose p;
  p.frame = 812;
  p.t_us = 123456789;
  p.confidence = 0.91;
  p.n_links = p.n_joints = p.n_tips = kMaxLinks;
  for (int i = 0; i < kMaxLinks; ++i) {
    p.links[i] = {i, v, -v, v, v};
    p.joints[i] = {i, i + 1, {v, v}};
    p.tips[i] = {i, {-v, v}};
  }
  return p;
}

TEST(PoseStream, APoseLineHasTheContractsFields) {
  Pose p = FullPose(12.5);
  p.n_links = 2;
  p.n_joints = 1;
  p.n_tips = 1;
  p.state = TrackState::kLost;
  std::vector<char> buf(pose_message_capacity(2));
  const int n = format_pose_message(p, 41, 3, buf.data(), buf.size());
  ASSERT_GT(n, 0);
  const std::string line(buf.data(), static_cast<std::size_t>(n));
  EXPECT_EQ(line.back(), '\n');
  EXPECT_EQ(line.find('\n'), line.size() - 1) << "one line";
  const json j = json::parse(line);
  EXPECT_EQ(j["type"], "pose");
  EXPECT_EQ(j["seq"], 41);
  EXPECT_EQ(j["frame"], 812);
  EXPECT_EQ(j["t_us"], 123456789);
  EXPECT_EQ(j["model_id"], 3);
  EXPECT_EQ(j["state"], "lost");
  EXPECT_NEAR(j["confidence"].get<double>(), 0.91, 1e-9);
  ASSERT_EQ(j["links"].size(), 2u);
  EXPECT_EQ(j["links"][1]["id"], 1);
  EXPECT_NEAR(j["links"][0]["x"].get<double>(), 12.5, 1e-9);
  for (const char* k : {"id", "x", "y", "angle", "scale"}) EXPECT_TRUE(j["links"][0].contains(k)) << k;
  ASSERT_EQ(j["joints"].size(), 1u);
  EXPECT_EQ(j["joints"][0]["child"], 1);
  ASSERT_EQ(j["tips"].size(), 1u);
  EXPECT_EQ(j["tips"][0]["link"], 0);
}

TEST(PoseStream, EveryLineIsValidJsonWhateverTheNumbers) {
  for (double v : {std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
                   -std::numeric_limits<double>::infinity(), 1e300, -1e300, 5e-320}) {
    const Pose p = FullPose(v);
    std::vector<char> buf(pose_message_capacity(kMaxLinks));
    const int n = format_pose_message(p, std::numeric_limits<long>::max(), 1, buf.data(), buf.size());
    ASSERT_GT(n, 0) << "the documented capacity must hold any pose (value " << v << ")";
    const json j = json::parse(std::string(buf.data(), static_cast<std::size_t>(n)));
    const double x = j["links"][0]["x"].get<double>();
    EXPECT_TRUE(std::isfinite(x));
    EXPECT_LE(std::fabs(x), 1e7);
  }
}

TEST(PoseStream, ABufferTooSmallGetsNoPartialLine) {
  const Pose p = FullPose(3.0);
  char buf[64];
  EXPECT_EQ(format_pose_message(p, 0, 1, buf, sizeof buf), -1);
  EXPECT_EQ(buf[0], '\0');
}

TEST(PoseStream, TheOtherMessagesPutTheirTypeFirst) {
  for (const std::string& line : {hello_message(640, 480), state_message("calibrating", 0.5, "raise both arms")}) {
    ASSERT_EQ(line.back(), '\n');
    EXPECT_EQ(line.rfind("{\"type\":", 0), 0u) << line;
    EXPECT_TRUE(json::accept(line)) << line;
  }
  const json h = json::parse(hello_message(640, 480));
  EXPECT_EQ(h["protocol"], kPoseProtocol);
  EXPECT_EQ(h["width"], 640);
  const json s = json::parse(state_message("tracking", -1, ""));
  EXPECT_FALSE(s.contains("progress"));
  EXPECT_FALSE(s.contains("reason"));
  Model m;
  m.width = 640;
  m.height = 480;
  m.reference_frame = 10;
  m.links = {{0, -1, {0, 0, 640, 480}, {320, 240}, 1000, "link0.png"},
             {1, 0, {10, 10, 5, 5}, {12, 12}, 25, "link1.png"}};
  m.joints = {{0, 1, {11, 11}, 0.5, 0.2}};
  const std::string ml = model_message(m, 7);
  EXPECT_EQ(ml.rfind("{\"type\":\"model\"", 0), 0u) << ml;
  const json mj = json::parse(ml);
  EXPECT_EQ(mj["model_id"], 7);
  ASSERT_EQ(mj["links"].size(), 2u);
  EXPECT_FALSE(mj["links"][0].contains("texture")) << "the stream carries no textures";
  EXPECT_EQ(mj["joints"][0]["child"], 1);
}

}  // namespace
}  // namespace mn::track
