// SPDX-License-Identifier: Apache-2.0
// The pose stream reader's optional fields (links, tips, state, confidence): read when
// a pose has them, absent when it does not, and a malformed one names its line.
#include "eval/pose_log.h"

#include <gtest/gtest.h>

namespace mn::tools {
namespace {

TEST(PoseLog, ReadsLinksTipsStateAndConfidenceWhenPresent) {
  const std::string text =
      "{\"type\":\"hello\",\"protocol\":1,\"width\":640,\"height\":480}\n"
      "{\"type\":\"pose\",\"seq\":7,\"frame\":3,\"state\":\"tracking\",\"confidence\":0.91,"
      "\"links\":[{\"id\":1,\"x\":10.5,\"y\":20,\"angle\":0.25,\"scale\":1.1}],"
      "\"joints\":[{\"parent\":0,\"child\":1,\"x\":1,\"y\":2}],"
      "\"tips\":[{\"link\":2,\"x\":30,\"y\":40.5}]}\n"
      "{\"type\":\"pose\",\"frame\":4,\"joints\":[]}\n";
  std::vector<PoseRecord> poses;
  std::string err;
  ASSERT_EQ(parse_pose_log(text, &poses, &err), Status::kOk) << err;
  ASSERT_EQ(poses.size(), 2u);
  const PoseRecord& p = poses[0];
  EXPECT_EQ(p.line, 2);
  EXPECT_EQ(p.seq, 7);
  EXPECT_EQ(p.state, "tracking");
  ASSERT_TRUE(p.confidence.has_value());
  EXPECT_EQ(*p.confidence, 0.91);
  ASSERT_EQ(p.links.size(), 1u);
  EXPECT_EQ(p.links[0].id, 1);
  EXPECT_EQ(p.links[0].x, 10.5);
  EXPECT_EQ(p.links[0].y, 20.0);
  EXPECT_EQ(p.links[0].angle, 0.25);
  EXPECT_EQ(p.links[0].scale, 1.1);
  ASSERT_EQ(p.tips.size(), 1u);
  EXPECT_EQ(p.tips[0].link, 2);
  EXPECT_EQ(p.tips[0].position.y, 40.5);
  ASSERT_EQ(p.joints.size(), 1u);

  const PoseRecord& bare = poses[1];  // nothing but the fields eval needs
  EXPECT_EQ(bare.line, 3);
  EXPECT_TRUE(bare.links.empty());
  EXPECT_TRUE(bare.tips.empty());
  EXPECT_TRUE(bare.state.empty());
  EXPECT_FALSE(bare.confidence.has_value());
}

TEST(PoseLog, AMalformedOptionalFieldNamesItsLine) {
  const std::string good = "{\"type\":\"pose\",\"frame\":0,\"joints\":[]}\n";
  struct Case {
    const char* extra;
    const char* why;
  };
  for (const Case& c : {Case{"\"links\":{}", "\"links\" is not an array"},
                        Case{"\"links\":[{\"id\":1,\"x\":0,\"y\":0,\"angle\":0}]", "pose link needs"},
                        Case{"\"links\":[{\"id\":1.5,\"x\":0,\"y\":0,\"angle\":0,\"scale\":1}]", "pose link needs"},
                        Case{"\"tips\":[{\"link\":1,\"x\":\"0\",\"y\":0}]", "pose tip needs"},
                        Case{"\"tips\":3", "\"tips\" is not an array"}, Case{"\"state\":1", "\"state\" is not"},
                        Case{"\"confidence\":\"high\"", "\"confidence\" is not"}}) {
    const std::string text = good + "{\"type\":\"pose\",\"frame\":1,\"joints\":[]," + c.extra + "}\n";
    std::vector<PoseRecord> poses;
    std::string err;
    EXPECT_EQ(parse_pose_log(text, &poses, &err), Status::kCorruptData) << c.extra;
    EXPECT_NE(err.find("line 2: "), std::string::npos) << c.extra << ": " << err;
    EXPECT_NE(err.find(c.why), std::string::npos) << c.extra << ": " << err;
  }
}

}  // namespace
}  // namespace mn::tools
