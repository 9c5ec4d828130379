// SPDX-License-Identifier: Apache-2.0
// Reading a pose stream file (POSES.jsonl, DESIGN.md "Pose stream"): the joint
// positions of every `pose` message, by frame. Other message types are skipped.
#pragma once

#include <string>
#include <vector>

#include "core/geometry.h"
#include "core/status.h"

namespace mn::tools {

struct PoseJoint {
  int parent = -1;
  int child = -1;
  Vec2 position;
};

struct PoseRecord {
  long seq = 0;
  int frame = 0;
  std::vector<PoseJoint> joints;
};

/// Parses JSON lines. A line that is not JSON, or a `pose` without an integer
/// `frame` or with malformed joints, is kCorruptData with "line N: why" in *error.
Status parse_pose_log(const std::string& text, std::vector<PoseRecord>* out, std::string* error);
Status load_pose_log(const std::string& path, std::vector<PoseRecord>* out, std::string* error);

}  // namespace mn::tools
