// SPDX-License-Identifier: Apache-2.0
// The stages between the links and the joints, all beyond the paper: EM saw only the
// +-N_F frames, and over the whole window a link may hold parts that move apart (split
// links, hinge split), pixels another link's motion explains better (refine supports),
// or be a piece of a link EM did find (merge explained) or of no limb at all (drop
// limbs); last, each limb's motion is walked afresh on its final support.
#include "acquire/stages/state.h"

namespace mn::acquire::stages {

bool split_links(AcquireState& s) {
  // A part that moved with its neighbour in EM's frames (or that EM could not place at
  // all) may move on its own over the window. The hinge candidates wait for the hinge
  // pass, when a limb's support is whole.
  SplitOptions first = s.split_options();
  first.hinge_candidates = false;
  if (split_nonrigid_links(s.w, s.ref, s.min_area, first, s.o.link_motion, s.unassigned, &s.r.links) > 0) s.tidy();
  return true;
}

bool refine_supports(AcquireState& s) {
  // Every link now has a motion over the whole window: its pixels are judged again by it.
  s.moved = refine_link_supports(s.w, s.ref, s.min_area, s.refine_options(), s.o.link_motion, s.unassigned, &s.r.links);
  return true;
}

bool merge_explained(AcquireState& s) {
  merge_explained_links(s.w, s.ref, s.o.merge_explained, s.refine_options(), s.o.link_motion, &s.r.links);
  return true;
}

bool tidy_refined_links(AcquireState& s) {
  tracef(s.o.trace, "refinement moved %ld pixels between links", s.moved);
  if (s.moved > 0) s.tidy();
  return true;
}

bool hinge_split(AcquireState& s) {
  // Limbs, their supports now whole (even a whole arm in a zooming window, of which EM
  // and the split stage saw a piece), are offered their hinges.
  SplitOptions hinges = s.split_options();
  hinges.hinge_candidates = true;
  hinges.hinges_only = true;
  if (split_nonrigid_links(s.w, s.ref, s.min_area, hinges, s.o.link_motion, cv::Mat(), &s.r.links) == 0) return true;
  s.tidy();
  // The new limbs' supports refined and merged as the stages above do, each as switched.
  s.moved = 0;
  if (s.o.refine.enabled) refine_supports(s);
  if (s.o.merge_explained.enabled) merge_explained(s);
  if (s.moved > 0) s.tidy();
  return true;
}

bool drop_limbs(AcquireState& s) {
  // A piece of background a limb swept over, which no motion explains, is no limb.
  drop_unexplained_limbs(s.w, s.ref, s.o.drop_limbs, s.refine_options(), &s.r.links);
  return true;
}

bool require_two_links(AcquireState& s) {
  if (s.r.links.size() < 2)
    return s.fail(Failure::kNoRelativeMotion,
                  "fewer than two regions moved differently: move your arms relative to your body");
  return true;
}

bool rewalk_motions(AcquireState& s) {
  // The supports are final: each limb's motion walked afresh from the EM's frames, in
  // case a slip from an earlier support was carried through the re-estimations.
  const int rewalked = rewalk_link_motions(s.w, s.ref, s.nf, s.o.rewalk, s.o.link_motion, &s.r.links, s.o.trace);
  tracef(s.o.trace, "%d limbs took their motions walked afresh", rewalked);
  return true;
}

}  // namespace mn::acquire::stages
