// SPDX-License-Identifier: Apache-2.0
// `marionette acquire INPUT --out MODEL.json [--layers K|auto] [--ref N] [--frames N]`.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "acquire/acquire.h"
#include "acquire/window.h"
#include "common/frame_source.h"
#include "model/model.h"

namespace mn::tools {

/// argv holds the arguments after "acquire". Returns the exit status.
int run_acquire(int argc, char** argv);

/// Reads up to `max_frames` frames of INPUT (a frames directory or a video) into a
/// window, each reframed (cut, then scaled: a recording made at another size or
/// framing than the kiosk camera's) and converted through the library's own
/// pixel-format path (BGR24 -> gray + RGB). Throws std::runtime_error naming the file
/// at fault, UsageError for a crop outside the frame.
acquire::FrameWindow read_window(const std::string& input, int max_frames, const Reframe& reframe = {});

/// The reference frame (RGB) with the layers tinted, link boxes and joints drawn (BGR, for imwrite).
cv::Mat draw_overlay(const cv::Mat& ref_rgb, const acquire::AcquireResult& result);

/// Saves a model as `out` with its link textures (CV_8UC4 RGBA, one per link, written
/// under the names the model gives, beside it) first, so that a model file never names
/// a texture that is not there. Throws std::runtime_error naming the file at fault.
void save_model_with_textures(const std::string& out, const Model& m, const std::vector<cv::Mat>& rgba);

/// Writes a colour picture of a label image (layer ids, -1 black) for people to look at.
cv::Mat colorize_labels(const cv::Mat& labels);

}  // namespace mn::tools
