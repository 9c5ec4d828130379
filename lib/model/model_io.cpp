// SPDX-License-Identifier: Apache-2.0
// model.json reading and writing (see model_io.h). nlohmann::json does the parsing;
// every field is checked for presence and type so that a foreign or damaged file is
// refused with a reason that names the field.
#include "model/model_io.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <vector>

#include "core/file_io.h"

namespace mn {
namespace {

using nlohmann::json;

struct FieldError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

const json& field(const json& obj, const char* name, const std::string& where) {
  if (!obj.is_object()) throw FieldError(where + " is not an object");
  auto it = obj.find(name);
  if (it == obj.end()) throw FieldError(where + ": missing field \"" + name + "\"");
  return *it;
}

double number(const json& obj, const char* name, const std::string& where) {
  const json& v = field(obj, name, where);
  if (!v.is_number()) throw FieldError(where + ": field \"" + name + "\" is not a number");
  return v.get<double>();
}

// An integer within +-1e9 (a JSON number above INT64_MAX would wrap if read as signed).
// A number written with an exponent or a fraction parses as a float: one beyond the
// range is called out of range, which is what is wrong with it.
int integer_value(const json& v, const std::string& what) {
  if (v.is_number_float() && !(std::fabs(v.get<double>()) <= 1e9)) throw FieldError(what + " is out of range");
  if (!v.is_number_integer()) throw FieldError(what + " is not an integer");
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > 1000000000u) throw FieldError(what + " is out of range");
  const auto x = v.get<std::int64_t>();
  if (x < -1000000000 || x > 1000000000) throw FieldError(what + " is out of range");
  return static_cast<int>(x);
}

int integer(const json& obj, const char* name, const std::string& where) {
  return integer_value(field(obj, name, where), where + ": field \"" + name + "\"");
}

Vec2 pair(const json& obj, const char* name, const std::string& where) {
  const json& v = field(obj, name, where);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw FieldError(where + ": field \"" + name + "\" is not [x, y]");
  return {v[0].get<double>(), v[1].get<double>()};
}

ModelLink parse_link(const json& j, std::size_t index) {
  const std::string where = "links[" + std::to_string(index) + "]";
  ModelLink l;
  l.id = integer(j, "id", where);
  l.parent = integer(j, "parent", where);
  const json& b = field(j, "bbox", where);
  if (!b.is_array() || b.size() != 4) throw FieldError(where + ": field \"bbox\" is not [x, y, w, h]");
  int v[4];
  for (int i = 0; i < 4; ++i) v[i] = integer_value(b[static_cast<std::size_t>(i)], where + ": field \"bbox\"");
  l.bbox = {v[0], v[1], v[2], v[3]};
  l.centroid = pair(j, "centroid", where);
  l.area = number(j, "area", where);
  if (auto it = j.find("texture"); it != j.end()) {
    if (!it->is_string()) throw FieldError(where + ": field \"texture\" is not a string");
    l.texture = it->get<std::string>();
    // Sidecars live beside model.json: refuse paths that climb out of that folder.
    if (l.texture.find("..") != std::string::npos || (!l.texture.empty() && l.texture[0] == '/'))
      throw FieldError(where + ": texture path must be a plain file name beside model.json");
  }
  return l;
}

ModelJoint parse_joint(const json& j, std::size_t index) {
  const std::string where = "joints[" + std::to_string(index) + "]";
  ModelJoint k;
  k.parent = integer(j, "parent", where);
  k.child = integer(j, "child", where);
  k.position = {number(j, "x", where), number(j, "y", where)};
  k.confidence = number(j, "confidence", where);
  k.coincidence_px = number(j, "coincidence_px", where);
  return k;
}

/// Parses `text`, refusing nesting deeper than kModelMaxDepth (so that a file of
/// nothing but "[" costs no more than its own size) and a key given twice in one object
/// (nlohmann keeps the last silently, so the file would not mean what it seems to).
json parse_limited(const std::string& text) {
  std::vector<std::set<std::string>> keys;  // one set per open object or array
  auto check = [&keys](int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        if (keys.size() >= kModelMaxDepth)
          throw FieldError("nested deeper than " + std::to_string(kModelMaxDepth) + " levels");
        keys.emplace_back();
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end: keys.pop_back(); break;
      case json::parse_event_t::key:
        if (!keys.back().insert(parsed.get<std::string>()).second)
          throw FieldError("duplicate key \"" + parsed.get<std::string>() + "\"");
        break;
      case json::parse_event_t::value: break;
    }
    return true;
  };
  return json::parse(text, check);
}

}  // namespace

