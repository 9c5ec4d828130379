// SPDX-License-Identifier: Apache-2.0
// Model acquisition end to end (paper Sect. 3-4). The stages, in the order they run
// (the table in acquire.cpp; lib/acquire/README.md says what each reads and writes):
//    1. check window          refuse a window no segmentation can use, with a reason
//    2. track features        KLT tracks through the reference frame (Sect. 3.2)
//    3. cluster tracks        Eq. 11 groups of tracks and their affine motions (Sect. 3.2)
//    4. motion hypotheses     dense-flow regions, plus clusters none of them explains
//    5. forward layers        layered EM against the frames after the reference (Sect. 3.1)
//    6. backward layers       the same against the frames before it, seeded by the forward pass
//    7. combine layers        both passes' layers matched, duplicates merged, intersected (Sect. 3.3)
//    8. extract links         components of the layers, motions over the window (Sect. 3.3)
//    9. split links           parts that move apart over the window become links    [split]
//   10. refine supports       pixels re-judged against every link's motion          [refine]
//   11. merge explained       a link a neighbour's motion explains joins it         [merge_explained]
//   12. tidy refined links    links sorted, rigidly moving pieces merged
//   13. hinge split           limbs, their supports whole, split at their hinges     [hinges]
//   14. drop limbs            limbs that no motion explains are dropped              [drop_limbs]
//   15. require two links     at least two regions that move apart
//   16. rewalk motions        limbs' motions walked afresh on the final supports     [rewalk]
//   17. affine joints         Eq. 12-21 for every pair of links (Sect. 4)
//   18. similarity joints     the same from the insides' similarity motions          [similarity_joints]
//   19. kinematic tree        maximum spanning tree, pruned (Sect. 4)
//   20. pinned joints         joints below the first, middle links held at the joint [pinned_joints]
//   21. adopt orphans         pixels no link holds go to the limb that explains them [adopt_orphans]
//   22. assemble model        links, parents, textures and joints
//   23. require joints        at least one joint
// A stage in brackets is switched off by that AcquireOptions member's `enabled`; the
// others are the model's backbone. When acquisition cannot succeed it says why, as a
// reason the daemon can show the user.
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

/// The similarity-joints stage: each pair's joint is also found from the links' similarity
/// motions on their insides, and the more confident of the two kept (registration.h,
/// MotionModel: a plain limb's affine motion takes shear and stretch from the noise, which
/// moves its joints). Neither wins everywhere, hence both.
struct SimilarityJointOptions {
  bool enabled = true;  // the similarity-joints stage
  // The similarity motions are estimated on the supports less their rim of this many
  // pixels (inset_supports: rim pixels mix a link with its neighbours); 0 is the supports
  // as they are.
  int inset_px = 2;
};

struct AcquireOptions {
  int reference = -1;             // window position of I_0; -1: frame 10 (the paper's), or the middle of a short window
  int layers = 0;                 // K, the number of layers; 0 = choose from the data ("--layers auto")
  int nf = 4;                     // N_F, frames on each side of the reference for the motion segmentation
  int track_half_span = 4;        // frames: feature tracks over [ref - span, ref + span]
  int hypothesis_span = 4;        // frames: dense-flow hypotheses over [ref - span, ref + span] (at least N_F)
  double min_link_area = 0.0015;  // smallest link, as a fraction of the image
  double rigid_merge_px = 1.0;    // px: links whose motions agree this well over the whole window are one
  double split_merge_px = 2.5;    // px: ... after the split and refinement, whose new parts have rougher motions
  FeatureOptions features;        // track features
  ClusterOptions clusters;        // cluster tracks
  HypothesisOptions hypotheses;   // motion hypotheses
  LayerOptions em;                // forward and backward layers
  LinkMotionOptions link_motion;  // every registration of a link over the window
  SplitOptions split;             // split links (and the hinge pass's other knobs)
  RefineOptions refine;           // refine supports (its judging also drops limbs and adopts orphans)
  ExplainedMergeOptions merge_explained;     // merge explained
  HingeSplitOptions hinges;                  // hinge split
  LimbDropOptions drop_limbs;                // drop limbs
  RewalkOptions rewalk;                      // rewalk motions
  JointOptions joint;                        // affine, similarity and pinned joints
  SimilarityJointOptions similarity_joints;  // similarity joints
  TreeOptions tree;                          // kinematic tree (and the pinned joints' coincidence limit)
  PinnedJointOptions pinned_joints;          // pinned joints
  OrphanAdoptOptions adopt_orphans;          // adopt orphans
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
  std::vector<std::string> stages;  // the stages that ran, in order, named as README.md lists them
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
