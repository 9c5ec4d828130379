// SPDX-License-Identifier: Apache-2.0
// Refining every link's support against the whole window (see support_refine.h).
#include "acquire/support_refine.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "acquire/window_residuals.h"

namespace mn::acquire {
namespace {

// Mean residual per compared frame of one link's motion, averaged over a box, inside
// its region of interest (infinite where nothing was compared).
struct LinkCost {
  cv::Rect roi;
  cv::Mat mean;  // CV_32F, roi-sized
};

// The frames a link's motion is judged on: every frame_step-th but the reference, where
// the motion is known.
std::vector<int> compared_frames(const FrameWindow& w, int ref, const MotionTrack& m, const RefineOptions& o) {
  std::vector<int> frames;
  for (int t = 0; t < w.size(); t += std::max(1, o.frame_step))
    if (t != ref && m.valid[t]) frames.push_back(t);
  return frames;
}

// A moving part (not the background): a link of at most max_limb_share of the picture.
bool is_limb(const Link& l, const RefineOptions& o) {
  return cv::countNonZero(l.mask) <= o.max_limb_share * l.mask.total();
}

LinkCost link_cost(const FrameWindow& w, int ref, const Link& link, const cv::Mat& candidates, const RefineOptions& o) {
  LinkCost c;
  const std::vector<int> frames = compared_frames(w, ref, link.motion, o);
  if (frames.size() < 4) return c;
  c.roi = grown(cv::boundingRect(link.mask), o.grow, link.mask.size());
  const ResidualMaps r = residual_maps(w, ref, candidates, c.roi, link.motion, frames, o.cap, o.cap);
  cv::Mat cost_sum, count_sum;
  const cv::Size box(o.smooth_px, o.smooth_px);
  cv::boxFilter(r.cost(c.roi), cost_sum, CV_32F, box, {-1, -1}, false);
  cv::boxFilter(r.count(c.roi), count_sum, CV_32F, box, {-1, -1}, false);
  c.mean = cv::Mat(c.roi.size(), CV_32F, cv::Scalar(std::numeric_limits<float>::infinity()));
  const cv::Mat own = r.count(c.roi);
  for (int y = 0; y < c.roi.height; ++y)
    for (int x = 0; x < c.roi.width; ++x)
      if (own.at<float>(y, x) > 0 && count_sum.at<float>(y, x) > 0)
        c.mean.at<float>(y, x) = cost_sum.at<float>(y, x) / count_sum.at<float>(y, x);
  return c;
}

float cost_at(const LinkCost& c, int x, int y) {
  if (c.mean.empty() || !c.roi.contains({x, y})) return std::numeric_limits<float>::infinity();
  return c.mean.at<float>(y - c.roi.y, x - c.roi.x);
}

// The cost over which a pixel of links[i] is set aside (see set_aside_ratio): infinite
// for the background, a link of over max_limb_share of the picture.
float set_aside_above(const Link& link, const LinkCost& cost, const RefineOptions& o) {
  const float never = std::numeric_limits<float>::infinity();
  if (o.set_aside_ratio <= 0 || cost.mean.empty() || !is_limb(link, o)) return never;
  std::vector<float> own;
  const cv::Mat mask = link.mask(cost.roi);
  for (int y = 0; y < cost.roi.height; ++y)
    for (int x = 0; x < cost.roi.width; ++x)
      if (const float c = cost.mean.at<float>(y, x); mask.at<std::uint8_t>(y, x) && std::isfinite(c)) own.push_back(c);
  if (own.empty()) return never;
  std::nth_element(own.begin(), own.begin() + own.size() / 2, own.end());
  return static_cast<float>(std::max(o.set_aside_floor, o.set_aside_ratio * own[own.size() / 2]));
}

// The link that explains pixel (x, y) best (the lowest index among equals), -1 when none
// compared it; its cost in *cost.
int best_link(const std::vector<LinkCost>& costs, int x, int y, float* cost) {
  int best = -1;
  *cost = std::numeric_limits<float>::infinity();
  for (int i = 0; i < static_cast<int>(costs.size()); ++i)
    if (const float c = cost_at(costs[i], x, y); c < *cost) best = i, *cost = c;
  return best;
}

}  // namespace

// Pieces of one body (a part the split stage adopted next to the link EM found for the
// rest of the limb) move alike but, estimated on small supports, not within a fixed
// tolerance. A link whose pixels a neighbour's motion explains (about) as well as its
// own over the whole window is part of that neighbour: merged into it, smallest first.
int merge_explained_links(const FrameWindow& w, int ref, const ExplainedMergeOptions& m, const RefineOptions& o,
                          const LinkMotionOptions& motion_options, std::vector<Link>* links) {
  int merges = 0;
  for (bool merged = true; merged && links->size() > 2;) {
    merged = false;
    const int L = static_cast<int>(links->size());
    std::vector<int> order(L);
    for (int i = 0; i < L; ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](int a, int b) { return (*links)[a].shape.area < (*links)[b].shape.area; });
    for (int a : order) {
      const Link& la = (*links)[a];
      const cv::Mat near = within_px(la.mask, m.merge_reach_px);
      for (int b = 0; b < L && !merged; ++b) {
        const Link& lb = (*links)[b];
        if (b == a || lb.shape.area < la.shape.area || cv::countNonZero(near & lb.mask) == 0) continue;
        // Both motions judged on a's pixels over the frames where both are known.
        std::vector<int> frames;
        for (int t = 0; t < w.size(); t += std::max(1, o.frame_step))
          if (t != ref && la.motion.valid[t] && lb.motion.valid[t]) frames.push_back(t);
        if (frames.size() < 4) continue;
        const double own = mean_residual(w, ref, la.mask, la.motion, frames, o.cap);
        const double other = mean_residual(w, ref, la.mask, lb.motion, frames, o.cap);
        tracef(o.trace, "refine: link %d (%.0f px) costs %.1f under its motion, %.1f under link %d's", a, la.shape.area,
               own, other, b);
        if (!(other <= m.explained_ratio * own + m.explained_slack)) continue;
        // One body: its motion re-estimated on the whole support, from the larger's.
        std::vector<Link> one(1, lb);
        one[0].mask |= la.mask;
        describe_link(w.rgb[ref], &one[0]);
        const int layer = one[0].layer;
        one[0].layer = 0;
        estimate_link_motions(w, ref, {lb.motion}, motion_options, &one);
        one[0].layer = layer;
        (*links)[b] = std::move(one[0]);
        links->erase(links->begin() + a);
        merged = true;
        ++merges;
      }
      if (merged) break;
    }
  }
  return merges;
}

