// SPDX-License-Identifier: Apache-2.0
// Joint candidates between pairs of links (paper Sect. 4, Eq. 12-21): where two links'
// motions share a fixed point, how well they share it, and how plausible that point is.
//
// Every link is described by its motion over the window (MotionTrack, reference frame to
// frame t) and by the shape of its support mask in the reference frame (LinkShape). All
// positions are reference-frame image coordinates in pixels, with pixel (col, row) centred
// at (x = col, y = row) as in OpenCV.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "acquire/window.h"
#include "core/geometry.h"

namespace mn::acquire {

/// First and second central moments of a link's support in the reference frame: mu_i and
/// Sigma_i of Eq. 19 (and of the shape term, Eq. 5). The covariance is that of the pixel
/// centres (divided by the pixel count, not count - 1), in px^2; area is the pixel count.
struct LinkShape {
  Vec2 mean;
  double cxx = 0.0, cxy = 0.0, cyy = 0.0;
  double area = 0.0;
};

/// The moments of a single-channel mask whose nonzero pixels are the support (normally
/// CV_8U). An empty mask gives area 0 and zero moments.
LinkShape shape_from_mask(const cv::Mat& mask);

/// Each pixel is a unit square, so the support seen as an area rather than as a set of
/// centres has covariance Sigma + (1/12) I (the variance of a uniform unit interval). We
/// add that term before inverting: it is the smallest honest regulariser, it makes a one
/// pixel wide or single-pixel support invertible, and it changes a real link's s by far
/// less than the segmentation noise does.
inline constexpr double kPixelFootprintVariance = 1.0 / 12.0;

/// s_i(x) of Eq. 19: half the squared Mahalanobis distance of x from the support, using
/// Sigma + kPixelFootprintVariance * I. +infinity for an empty support (area 0): no
/// joint can lie on a link that has no pixels.
double mahalanobis_half(const LinkShape& shape, Vec2 x);

/// The paper's manually chosen constants (Sect. 4) and the solvability guards.
struct JointOptions {
  /// Rate of the exponential prior on the coincidence d (Eq. 18), in 1/px: each pixel of
  /// average coincidence error costs a_d in log confidence. The paper writes "1.5 pixel".
  double a_d = 1.5;
  /// Rate of the exponential prior on s_i + s_j (Eq. 20); s is dimensionless.
  double a_s = 1.5;
  /// Fewer frames valid in both tracks than this and the joint is not estimated.
  int min_frames = 3;
  /// The smallest RMS relative rotation (radians) between the links along their least
  /// moving direction, i.e. sqrt of the smallest eigenvalue of mean_t A_ijᵀA_ij; below it
  /// the links have not moved relative to each other in a way that pins a fixed point.
  /// 1e-4 rad moves a point 300 px away by 0.03 px: invisible in any video.
  double min_relative_rotation = 1e-4;
  /// The least relative motion (JointCandidate::relative_motion_px) of a solvable pair, in
  /// px: a pair that turned the smaller link's pixels less than this has not moved apart
  /// enough to place a joint, while a true joint turns them by several pixels.
  double min_relative_px = 2.0;
  /// Rounds of leaving out the frames whose coincidence error at x* exceeds
  /// max(outlier_factor x the median frame's, min_outlier_px) and solving Eq. 16-17 again,
  /// as long as min_inlier_share of the frames (and min_frames) remain; 0: every frame counts.
  int outlier_rounds = 3;
  /// A frame is an outlier beyond this many times the median frame's coincidence error.
  double outlier_factor = 3.0;
  /// ... and beyond this floor (px), low enough that a limb which slid by a few pixels
  /// along a plain sleeve in some frames has those frames set aside.
  double min_outlier_px = 3.0;
  /// The share of the frames that must remain inliers: a true joint keeps most of its
  /// frames, a background patch paired with the background it lies on fewer.
  double min_inlier_share = 2.0 / 3.0;
};

/// A possible joint between links a and b.
struct JointCandidate {
  int a = -1, b = -1;
  /// x*_ab of Eq. 16, reference-frame pixels (the same point whichever order a, b).
  Vec2 position;
  /// d_ab of Eq. 17: RMS distance, in px, between where the two links carry the joint.
  double coincidence_px = 0.0;
  /// s_a(x*) and s_b(x*) of Eq. 19.
  double s_a = 0.0, s_b = 0.0;
  /// log c_ab of Eq. 21 (natural log); -infinity when not solvable or when a support is
  /// empty (s = +infinity).
  double log_confidence = 0.0;
  /// Frames valid in both tracks (the reference frame too).
  int frames = 0;
  /// How far the smaller link's pixels moved about the joint relative to the other link,
  /// RMS over its support and the frames used, in px: the relative rotation that Eq. 16
  /// rests on, seen where it is measured.
  double relative_motion_px = 0.0;
  /// Of those, the frames Eq. 16-17 used: the rest were outliers (JointOptions::outlier_rounds).
  int inlier_frames = 0;
  /// False when the links never moved relative to each other enough to fix a joint
  /// (min_relative_rotation, min_relative_px), or when too few frames were valid in
  /// both; position and coincidence are then 0.
  bool solvable = false;
};

/// Eq. 16-21 for links a and b (the ids are copied into the result; ma/sa belong to a).
JointCandidate estimate_joint(int a, int b, const MotionTrack& ma, const MotionTrack& mb, const LinkShape& sa,
                              const LinkShape& sb, const JointOptions& params);

/// estimate_joint for every unordered pair a < b, in the order (0,1), (0,2), ... (1,2), ...
/// tracks[i] and shapes[i] describe link i; only the first min(tracks, shapes) links are
/// used when the two lists differ in length.
std::vector<JointCandidate> all_joint_candidates(const std::vector<MotionTrack>& tracks,
                                                 const std::vector<LinkShape>& shapes, const JointOptions& params);

}  // namespace mn::acquire