Status parse_model_json(const std::string& text, Model* out, std::string* error) {
  try {
    const json j = parse_limited(text);
    const std::string where = "model";
    const json& fmt = field(j, "format", where);
    if (!fmt.is_string() || fmt.get<std::string>() != "marionette-model")
      throw FieldError("not a marionette model (\"format\" is not \"marionette-model\")");
    const int version = integer(j, "version", where);
    if (version != Model::kFormatVersion)
      throw FieldError("model format version " + std::to_string(version) + " is not supported (this build reads " +
                       std::to_string(Model::kFormatVersion) + ")");
    Model m;
    m.width = integer(j, "width", where);
    m.height = integer(j, "height", where);
    m.reference_frame = integer(j, "reference_frame", where);
    const json& links = field(j, "links", where);
    const json& joints = field(j, "joints", where);
    if (!links.is_array()) throw FieldError("field \"links\" is not an array");
    if (!joints.is_array()) throw FieldError("field \"joints\" is not an array");
    for (std::size_t i = 0; i < links.size(); ++i) m.links.push_back(parse_link(links[i], i));
    for (std::size_t i = 0; i < joints.size(); ++i) m.joints.push_back(parse_joint(joints[i], i));
    if (std::string why = validate_model(m); !why.empty()) throw FieldError(why);
    *out = std::move(m);
    return Status::kOk;
  } catch (const json::exception& e) {
    if (error) *error = std::string("not valid JSON: ") + e.what();
  } catch (const FieldError& e) {
    if (error) *error = e.what();
  }
  return Status::kCorruptData;
}

std::string model_to_json(const Model& m) {
  json links = json::array();
  for (const auto& l : m.links) {
    json o = {{"id", l.id},
              {"parent", l.parent},
              {"bbox", {l.bbox.x, l.bbox.y, l.bbox.w, l.bbox.h}},
              {"centroid", {l.centroid.x, l.centroid.y}},
              {"area", l.area}};
    if (!l.texture.empty()) o["texture"] = l.texture;
    links.push_back(std::move(o));
  }
  json joints = json::array();
  for (const auto& k : m.joints)
    joints.push_back({{"parent", k.parent},
                      {"child", k.child},
                      {"x", k.position.x},
                      {"y", k.position.y},
                      {"confidence", k.confidence},
                      {"coincidence_px", k.coincidence_px}});
  // ordered_json keeps the key order of docs/design.md, "Model file", which makes files easy to read and diff.
  nlohmann::ordered_json j;
  j["format"] = "marionette-model";
  j["version"] = Model::kFormatVersion;
  j["width"] = m.width;
  j["height"] = m.height;
  j["reference_frame"] = m.reference_frame;
  j["links"] = links;
  j["joints"] = joints;
  return j.dump();
}

Status load_model(const std::string& path, Model* out, std::string* error) {
  std::string text, why;
  if (Status s = read_regular_file(path, {kModelMaxFileBytes, true}, &text, error); s != Status::kOk) return s;
  const Status s = parse_model_json(text, out, &why);
  if (s != Status::kOk && error) *error = path + ": " + why;
  return s;
}

Status save_model(const std::string& path, const Model& m, std::string* error) {
  if (std::string why = validate_model(m); !why.empty()) {
    if (error) *error = path + ": refusing to write an invalid model: " + why;
    return Status::kInvalidArgument;
  }
  return write_file_atomic(path, model_to_json(m) + "\n", error);
}

}  // namespace mn
