// SPDX-License-Identifier: Apache-2.0
// The limbs' motions walked afresh on their final supports, before the joints (beyond
// the paper).
//
// A link's motion over the window is first walked out from the EM's frames (their
// motions at the reference +- N_F, constant velocity beyond). Every later stage that
// changes a support (the split, the refinement, the hinges) re-registers the link
// seeded by its previous motion in every frame, which keeps results stable but also
// keeps a slip: a registration that slid along a plain sleeve while the support was
// still wrong stays slid on the corrected support, and so do the joints it carries. Here
// each limb is walked again from the EM's frames alone, and keeps whichever of the two
// motions explains its support better over the window.
#pragma once

#include <vector>

#include "acquire/links.h"
#include "acquire/trace.h"
#include "acquire/window.h"
#include "acquire/window_residuals.h"

namespace mn::acquire {

struct RewalkOptions {
  bool enabled = true;  // the rewalk stage
  // Links holding more of the picture than this (the background) keep their motion:
  // their supports are large and well textured, and their walk is the costliest.
  double max_limb_share = kMaxLimbShare;
  int frame_step = kCompareFrameStep;  // every this many frames of the window are compared
  double cap = kResidualCap;           // gray levels: a frame's residual counts at most this much
};

/// Walks each limb of `links` afresh from its motion at the frames within `nf` of `ref`
/// (estimate_link_motions seeded there only) and keeps the new motion when it is valid
/// in as many frames as the old one and its mean truncated residual over the support,
/// per compared frame (at least 4, valid in both), is lower than the old one's. Masks
/// are not touched. Returns how many links took the new walk.
int rewalk_link_motions(const FrameWindow& w, int ref, int nf, const RewalkOptions& o,
                        const LinkMotionOptions& motion_options, std::vector<Link>* links, const TraceFn& trace = {});

}  // namespace mn::acquire
