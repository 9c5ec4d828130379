// SPDX-License-Identifier: Apache-2.0
// Model acquisition end to end (paper Sect. 3-4): feature tracks -> track clusters ->
// layered EM (forward and backward) -> links -> links split where they are not rigid
// over the whole window -> joints -> kinematic tree -> model.
// When it cannot succeed it says why, as a reason the daemon can show the user.
#pragma once

#include <functional>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "acquire/features.h"
#include "acquire/joints.h"
#include "acquire/layers.h"
#include "acquire/link_split.h"
#include "acquire/links.h"
#include "acquire/motion_hypotheses.h"
#include "acquire/motion_rewalk.h"
#include "acquire/pinned_joints.h"
#include "acquire/support_refine.h"
#include "acquire/trace.h"
#include "acquire/track_cluster.h"
#include "acquire/tree.h"
#include "acquire/window.h"
#include "model/model.h"

namespace mn::acquire {

/// Why acquisition failed, for the user ("move your elbows") and for tests.
enum class Failure {
  kNone = 0,
  kTooFewFrames,      // fewer frames than the motion segmentation needs
  kFramesDiffer,      // frames of different sizes or types
  kTooDark,           // the window is (nearly) black
  kSaturated,         // the window is (nearly) white
  kNoMotion,          // identical frames: nothing moved at all
  kTooFewTracks,      // too little texture to track
  kNoRelativeMotion,  // everything moved as one: no second region to separate
  kNoJoints,          // regions found, but no two of them share a joint
  kCount
};
const char* failure_str(Failure f);

struct AcquireOptions {
  int reference = -1;             // window position of I_0; -1: frame 10 (the paper's), or the middle of a short window
  int layers = 0;                 // K; 0 = choose from the data ("--layers auto")
  int nf = 4;                     // N_F frames on each side for the motion segmentation
  int track_half_span = 4;        // feature tracks over [ref - span, ref + span]
  int hypothesis_span = 4;        // dense-flow hypotheses over [ref - span, ref + span]; 8 measured worse
  double min_link_area = 0.0015;  // smallest link, as a fraction of the image
  double rigid_merge_px = 1.0;    // links whose motions agree this well over the whole window are one
  double split_merge_px = 2.5;    // ... and after the split stage, whose new parts have rougher motions
  FeatureOptions features;
  ClusterOptions clusters;
  HypothesisOptions hypotheses;
  LayerOptions em;
  LinkMotionOptions link_motion;
  SplitOptions split;
  RefineOptions refine;
  // Before the joints, each limb's motion walked again from the EM's frames alone on its
  // final support, kept where it explains the support better (motion_rewalk.h). On the
  // scene matrix it took noisy upper-body seed 2's right shoulder and elbow from 14.5 and
  // 10.5 px to 2.1 and 3.6 px, the mean over the 83 joints from 0.57 to 0.33 px, and
  // changed no other case by more than 0.2 px.
  RewalkOptions rewalk;
  JointParams joint;
  // Each pair's joint is also found from the links' similarity motions, and the more
  // confident of the two kept (registration.h, MotionModel: a plain limb's affine
  // motion takes shear and stretch from the noise, which moves its joints).
  bool similarity_joints = true;
  // The similarity motions are estimated on the supports less their rim of this many
  // pixels (inset_supports: rim pixels mix a link with its neighbours). On the scene
  // matrix it took upper-body seed 4 (clean) from 0.39 to 0.04 px mean joint error and
  // noisy seed 4's left elbow from 2.98 to 0.75 px; 3 px was worse (same-sleeve seed 3
  // 6.4 px), and 0 is the supports as they are.
  int joint_support_inset_px = 2;
  TreeParams tree;
  // Once the tree is known, a middle link (an upper arm) is registered again held at its
  // joint to its parent, and its joints below estimated again from that motion
  // (pinned_joints.h).
  PinnedJointOptions pinned_joints;
  /// Called with one line on each decision worth knowing when a result surprises
  /// (hypotheses, layer sizes, why a link was or was not split); may be empty.
  TraceFn trace;
  /// Called with a stage name and the overall fraction done (0..1); may be empty.
  std::function<void(const char* stage, double done)> progress;
};

struct AcquireResult {
  Failure failure = Failure::kNone;
  std::string reason;                      // a sentence for the user when failure != kNone
  Model model;                             // links (ids 0..n-1, largest first) and joints
  std::vector<cv::Mat> textures;           // per model link, CV_8UC4 R G B A
  std::vector<Link> links;                 // with masks and motions over the window
  std::vector<JointCandidate> candidates;  // every pair, for diagnostics
  cv::Mat labels;                          // final layer labels at the reference frame (CV_32S, -1 outlier)
  int tracks = 0;                          // feature tracks that survived
  int clusters = 0;                        // motion clusters found in them
  double seconds = 0.0;
  bool ok() const { return failure == Failure::kNone; }
};

/// The window position of the reference frame I_0 that acquire_model() uses for a
/// window of `window_frames` frames. It is the only frame whose colour any stage reads
/// (the EM's colour term, link colours and textures, colour parts), so a caller that
/// keeps frames compactly needs RGB for this one alone (window.h).
int reference_position(const AcquireOptions& o, int window_frames);

/// Learns the model of the window's subject. Never throws for bad video: the result
/// carries the failure and its reason. w.rgb[t] may be empty except at
/// reference_position(o, w.size()).
AcquireResult acquire_model(const FrameWindow& w, const AcquireOptions& o);

}  // namespace mn::acquire
