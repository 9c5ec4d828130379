// SPDX-License-Identifier: Apache-2.0
// The pose stream's messages (docs/design.md, "Pose stream"): one JSON object a line. The
// `pose` line, written every frame, is formatted into a caller's buffer without any
// allocation; the rarer messages (hello, model, state) return strings.
#pragma once

#include <cstddef>
#include <string>

#include "model/model.h"
#include "track/pose.h"

namespace mn::track {

constexpr int kPoseProtocol = 1;

/// The `pose` message of `p` with its trailing newline into buf[0, cap), NUL-terminated.
/// Returns its length without the NUL, or -1 when cap is too small (buf then holds no
/// partial message). pose_message_capacity(links) always suffices: every number is
/// clamped to +-1e7 (and NaN sent as 0), so that every line is valid JSON of bounded size.
int format_pose_message(const Pose& p, long seq, int model_id, char* buf, std::size_t cap);

/// Enough bytes for any pose of a model with `links` links.
constexpr std::size_t pose_message_capacity(int links) { return 256 + 3 * 96 * static_cast<std::size_t>(links); }

std::string hello_message(int width, int height);
/// The model as model.json has it, without textures, as a `model` message.
std::string model_message(const Model& m, int model_id);
/// `state` with progress (0..1, or negative to leave it out) and a reason (may be empty).
std::string state_message(const char* state, double progress, const std::string& reason);

}  // namespace mn::track
