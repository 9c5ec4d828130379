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

namespace mn::acquire {

struct RefineOptions {
  int frame_step = 3;         // every this many frames of the window are compared
  double cap = 48.0;          // gray levels: a frame's residual counts at most this much
  double margin = 2.0;        // mean gray levels per frame by which another link must be better
  double adopt_below = 10.0;  // an unassigned pixel joins the best link when it explains it this well
  int smooth_px = 5;          // box over which residuals are averaged
  double grow = 0.25;         // each link competes within its box grown by this fraction (+ 8 px)
  // refine <-> re-estimate rounds (0: off). The second lets a limb whose motion changed
  // with what was set aside (below) take what that motion now explains: same-sleeve
  // seed 3's left shoulder was 4.22 px off after one round, 0.02 after two.
  int rounds = 2;
  // A moving link's pixel (of a link of at most adopt_max_link_share) is set aside, held
  // by no link, when its own motion explains it over set_aside_ratio times the median
  // over the link's support, and over set_aside_floor gray levels per frame, and no other
  // link does clearly better. Such a pixel is background that the limb covers and
  // uncovers as it moves, which neither motion explains, handed to the limb by the
  // smoothness prior or a split: kept, it held the limb's affine motion back (same-sleeve
  // seed 3's upper arm carried a triangle of the tile below it and turned about a point
  // 8 px below the shoulder, so the shoulder end of its sleeve stayed with the
  // background and the shoulder was pruned). 0 turns it off.
  double set_aside_ratio = 3.0;
  double set_aside_floor = 12.0;
  // A limb (a link of at most adopt_max_link_share) whose own motion explains its support
  // over drop_ratio times worse than the limbs' median, and over drop_floor gray levels
  // per frame, is dropped (drop_unexplained_limbs): a piece of background a limb sweeps
  // over, split off because no motion explains it, made a spurious joint (arm seed 3 and
  // zoom seed 3: 8.0 and 6.9 against the limbs' 1.2; the true limbs of the scene matrix
  // are within 1.44 times the median). 0 turns it off.
  double drop_ratio = 2.5;
  double drop_floor = 4.0;
  // A link is part of a larger neighbour when the neighbour's motion explains its pixels
  // within this ratio (and slack, gray levels per frame) of its own motion.
  double explained_ratio = 1.1;
  double explained_slack = 1.0;
  // ... and whose support comes within this many pixels of the link's: pieces of one
  // forearm a few outlier pixels apart were never compared when they had to come within
  // 3 px, and gave sway seed 1 a spurious elbow once its registrations were perturbed
  // by ~0.01 px (the issue notes). The merged support may then have a gap (as
  // merge_rigid_links' may): a later refinement round keeps each link's largest piece.
  int merge_reach_px = 15;
  // After the joints, the pixels no link holds are adopted only by links of at most this
  // share of the picture (the moving parts, not the background): the background's
  // orphans lie beside the limbs, where they sweep, and with them in its template the
  // tracker took 5 frames longer to find the arms after a blank (upper-body, frames
  // 150-159 blanked: elbows 0.95 / 1.25 px after it without them, 4.02 / 3.55 with).
  double adopt_max_link_share = 0.1;
  TraceFn trace;  // each merge test's figures; may be empty
};

/// Re-assigns the pixels of `links` (and the unassigned pixels in `unassigned`, CV_8U,
/// may be empty) between the links, sets aside the pixels no link explains (see
/// set_aside_ratio), then re-estimates the motions. Links left with less
/// than half of `min_area` are dropped, and a link a larger neighbour's motion explains as well
/// as its own is merged into it. Returns how many pixels changed link.
long refine_link_supports(const FrameWindow& w, int ref, int min_area, const RefineOptions& o,
                          const LinkMotionOptions& motion_options, const cv::Mat& unassigned, std::vector<Link>* links);

/// Drops the limbs that their own motions explain far worse than the others (see
/// drop_ratio); needs at least three limbs. Their pixels are then held by no link. Returns
/// how many were dropped.
int drop_unexplained_limbs(const FrameWindow& w, int ref, const RefineOptions& o, std::vector<Link>* links);

/// The last word on the supports, once the joints are estimated: each pixel that no link
/// holds goes to the link whose motion explains it best over the window (judged as the
/// refinement judges), when that link explains it within adopt_below and is no larger
/// than adopt_max_link_share of the picture, and each link keeps its largest piece; the
/// motions are left as they are. EM's fragments too small for a link of their own (a
/// forearm's fast tip, say) and the edge bands that the forward and backward passes
/// disagreed on are then part of the link they belong to, and the texture the tracker
/// matches is the whole of it. Nothing when o.rounds is 0 (refinement off). Returns how
/// many pixels were adopted.
long adopt_orphan_pixels(const FrameWindow& w, int ref, const RefineOptions& o, std::vector<Link>* links);

}  // namespace mn::acquire
