// SPDX-License-Identifier: Apache-2.0
// Splitting links that are not rigid over the whole window (see link_split.h).
#include "acquire/link_split.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <string>

#include "acquire/colour_parts.h"
#include "acquire/motion_hypotheses.h"
#include "acquire/window_residuals.h"

namespace mn::acquire {
namespace {

// The link's typical residual under its own motion (median over a thinned support of
// the per-pixel mean), so that a noisy window does not make every pixel fail.
double typical_residual(const FrameWindow& w, int ref, const Link& link, const std::vector<int>& frames) {
  std::vector<float> per_pixel;
  for (int y = 0; y < link.mask.rows; y += 4)
    for (int x = 0; x < link.mask.cols; x += 4) {
      if (!link.mask.at<std::uint8_t>(y, x)) continue;
      double sum = 0;
      int n = 0;
      for (int t : frames) {
        const Vec2 q = link.motion.motion[t].apply({double(x), double(y)});
        float v;
        if (!sample_bilinear_as<std::uint8_t>(w.gray[t], q.x, q.y, &v)) continue;
        sum += std::fabs(w.gray[ref].at<std::uint8_t>(y, x) - v);
        ++n;
      }
      if (n) per_pixel.push_back(static_cast<float>(sum / n));
    }
  if (per_pixel.empty()) return 0.0;
  std::nth_element(per_pixel.begin(), per_pixel.begin() + per_pixel.size() / 2, per_pixel.end());
  return per_pixel[per_pixel.size() / 2];
}

// A body part's motion is smooth and changes its area only as far as a camera zoom
// does. Where the walk outwards from the reference breaks either rule it ran off
// (onto whatever swept over the part, or out of the picture), and every frame after
// that one, walked from it, is as unreliable: all are marked invalid.
void drop_runaway_frames(int ref, const Vec2& centre, const SplitOptions& o, MotionTrack* m) {
  const int T = static_cast<int>(m->motion.size());
  for (int dir : {+1, -1}) {
    bool broken = false;
    for (int t = ref + dir; t >= 0 && t < T; t += dir) {
      const Affine2& a = m->motion[t];
      const double det = a.a11 * a.a22 - a.a12 * a.a21;
      broken = broken || !(det > 1.0 / o.max_area_change && det < o.max_area_change) ||
               norm(a.apply(centre) - m->motion[t - dir].apply(centre)) > o.max_step_px;
      if (broken) m->valid[t] = false;
    }
  }
}

// The frames of the window a link's motion is compared in: every frame_step-th one it
// is valid in, the reference left out.
std::vector<int> compared_frames(const FrameWindow& w, int ref, const Link& link, const SplitOptions& o) {
  std::vector<int> frames;
  for (int t = 0; t < w.size(); t += std::max(1, o.frame_step))
    if (t != ref && link.motion.valid[t]) frames.push_back(t);
  return frames;
}

// The parts of a link that its motion fails in many of `frames` (at most the three
// largest, each at least half the least link). Texture is sparse, so the failing pixels
// are closed into regions before they are counted.
std::vector<cv::Mat> failing_regions(const FrameWindow& w, int ref, const Link& link, const std::vector<int>& frames,
                                     int min_area, double min_fail_fraction, double tau, double cap) {
  const cv::Rect all(cv::Point(0, 0), link.mask.size());
  const ResidualMaps own = residual_maps(w, ref, link.mask, all, link.motion, frames, tau, cap);
  cv::Mat failing = (own.fails >= min_fail_fraction * cv::max(own.count, 1.0)) & (own.count > 0);
  failing.convertTo(failing, CV_8U);
  failing &= link.mask;
  cv::morphologyEx(failing, failing, cv::MORPH_CLOSE, cv::getStructuringElement(cv::MORPH_ELLIPSE, {9, 9}));
  cv::morphologyEx(failing, failing, cv::MORPH_OPEN, cv::getStructuringElement(cv::MORPH_ELLIPSE, {5, 5}));
  failing &= link.mask;
  cv::Mat cc, stats, centroids;
  const int n = cv::connectedComponentsWithStats(failing, cc, stats, centroids, 4, CV_32S);
  std::vector<int> parts;
  for (int c = 1; c < n; ++c)
    if (stats.at<int>(c, cv::CC_STAT_AREA) >= min_area / 2) parts.push_back(c);
  std::sort(parts.begin(), parts.end(),
            [&](int a, int b) { return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA); });
  if (parts.size() > 3) parts.resize(3);
  std::vector<cv::Mat> masks;
  for (int c : parts) masks.push_back(cc == c);
  return masks;
}

// The candidates: the failing regions, then (on links the size of a limb, not the
// background) the regions of one colour, whose support stays as the colour drew it,
// and the far ends of a long support, whose support the motions then redraw. Last,
// after all of those, the one-colour pieces around each failing region that was lost
// (colour_retry); a link's outcome changes only if one of those is split off.
// Only a colour region keeps its support fixed; only a failing region is retried when
// lost; only a retried piece is held to retry_max_cost_ratio.
enum class Kind { kFailing, kColour, kHinge, kRetried };
struct Candidate {
  cv::Mat mask;
  Kind kind;
};

// One link under examination, and what each of its candidates is measured with.
struct Examined {
  const FrameWindow& w;
  int ref;
  int min_area;
  const SplitOptions& o;
  const LinkMotionOptions& mo;
  const Link& link;
  std::size_t index;  // for the trace
  bool pseudo;        // the still pseudo-link of the unassigned pixels
  const std::vector<int>& frames;
  double tau, cap;  // residual_maps' failing threshold and cap
  double noise_floor;
};

std::vector<Candidate> gather_candidates(const Examined& s, bool limb_sized, bool hinges) {
  const SplitOptions& o = s.o;
  std::vector<Candidate> candidates;
  if (!o.hinges_only)
    for (cv::Mat& m : failing_regions(s.w, s.ref, s.link, s.frames, s.min_area, o.min_fail_fraction, s.tau, s.cap))
      candidates.push_back({m, Kind::kFailing});
  if (o.colour_candidates && limb_sized && !o.hinges_only)
    for (cv::Mat& m : colour_parts(s.w.rgb[s.ref], s.link.mask, s.min_area, o.colour))
      candidates.push_back({m, Kind::kColour});
  if (hinges)
    for (cv::Mat& m : hinge_parts(s.link.mask, s.min_area, o.hinge)) candidates.push_back({m, Kind::kHinge});
  return candidates;
}

// A candidate after the rounds: its support and own motion, and the residuals of both
// motions near it over the compared frames its motion is valid in.
struct Grown {
  cv::Mat part;
  MotionTrack motion;
  std::vector<int> common;
  ResidualMaps under_link, under_part;
  bool lost = false;
  std::string why_lost;  // for the trace
};

// The part's motion over the window, estimated like any link's from `last`, without the
// frames in which the walk ran off.
MotionTrack part_motion(const Examined& s, const cv::Mat& part, const MotionTrack& last) {
  std::vector<Link> one(1);
  one[0].mask = part;
  one[0].layer = 0;
  describe_link(s.w.rgb[s.ref], &one[0]);
  estimate_link_motions(s.w, s.ref, {last}, s.mo, &one);
  MotionTrack pm = one[0].motion;
  drop_runaway_frames(s.ref, one[0].shape.mean, s.o, &pm);
  return pm;
}

// The part's next support: the link's pixels near it shared out by which motion explains
// them better (per compared frame), averaged over a box so that flat pixels follow their
// textured neighbours; the largest piece.
cv::Mat shared_out(const Examined& s, const cv::Rect& roi, const Grown& g, cv::Mat* support_sum) {
  const cv::Mat& mask = s.link.mask;
  cv::Mat gain = cv::Mat::zeros(mask.size(), CV_32F);
  for (int y = roi.y; y < roi.y + roi.height; ++y)
    for (int x = roi.x; x < roi.x + roi.width; ++x) {
      const float na = g.under_link.count.at<float>(y, x), nb = g.under_part.count.at<float>(y, x);
      if (na > 0 && nb > 0)
        gain.at<float>(y, x) = g.under_link.cost.at<float>(y, x) / na - g.under_part.cost.at<float>(y, x) / nb;
    }
  const cv::Size box(s.o.smooth_px, s.o.smooth_px);
  if (support_sum->empty()) {  // the link's, the same for every round of every candidate
    cv::Mat support;
    mask.convertTo(support, CV_32F, 1.0 / 255.0);
    cv::boxFilter(support, *support_sum, CV_32F, box, {-1, -1}, false);
  }
  cv::Mat gain_sum;
  cv::boxFilter(gain, gain_sum, CV_32F, box, {-1, -1}, false);
  cv::Mat moved = cv::Mat::zeros(mask.size(), CV_8U);
  moved(roi).setTo(255, (gain_sum(roi) > s.o.min_gain * (*support_sum)(roi)) & mask(roi));
  return largest_component(moved, &g.part);
}

// Alternates between the part's motion over the window (estimated like any link's)
// and its support (the link's pixels near it that this motion explains better than the
// link's): the failing pixels mix the part with what swept over the link, and the first
// motion is a compromise that the next supports sharpen.
Grown grow_part(const Examined& s, const Candidate& candidate, cv::Mat* support_sum) {
  const int T = s.w.size();
  const Link& link = s.link;
  Grown g;
  g.part = candidate.mask;
  g.motion.motion = link.motion.motion;
  g.motion.valid.assign(T, false);
  for (int t : {s.ref - 1, s.ref + 1})
    if (t >= 0 && t < T) g.motion.valid[t] = link.motion.valid[t];
  for (int round = 0; round < s.o.rounds; ++round) {
    g.motion = part_motion(s, g.part, g.motion);
    g.common.clear();
    for (int t : s.frames)
      if (g.motion.valid[t]) g.common.push_back(t);
    if (g.common.size() < 4) {
      g.why_lost = "round " + std::to_string(round + 1) + ": valid in " + std::to_string(g.common.size()) + " of " +
                   std::to_string(s.frames.size()) + " compared frames";
      g.lost = true;
      break;
    }
    const cv::Rect roi = grown(cv::boundingRect(g.part), 0.5, link.mask.size());
    g.under_link = residual_maps(s.w, s.ref, link.mask, roi, link.motion, g.common, s.tau, s.cap);
    g.under_part = residual_maps(s.w, s.ref, link.mask, roi, g.motion, g.common, s.tau, s.cap);
    if (candidate.kind == Kind::kColour) continue;
    const cv::Mat next = shared_out(s, roi, g, support_sum);
    if (cv::countNonZero(next) < s.min_area / 2) {
      g.why_lost =
          "round " + std::to_string(round + 1) + ": support down to " + std::to_string(cv::countNonZero(next)) + " px";
      g.lost = true;
      break;
    }
    g.part = next;
  }
  return g;
}

// The limb may lie beside a lost failing region rather than in it (a low-contrast cloth
// fails less than the busy background it sweeps over): its surroundings' one-colour
// pieces become candidates too.
void queue_retries(const Examined& s, const Candidate& lost, const Vec2& centre, std::vector<Candidate>* candidates) {
  const cv::Mat around = within_px(lost.mask, s.o.retry_reach_px) & s.link.mask;
  // Pieces of half the least link, as the failing regions: their support is redrawn
  // by the rounds (unlike a colour candidate's), and must reach min_area to split off.
  std::vector<cv::Mat> pieces = colour_parts(s.w.rgb[s.ref], around, s.min_area / 2, s.o.colour);
  if (!pieces.empty())
    tracef(s.o.trace, "split: link %zu part at (%.0f, %.0f): retried as %zu one-colour pieces", s.index, centre.x,
           centre.y, pieces.size());
  for (cv::Mat& m : pieces) candidates->push_back({m, Kind::kRetried});
}

// How far apart the two motions carry the part's (thinned) pixels over its frames.
double apart_px(const Examined& s, const Grown& g) {
  std::vector<Vec2> pts;
  for (int y = 0; y < g.part.rows; y += 3)
    for (int x = 0; x < g.part.cols; x += 3)
      if (g.part.at<std::uint8_t>(y, x)) pts.push_back({double(x), double(y)});
  std::vector<Affine2> ma, mb;
  for (int t : g.common) {
    ma.push_back(s.link.motion.motion[t]);
    mb.push_back(g.motion.motion[t]);
  }
  return motion_disagreement(ma, mb, pts);
}

// Whether the grown part splits off: its motion explains it far better, it moves apart
// from the link, and both it and the rest (`*rest`) are large enough.
bool judge(const Examined& s, const Grown& g, Kind kind, const Vec2& centre, cv::Mat* rest) {
  const SplitOptions& o = s.o;
  const cv::Mat& part = g.part;
  // "Better" is judged above the window's noise floor: no motion explains sensor noise
  // and JPEG blocks, and in a noisy window they would swamp the ratio.
  const double cost_link = cv::mean(g.under_link.cost, part)[0];
  const double cost_part = cv::mean(g.under_part.cost, part)[0];
  // The floor is the best-explained link's, and plain pixels leave less than textured
  // ones; so at most max_noise_share of the part's own cost is taken for noise.
  const double floor = std::min(s.noise_floor * cv::mean(g.under_part.count, part)[0], o.max_noise_share * cost_part);
  const double max_ratio = kind == Kind::kRetried ? o.retry_max_cost_ratio : o.max_cost_ratio;
  if (!(cost_part < cost_link && cost_part - floor <= max_ratio * (cost_link - floor))) {
    tracef(o.trace,
           "split: link %zu part at (%.0f, %.0f) area %d: own motion costs %.1f, the link's %.1f (noise %.1f): no "
           "better",
           s.index, centre.x, centre.y, cv::countNonZero(part), cost_part, cost_link, floor);
    return false;
  }
  const double apart = apart_px(s, g);
  if (apart < o.min_apart_px) {
    tracef(o.trace, "split: link %zu part at (%.0f, %.0f): moves with the link (%.1f px)", s.index, centre.x, centre.y,
           apart);
    return false;
  }
  *rest = largest_component(s.link.mask & ~part, nullptr);
  // The rest of the unassigned pseudo-link is dropped after, so its size does not matter.
  if (cv::countNonZero(part) < s.min_area || (!s.pseudo && cv::countNonZero(*rest) < s.min_area)) {
    tracef(o.trace, "split: link %zu part at (%.0f, %.0f): too small (%d px, rest %d)", s.index, centre.x, centre.y,
           cv::countNonZero(part), cv::countNonZero(*rest));
    return false;
  }
  tracef(o.trace,
         "split: link %zu%s: part at (%.0f, %.0f) area %d, cost %.1f -> %.1f over %zu of %zu compared frames, apart "
         "%.1f px",
         s.index, s.pseudo ? " (unassigned)" : "", centre.x, centre.y, cv::countNonZero(part), cost_link, cost_part,
         g.common.size(), s.frames.size(), apart);
  return true;
}

// Both links with their final supports, their motions re-estimated from the ones
// above (the pseudo-link of unassigned pixels only gives its pixels up); the new one is
// appended with layer -1.
void commit_split(const Examined& s, const Grown& g, const cv::Mat& rest, std::vector<Link>* links) {
  const Link& link = s.link;
  std::vector<Link> two(2);
  two[0].mask = rest;
  two[1].mask = g.part;
  two[0].layer = 0;
  two[1].layer = 1;
  if (s.pseudo) {
    (*links)[s.index].mask = rest;
    two.erase(two.begin());
    describe_link(s.w.rgb[s.ref], &two[0]);
    two[0].layer = 0;
    estimate_link_motions(s.w, s.ref, {g.motion}, s.mo, &two);
  } else {
    for (Link& l : two) describe_link(s.w.rgb[s.ref], &l);
    estimate_link_motions(s.w, s.ref, {link.motion, g.motion}, s.mo, &two);
    two[0].layer = link.layer;
    (*links)[s.index] = std::move(two[0]);
  }
  two.back().layer = -1;
  links->push_back(std::move(two.back()));
}

// Tries to split one part off link `i`; true when it did.
bool split_once(const FrameWindow& w, int ref, int min_area, const SplitOptions& o, const LinkMotionOptions& mo,
                double noise_floor, std::size_t i, bool pseudo, std::vector<Link>* links) {
  const Link& link = (*links)[i];
  const std::vector<int> frames = compared_frames(w, ref, link, o);
  if (frames.size() < 4) return false;
  const bool limb_sized = cv::countNonZero(link.mask) <= o.max_limb_share * link.mask.total();
  const bool hinges = o.hinge_candidates && limb_sized && !pseudo;
  if (o.hinges_only && !hinges) return false;
  const double tau = std::max(o.min_residual, 3.0 * typical_residual(w, ref, link, frames));
  const Examined s{w, ref, min_area, o, mo, link, i, pseudo, frames, tau, 2.0 * tau, noise_floor};
  std::vector<Candidate> candidates = gather_candidates(s, limb_sized, hinges);
  cv::Mat support_sum;  // the link's support summed over the smoothing box, once needed
  // (By index: a lost failing region appends its pieces.)
  for (std::size_t c = 0; c < candidates.size(); ++c) {
    const Candidate candidate = candidates[c];
    const Grown g = grow_part(s, candidate, &support_sum);
    const Vec2 centre = shape_from_mask(g.part).mean;
    if (g.lost) {
      tracef(o.trace, "split: link %zu part at (%.0f, %.0f): lost its own motion (%s)", i, centre.x, centre.y,
             g.why_lost.c_str());
      if (o.colour_retry && candidate.kind == Kind::kFailing) queue_retries(s, candidate, centre, &candidates);
      continue;
    }
    cv::Mat rest;
    if (!judge(s, g, candidate.kind, centre, &rest)) continue;
    commit_split(s, g, rest, links);
    return true;
  }
  return false;
}

}  // namespace

