// SPDX-License-Identifier: Apache-2.0
// Splitting links that are not rigid over the whole window (beyond the paper).
//
// The layered EM sees only the N_F frames on each side of the reference. A part that
// happens to move with its neighbour there (an upper arm at the turn of its swing, an
// elbow that is not bending just then) lands in the neighbour's layer, and the joint
// between them is lost. Over the whole calibration window the two do move apart, and
// the link's fixed-support motion then leaves that part unexplained. This stage looks
// for such parts in every link: pixels the link's motion fails in many frames of the
// window, grouped into regions; a region becomes a link of its own when its own motion,
// estimated over the window like any link's, explains it far better and really differs
// from the link's. The pixels are then shared out between the two by which motion
// explains them, smoothed so that untextured pixels follow their neighbours.
#pragma once

#include <functional>
#include <vector>

#include "acquire/colour_parts.h"
#include "acquire/hinge_parts.h"
#include "acquire/links.h"
#include "acquire/trace.h"
#include "acquire/window.h"
#include "acquire/window_residuals.h"

namespace mn::acquire {

struct SplitOptions {
  bool enabled = true;                 // the split stage (the hinge pass has its own flag, HingeSplitOptions)
  int frame_step = kCompareFrameStep;  // every this many frames of the window are compared
  double min_residual = 24.0;          // gray levels: a pixel fails a frame beyond max(this, 3 x the link's median)
  double min_fail_fraction = 0.3;      // ... and a part fails at least this share of the compared frames
  double max_cost_ratio = 0.6;         // the part's own motion must cut its residual cost to this fraction
  bool judge_above_noise = true;       // ... of what lies above the window's noise floor
  double max_noise_share = 0.8;        // ... taken as at most this share of the part's own cost
  double min_apart_px = 3.0;           // ... and carry it this far (px) from where the link's motion does, somewhere
  double max_step_px = 15.0;           // a part's centre moves at most this far (px) from frame to frame
  double max_area_change = 3.0;        // ... and its area changes by at most this factor (a zoom of +-40%)
  int rounds = 3;                      // motion <-> support alternations per candidate part
  double min_gain = 0.5;               // gray levels per frame by which the part's motion must explain a pixel better
  int smooth_px = 11;                  // side (px) of the box averaging the evidence when sharing pixels out
  bool colour_candidates = true;       // also try the link's one-colour regions (colour_parts.h)
  // The colour and hinge candidates are tried only on links of at most this share of the picture (limbs).
  double max_limb_share = kMaxLimbShare;
  ColourPartOptions colour;
  // A failing region whose own motion is lost (it mixes a limb with what swept over the
  // link, and the motion estimated on the mixture explains neither) is tried again as
  // its one-colour pieces, on any link: the limb's cloth is usually one of them.
  bool colour_retry = true;
  int retry_reach_px = 15;  // ... with the link's pixels this close (px) to it
  // A piece picked by colour (on the background, among many) must cut its cost to this
  // fraction, not max_cost_ratio: a mixed piece at the torso's edge passes the looser one.
  double retry_max_cost_ratio = 0.3;
  // Which candidates a call offers; the stages set them: the split stage offers all but
  // the hinges, the hinge pass (HingeSplitOptions) the hinges alone.
  bool hinge_candidates = true;  // the far ends of a long limb's support (hinge_parts.h)
  HingePartOptions hinge;
  bool hinges_only = false;  // offer only the hinge candidates
  int max_splits = 6;        // in all, per call: a guard against runaway splitting of a noisy window
  TraceFn trace;             // why each candidate part was taken or not; may be empty
};

/// The hinge pass: once the supports are refined (a limb's support whole, even a whole
/// arm in a zooming window, of which EM and the split stage saw a piece), the limbs are
/// split again with their hinge candidates alone (SplitOptions' other knobs apply), and
/// the supports refined again when a limb was split.
struct HingeSplitOptions {
  bool enabled = true;  // the hinge pass
};

/// Splits the links of `links` (motions already estimated over the window) whose
/// support holds a part that moves differently; new links are appended with layer -1
/// and both motions re-estimated. `min_area` is the smallest link (pixels).
///
/// `unassigned` (CV_8U, may be empty) holds the pixels EM gave no layer (its outliers):
/// it is searched the same way, as a region that stays still, so that a part EM could
/// not place (a limb too slow near the reference to be told from the background, yet
/// too fast to be the background's) still becomes a link when it moves over the window.
/// Returns the number of links added.
int split_nonrigid_links(const FrameWindow& w, int ref, int min_area, const SplitOptions& o,
                         const LinkMotionOptions& motion_options, const cv::Mat& unassigned, std::vector<Link>* links);

}  // namespace mn::acquire
