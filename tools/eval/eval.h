// SPDX-License-Identifier: Apache-2.0
// The paper's Table 1: how far the model's joints are from the ground truth, at the
// model's reference frame and over every frame that has a pose.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "common/ground_truth.h"
#include "eval/pose_log.h"
#include "model/model.h"

namespace mn::tools {

struct JointScore {
  std::string name;               // ground-truth joint name
  int model_joint = -1;           // index into Model::joints, -1 when not found
  double dx = 0.0, dy = 0.0;      // estimate - truth at the reference frame
  double ref_px = 0.0;            // Delta(t = ref) = |(dx, dy)|
  std::optional<double> mean_px;  // Mean(Delta) over frames with a pose for this joint
  int frames = 0;                 // how many frames that mean is over
};

struct EvalReport {
  int reference_frame = 0;
  int found = 0;                        // ground-truth joints matched by a model joint
  int expected = 0;                     // ground-truth joints
  int spurious = 0;                     // model joints matched to no ground-truth joint
  std::optional<double> ref_mean_px;    // mean ref_px over found joints
  std::optional<double> track_mean_px;  // mean over found joints of mean_px; empty without poses
  std::vector<JointScore> joints;       // one per ground-truth joint, in gt order
};

/// Matches model joints to ground-truth joints at the model's reference frame with an
/// optimal assignment gated at `gate_px`, then scores them; `poses` (may be null)
/// adds Mean(Delta). Throws std::runtime_error when the three do not belong together
/// (different image sizes, reference or pose frames outside the sequence).
EvalReport evaluate(const GroundTruth& gt, const Model& model, const std::vector<PoseRecord>* poses,
                    double gate_px = 30.0);

/// One JSON object with the keys of docs/design.md, "CLI" (`marionette eval --json`).
std::string report_to_json(const EvalReport& r);
/// The human-readable table, laid out like the paper's Table 1.
std::string report_to_table(const EvalReport& r);

}  // namespace mn::tools