namespace {

// Each candidate pixel's link after one round: the one that explains it clearly better
// than its own (or, unassigned, well enough), else none when its own explains it far
// worse than the rest of its pixels (set aside). Counts into *changed and *aside.
cv::Mat relabel(const cv::Mat& label, const cv::Mat& candidates, const std::vector<LinkCost>& costs,
                const std::vector<float>& set_aside, const RefineOptions& o, long* changed, long* aside) {
  cv::Mat next = label.clone();
  for (int y = 0; y < label.rows; ++y)
    for (int x = 0; x < label.cols; ++x) {
      if (!candidates.at<std::uint8_t>(y, x)) continue;
      const int cur = label.at<int>(y, x);
      float best_cost;
      const int best = best_link(costs, x, y, &best_cost);
      if (best >= 0 && best != cur) {
        const bool take = cur >= 0 ? best_cost < cost_at(costs[cur], x, y) - o.margin : best_cost < o.adopt_below;
        if (take) {
          next.at<int>(y, x) = best;
          ++*changed;
          continue;
        }
      }
      // No link does clearly better, and its own explains it far worse than the rest.
      if (cur < 0) continue;
      if (const float own = cost_at(costs[cur], x, y); std::isfinite(own) && own > set_aside[cur]) {
        next.at<int>(y, x) = -1;
        ++*changed;
        ++*aside;
      }
    }
  return next;
}

// New supports from the labels `next` (each link's largest piece), then their motions,
// seeded by the old ones.
void rebuild_links(const FrameWindow& w, int ref, int min_area, const RefineOptions& o,
                   const LinkMotionOptions& motion_options, const cv::Mat& next, std::vector<Link>* links) {
  const int L = static_cast<int>(links->size());
  std::vector<Link> kept;
  std::vector<MotionTrack> seeds;
  std::vector<int> layers;  // the links' own layer ids, while `layer` indexes the seeds
  for (int i = 0; i < L; ++i) {
    Link l = (*links)[i];
    l.mask = largest_component(next == i);
    if (cv::countNonZero(l.mask) < min_area / 2) {
      tracef(o.trace, "refine: link %d (%.0f px at (%.0f, %.0f)) keeps %d px, under half the least link: dropped", i,
             (*links)[i].shape.area, (*links)[i].shape.mean.x, (*links)[i].shape.mean.y, cv::countNonZero(l.mask));
      continue;
    }
    describe_link(w.rgb[ref], &l);
    seeds.push_back(l.motion);
    layers.push_back(l.layer);
    l.layer = static_cast<int>(kept.size());
    kept.push_back(std::move(l));
  }
  estimate_link_motions(w, ref, seeds, motion_options, &kept);
  for (std::size_t k = 0; k < kept.size(); ++k) kept[k].layer = layers[k];
  *links = std::move(kept);
}

// One round of refinement; returns how many pixels changed link (the links stay as they
// were when none did).
long refine_round(const FrameWindow& w, int ref, int min_area, const RefineOptions& o,
                  const LinkMotionOptions& motion_options, const cv::Mat& unassigned, int round,
                  std::vector<Link>* links) {
  const int L = static_cast<int>(links->size());
  cv::Mat label(w.gray[ref].size(), CV_32S, cv::Scalar(-1));
  for (int i = 0; i < L; ++i) label.setTo(i, (*links)[i].mask);
  cv::Mat candidates = label >= 0;
  if (!unassigned.empty()) candidates |= unassigned;

  std::vector<LinkCost> costs(L);
  std::vector<float> set_aside(L);
  for (int i = 0; i < L; ++i) {
    costs[i] = link_cost(w, ref, (*links)[i], candidates, o);
    set_aside[i] = set_aside_above((*links)[i], costs[i], o);
  }
  long changed = 0, aside = 0;
  const cv::Mat next = relabel(label, candidates, costs, set_aside, o, &changed, &aside);
  tracef(o.trace, "refine: round %d moved %ld pixels, of which %ld set aside", round, changed, aside);
  if (changed == 0) return 0;
  rebuild_links(w, ref, min_area, o, motion_options, next, links);
  return changed;
}

}  // namespace

