// SPDX-License-Identifier: Apache-2.0
// `marionette track INPUT --model MODEL.json --out POSES.jsonl`: follows a model through
// recorded frames (lib/track) and writes the pose stream (docs/design.md, "Pose stream") to a
// file.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/model.h"
#include "track/tracker.h"

namespace mn::tools {

/// The link textures model.json names, read from beside it (CV_8UC4, RGBA), one per
/// link in m.links order. Throws std::runtime_error naming the file at fault.
std::vector<cv::Mat> load_link_textures(const std::string& model_path, const Model& m);

/// The tracker for `m` with `textures` (as load_link_textures gives them). Throws
/// std::runtime_error with the reason when the model cannot be tracked.
std::unique_ptr<track::Tracker> make_tracker(const Model& m, const std::vector<cv::Mat>& textures,
                                             const track::TrackerOptions& config);

int run_track(int argc, char** argv);

}  // namespace mn::tools
