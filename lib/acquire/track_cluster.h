// SPDX-License-Identifier: Apache-2.0
// Grouping feature tracks into rigidly moving regions (paper Sect. 3.2, Eq. 11) and
// the least-squares affine motion of each group, which bootstraps the layered EM.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "acquire/window.h"
#include "core/geometry.h"

namespace mn::acquire {

/// Eq. 11: sum_t (|a_t - b_t| - mean_t |a_t - b_t|)^2 + alpha sum_{t<T-1} |v_a^t - v_b^t|^2,
/// with v^t = y^{t+1} - y^t. Small when two tracks keep their distance and velocity,
/// i.e. move with one rigid region. Throws std::invalid_argument if the lengths differ.
double eq11_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double alpha);

/// The affine map minimising sum_i w_i |A from_i + t - to_i|^2. Nothing when fewer than
/// three points have positive weight, the points (so weighted) are collinear or
/// coincide, or the sizes differ. Weights must be >= 0; null means all 1.
std::optional<Affine2> fit_affine(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                                  const std::vector<double>* weights = nullptr);

struct ClusterOptions {
  // Weight of the velocity term of Eq. 11. 1 weighs a 1 px/frame velocity difference
  // like a 1 px change of relative distance, which is what KLT noise gives both.
  double alpha = 1.0;

  // Sequential RANSAC of multi-frame affine motions. A track is an inlier of a motion
  // when its prediction misses it by at most this at EVERY frame (px): above KLT noise
  // (~0.1-0.3 px) plus drift over ~8 frames, below a limb's motion relative to its parent.
  double ransac_tol_px = 1.5;
  int ransac_iterations = 400;  // hypotheses per extracted motion
  // Probability that a hypothesis's 2nd and 3rd tracks are drawn among the
  // `neighbours` nearest (at the reference frame) remaining tracks of the 1st instead
  // of anywhere: limbs are small, so three random tracks rarely lie on one.
  double local_sampling = 0.7;  // that probability
  int neighbours = 20;          // tracks: how many nearest ones local sampling draws from
  // A triple whose reference-frame triangle is smaller than this (px^2) is too
  // degenerate to define an affine map and is resampled.
  double min_triangle_area = 20.0;
  // Motions are extracted until fewer tracks than this remain unexplained; clusters
  // smaller than this are dissolved (a limb needs a few tracks to give its motion).
  int min_cluster_size = 8;  // tracks
  int max_clusters = 16;     // motions extracted at most
  uint64_t seed = 1;         // of the RANSAC's random draws

  // Two motions whose predictions differ by at most this anywhere on the union of
  // their supports, at every frame (px), are one motion and get merged.
  double merge_tol_px = 1.0;

  // Eq. 11 refinement. A track may join a cluster whose motion predicts it within
  // refine_gate_px at every frame and whose nearest member (at the reference frame)
  // is within max_member_gap_px; among those it joins the one whose eq11_members
  // nearest members are, on average, closest to it by Eq. 11. Tracks with no such
  // cluster are outliers (-1). Why the gates: Eq. 11 is not rotation invariant (its
  // velocity term grows with distance on a turning limb), so on its own it hands a
  // track near a limb's pivot to any far region that happens to move at the same
  // speed; and a whole-cluster mean would hand everything to the biggest cluster.
  int refine_iterations = 5;        // reassignment sweeps
  int eq11_members = 12;            // nearest members a track is compared with by Eq. 11
  double refine_gate_px = 3.0;      // px: the cluster's motion predicts the track this well at every frame
  double max_member_gap_px = 60.0;  // px: the cluster's nearest member at the reference frame is this close
};

struct TrackClusters {
  std::vector<int> label;  // per track: cluster index, or -1 for an outlier
  int k = 0;               // number of clusters
  // Per cluster, over frames [t0, t1] of the TrackSet, indexed by t - t0 (identity at
  // ref): the least-squares affine motion of its members.
  std::vector<MotionTrack> motion;
  std::vector<int> sizes;  // members per cluster; clusters are sorted by size, largest first
};

/// Groups tracks by motion. k = 0 chooses the number of clusters from the data
/// (sequential RANSAC, then merging of equal motions); k > 0 asks for exactly k:
/// while there are more, the two clusters with the most alike motions are merged. If
/// the data hold fewer than k distinct motions the result has fewer (result.k < k);
/// nothing is split artificially, and the caller decides what that means.
/// Deterministic for a given options.seed. Motions of clusters whose members are
/// collinear fall back to a pure translation per frame.
TrackClusters cluster_tracks(const TrackSet& tracks, int k, const ClusterOptions& o = {});

/// The largest prediction difference (px) between two motions over `support`
/// (reference-frame points) and all frames; what merging and "most alike" use.
double motion_difference(const MotionTrack& a, const MotionTrack& b, const std::vector<Vec2>& support);

}  // namespace mn::acquire
