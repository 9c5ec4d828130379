// SPDX-License-Identifier: Apache-2.0
// Similarity joints, pinned joints and adopt orphans (beyond the paper): joints also from
// motions that a plain sleeve's noise cannot shear, joints below the first re-estimated
// with their middle link held at the joint above, and the pixels no link holds given to
// the limbs whose motions explain them.
#include "acquire/stages/state.h"

namespace mn::acquire::stages {

bool similarity_joints(AcquireState& s) {
  // The supports' insides (their rims mix in what lay beside them) under the 4-parameter
  // model, started from the affine motions; per pair the more confident candidate decides.
  s.insides = inset_supports(s.r.links, s.o.similarity_joints.inset_px, s.min_area);
  LinkMotionOptions so = s.o.link_motion;
  so.registration.model = MotionModel::kSimilarity;
  estimate_link_motions(s.w, s.ref, s.motions, so, &s.insides);
  std::vector<MotionTrack> similar_motions;
  for (const Link& l : s.insides) similar_motions.push_back(l.motion);
  const std::vector<JointCandidate> alt = all_joint_candidates(similar_motions, s.shapes, s.o.joint);
  std::vector<JointCandidate>& c = s.r.candidates;
  for (std::size_t i = 0; i < alt.size(); ++i)
    if (alt[i].solvable && (!c[i].solvable || alt[i].log_confidence > c[i].log_confidence)) {
      tracef(s.o.trace, "joint %d-%d from similarities: d %.2f px (affine %.2f)", alt[i].a, alt[i].b,
             alt[i].coincidence_px, c[i].coincidence_px);
      c[i] = alt[i];
    }
  return true;
}

bool pinned_joints(AcquireState& s) {
  const int rejoined = pin_and_rejoin(s.w, s.ref, s.r.links, s.insides, s.o.link_motion, s.o.joint, s.o.tree,
                                      s.o.pinned_joints, &s.tree, s.o.trace);
  tracef(s.o.trace, "%d joints taken from links held at their parents' joints", rejoined);
  return true;
}

bool adopt_orphans(AcquireState& s) {
  // The joints are settled; what the tracker will match is each link's whole support.
  const long adopted = adopt_orphan_pixels(s.w, s.ref, s.refine_options(), &s.r.links);
  tracef(s.o.trace, "%ld pixels no link held were adopted", adopted);
  return true;
}

}  // namespace mn::acquire::stages