int split_nonrigid_links(const FrameWindow& w, int ref, int min_area, const SplitOptions& o,
                         const LinkMotionOptions& motion_options, const cv::Mat& unassigned, std::vector<Link>* links) {
  int splits = 0;
  const std::size_t real = links->size();
  // The unassigned pixels as a still pseudo-link, searched last and dropped after.
  const bool adopt = !o.hinges_only && !unassigned.empty() && cv::countNonZero(unassigned) >= min_area;
  if (adopt) {
    Link still;
    still.mask = unassigned.clone();
    still.motion.motion.assign(w.size(), Affine2::identity());
    still.motion.valid.assign(w.size(), true);
    links->push_back(std::move(still));
  }
  // The window's noise floor: the per-frame residual of the best-explained link (its
  // median pixel's), what even the right motion leaves.
  double noise_floor = 0.0;
  if (o.judge_above_noise) {
    noise_floor = 1e30;
    for (std::size_t i = 0; i < real; ++i) {
      const Link& link = (*links)[i];
      const std::vector<int> frames = compared_frames(w, ref, link, o);
      if (frames.size() >= 4) noise_floor = std::min(noise_floor, typical_residual(w, ref, link, frames));
    }
    if (noise_floor > 1e29) noise_floor = 0.0;
    tracef(o.trace, "split: noise floor %.2f gray levels per frame", noise_floor);
  }
  // New links are appended and examined in turn: a whole arm split off the background
  // may itself hold an upper arm and a forearm.
  for (std::size_t i = 0; i < links->size() && splits < o.max_splits; ++i)
    while (splits < o.max_splits &&
           split_once(w, ref, min_area, o, motion_options, noise_floor, i, adopt && i == real, links))
      ++splits;
  if (adopt) links->erase(links->begin() + static_cast<long>(real));
  return splits;
}

}  // namespace mn::acquire
