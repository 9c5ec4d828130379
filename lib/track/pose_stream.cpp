// SPDX-License-Identifier: Apache-2.0
// The pose stream's messages (see pose_stream.h).
#include "track/pose_stream.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "model/model_io.h"

namespace mn::track {
namespace {

// Appends to buf at *len; false (and *len past cap) when it does not fit.
bool append(char* buf, std::size_t cap, std::size_t* len, const char* fmt, ...) {
  if (*len >= cap) return false;
  va_list ap;
  va_start(ap, fmt);
  const int n = std::vsnprintf(buf + *len, cap - *len, fmt, ap);
  va_end(ap);
  if (n < 0 || static_cast<std::size_t>(n) >= cap - *len) {
    *len = cap;
    return false;
  }
  *len += static_cast<std::size_t>(n);
  return true;
}

// JSON has no NaN or infinity: a value that is not finite is sent as 0, and one beyond
// +-1e7 (pixels or radians: only a tracker gone wild gives it) is clamped there, which
// also bounds every number's printed width so that pose_message_capacity holds.
double finite(double v) { return std::isfinite(v) ? std::clamp(v, -1e7, 1e7) : 0.0; }

}  // namespace

int format_pose_message(const Pose& p, long seq, int model_id, char* buf, std::size_t cap) {
  std::size_t len = 0;
  bool ok =
      append(buf, cap, &len,
             "{\"type\":\"pose\",\"seq\":%ld,\"frame\":%d,\"t_us\":%lld,\"model_id\":%d,\"state\":\"%s\","
             "\"confidence\":%.3f,\"links\":[",
             seq, p.frame, static_cast<long long>(p.t_us), model_id, track_state_str(p.state), finite(p.confidence));
  for (int i = 0; ok && i < p.n_links; ++i) {
    const LinkPose& l = p.links[i];
    ok = append(buf, cap, &len, "%s{\"id\":%d,\"x\":%.2f,\"y\":%.2f,\"angle\":%.4f,\"scale\":%.4f}", i ? "," : "", l.id,
                finite(l.x), finite(l.y), finite(l.angle), finite(l.scale));
  }
  ok = ok && append(buf, cap, &len, "],\"joints\":[");
  for (int i = 0; ok && i < p.n_joints; ++i) {
    const JointPose& j = p.joints[i];
    ok = append(buf, cap, &len, "%s{\"parent\":%d,\"child\":%d,\"x\":%.2f,\"y\":%.2f}", i ? "," : "", j.parent, j.child,
                finite(j.position.x), finite(j.position.y));
  }
  ok = ok && append(buf, cap, &len, "],\"tips\":[");
  for (int i = 0; ok && i < p.n_tips; ++i) {
    const TipPose& t = p.tips[i];
    ok = append(buf, cap, &len, "%s{\"link\":%d,\"x\":%.2f,\"y\":%.2f}", i ? "," : "", t.link, finite(t.position.x),
                finite(t.position.y));
  }
  ok = ok && append(buf, cap, &len, "]}\n");
  if (!ok) {
    if (cap) buf[0] = '\0';
    return -1;
  }
  return static_cast<int>(len);
}

std::string hello_message(int width, int height) {
  // Ordered: "type" first, as in the examples of docs/design.md, "Pose stream", and the pose line.
  return nlohmann::ordered_json{{"type", "hello"}, {"protocol", kPoseProtocol}, {"width", width}, {"height", height}}
             .dump() +
         "\n";
}

std::string model_message(const Model& m, int model_id) {
  nlohmann::json j = nlohmann::json::parse(model_to_json(m));
  nlohmann::ordered_json out{{"type", "model"},
                             {"model_id", model_id},
                             {"width", m.width},
                             {"height", m.height},
                             {"reference_frame", m.reference_frame}};
  for (auto& l : j["links"]) l.erase("texture");
  out["links"] = j["links"];
  out["joints"] = j["joints"];
  return out.dump() + "\n";
}

std::string state_message(const char* state, double progress, const std::string& reason) {
  nlohmann::ordered_json j{{"type", "state"}, {"state", state}};
  if (progress >= 0) j["progress"] = progress;
  if (!reason.empty()) j["reason"] = reason;
  return j.dump() + "\n";
}

}  // namespace mn::track
