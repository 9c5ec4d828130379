// SPDX-License-Identifier: Apache-2.0
// Model invariants (see model.h).
#include "model/model.h"

#include <cmath>
#include <map>
#include <set>

namespace mn {

const ModelLink* Model::find_link(int id) const {
  for (const auto& l : links)
    if (l.id == id) return &l;
  return nullptr;
}

namespace {
bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }
}  // namespace

std::string validate_model(const Model& m) {
  if (m.width <= 0 || m.height <= 0) return "width and height must be positive";
  if (m.reference_frame < 0) return "reference_frame must be >= 0";
  std::map<int, int> parent_of;
  for (const auto& l : m.links) {
    const std::string who = "link " + std::to_string(l.id);
    if (l.id < 0) return who + ": id must be >= 0";
    if (!parent_of.emplace(l.id, l.parent).second) return who + ": duplicate id";
    if (l.parent == l.id) return who + ": is its own parent";
    if (l.bbox.w < 0 || l.bbox.h < 0) return who + ": bbox has a negative size";
    if (!finite(l.centroid) || !std::isfinite(l.area) || l.area < 0) return who + ": centroid/area not finite";
  }
  for (const auto& [id, parent] : parent_of) {
    if (parent != -1 && !parent_of.count(parent))
      return "link " + std::to_string(id) + ": parent " + std::to_string(parent) + " does not exist";
    // Walk to the root; more steps than links means a cycle.
    int cur = id;
    for (std::size_t steps = 0; cur != -1; ++steps) {
      if (steps > parent_of.size()) return "link " + std::to_string(id) + ": parent chain has a cycle";
      const auto up = parent_of.find(cur);
      if (up == parent_of.end())
        return "link " + std::to_string(id) + ": ancestor " + std::to_string(cur) + " does not exist";
      cur = up->second;
    }
  }
  std::set<std::pair<int, int>> seen;
  for (const auto& j : m.joints) {
    const std::string who = "joint " + std::to_string(j.parent) + "-" + std::to_string(j.child);
    if (!parent_of.count(j.parent) || !parent_of.count(j.child)) return who + ": names a link that does not exist";
    if (parent_of[j.child] != j.parent) return who + ": child's parent in the link tree is not this joint's parent";
    if (!seen.insert({j.parent, j.child}).second) return who + ": duplicate joint";
    if (!finite(j.position) || !std::isfinite(j.confidence) || !std::isfinite(j.coincidence_px))
      return who + ": non-finite number";
  }
  return "";
}

}  // namespace mn
