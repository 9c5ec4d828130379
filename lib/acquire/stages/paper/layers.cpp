// SPDX-License-Identifier: Apache-2.0
// Forward layers, backward layers and combine layers: the layered EM against the N_F
// frames after the reference and before it (paper Sect. 3.1), and the two passes'
// labels intersected (Sect. 3.3). Beyond the paper, the backward pass is seeded by the
// forward one, and before the intersection its layers are renumbered to match and
// layers that are one region are merged.
#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "acquire/stages/state.h"

namespace mn::acquire::stages {
namespace {

// Two layers whose motions carry the smaller's pixels within this many times the merge
// tolerance of each other are compared by how well each explains those pixels.
constexpr double kPhotometricReach = 3.0;
// The smaller layer is a duplicate when the larger's motion explains its pixels within
// this ratio of its own motion's cost plus this slack (squared gray levels, Huber).
constexpr double kDuplicateCostRatio = 1.25;
constexpr double kDuplicateCostSlack = 8.0;

// The two passes start from the same hypotheses, but EM may let a region end up in
// a different layer in each (two hypotheses competing for one limb). Give every
// backward layer the index of the forward layer it overlaps most, when that is mutual.
void match_backward_layers(const cv::Mat& fwd, int K, cv::Mat* bwd) {
  std::vector<std::vector<int>> overlap(K, std::vector<int>(K, 0));
  for (int y = 0; y < fwd.rows; ++y)
    for (int x = 0; x < fwd.cols; ++x) {
      const int a = fwd.at<int>(y, x), b = bwd->at<int>(y, x);
      if (a >= 0 && b >= 0) ++overlap[a][b];
    }
  std::vector<int> map(K);
  for (int b = 0; b < K; ++b) {
    int best_a = b;
    for (int a = 0; a < K; ++a)
      if (overlap[a][b] > overlap[best_a][b]) best_a = a;
    int best_b_for_a = b;
    for (int b2 = 0; b2 < K; ++b2)
      if (overlap[best_a][b2] > overlap[best_a][best_b_for_a]) best_b_for_a = b2;
    map[b] = overlap[best_a][b] > 0 && best_b_for_a == b ? best_a : b;
  }
  for (int y = 0; y < bwd->rows; ++y)
    for (int x = 0; x < bwd->cols; ++x) {
      int& l = bwd->at<int>(y, x);
      if (l >= 0) l = map[l];
    }
}

// Mean squared residual I_0(x) - I_f(M_f(x)) over points and pass frames, a robust
// (Huber) one so that occlusion does not decide.
double photometric_cost(const FrameWindow& w, int ref, const std::vector<int>& frames,
                        const std::vector<Affine2>& motion, const std::vector<Vec2>& pts) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const cv::Mat& img = w.gray[frames[f]];
    for (const Vec2& p : pts) {
      const Vec2 q = motion[f].apply(p);
      float v;
      if (!sample_bilinear_as<std::uint8_t>(img, q.x, q.y, &v)) continue;
      const double r = std::fabs(w.gray[ref].at<std::uint8_t>(static_cast<int>(p.y), static_cast<int>(p.x)) - v);
      sum += r <= 10.0 ? r * r : 10.0 * (2 * r - 10.0);
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

// Layers that are one region (two hypotheses for the background, say) are merged,
// the smaller into the larger, in both passes' labels before they are combined, so
// that the passes do not disagree about which duplicate a pixel belongs to. The
// smaller layer is a duplicate when the larger one's motion carries its pixels where
// its own motion does, or explains them (almost) as well: an untextured patch fits
// any motion, and a layer that exists only there is no region of its own.
void merge_equal_layers(const FrameWindow& w, int ref, const LayerPass& fwd, const LayerPass& bwd, double tol_px,
                        cv::Mat* la, cv::Mat* lb) {
  const int K = static_cast<int>(fwd.motion.size());
  std::vector<std::vector<Vec2>> pts(K);
  for (int y = 0; y < la->rows; y += 3)
    for (int x = 0; x < la->cols; x += 3) {
      const int a = la->at<int>(y, x), b = lb->at<int>(y, x);
      if (a >= 0) pts[a].push_back({double(x), double(y)});
      if (b >= 0 && b != a) pts[b].push_back({double(x), double(y)});
    }
  std::vector<int> into(K);
  for (int k = 0; k < K; ++k) into[k] = k;
  // Largest first, so that every layer is compared with the big ones it may belong to.
  std::vector<int> order(K);
  for (int k = 0; k < K; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return pts[a].size() > pts[b].size(); });
  for (int ia = 0; ia < K; ++ia)
    for (int ib = ia + 1; ib < K; ++ib) {
      const int keep = order[ia], gone = order[ib];
      if (into[keep] != keep || into[gone] != gone || pts[keep].empty() || pts[gone].empty()) continue;
      const double apart = std::max(motion_disagreement(fwd.motion[keep], fwd.motion[gone], pts[gone]),
                                    motion_disagreement(bwd.motion[keep], bwd.motion[gone], pts[gone]));
      bool same = apart <= tol_px;
      // The photometric test only for motions that are close anyway: a plain sleeve
      // explains itself almost as well under a wrong motion, yet it moves.
      if (!same && apart <= kPhotometricReach * tol_px) {
        const double own = photometric_cost(w, ref, fwd.frames, fwd.motion[gone], pts[gone]) +
                           photometric_cost(w, ref, bwd.frames, bwd.motion[gone], pts[gone]);
        const double other = photometric_cost(w, ref, fwd.frames, fwd.motion[keep], pts[gone]) +
                             photometric_cost(w, ref, bwd.frames, bwd.motion[keep], pts[gone]);
        same = other <= kDuplicateCostRatio * own + kDuplicateCostSlack;
      }
      if (same) {
        into[gone] = keep;
        pts[keep].insert(pts[keep].end(), pts[gone].begin(), pts[gone].end());
        pts[gone].clear();
      }
    }
  for (cv::Mat* m : {la, lb})
    for (int y = 0; y < m->rows; ++y)
      for (int x = 0; x < m->cols; ++x) {
        int& l = m->at<int>(y, x);
        if (l >= 0) l = into[l];
      }
}

// The hypotheses' motions to one pass's frames: [begin, begin + N_F) of each.
std::vector<std::vector<Affine2>> pass_init(const AcquireState& s, int begin) {
  std::vector<std::vector<Affine2>> init(s.K);
  for (int k = 0; k < s.K; ++k) init[k].assign(s.hyp[k].begin() + begin, s.hyp[k].begin() + begin + s.nf);
  return init;
}

}  // namespace

bool forward_layers(AcquireState& s) {
  s.forward = segment_layers(s.w, s.ref, s.fwd, pass_init(s, 0), s.o.em);
  // The forward pass is kept as its labels and, for seeding the backward pass, its
  // posteriors at the coarsest level (where that pass starts): the full-resolution
  // planes would double the peak memory while the backward pass runs.
  s.fwd_labels = pass_labels(s.forward);
  cv::Size coarse(s.w.width(), s.w.height());
  for (int l = 1; l < s.o.em.levels; ++l) coarse = {(coarse.width + 1) / 2, (coarse.height + 1) / 2};
  for (const cv::Mat& m : s.forward.lambda) {
    cv::Mat small;
    cv::resize(m, small, coarse, 0, 0, cv::INTER_AREA);
    s.seed_lambda.push_back(small);
  }
  s.forward.lambda.clear();
  return true;
}

bool backward_layers(AcquireState& s) {
  // The backward pass starts from the forward posteriors: the same region keeps the
  // same layer, and only what occlusion changes moves.
  s.backward = segment_layers(s.w, s.ref, s.bwd, pass_init(s, s.nf), s.o.em, &s.seed_lambda);
  s.bwd_labels = pass_labels(s.backward);
  s.backward.lambda.clear();
  s.seed_lambda.clear();
  return true;
}

bool combine_layers(AcquireState& s) {
  const cv::Mat fwd_raw = s.fwd_labels.clone(), bwd_raw = s.bwd_labels.clone();  // for the trace
  match_backward_layers(s.fwd_labels, s.K, &s.bwd_labels);
  merge_equal_layers(s.w, s.ref, s.forward, s.backward, s.o.hypotheses.global_merge_px, &s.fwd_labels, &s.bwd_labels);
  s.r.labels = combine_labels(s.fwd_labels, s.bwd_labels);
  if (s.o.trace)
    for (int k = -1; k < s.K; ++k)
      tracef(s.o.trace, "layer %d: %d px forward, %d backward, %d after merging and intersecting; sigma %.1f / %.1f", k,
             cv::countNonZero(fwd_raw == k), cv::countNonZero(bwd_raw == k), cv::countNonZero(s.r.labels == k),
             k >= 0 ? s.forward.sigma[k] : 0.0, k >= 0 ? s.backward.sigma[k] : 0.0);
  s.unassigned = s.r.labels < 0;
  // The EM's motions seed the link motions at the pass frames; the track clusters'
  // cannot, since layers no longer correspond to clusters.
  s.layer_motions.resize(s.K);
  for (int k = 0; k < s.K; ++k) {
    MotionTrack& m = s.layer_motions[k];
    m.motion.assign(s.T, Affine2::identity());
    m.valid.assign(s.T, false);
    for (int i = 0; i < s.nf; ++i) {
      m.motion[s.fwd[i]] = s.forward.motion[k][i];
      m.motion[s.bwd[i]] = s.backward.motion[k][i];
      m.valid[s.fwd[i]] = m.valid[s.bwd[i]] = true;
    }
  }
  return true;
}

}  // namespace mn::acquire::stages
