// SPDX-License-Identifier: Apache-2.0
// Links from the final layers (paper Sect. 3.3): the connected components of each layer
// (the paper: its largest alone), their tight boxes, RGBA textures (alpha = support),
// and their motions over the whole window re-estimated with the supports fixed.
#pragma once

#include <opencv2/core.hpp>
#include <vector>

#include "acquire/joints.h"
#include "acquire/registration.h"
#include "acquire/window.h"
#include "model/model.h"

namespace mn::acquire {

/// A link holding at most this share of the picture is a limb (a moving part), not the
/// background: the stages that treat limbs alone (colour and hinge candidates, setting
/// aside, dropping, rewalking, adopting orphans) tell the two apart by it.
inline constexpr double kMaxLimbShare = 0.1;

struct Link {
  int layer = -1;      // the EM layer it came from
  cv::Mat mask;        // CV_8U, full reference image, 255 on the support
  BoxI bbox;           // tight box of the support
  LinkShape shape;     // moments of the support (Eq. 19)
  cv::Mat texture;     // CV_8UC4 R G B A over bbox, alpha = 255 on the support
  MotionTrack motion;  // over every frame of the window
};

/// Fills a link's box, moments (Eq. 19) and RGBA texture from its mask.
void describe_link(const cv::Mat& ref_rgb, Link* l);

/// One link per connected component (4-connected) of a layer that covers at least
/// `min_area` pixels, a layer's largest first; `labels` is CV_32S with layer ids (-1 =
/// outlier). The paper keeps each layer's largest component only (see links.cpp).
std::vector<Link> extract_links(const cv::Mat& labels, int layer_count, const cv::Mat& ref_rgb, int min_area);

/// The links with each support's rim of `inset_px` pixels taken off (an elliptical
/// erosion), for estimating their motions from their insides alone. A rim pixel mixes
/// the link with what lay beside it in the reference frame (background, or the other
/// link at a joint), which moves differently, so registration on the whole support is
/// pulled by a few tenths of a pixel; at a joint that turns little that moves the joint
/// by pixels. A support with too little inside (less than half its pixels, or fewer
/// than `min_area`) keeps its rim. Only the masks change; 0 returns the links as they are.
std::vector<Link> inset_supports(const std::vector<Link>& links, int inset_px, int min_area);

/// Links that moved as one rigid body over the whole window (the larger's motion
/// carries the smaller's support within `tol_px` in every frame valid in both, and in at
/// least half the frames) are one link: a flat head that EM gave its own layer, say.
/// `links` must be sorted largest first; the larger keeps its motion. Returns how many
/// links were merged away.
int merge_rigid_links(const cv::Mat& ref_rgb, double tol_px, std::vector<Link>* links);

struct LinkMotionOptions {
  int levels = 2;           // coarse-to-fine levels per frame
  int max_pixels = 12000;   // support pixels used per registration (an even subsample beyond this)
  double max_rms = 0.0;     // a frame is valid when its RMS residual is below this (0: 3.5 x the link's median)
  double min_inside = 0.6;  // ... and at least this share of the support lands inside the frame (see below)
  RegistrationOptions registration;
  /// Register on pyramids of only the part of each frame the links can reach
  /// (reachable_region) instead of the whole frame, which saves much of the split stage's
  /// time. Off, each frame's whole pyramid is built (the results differ in the last digits).
  bool crop_to_reach = true;
};

/// How far (level-0 px) a registration may end up from its predicted motion and still
/// sample the frame it lands in: with LinkMotionOptions::crop_to_reach,
/// estimate_link_motions registers on pyramids of only the part of each frame within
/// this of the links' predicted supports.
constexpr int kReachPx = 40;

/// That part of a frame of size `frame`: the boxes (reference frame) of the supports
/// carried by their predicted motions, grown by kReachPx plus what the filters of a
/// `levels`-level pyramid reach, with corners on multiples of 2^(levels-1) so that each
/// level of the crop's pyramid is a crop of the frame's. The whole frame when that is
/// over half of it (a background link), when no box is non-empty, or when the region
/// is thinner than two pixels of the coarsest level.
cv::Rect reachable_region(const std::vector<cv::Rect2d>& boxes, const std::vector<Affine2>& predicted, cv::Size frame,
                          int levels);

/// Re-estimates every link's motion for every frame of the window with its support
/// fixed, walking outwards from the reference frame; `init[link.layer]` (may be empty or
/// partly invalid) seeds frames where the track clusters or the EM knew the motion, so
/// links of one layer share their seed. With crop_to_reach, a support that lands beyond
/// kReachPx of its predicted place counts as outside the frame (RegistrationResult::inside).
/// A link given a pin (pins[i].parent set) is registered as a similarity that holds the
/// pin where its parent's motion carries it (MotionModel::kPinnedSimilarity), and is
/// valid only in frames where that motion is.
struct LinkPin {
  Vec2 point;                           // reference-frame pixels: the joint to the parent
  const MotionTrack* parent = nullptr;  // nullptr: the link is not pinned
};
void estimate_link_motions(const FrameWindow& w, int ref, const std::vector<MotionTrack>& init,
                           const LinkMotionOptions& o, std::vector<Link>* links, const std::vector<LinkPin>& pins = {});

}  // namespace mn::acquire
