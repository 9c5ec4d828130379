// SPDX-License-Identifier: Apache-2.0
// One frame's tracking result: what a `pose` message of the pose stream carries
// (docs/design.md, "Pose stream"). Fixed capacity, so that producing one allocates nothing.
#pragma once

#include <cstdint>

#include "core/geometry.h"

namespace mn::track {

/// The tracker's state, as the pose stream spells it ("tracking", "lost").
enum class TrackState { kTracking, kLost };
const char* track_state_str(TrackState s);

/// Most links a model may have for tracking (a person is ~10; the background one more).
constexpr int kMaxLinks = 24;

/// A link's pose in the current frame: where its reference-frame centroid is now
/// (x, y, image pixels), its rotation from the reference frame (radians, image axes,
/// positive turning +x towards +y) and its scale from the reference frame (along the
/// link's axis for a child link, uniform for a root).
struct LinkPose {
  int id = 0;
  double x = 0, y = 0, angle = 0, scale = 1;
};

struct JointPose {
  int parent = -1, child = -1;
  Vec2 position;  // image pixels, current frame
};

/// The distal end of a leaf link (the hand of "hand as a mouse"), image pixels.
struct TipPose {
  int link = -1;
  Vec2 position;
};

struct Pose {
  int frame = 0;          // 0-based frame index (docs/design.md, "Pose stream")
  std::int64_t t_us = 0;  // capture time, CLOCK_MONOTONIC microseconds
  TrackState state = TrackState::kTracking;
  double confidence = 0;  // 0..1
  int n_links = 0, n_joints = 0, n_tips = 0;
  LinkPose links[kMaxLinks];
  JointPose joints[kMaxLinks];
  TipPose tips[kMaxLinks];
};

}  // namespace mn::track
