// SPDX-License-Identifier: Apache-2.0
// Reading a pose stream file (POSES.jsonl, docs/design.md, "Pose stream"): the joints of
// every `pose` message by frame (what eval scores), and its links, tips, state and
// confidence when the message has them (what overlay draws). Other message types are
// skipped.
#pragma once

#include <optional>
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

struct PoseLink {
  int id = 0;
  double x = 0, y = 0;  // where the link's reference centroid is now, pixels
  double angle = 0;     // radians from the reference frame
  double scale = 1;     // from the reference frame
};

struct PoseTip {
  int link = -1;
  Vec2 position;
};

struct PoseRecord {
  long seq = 0;
  int frame = 0;
  int line = 0;  // 1-based line of the file the pose came from, for messages about it
  std::vector<PoseJoint> joints;
  std::vector<PoseLink> links;       // empty when the message has no "links"
  std::vector<PoseTip> tips;         // empty when the message has no "tips"
  std::string state;                 // empty when the message has no "state"
  std::optional<double> confidence;  // absent when the message has none
};

/// Parses JSON lines. A line that is not JSON, or a `pose` without an integer
/// `frame` or with malformed joints, is kCorruptData with "line N: why" in *error;
/// so is a pose whose optional "links", "tips", "state" or "confidence" is there
/// but malformed (links need integer id and numeric x, y, angle, scale; tips integer
/// link and numeric x, y).
Status parse_pose_log(const std::string& text, std::vector<PoseRecord>* out, std::string* error);
Status load_pose_log(const std::string& path, std::vector<PoseRecord>* out, std::string* error);

}  // namespace mn::tools
