// SPDX-License-Identifier: Apache-2.0
// model.json: round trip, atomic save, and refusal (with a reason) of foreign,
// newer, truncated and inconsistent files.
#include "model/model_io.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

namespace mn {
namespace {

Model TwoLinkModel() {
  Model m;
  m.width = 640;
  m.height = 480;
  m.reference_frame = 10;
  m.links.push_back({0, -1, {10, 20, 100, 200}, {60.5, 120.25}, 15000, "link0.png"});
  m.links.push_back({1, 0, {100, 50, 40, 120}, {120, 110}, 3000, "link1.png"});
  m.joints.push_back({0, 1, {301.2, 188.0}, 0.93, 0.41});
  return m;
}

std::string TempPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("mn_model_test_") + std::to_string(getpid()) + name))
      .string();
}

TEST(ModelIo, RoundTripsEveryField) {
  const Model m = TwoLinkModel();
  Model back;
  std::string err;
  ASSERT_EQ(parse_model_json(model_to_json(m), &back, &err), Status::kOk) << err;
  ASSERT_EQ(back.links.size(), 2u);
  EXPECT_EQ(back.reference_frame, 10);
  EXPECT_EQ(back.links[1].parent, 0);
  EXPECT_EQ(back.links[1].bbox.h, 120);
  EXPECT_EQ(back.links[0].centroid.y, 120.25);
  EXPECT_EQ(back.links[0].texture, "link0.png");
  EXPECT_EQ(back.joints[0].position.x, 301.2);
  EXPECT_EQ(back.joints[0].confidence, 0.93);
  EXPECT_EQ(back.joints[0].coincidence_px, 0.41);
}

TEST(ModelIo, WritesTheDesignKeysInOrder) {
  const std::string j = model_to_json(TwoLinkModel());
  EXPECT_EQ(
      j.rfind("{\"format\":\"marionette-model\",\"version\":1,\"width\":640,\"height\":480,\"reference_frame\":10,", 0),
      0u)
      << j;
}

void ExpectRefused(const std::string& text, const std::string& reason_part) {
  Model out;
  out.width = 7;  // must stay untouched
  std::string err;
  EXPECT_EQ(parse_model_json(text, &out, &err), Status::kCorruptData) << text;
  EXPECT_NE(err.find(reason_part), std::string::npos) << "reason was: " << err;
  EXPECT_EQ(out.width, 7);
}

TEST(ModelIo, RefusesForeignNewerAndBrokenFiles) {
  const std::string good = model_to_json(TwoLinkModel());
  ExpectRefused("", "not valid JSON");
  ExpectRefused(good.substr(0, good.size() / 2), "not valid JSON");
  ExpectRefused("[1,2,3]", "not an object");
  ExpectRefused("{\"format\":\"other\",\"version\":1}", "not a marionette model");
  std::string newer = good;
  newer.replace(newer.find("\"version\":1"), 11, "\"version\":2");
  ExpectRefused(newer, "version 2 is not supported");
  std::string no_links = good;
  no_links.replace(no_links.find("\"links\""), 7, "\"linkz\"");
  ExpectRefused(no_links, "missing field \"links\"");
  // Numbers that would wrap when read as int (found by reading what the fuzzer reached).
  std::string huge_parent = good;
  huge_parent.replace(huge_parent.find("\"parent\":-1"), 11, "\"parent\":18446744073709551615");
  ExpectRefused(huge_parent, "out of range");
  std::string huge_box = good;
  huge_box.replace(huge_box.find("\"bbox\":[") + 8, 1, "4294967296");
  ExpectRefused(huge_box, "out of range");
}

TEST(ModelIo, RefusesInconsistentTrees) {
  Model m = TwoLinkModel();
  m.links[1].parent = 5;
  EXPECT_NE(validate_model(m).find("does not exist"), std::string::npos);
  m = TwoLinkModel();
  m.links[0].parent = 1;  // 0 -> 1 -> 0
  EXPECT_NE(validate_model(m).find("cycle"), std::string::npos);
  m = TwoLinkModel();
  m.joints[0].parent = 1;
  m.joints[0].child = 0;
  EXPECT_NE(validate_model(m).find("parent"), std::string::npos);
  m = TwoLinkModel();
  m.links[1].id = 0;
  EXPECT_NE(validate_model(m).find("duplicate"), std::string::npos);
  m = TwoLinkModel();  // 1's parent is 0, whose parent 7 is missing: said as such, not as a cycle
  m.links[0].parent = 7;
  EXPECT_NE(validate_model(m).find("does not exist"), std::string::npos) << validate_model(m);
  m = TwoLinkModel();
  m.links[0].texture = "../../etc/passwd";
  Model out;
  std::string err;
  EXPECT_EQ(parse_model_json(model_to_json(m), &out, &err), Status::kCorruptData);
  EXPECT_NE(err.find("beside model.json"), std::string::npos) << err;
}

TEST(ModelIo, SaveIsAtomicAndLoadNamesTheFile) {
  const std::string path = TempPath("_a.json");
  std::string err;
  ASSERT_EQ(save_model(path, TwoLinkModel(), &err), Status::kOk) << err;
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(std::filesystem::path(path).filename().string() + ".tmp."),
              std::string::npos)
        << "a temporary file left: " << e.path();
  Model back;
  ASSERT_EQ(load_model(path, &back, &err), Status::kOk) << err;
  EXPECT_EQ(back.joints.size(), 1u);

  // An invalid model is not written, and the good file on disk stays as it was.
  Model bad = TwoLinkModel();
  bad.links[1].parent = 9;
  EXPECT_EQ(save_model(path, bad, &err), Status::kInvalidArgument);
  ASSERT_EQ(load_model(path, &back, &err), Status::kOk) << err;

  {
    std::ofstream(path) << "{\"format\":\"marionette-model\",\"version\":1,";  // truncated on disk
  }
  EXPECT_EQ(load_model(path, &back, &err), Status::kCorruptData);
  EXPECT_EQ(err.rfind(path, 0), 0u) << err;
  std::remove(path.c_str());
  EXPECT_EQ(load_model(path, &back, &err), Status::kIoError);
  EXPECT_EQ(save_model("/nonexistent-dir/x/model.json", TwoLinkModel(), &err), Status::kIoError);
  EXPECT_NE(err.find("/nonexistent-dir/x/model.json"), std::string::npos);
}

}  // namespace
}  // namespace mn
