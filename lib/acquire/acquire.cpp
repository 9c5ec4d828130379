// SPDX-License-Identifier: Apache-2.0
// The acquisition pipeline: its stages in order (see acquire.h), run over one shared
// state (stages/state.h).
#include "acquire/acquire.h"

#include <algorithm>

#include "acquire/stages/state.h"

namespace mn::acquire {

const char* failure_str(Failure f) {
  switch (f) {
    case Failure::kNone: return "ok";
    case Failure::kTooFewFrames: return "too few frames";
    case Failure::kFramesDiffer: return "frames differ in size";
    case Failure::kTooDark: return "frames too dark";
    case Failure::kSaturated: return "frames saturated";
    case Failure::kNoMotion: return "nothing moved";
    case Failure::kTooFewTracks: return "too few tracks";
    case Failure::kNoRelativeMotion: return "not enough relative motion";
    case Failure::kNoJoints: return "no joints found";
    case Failure::kCount: break;
  }
  return "unknown failure";
}

namespace {

using stages::AcquireState;

// One stage: its name (as acquire.h and README.md list it), the progress it reports as it
// starts (none when null; the daemon and the CLI show these), whether it runs (always
// when null), and what it does (false: acquisition failed, s.r says why).
struct Stage {
  const char* name;
  const char* progress;
  double done;
  bool (*enabled)(const AcquireOptions& o);
  bool (*run)(AcquireState& s);
};

// The stages, in the order they run.
const Stage kStages[] = {
    {"check window", nullptr, 0.0, nullptr, stages::check_window},
    {"track features", "tracking features", 0.0, nullptr, stages::track_features},
    {"cluster tracks", "clustering tracks", 0.15, nullptr, stages::cluster_tracks},
    {"motion hypotheses", "motion hypotheses", 0.2, nullptr, stages::motion_hypotheses},
    {"forward layers", "segmenting layers (forward)", 0.25, nullptr, stages::forward_layers},
    {"backward layers", "segmenting layers (backward)", 0.45, nullptr, stages::backward_layers},
    {"combine layers", nullptr, 0.0, nullptr, stages::combine_layers},
    {"extract links", "extracting links", 0.65, nullptr, stages::extract_links},
    {"split links", "splitting links", 0.8, [](const AcquireOptions& o) { return o.split.enabled; },
     stages::split_links},
    {"refine supports", "refining supports", 0.85, [](const AcquireOptions& o) { return o.refine.enabled; },
     stages::refine_supports},
    {"merge explained", nullptr, 0.0, [](const AcquireOptions& o) { return o.merge_explained.enabled; },
     stages::merge_explained},
    {"tidy refined links", nullptr, 0.0, nullptr, stages::tidy_refined_links},
    {"hinge split", nullptr, 0.0, [](const AcquireOptions& o) { return o.hinges.enabled; }, stages::hinge_split},
    {"drop limbs", nullptr, 0.0, [](const AcquireOptions& o) { return o.drop_limbs.enabled; }, stages::drop_limbs},
    {"require two links", nullptr, 0.0, nullptr, stages::require_two_links},
    {"rewalk motions", nullptr, 0.0, [](const AcquireOptions& o) { return o.rewalk.enabled; }, stages::rewalk_motions},
    {"affine joints", "estimating joints", 0.9, nullptr, stages::affine_joints},
    {"similarity joints", nullptr, 0.0, [](const AcquireOptions& o) { return o.similarity_joints.enabled; },
     stages::similarity_joints},
    {"kinematic tree", nullptr, 0.0, nullptr, stages::kinematic_tree},
    {"pinned joints", nullptr, 0.0, [](const AcquireOptions& o) { return o.pinned_joints.enabled; },
     stages::pinned_joints},
    {"adopt orphans", nullptr, 0.0, [](const AcquireOptions& o) { return o.adopt_orphans.enabled; },
     stages::adopt_orphans},
    {"assemble model", nullptr, 0.0, nullptr, stages::assemble_model},
    {"require joints", "done", 1.0, nullptr, stages::require_joints},
};

// The paper's reference frame I_0 (Sect. 3), as a window position.
constexpr int kPaperReference = 10;

}  // namespace

int reference_position(const AcquireOptions& o, int window_frames) {
  const int nf = std::max(1, o.nf);
  const int ref = o.reference >= 0 ? o.reference : std::min(kPaperReference, window_frames / 2);
  return std::max(nf, std::min(ref, window_frames - 1 - nf));  // (a window too short is refused anyway)
}

AcquireResult acquire_model(const FrameWindow& w, const AcquireOptions& o) {
  AcquireState s(w, o);
  for (const Stage& stage : kStages) {
    // A stage switched off still reports its progress, so that the steps stay the same.
    if (stage.progress && o.progress) o.progress(stage.progress, stage.done);
    if (stage.enabled && !stage.enabled(o)) continue;
    s.r.stages.emplace_back(stage.name);
    if (!stage.run(s)) break;
  }
  return std::move(s.r);
}

}  // namespace mn::acquire
