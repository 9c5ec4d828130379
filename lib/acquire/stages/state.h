// SPDX-License-Identifier: Apache-2.0
// What the acquisition stages share: the window and options they read, what each
// leaves for the stages after it, and the result being built. acquire.cpp lists the
// stages and runs them in order; paper/ holds the paper's stages, added/ the ones
// beyond it (lib/acquire/README.md).
#pragma once

#include <chrono>
#include <string>
#include <vector>

#include "acquire/acquire.h"

namespace mn::acquire::stages {

struct AcquireState {
  AcquireState(const FrameWindow& window, const AcquireOptions& options);

  const FrameWindow& w;
  const AcquireOptions& o;
  const std::chrono::steady_clock::time_point start;
  const int nf;   // N_F, at least 1
  const int T;    // frames in the window
  const int ref;  // the reference frame's window position
  AcquireResult r;

  // Feature tracks over [t0, t1] and their clusters, with each cluster's motion over the window.
  int t0 = 0, t1 = 0;
  TrackSet tracks;
  TrackClusters clusters;
  std::vector<MotionTrack> cluster_motions;
  // The forward and backward passes' frames, both passes' (forward first), and the K
  // layer hypotheses, each a motion to every frame of pass_frames.
  std::vector<int> fwd, bwd, pass_frames;
  std::vector<std::vector<Affine2>> hyp;
  int K = 0;
  // The two EM passes (their posteriors dropped) and their labels; the forward posteriors
  // at the coarsest level seed the backward pass.
  LayerPass forward, backward;
  cv::Mat fwd_labels, bwd_labels;
  std::vector<cv::Mat> seed_lambda;
  // Per layer, the EM's motions at the pass frames; the pixels EM gave no layer.
  std::vector<MotionTrack> layer_motions;
  cv::Mat unassigned;
  int min_area = 0;  // the least link (pixels)
  long moved = 0;    // pixels the last refinement moved between links
  // The links' motions and shapes for the joints, their insides with similarity motions
  // (empty unless the similarity joints ran), and the kinematic tree.
  std::vector<MotionTrack> motions;
  std::vector<LinkShape> shapes;
  std::vector<Link> insides;
  KinematicTree tree;

  /// Records why acquisition failed; returns false, which stops the stages.
  bool fail(Failure f, std::string why);
  /// Links largest first, and those moving alike within split_merge_px merged: what a
  /// split or a refinement leaves is tidied so (a new part may be a piece of a link EM
  /// did find, whose motion it shares up to the small part's less certain estimate).
  void tidy();
  /// o.split and o.refine, tracing to o.trace unless they have a trace of their own.
  SplitOptions split_options() const;
  RefineOptions refine_options() const;
};

/// Links largest first (the background first, and the larger of two rigid pieces keeps
/// its motion when they merge); stable, so that equal areas keep their order.
void sort_largest_first(std::vector<Link>* links);

// The stages, in the order acquire.cpp runs them. Each returns false when acquisition
// failed (s.r says why) and true to go on.
bool check_window(AcquireState& s);
bool track_features(AcquireState& s);
bool cluster_tracks(AcquireState& s);
bool motion_hypotheses(AcquireState& s);
bool forward_layers(AcquireState& s);
bool backward_layers(AcquireState& s);
bool combine_layers(AcquireState& s);
bool extract_links(AcquireState& s);
bool split_links(AcquireState& s);
bool refine_supports(AcquireState& s);
bool merge_explained(AcquireState& s);
bool tidy_refined_links(AcquireState& s);
bool hinge_split(AcquireState& s);
bool drop_limbs(AcquireState& s);
bool require_two_links(AcquireState& s);
bool rewalk_motions(AcquireState& s);
bool affine_joints(AcquireState& s);
bool similarity_joints(AcquireState& s);
bool kinematic_tree(AcquireState& s);
bool pinned_joints(AcquireState& s);
bool adopt_orphans(AcquireState& s);
bool assemble_model(AcquireState& s);
bool require_joints(AcquireState& s);

}  // namespace mn::acquire::stages
