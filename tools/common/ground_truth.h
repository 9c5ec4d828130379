// SPDX-License-Identifier: Apache-2.0
// gt.json, the ground truth of a generated sequence (docs/design.md, "Recorded input"):
// links, which of them move with the background, joints and each joint's image
// position in every frame.
#pragma once

#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/status.h"

namespace mn::tools {

struct GroundTruthJoint {
  std::string name;
  std::string parent;  // link names
  std::string child;
  std::vector<Vec2> positions;  // one per frame
};

struct GroundTruth {
  int width = 0;
  int height = 0;
  double fps = 0.0;
  int frames = 0;
  std::vector<std::string> links;
  std::vector<std::string> static_links;
  std::vector<GroundTruthJoint> joints;
};

/// Parses gt.json text; kCorruptData with the missing or malformed field named in *error.
Status parse_ground_truth(const std::string& text, GroundTruth* out, std::string* error);
/// Loads a file; *error starts with the path.
Status load_ground_truth(const std::string& path, GroundTruth* out, std::string* error);
/// The JSON text (schema and key order of docs/design.md, "Recorded input").
std::string ground_truth_to_json(const GroundTruth& gt);

}  // namespace mn::tools
