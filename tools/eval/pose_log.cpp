// SPDX-License-Identifier: Apache-2.0
// Pose stream reading (see pose_log.h).
#include "eval/pose_log.h"

#include <nlohmann/json.hpp>
#include <sstream>

#include "core/file_io.h"

namespace mn::tools {
namespace {

bool is_int(const nlohmann::json& o, const char* key) {
  auto v = o.find(key);
  return v != o.end() && v->is_number_integer();
}
bool is_num(const nlohmann::json& o, const char* key) {
  auto v = o.find(key);
  return v != o.end() && v->is_number();
}

// The fields eval does not need: absent is fine, present but malformed is a problem
// (returned in words; empty when there is none), since a producer that writes them
// wrong is broken.
std::string parse_optional_fields(const nlohmann::json& j, PoseRecord* p) {
  if (auto links = j.find("links"); links != j.end()) {
    if (!links->is_array()) return "pose \"links\" is not an array";
    for (const auto& e : *links) {
      if (!e.is_object() || !is_int(e, "id") || !is_num(e, "x") || !is_num(e, "y") || !is_num(e, "angle") ||
          !is_num(e, "scale"))
        return "pose link needs integer id and numeric x, y, angle, scale";
      p->links.push_back({e.at("id").get<int>(), e.at("x").get<double>(), e.at("y").get<double>(),
                          e.at("angle").get<double>(), e.at("scale").get<double>()});
    }
  }
  if (auto tips = j.find("tips"); tips != j.end()) {
    if (!tips->is_array()) return "pose \"tips\" is not an array";
    for (const auto& e : *tips) {
      if (!e.is_object() || !is_int(e, "link") || !is_num(e, "x") || !is_num(e, "y"))
        return "pose tip needs integer link and numeric x, y";
      p->tips.push_back({e.at("link").get<int>(), {e.at("x").get<double>(), e.at("y").get<double>()}});
    }
  }
  if (auto state = j.find("state"); state != j.end()) {
    if (!state->is_string()) return "pose \"state\" is not a string";
    p->state = state->get<std::string>();
  }
  if (auto confidence = j.find("confidence"); confidence != j.end()) {
    if (!confidence->is_number()) return "pose \"confidence\" is not a number";
    p->confidence = confidence->get<double>();
  }
  return "";
}

}  // namespace

Status parse_pose_log(const std::string& text, std::vector<PoseRecord>* out, std::string* error) {
  std::istringstream in(text);
  std::string line;
  std::vector<PoseRecord> poses;
  for (int n = 1; std::getline(in, line); ++n) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    auto fail = [&](const std::string& why) {
      if (error) *error = "line " + std::to_string(n) + ": " + why;
      return Status::kCorruptData;
    };
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception&) {
      return fail("not a JSON object");
    }
    if (!j.is_object()) return fail("not a JSON object");
    auto type = j.find("type");
    if (type == j.end() || !type->is_string()) return fail("message without a \"type\"");
    if (type->get<std::string>() != "pose") continue;
    PoseRecord p;
    auto frame = j.find("frame");
    if (frame == j.end() || !frame->is_number_integer() || frame->get<long long>() < 0 ||
        frame->get<long long>() > 1000000000)
      return fail("pose without a non-negative integer \"frame\"");
    p.frame = frame->get<int>();
    if (auto seq = j.find("seq"); seq != j.end() && seq->is_number_integer()) p.seq = seq->get<long>();
    auto joints = j.find("joints");
    if (joints == j.end() || !joints->is_array()) return fail("pose without a \"joints\" array");
    for (const auto& e : *joints) {
      auto parent = e.find("parent"), child = e.find("child"), x = e.find("x"), y = e.find("y");
      if (!e.is_object() || parent == e.end() || child == e.end() || x == e.end() || y == e.end() ||
          !parent->is_number_integer() || !child->is_number_integer() || !x->is_number() || !y->is_number())
        return fail("pose joint needs integer parent, child and numeric x, y");
      p.joints.push_back({parent->get<int>(), child->get<int>(), {x->get<double>(), y->get<double>()}});
    }
    if (const std::string problem = parse_optional_fields(j, &p); !problem.empty()) return fail(problem);
    p.line = n;
    poses.push_back(std::move(p));
  }
  *out = std::move(poses);
  return Status::kOk;
}

Status load_pose_log(const std::string& path, std::vector<PoseRecord>* out, std::string* error) {
  std::string text, why;
  if (Status s = read_text_file(path, &text, error); s != Status::kOk) return s;
  const Status s = parse_pose_log(text, out, &why);
  if (s != Status::kOk && error) *error = path + ": " + why;
  return s;
}

}  // namespace mn::tools
