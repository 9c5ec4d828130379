// SPDX-License-Identifier: Apache-2.0
// Refining every link's support against the whole window (beyond the paper).
//
// The layers come from +-N_F frames, where a slow limb and the background next to it
// explain a pixel almost equally well, and a noisy picture lets the smoothness prior
// carry a limb's label over a patch of background (or the background's into a plain
// sleeve). Once every link has a motion over the whole window, the question can be
// asked again over many frames: each pixel near a link goes to the link whose motion
// explains it best on average (residuals averaged over a small box, so that flat pixels
// follow their textured neighbours), but only by a clear margin, so that pixels no
// motion can tell apart keep their label. The links' motions are then re-estimated on
// the new supports.
#pragma once

#include <functional>
#include <vector>

#include "acquire/links.h"
#include "acquire/trace.h"
#include "acquire/window.h"
#include "acquire/window_residuals.h"

namespace mn::acquire {

struct RefineOptions {
  bool enabled = true;  // reassign pixels between links over the window (the refine stage)
  // Reassign <-> re-estimate rounds: a second lets a limb take what its changed motion explains.
  int rounds = 2;
  int frame_step = kCompareFrameStep;  // every this many frames of the window are compared
  double cap = kResidualCap;           // gray levels: a frame's residual counts at most this much
  double margin = 2.0;                 // gray levels per frame by which another link must explain a pixel better
  double adopt_below = 10.0;           // gray levels per frame: an unassigned pixel joins a link explaining it so well
  int smooth_px = 5;                   // side (px) of the box over which residuals are averaged
  double grow = 0.25;                  // each link competes within its box grown by this share of its size (+ 8 px)
  double max_limb_share = kMaxLimbShare;  // links of at most this share of the picture are limbs (see below)
  // A limb's pixel is set aside, held by no link, when its own motion explains it over
  // set_aside_ratio times the median over the limb's support, and over set_aside_floor
  // gray levels per frame, and no other link does clearly better. Such a pixel is
  // background that the limb covers and uncovers as it moves, which neither motion
  // explains, handed to the limb by the smoothness prior or a split: kept, it holds the
  // limb's affine motion back, enough to turn it about a wrong point. 0 turns it off.
  double set_aside_ratio = 3.0;   // times the limb's median cost
  double set_aside_floor = 12.0;  // gray levels per frame
  TraceFn trace;                  // each round's and each merge test's figures; may be empty
};

/// A link that a larger neighbour's motion explains (about) as well as its own over the
/// whole window is part of that neighbour, and merged into it (merge_explained_links).
struct ExplainedMergeOptions {
  bool enabled = true;           // the merge stage (and the merge after the hinge pass)
  double explained_ratio = 1.1;  // the neighbour's cost on the link's pixels over the link's own, at most
  double explained_slack = 1.0;  // ... plus this many gray levels per frame
  // Px: only a neighbour whose support comes this close is compared. Pieces of one limb a
  // few outlier pixels apart must still meet; the merged support may then have a gap (as
  // merge_rigid_links' may), and a later refinement round keeps each link's largest piece.
  int merge_reach_px = 15;
};

/// A limb whose own motion explains its support far worse than the other limbs' do is
/// dropped (drop_unexplained_limbs): a piece of background a limb swept over, split off
/// because no motion explains it, would make a spurious joint.
struct LimbDropOptions {
  bool enabled = true;  // the drop stage
  double ratio = 2.5;   // dropped over this many times the limbs' median cost ...
  double floor = 4.0;   // ... and over this many gray levels per frame
};

/// After the joints, the pixels no link holds are adopted by the limbs whose motions
/// explain them (adopt_orphan_pixels), so that the texture the tracker matches is a
/// limb's whole support.
struct OrphanAdoptOptions {
  bool enabled = true;  // the adoption stage
};

/// Re-assigns the pixels of `links` (and the unassigned pixels in `unassigned`, CV_8U,
/// may be empty) between the links, sets aside the pixels no link explains (see
/// set_aside_ratio), then re-estimates the motions, o.rounds times or until nothing moves.
/// Links left with less than half of `min_area` are dropped. Returns how many pixels
/// changed link.
long refine_link_supports(const FrameWindow& w, int ref, int min_area, const RefineOptions& o,
                          const LinkMotionOptions& motion_options, const cv::Mat& unassigned, std::vector<Link>* links);

/// Merges each link that a larger neighbour's motion explains as well as its own into
/// that neighbour (smallest first), the merged link's motion re-estimated; `judge` gives
/// the compared frames, the residual cap and the trace. Returns how many links were merged away.
int merge_explained_links(const FrameWindow& w, int ref, const ExplainedMergeOptions& o, const RefineOptions& judge,
                          const LinkMotionOptions& motion_options, std::vector<Link>* links);

/// Drops the limbs that their own motions explain far worse than the others (see
/// LimbDropOptions); needs at least three limbs. Their pixels are then held by no link.
/// `judge` gives the compared frames, the residual cap, the limb share and the trace.
/// Returns how many were dropped.
int drop_unexplained_limbs(const FrameWindow& w, int ref, const LimbDropOptions& o, const RefineOptions& judge,
                           std::vector<Link>* links);

/// The last word on the supports, once the joints are estimated: each pixel that no link
/// holds goes to the link whose motion explains it best over the window (judged as the
/// refinement `judge` judges), when that link explains it within adopt_below and is a
/// limb (max_limb_share), and each link keeps its largest piece; the motions are left as
/// they are. EM's fragments too small for a link of their own (a forearm's fast tip, say)
/// and the edge bands that the forward and backward passes disagreed on are then part of
/// the link they belong to. Only limbs adopt: the background's orphans lie beside the
/// limbs, where they sweep, and in its template they would slow the tracker's recovery
/// after a blank. Returns how many pixels were adopted.
long adopt_orphan_pixels(const FrameWindow& w, int ref, const RefineOptions& judge, std::vector<Link>* links);

}  // namespace mn::acquire
