// SPDX-License-Identifier: Apache-2.0
// Model invariants (see model.h).
#include "model/model.h"

#include <cmath>
#include <map>
#include <set>
#include <vector>

namespace mn {

const ModelLink* Model::find_link(int id) const {
  for (const auto& l : links)
    if (l.id == id) return &l;
  return nullptr;
}

namespace {

bool finite(Vec2 v) { return std::isfinite(v.x) && std::isfinite(v.y); }

/// What walking up from a link ends in: a root, a cycle, or an ancestor that is missing.
enum class Fate : char { kUnknown, kOnPath, kRoot, kCycle, kMissing };

struct Node {
  int parent = -1;
  Fate fate = Fate::kUnknown;
  int missing = 0;  // the missing ancestor, when fate is kMissing
};

using Nodes = std::map<int, Node>;

/// Walks up from `id` until a link whose fate is known, then gives that fate to every
/// link on the way: each link is walked once, so checking the whole tree is linear in
/// its size (times the map's log) however deep the chains.
void resolve_fate(Nodes& nodes, int id) {
  std::vector<Node*> path;
  Fate fate = Fate::kRoot;
  int missing = 0;
  for (int cur = id; cur != -1;) {
    const auto it = nodes.find(cur);
    if (it == nodes.end()) {
      fate = Fate::kMissing;
      missing = cur;
      break;
    }
    Node& n = it->second;
    if (n.fate == Fate::kOnPath) {
      fate = Fate::kCycle;
      break;
    }
    if (n.fate != Fate::kUnknown) {
      fate = n.fate;
      missing = n.missing;
      break;
    }
    n.fate = Fate::kOnPath;
    path.push_back(&n);
    cur = n.parent;
  }
  for (Node* n : path) {
    n->fate = fate;
    n->missing = missing;
  }
}

/// The first problem of the parent relation, in ascending id order ("" when it is a forest).
std::string tree_problem(Nodes& nodes) {
  for (auto& [id, n] : nodes) {
    const auto who = [id = id] { return "link " + std::to_string(id); };
    if (n.parent != -1 && !nodes.count(n.parent))
      return who() + ": parent " + std::to_string(n.parent) + " does not exist";
    if (n.fate == Fate::kUnknown) resolve_fate(nodes, id);
    if (n.fate == Fate::kCycle) return who() + ": parent chain has a cycle";
    if (n.fate == Fate::kMissing) return who() + ": ancestor " + std::to_string(n.missing) + " does not exist";
  }
  return "";
}

}  // namespace

std::string validate_model(const Model& m) {
  if (m.width <= 0 || m.height <= 0) return "width and height must be positive";
  if (m.reference_frame < 0) return "reference_frame must be >= 0";
  Nodes nodes;
  for (const auto& l : m.links) {
    const std::string who = "link " + std::to_string(l.id);
    if (l.id < 0) return who + ": id must be >= 0";
    if (!nodes.emplace(l.id, Node{l.parent}).second) return who + ": duplicate id";
    if (l.parent == l.id) return who + ": is its own parent";
    if (l.bbox.w < 0 || l.bbox.h < 0) return who + ": bbox has a negative size";
    if (!finite(l.centroid) || !std::isfinite(l.area) || l.area < 0) return who + ": centroid/area not finite";
  }
  if (std::string why = tree_problem(nodes); !why.empty()) return why;
  std::set<std::pair<int, int>> seen;
  for (const auto& j : m.joints) {
    const std::string who = "joint " + std::to_string(j.parent) + "-" + std::to_string(j.child);
    const auto parent = nodes.find(j.parent), child = nodes.find(j.child);
    if (parent == nodes.end() || child == nodes.end()) return who + ": names a link that does not exist";
    if (child->second.parent != j.parent) return who + ": child's parent in the link tree is not this joint's parent";
    if (!seen.insert({j.parent, j.child}).second) return who + ": duplicate joint";
    if (!finite(j.position) || !std::isfinite(j.confidence) || !std::isfinite(j.coincidence_px))
      return who + ": non-finite number";
  }
  return "";
}

}  // namespace mn
