// SPDX-License-Identifier: Apache-2.0
// A tracker straight from a model's link textures as acquisition and model files give
// them (cv::Mat, CV_8UC4 RGBA, one per link): the one way every caller builds one.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "track/tracker.h"

namespace mn::track {

/// The tracker for `m` with `rgba[i]` the texture of m.links[i], or nullptr with the
/// reason in *why (a texture missing or of the wrong type, a model it cannot track).
std::unique_ptr<Tracker> tracker_for(const Model& m, const std::vector<cv::Mat>& rgba, const TrackerOptions& options,
                                     std::string* why);

}  // namespace mn::track
