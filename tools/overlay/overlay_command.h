// SPDX-License-Identifier: Apache-2.0
// `marionette overlay INPUT --poses POSES.jsonl --out OUT [--model MODEL.json]`: the
// tracked model drawn on every frame of INPUT, for a person to look at. OUT is a video
// when it ends in .avi/.mp4/.mkv, else a directory of OUT/NNNN.png, one per input frame.
#pragma once

#include <opencv2/core.hpp>

#include "eval/pose_log.h"
#include "model/model.h"

namespace mn::tools {

/// argv holds the arguments after "overlay". Returns the exit status.
int run_overlay(int argc, char** argv);

/// Draws a pose on a BGR frame, coloured by link id: with `model`, each link's
/// reference box mapped by its pose; the joint chain (root link centre -> joint ->
/// joint -> tip); link centres with their ids; joints as filled circles; tips as
/// filled squares; and the frame, state and confidence in the top-left corner.
void draw_pose(const PoseRecord& pose, const Model* model, cv::Mat* bgr);

/// Writes "no pose" in the top-left corner, the only pixels it changes.
void draw_no_pose(cv::Mat* bgr);

}  // namespace mn::tools
