// SPDX-License-Identifier: Apache-2.0
// gt.json reading and writing (see ground_truth.h).
#include "common/ground_truth.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>

#include "core/file_io.h"

namespace mn::tools {
namespace {

using nlohmann::json;

struct GtError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const json& need(const json& o, const char* key) {
  auto it = o.find(key);
  if (it == o.end()) throw GtError(std::string("missing field \"") + key + "\"");
  return *it;
}

std::vector<std::string> strings(const json& o, const char* key) {
  const json& a = need(o, key);
  if (!a.is_array()) throw GtError(std::string("field \"") + key + "\" is not an array");
  std::vector<std::string> out;
  for (const auto& e : a) {
    if (!e.is_string()) throw GtError(std::string("field \"") + key + "\" holds a non-string");
    out.push_back(e.get<std::string>());
  }
  return out;
}

int positive_int(const json& o, const char* key) {
  const json& v = need(o, key);
  if (!v.is_number_integer() || v.get<long long>() <= 0 || v.get<long long>() > 100000000)
    throw GtError(std::string("field \"") + key + "\" is not a positive integer");
  return v.get<int>();
}

}  // namespace

Status parse_ground_truth(const std::string& text, GroundTruth* out, std::string* error) {
  try {
    const json j = json::parse(text);
    if (!j.is_object()) throw GtError("top level is not an object");
    GroundTruth gt;
    gt.width = positive_int(j, "width");
    gt.height = positive_int(j, "height");
    const json& fps = need(j, "fps");
    if (!fps.is_number() || !(fps.get<double>() > 0)) throw GtError("field \"fps\" is not a positive number");
    gt.fps = fps.get<double>();
    gt.frames = positive_int(j, "frames");
    gt.links = strings(j, "links");
    gt.static_links = strings(j, "static_links");
    const std::set<std::string> known(gt.links.begin(), gt.links.end());
    if (known.size() != gt.links.size()) throw GtError("field \"links\" names a link twice");
    for (const auto& s : gt.static_links)
      if (!known.count(s)) throw GtError("static link \"" + s + "\" is not in \"links\"");
    const json& joints = need(j, "joints");
    const json& positions = need(j, "positions");
    if (!joints.is_array()) throw GtError("field \"joints\" is not an array");
    if (!positions.is_object()) throw GtError("field \"positions\" is not an object");
    std::set<std::string> names;
    for (std::size_t i = 0; i < joints.size(); ++i) {
      const json& e = joints[i];
      const std::string where = "joints[" + std::to_string(i) + "]";
      if (!e.is_object()) throw GtError(where + " is not an object");
      GroundTruthJoint g;
      for (auto [key, dst] :
           {std::pair<const char*, std::string*>{"name", &g.name}, {"parent", &g.parent}, {"child", &g.child}}) {
        auto it = e.find(key);
        if (it == e.end() || !it->is_string()) throw GtError(where + ": missing string field \"" + key + "\"");
        *dst = it->get<std::string>();
      }
      if (!names.insert(g.name).second) throw GtError(where + ": joint name \"" + g.name + "\" used twice");
      if (!known.count(g.parent) || !known.count(g.child))
        throw GtError(where + ": parent or child is not in \"links\"");
      auto p = positions.find(g.name);
      if (p == positions.end()) throw GtError("positions: missing joint \"" + g.name + "\"");
      if (!p->is_array() || static_cast<int>(p->size()) != gt.frames)
        throw GtError("positions." + g.name + ": needs one [x, y] per frame (" + std::to_string(gt.frames) + ")");
      for (const auto& xy : *p) {
        if (!xy.is_array() || xy.size() != 2 || !xy[0].is_number() || !xy[1].is_number())
          throw GtError("positions." + g.name + ": an entry is not [x, y]");
        g.positions.push_back({xy[0].get<double>(), xy[1].get<double>()});
        if (!std::isfinite(g.positions.back().x) || !std::isfinite(g.positions.back().y))
          throw GtError("positions." + g.name + ": non-finite coordinate");
      }
      gt.joints.push_back(std::move(g));
    }
    *out = std::move(gt);
    return Status::kOk;
  } catch (const json::exception& e) {
    if (error) *error = std::string("not valid JSON: ") + e.what();
  } catch (const GtError& e) {
    if (error) *error = e.what();
  }
  return Status::kCorruptData;
}

Status load_ground_truth(const std::string& path, GroundTruth* out, std::string* error) {
  std::string text, why;
  if (Status s = read_text_file(path, &text, error); s != Status::kOk) return s;
  const Status s = parse_ground_truth(text, out, &why);
  if (s != Status::kOk && error) *error = path + ": " + why;
  return s;
}

std::string ground_truth_to_json(const GroundTruth& gt) {
  nlohmann::ordered_json j;
  j["width"] = gt.width;
  j["height"] = gt.height;
  // Whole frame rates are written as integers, as in the example of docs/design.md,
  // "Recorded input" ("fps":30).
  if (gt.fps == std::floor(gt.fps) && gt.fps < 1e6)
    j["fps"] = static_cast<int>(gt.fps);
  else
    j["fps"] = gt.fps;
  j["frames"] = gt.frames;
  j["links"] = gt.links;
  j["static_links"] = gt.static_links;
  j["joints"] = nlohmann::ordered_json::array();
  for (const auto& g : gt.joints) j["joints"].push_back({{"name", g.name}, {"parent", g.parent}, {"child", g.child}});
  j["positions"] = nlohmann::ordered_json::object();
  for (const auto& g : gt.joints) {
    auto arr = nlohmann::ordered_json::array();
    for (const auto& p : g.positions) arr.push_back({p.x, p.y});
    j["positions"][g.name] = std::move(arr);
  }
  return j.dump();
}

}  // namespace mn::tools