long refine_link_supports(const FrameWindow& w, int ref, int min_area, const RefineOptions& o,
                          const LinkMotionOptions& motion_options, const cv::Mat& unassigned,
                          std::vector<Link>* links) {
  long changed_total = 0;
  for (int round = 0; round < o.rounds && !links->empty(); ++round) {
    const long changed = refine_round(w, ref, min_area, o, motion_options, unassigned, round, links);
    changed_total += changed;
    if (changed == 0) break;
  }
  return changed_total;
}

int drop_unexplained_limbs(const FrameWindow& w, int ref, const LimbDropOptions& d, const RefineOptions& o,
                           std::vector<Link>* links) {
  std::vector<double> cost(links->size(), -1.0), limbs;
  for (std::size_t i = 0; i < links->size(); ++i) {
    const Link& l = (*links)[i];
    if (!is_limb(l, o)) continue;
    const std::vector<int> frames = compared_frames(w, ref, l.motion, o);
    if (frames.size() < 4) continue;
    cost[i] = mean_residual(w, ref, l.mask, l.motion, frames, o.cap);
    if (std::isfinite(cost[i])) limbs.push_back(cost[i]);
  }
  if (limbs.size() < 3) return 0;
  std::nth_element(limbs.begin(), limbs.begin() + limbs.size() / 2, limbs.end());
  const double median = limbs[limbs.size() / 2], above = std::max(d.floor, d.ratio * median);
  std::vector<Link> kept;
  for (std::size_t i = 0; i < links->size(); ++i) {
    const Link& l = (*links)[i];
    if (std::isfinite(cost[i]) && cost[i] > above) {
      tracef(o.trace,
             "refine: link %zu (%.0f px at (%.0f, %.0f)) costs %.1f under its motion, the limbs' median %.1f: dropped",
             i, l.shape.area, l.shape.mean.x, l.shape.mean.y, cost[i], median);
      continue;
    }
    kept.push_back(l);
  }
  const int dropped = static_cast<int>(links->size() - kept.size());
  *links = std::move(kept);
  return dropped;
}

long adopt_orphan_pixels(const FrameWindow& w, int ref, const RefineOptions& o, std::vector<Link>* links) {
  if (links->empty()) return 0;
  const int L = static_cast<int>(links->size());
  cv::Mat held = cv::Mat::zeros(w.gray[ref].size(), CV_8U);
  for (const Link& l : *links) held |= l.mask;
  const cv::Mat orphans = ~held;
  if (cv::countNonZero(orphans) == 0) return 0;
  // The orphans are compared with their surroundings, as far as the averaging box
  // reaches (the links' own pixels count there too); only the orphans change hands.
  const cv::Mat compared = within_px(orphans, o.smooth_px / 2 + 1);
  std::vector<LinkCost> costs(L);
  for (int i = 0; i < L; ++i) costs[i] = link_cost(w, ref, (*links)[i], compared, o);
  std::vector<cv::Mat> adopted(L);
  for (cv::Mat& m : adopted) m = cv::Mat::zeros(held.size(), CV_8U);
  for (int y = 0; y < held.rows; ++y)
    for (int x = 0; x < held.cols; ++x) {
      if (!orphans.at<std::uint8_t>(y, x)) continue;
      float best_cost;
      const int best = best_link(costs, x, y, &best_cost);
      if (best >= 0 && best_cost < o.adopt_below) adopted[best].at<std::uint8_t>(y, x) = 255;
    }
  long total = 0;
  for (int i = 0; i < L; ++i) {
    Link& l = (*links)[i];
    if (!is_limb(l, o) || cv::countNonZero(adopted[i]) == 0) continue;
    // Adopted pixels count only where they join the link: its largest piece, the one
    // that holds its old support.
    const cv::Mat grown_mask = largest_component(l.mask | adopted[i], &l.mask);
    const long gained = cv::countNonZero(grown_mask) - cv::countNonZero(l.mask);
    if (gained <= 0) continue;
    tracef(o.trace, "refine: link %d (%.0f px) adopts %ld pixels no link held", i, l.shape.area, gained);
    l.mask = grown_mask;
    describe_link(w.rgb[ref], &l);
    total += gained;
  }
  return total;
}

}  // namespace mn::acquire
