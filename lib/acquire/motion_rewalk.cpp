// SPDX-License-Identifier: Apache-2.0
// Walking the limbs' motions afresh on their final supports (see motion_rewalk.h).
#include "acquire/motion_rewalk.h"

#include <algorithm>
#include <cstdlib>

#include "acquire/window_residuals.h"

namespace mn::acquire {

int rewalk_link_motions(const FrameWindow& w, int ref, int nf, const RewalkOptions& o,
                        const LinkMotionOptions& motion_options, std::vector<Link>* links, const TraceFn& trace) {
  if (!o.enabled) return 0;
  const int T = w.size();
  const double picture = static_cast<double>(w.gray[ref].total());
  // The limbs, each seeded by its own motion at the EM's frames (estimate_link_motions
  // reads a link's seed through its `layer`).
  std::vector<int> limbs;
  std::vector<Link> fresh;
  std::vector<MotionTrack> seeds;
  for (int i = 0; i < static_cast<int>(links->size()); ++i) {
    const Link& l = (*links)[i];
    if (l.shape.area > o.max_limb_share * picture) continue;
    MotionTrack seed = l.motion;
    for (int t = 0; t < T; ++t)
      if (std::abs(t - ref) > nf) seed.valid[t] = false;
    Link copy = l;
    copy.layer = static_cast<int>(seeds.size());
    seeds.push_back(std::move(seed));
    fresh.push_back(std::move(copy));
    limbs.push_back(i);
  }
  if (limbs.empty()) return 0;
  estimate_link_motions(w, ref, seeds, motion_options, &fresh);
  // A walk that lost the limb in some frames is marked invalid there, which would take
  // those frames out of a comparison over the frames valid in both: it must keep at
  // least as many valid frames as the motion it replaces.
  const auto valid_frames = [](const MotionTrack& m) { return std::count(m.valid.begin(), m.valid.end(), true); };
  int taken = 0;
  for (std::size_t k = 0; k < limbs.size(); ++k) {
    Link& l = (*links)[limbs[k]];
    const MotionTrack& walked = fresh[k].motion;
    std::vector<int> frames;
    for (int t = 0; t < T; t += std::max(1, o.frame_step))
      if (t != ref && l.motion.valid[t] && walked.valid[t]) frames.push_back(t);
    if (frames.size() < 4 || valid_frames(walked) < valid_frames(l.motion)) {
      tracef(trace, "rewalk: link %d (%.0f px) walked afresh is valid in %ld frames, as it was in %ld: kept", limbs[k],
             l.shape.area, static_cast<long>(valid_frames(walked)), static_cast<long>(valid_frames(l.motion)));
      continue;
    }
    const double before = mean_residual(w, ref, l.mask, l.motion, frames, o.cap);
    const double after = mean_residual(w, ref, l.mask, walked, frames, o.cap);
    const bool take = after < before;
    tracef(trace, "rewalk: link %d (%.0f px) costs %.3f as it was, %.3f walked afresh from the EM's frames: %s",
           limbs[k], l.shape.area, before, after, take ? "walked afresh" : "kept");
    if (!take) continue;
    l.motion = walked;
    ++taken;
  }
  return taken;
}

}  // namespace mn::acquire
