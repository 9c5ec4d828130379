// SPDX-License-Identifier: Apache-2.0
// Split-and-merge motion hypotheses from dense flow (see motion_hypotheses.h).
#include "acquire/motion_hypotheses.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include "acquire/track_cluster.h"

namespace mn::acquire {
namespace {

struct Block {
  int bx, by;
  std::vector<Vec2> pts;                 // reference positions used
  std::vector<std::vector<Vec2>> moved;  // [frame][point]
  std::vector<Affine2> motion;           // per frame
  bool rigid = false;
};

// Least-squares affine motions of a point set, one per frame.
bool fit_all(const std::vector<Vec2>& pts, const std::vector<std::vector<Vec2>>& moved, std::vector<Affine2>* out) {
  out->clear();
  for (const auto& m : moved) {
    const auto a = fit_affine(pts, m);
    if (!a) return false;
    out->push_back(*a);
  }
  return true;
}

}  // namespace

double motion_disagreement(const std::vector<Affine2>& a, const std::vector<Affine2>& b, const std::vector<Vec2>& pts) {
  double worst = 0.0;
  for (std::size_t f = 0; f < a.size() && f < b.size(); ++f)
    for (const Vec2& p : pts) worst = std::max(worst, norm(a[f].apply(p) - b[f].apply(p)));
  return worst;
}

std::vector<MotionHypothesis> motion_hypotheses(const FrameWindow& w, int ref, const std::vector<int>& frames,
                                                const HypothesisOptions& o) {
  const int W = w.width(), H = w.height(), B = std::max(4, o.block);
  const int F = static_cast<int>(frames.size());
  std::vector<cv::Mat> flows(F);
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(o.dis_preset);
  for (int f = 0; f < F; ++f) dis->calc(w.gray[ref], w.gray[frames[f]], flows[f]);

  // Split: one affine per block and frame, from every other pixel's flow.
  const int nbx = W / B, nby = H / B;
  std::vector<Block> blocks(static_cast<std::size_t>(nbx) * nby);
  for (int by = 0; by < nby; ++by)
    for (int bx = 0; bx < nbx; ++bx) {
      Block& b = blocks[by * nbx + bx];
      b.bx = bx;
      b.by = by;
      for (int y = by * B; y < (by + 1) * B; y += 2)
        for (int x = bx * B; x < (bx + 1) * B; x += 2) b.pts.push_back({double(x), double(y)});
      b.moved.assign(F, {});
      for (int f = 0; f < F; ++f)
        for (const Vec2& p : b.pts) {
          const cv::Point2f d = flows[f].at<cv::Point2f>(static_cast<int>(p.y), static_cast<int>(p.x));
          b.moved[f].push_back({p.x + d.x, p.y + d.y});
        }
      if (!fit_all(b.pts, b.moved, &b.motion)) continue;
      double sq = 0;
      for (int f = 0; f < F; ++f)
        for (std::size_t i = 0; i < b.pts.size(); ++i)
          sq += std::pow(norm(b.motion[f].apply(b.pts[i]) - b.moved[f][i]), 2);
      b.rigid = std::sqrt(sq / (F * b.pts.size())) <= o.block_rms_px;
    }

  // Merge by region growing: a neighbouring rigid block joins when it agrees with the
  // REGION's motion (refitted as it grows), not just with the block next to it, so that
  // a limb is not chained into the background through the slow blocks at its pivot.
  struct Region {
    std::vector<int> members;
    std::vector<Vec2> pts;
    std::vector<std::vector<Vec2>> moved;
    std::vector<Affine2> motion;
  };
  std::vector<Region> regions;
  std::vector<char> taken(blocks.size(), 0);
  for (std::size_t seed = 0; seed < blocks.size(); ++seed) {
    if (!blocks[seed].rigid || taken[seed]) continue;
    Region g;
    g.moved.assign(F, {});
    g.motion = blocks[seed].motion;
    std::vector<int> queue = {static_cast<int>(seed)};
    taken[seed] = 1;
    std::size_t since_refit = 0;
    for (std::size_t q = 0; q < queue.size(); ++q) {
      const int i = queue[q];
      g.members.push_back(i);
      g.pts.insert(g.pts.end(), blocks[i].pts.begin(), blocks[i].pts.end());
      for (int f = 0; f < F; ++f)
        g.moved[f].insert(g.moved[f].end(), blocks[i].moved[f].begin(), blocks[i].moved[f].end());
      if (++since_refit >= 8) {
        since_refit = 0;
        std::vector<Affine2> m;
        if (fit_all(g.pts, g.moved, &m)) g.motion = m;
      }
      const int bx = blocks[i].bx, by = blocks[i].by;
      for (int j :
           {bx > 0 ? i - 1 : -1, bx + 1 < nbx ? i + 1 : -1, by > 0 ? i - nbx : -1, by + 1 < nby ? i + nbx : -1}) {
        if (j < 0 || taken[j] || !blocks[j].rigid) continue;
        if (motion_disagreement(g.motion, blocks[j].motion, blocks[j].pts) > o.merge_px) continue;
        taken[j] = 1;
        queue.push_back(j);
      }
    }
    if (static_cast<int>(g.members.size()) >= o.min_blocks && fit_all(g.pts, g.moved, &g.motion))
      regions.push_back(std::move(g));
  }
  std::sort(regions.begin(), regions.end(),
            [](const Region& a, const Region& b) { return a.pts.size() > b.pts.size(); });

  // Merge regions that are apart but move alike (the background on both sides of an arm).
  for (std::size_t i = 0; i < regions.size(); ++i)
    for (std::size_t j = i + 1; j < regions.size();) {
      // Compared on the smaller region's own points (regions are sorted, j is smaller):
      // two affine maps that agree on a region may part far from it, which does not matter.
      std::vector<Vec2> both = regions[i].pts;
      both.insert(both.end(), regions[j].pts.begin(), regions[j].pts.end());
      if (motion_disagreement(regions[i].motion, regions[j].motion, regions[j].pts) <= o.global_merge_px) {
        regions[i].members.insert(regions[i].members.end(), regions[j].members.begin(), regions[j].members.end());
        regions[i].pts = both;
        for (int f = 0; f < F; ++f)
          regions[i].moved[f].insert(regions[i].moved[f].end(), regions[j].moved[f].begin(), regions[j].moved[f].end());
        fit_all(regions[i].pts, regions[i].moved, &regions[i].motion);
        regions.erase(regions.begin() + static_cast<long>(j));
      } else {
        ++j;
      }
    }

  std::vector<MotionHypothesis> out;
  for (const Region& g : regions) {
    if (static_cast<int>(out.size()) >= o.max_hypotheses) break;
    MotionHypothesis h;
    h.motion = g.motion;
    h.support = cv::Mat::zeros(H, W, CV_8U);
    for (int m : g.members) h.support(cv::Rect(blocks[m].bx * B, blocks[m].by * B, B, B)).setTo(255);
    h.area = cv::countNonZero(h.support);
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace mn::acquire
