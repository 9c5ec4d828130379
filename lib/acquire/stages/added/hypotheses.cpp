// SPDX-License-Identifier: Apache-2.0
// Motion hypotheses (beyond the paper, which seeds EM from the track clusters alone):
// split-and-merge regions of the dense flow, then every track cluster whose motion none
// of them explains on its tracks, so that the number of layers comes from the data (the
// paper's future work) and two small distant limbs are not one global affine motion.
#include <algorithm>
#include <opencv2/imgproc.hpp>

#include "acquire/stages/state.h"
#include "kernels/warp_kernels.h"

namespace mn::acquire::stages {
namespace {

// The track clusters may add at most this many hypotheses beyond HypothesisOptions::max_hypotheses.
constexpr int kMaxExtraClusterHypotheses = 4;

// The forward pass's frames ref + 1 .. ref + N_F, the backward pass's ref - 1 .. ref - N_F,
// and both (forward first).
void choose_pass_frames(AcquireState& s) {
  for (int i = 1; i <= s.nf; ++i) {
    s.fwd.push_back(s.ref + i);
    s.bwd.push_back(s.ref - i);
  }
  s.pass_frames = s.fwd;
  s.pass_frames.insert(s.pass_frames.end(), s.bwd.begin(), s.bwd.end());
}

// The regions may be found over a longer span than the EM uses (a slow upper arm moves
// little in +-N_F frames); each keeps its motions to the pass frames.
void dense_flow_hypotheses(AcquireState& s) {
  std::vector<int> hyp_frames = s.pass_frames;
  for (int i = s.nf + 1; i <= s.o.hypothesis_span; ++i)
    for (int f : {s.ref + i, s.ref - i})
      if (f >= 0 && f < s.T) hyp_frames.push_back(f);
  for (const MotionHypothesis& h : acquire::motion_hypotheses(s.w, s.ref, hyp_frames, s.o.hypotheses)) {
    s.hyp.emplace_back(h.motion.begin(), h.motion.begin() + static_cast<long>(s.pass_frames.size()));
    const cv::Moments mo = cv::moments(h.support, true);
    const Vec2 c{mo.m10 / std::max(1.0, mo.m00), mo.m01 / std::max(1.0, mo.m00)};
    const Vec2 d = h.motion[s.nf - 1].apply(c) - c;
    tracef(s.o.trace, "hypothesis %zu: area %.0f centre (%.0f, %.0f) moves (%.2f, %.2f) px by frame +%d",
           s.hyp.size() - 1, h.area, c.x, c.y, d.x, d.y, s.nf);
  }
}

void cluster_hypotheses(AcquireState& s) {
  for (int k = 0; k < s.clusters.k; ++k) {
    std::vector<Vec2> members;
    for (int i = 0; i < s.tracks.size(); ++i)
      if (s.clusters.label[i] == k) members.push_back(s.tracks.at_ref(i));
    std::vector<Affine2> m;
    for (int f : s.pass_frames) m.push_back(s.cluster_motions[k].motion[f]);
    const bool explained = std::any_of(s.hyp.begin(), s.hyp.end(), [&](const std::vector<Affine2>& h) {
      return motion_disagreement(h, m, members) <= s.o.hypotheses.global_merge_px;
    });
    if (!explained && static_cast<int>(s.hyp.size()) < s.o.hypotheses.max_hypotheses + kMaxExtraClusterHypotheses)
      s.hyp.push_back(m);
  }
}

}  // namespace

bool motion_hypotheses(AcquireState& s) {
  choose_pass_frames(s);
  dense_flow_hypotheses(s);
  cluster_hypotheses(s);
  if (s.o.layers > 0 && static_cast<int>(s.hyp.size()) > s.o.layers) s.hyp.resize(s.o.layers);
  // The mean-field kernel holds a pixel's labels on the stack (the outliers are one more).
  if (static_cast<int>(s.hyp.size()) > kernels::kMaxLabels - 1) s.hyp.resize(kernels::kMaxLabels - 1);
  if (s.hyp.size() < 2)
    return s.fail(Failure::kNoRelativeMotion, "everything moved as one region: move your arms relative to your body");
  s.K = static_cast<int>(s.hyp.size());
  tracef(s.o.trace, "%d layer hypotheses (%d track clusters)", s.K, s.clusters.k);
  return true;
}

}  // namespace mn::acquire::stages
