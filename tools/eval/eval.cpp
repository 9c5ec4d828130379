// SPDX-License-Identifier: Apache-2.0
// Table-1 scoring (see eval.h).
#include "eval/eval.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "eval/assignment.h"

namespace mn::tools {

EvalReport evaluate(const GroundTruth& gt, const Model& model, const std::vector<PoseRecord>* poses, double gate_px) {
  if (model.width != gt.width || model.height != gt.height)
    throw std::runtime_error("model is " + std::to_string(model.width) + "x" + std::to_string(model.height) +
                             " but the ground truth is " + std::to_string(gt.width) + "x" + std::to_string(gt.height));
  const int ref = model.reference_frame;
  if (ref < 0 || ref >= gt.frames)
    throw std::runtime_error("model reference_frame " + std::to_string(ref) + " is outside the ground truth's " +
                             std::to_string(gt.frames) + " frames");
  EvalReport r;
  r.reference_frame = ref;
  r.expected = static_cast<int>(gt.joints.size());

  std::vector<std::vector<double>> cost(gt.joints.size(), std::vector<double>(model.joints.size()));
  for (std::size_t g = 0; g < gt.joints.size(); ++g)
    for (std::size_t m = 0; m < model.joints.size(); ++m)
      cost[g][m] = norm(model.joints[m].position - gt.joints[g].positions[ref]);
  const std::vector<int> match = assign_min_cost(cost, gate_px);

  if (poses)
    for (const auto& p : *poses)
      if (p.frame >= gt.frames)
        throw std::runtime_error("pose for frame " + std::to_string(p.frame) + " is outside the ground truth's " +
                                 std::to_string(gt.frames) + " frames");

  double ref_sum = 0.0, track_sum = 0.0;
  int tracked = 0;
  for (std::size_t g = 0; g < gt.joints.size(); ++g) {
    JointScore s;
    s.name = gt.joints[g].name;
    s.model_joint = match[g];
    if (s.model_joint >= 0) {
      const ModelJoint& mj = model.joints[s.model_joint];
      const Vec2 d = mj.position - gt.joints[g].positions[ref];
      s.dx = d.x;
      s.dy = d.y;
      s.ref_px = norm(d);
      ++r.found;
      ref_sum += s.ref_px;
      if (poses) {
        double sum = 0.0;
        for (const auto& p : *poses)
          for (const auto& pj : p.joints)
            if (pj.parent == mj.parent && pj.child == mj.child) {
              sum += norm(pj.position - gt.joints[g].positions[p.frame]);
              ++s.frames;
              break;
            }
        if (s.frames > 0) {
          s.mean_px = sum / s.frames;
          track_sum += *s.mean_px;
          ++tracked;
        }
      }
    }
    r.joints.push_back(s);
  }
  r.spurious = static_cast<int>(model.joints.size()) - r.found;
  if (r.found > 0) r.ref_mean_px = ref_sum / r.found;
  if (poses && tracked > 0) r.track_mean_px = track_sum / tracked;
  return r;
}

namespace {
nlohmann::ordered_json opt(const std::optional<double>& v) {
  return v ? nlohmann::ordered_json(*v) : nlohmann::ordered_json(nullptr);
}
}  // namespace

std::string report_to_json(const EvalReport& r) {
  nlohmann::ordered_json j;
  j["found"] = r.found;
  j["expected"] = r.expected;
  j["spurious"] = r.spurious;
  j["ref_mean_px"] = opt(r.ref_mean_px);
  j["track_mean_px"] = opt(r.track_mean_px);
  j["joints"] = nlohmann::ordered_json::object();
  for (const auto& s : r.joints) {
    const bool found = s.model_joint >= 0;
    nlohmann::ordered_json o;
    o["dx"] = found ? nlohmann::ordered_json(s.dx) : nlohmann::ordered_json(nullptr);
    o["dy"] = found ? nlohmann::ordered_json(s.dy) : nlohmann::ordered_json(nullptr);
    o["ref_px"] = found ? nlohmann::ordered_json(s.ref_px) : nlohmann::ordered_json(nullptr);
    o["mean_px"] = opt(s.mean_px);
    o["frames"] = s.frames;
    j["joints"][s.name] = std::move(o);
  }
  return j.dump();
}

std::string report_to_table(const EvalReport& r) {
  std::ostringstream out;
  char buf[64];
  auto cell = [&](bool have, double v) {
    if (have)
      std::snprintf(buf, sizeof buf, "%12.2f", v);
    else
      std::snprintf(buf, sizeof buf, "%12s", "-");
    return std::string(buf);
  };
  std::snprintf(buf, sizeof buf, "%-14s", "");
  out << buf;
  for (const auto& s : r.joints) {
    std::snprintf(buf, sizeof buf, "%12.12s", s.name.c_str());
    out << buf;
  }
  out << "\n";
  auto row = [&](const char* label, auto value) {
    std::snprintf(buf, sizeof buf, "%-14s", label);
    out << buf;
    for (const auto& s : r.joints) out << value(s);
    out << "\n";
  };
  row("Delta_x", [&](const JointScore& s) { return cell(s.model_joint >= 0, s.dx); });
  row("Delta_y", [&](const JointScore& s) { return cell(s.model_joint >= 0, s.dy); });
  const std::string ref_label = "Delta(t=" + std::to_string(r.reference_frame) + ")";
  row(ref_label.c_str(), [&](const JointScore& s) { return cell(s.model_joint >= 0, s.ref_px); });
  row("Mean(Delta)", [&](const JointScore& s) { return cell(s.mean_px.has_value(), s.mean_px.value_or(0)); });
  row("frames", [&](const JointScore& s) {
    std::snprintf(buf, sizeof buf, "%12d", s.frames);
    return std::string(buf);
  });
  out << "joints found " << r.found << " of " << r.expected << ", spurious " << r.spurious;
  if (r.ref_mean_px) {
    std::snprintf(buf, sizeof buf, "%.2f", *r.ref_mean_px);
    out << "; mean Delta(t=ref) " << buf << " px";
  }
  if (r.track_mean_px) {
    std::snprintf(buf, sizeof buf, "%.2f", *r.track_mean_px);
    out << "; mean Mean(Delta) " << buf << " px";
  }
  out << "\n";
  return out.str();
}

}  // namespace mn::tools
