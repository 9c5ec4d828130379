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

// The sums a least-squares affine fit needs, for points p moved to q: regions are fitted
// from the sums of their blocks' sums, so refitting a growing region costs nothing.
struct Moments {
  double n = 0, x = 0, y = 0, xx = 0, xy = 0, yy = 0, u = 0, v = 0, ux = 0, uy = 0, vx = 0, vy = 0, qq = 0;
  void add(const Vec2& p, const Vec2& q) {
    n += 1;
    x += p.x;
    y += p.y;
    xx += p.x * p.x;
    xy += p.x * p.y;
    yy += p.y * p.y;
    u += q.x;
    v += q.y;
    ux += q.x * p.x;
    uy += q.x * p.y;
    vx += q.y * p.x;
    vy += q.y * p.y;
    qq += q.x * q.x + q.y * q.y;
  }
  Moments& operator+=(const Moments& o) {
    n += o.n, x += o.x, y += o.y, xx += o.xx, xy += o.xy, yy += o.yy;
    u += o.u, v += o.v, ux += o.ux, uy += o.uy, vx += o.vx, vy += o.vy, qq += o.qq;
    return *this;
  }
  // sum |q - a(p)|^2 for the least-squares fit `a` of these points: the residual is
  // orthogonal to the fitted values, so it is sum |q|^2 - sum q . a(p).
  double residual(const Affine2& a) const {
    return qq - (a.a11 * ux + a.a12 * uy + a.tx * u + a.a21 * vx + a.a22 * vy + a.ty * v);
  }
  // The same solution as fit_affine() (centred normal equations); false when degenerate.
  bool fit(Affine2* a) const {
    if (n < 3) return false;
    const double mx = x / n, my = y / n, mu = u / n, mv = v / n;
    const double sxx = xx - n * mx * mx, sxy = xy - n * mx * my, syy = yy - n * my * my;
    const double uxx = ux - n * mu * mx, uxy = uy - n * mu * my, uyx = vx - n * mv * mx, uyy = vy - n * mv * my;
    const double det = sxx * syy - sxy * sxy, trace = sxx + syy;
    if (!(trace > 0.0) || !(det > 1e-10 * trace * trace)) return false;
    const double i11 = syy / det, i12 = -sxy / det, i22 = sxx / det;
    a->a11 = uxx * i11 + uxy * i12;
    a->a12 = uxx * i12 + uxy * i22;
    a->a21 = uyx * i11 + uyy * i12;
    a->a22 = uyx * i12 + uyy * i22;
    a->tx = mu - (a->a11 * mx + a->a12 * my);
    a->ty = mv - (a->a21 * mx + a->a22 * my);
    return true;
  }
};

bool fit_all(const std::vector<Moments>& m, std::vector<Affine2>* out) {
  out->assign(m.size(), Affine2::identity());
  for (std::size_t f = 0; f < m.size(); ++f)
    if (!m[f].fit(&(*out)[f])) return false;
  return true;
}

void add_all(const std::vector<Moments>& from, std::vector<Moments>* to) {
  for (std::size_t f = 0; f < from.size(); ++f) (*to)[f] += from[f];
}

struct Block {
  int bx, by;
  std::vector<Moments> sums;    // per frame
  std::vector<Vec2> corners;    // the extreme sample points: an affine difference is largest at one
  std::vector<Affine2> motion;  // per frame
  bool rigid = false;
};

// The frame's B x B blocks.
struct BlockGrid {
  int B, nbx, nby;
  std::vector<Block> blocks;  // row by row
};

BlockGrid empty_blocks(int W, int H, int B, int F) {
  BlockGrid g{B, W / B, H / B, {}};
  g.blocks.resize(static_cast<std::size_t>(g.nbx) * g.nby);
  for (int by = 0; by < g.nby; ++by)
    for (int bx = 0; bx < g.nbx; ++bx) {
      Block& b = g.blocks[by * g.nbx + bx];
      b.bx = bx;
      b.by = by;
      const double x0 = bx * B, y0 = by * B, x1 = x0 + 2 * ((B - 1) / 2), y1 = y0 + 2 * ((B - 1) / 2);
      b.corners = {{x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}};
      b.sums.assign(F, Moments{});
    }
  return g;
}

// Split: one affine per block and frame, from every other pixel's flow. The frames are
// taken one at a time, each flow field folded into the blocks' sums and dropped, so that
// only one field is alive. A block is rigid when its affines explain its flow.
BlockGrid block_motions(const FrameWindow& w, int ref, const std::vector<int>& frames, const HypothesisOptions& o) {
  const int F = static_cast<int>(frames.size());
  BlockGrid g = empty_blocks(w.width(), w.height(), std::max(4, o.block), F);
  const int B = g.B;
  cv::Ptr<cv::DISOpticalFlow> dis = cv::DISOpticalFlow::create(o.dis_preset);
  cv::Mat flow;
  for (int f = 0; f < F; ++f) {
    flow.release();  // DIS would take a flow it is given as its starting point
    dis->calc(w.gray[ref], w.gray[frames[f]], flow);
    for (Block& b : g.blocks)
      for (int y = b.by * B; y < (b.by + 1) * B; y += 2)
        for (int x = b.bx * B; x < (b.bx + 1) * B; x += 2) {
          const cv::Point2f d = flow.at<cv::Point2f>(y, x);
          b.sums[f].add({double(x), double(y)}, {x + double(d.x), y + double(d.y)});
        }
  }
  for (Block& b : g.blocks) {
    if (!fit_all(b.sums, &b.motion)) continue;
    double sq = 0;
    for (int f = 0; f < F; ++f) sq += b.sums[f].residual(b.motion[f]);
    b.rigid = std::sqrt(std::max(0.0, sq) / (F * b.sums[0].n)) <= o.block_rms_px;
  }
  return g;
}

struct Region {
  std::vector<int> members;
  std::vector<Vec2> corners;
  std::vector<Moments> sums;
  std::vector<Affine2> motion;
  double points = 0;
};

// The region grown from rigid block `seed`: a neighbouring rigid block joins when it
// agrees with the REGION's motion (refitted as it grows), not just with the block next
// to it, so that a limb is not chained into the background through the slow blocks at
// its pivot.
Region grow_region(const BlockGrid& grid, std::size_t seed, int F, const HypothesisOptions& o,
                   std::vector<char>* taken) {
  const std::vector<Block>& blocks = grid.blocks;
  const int nbx = grid.nbx, nby = grid.nby;
  Region g;
  g.sums.assign(F, Moments{});
  g.motion = blocks[seed].motion;
  std::vector<int> queue = {static_cast<int>(seed)};
  (*taken)[seed] = 1;
  std::size_t since_refit = 0;
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const int i = queue[q];
    g.members.push_back(i);
    g.corners.insert(g.corners.end(), blocks[i].corners.begin(), blocks[i].corners.end());
    add_all(blocks[i].sums, &g.sums);
    if (++since_refit >= 8) {
      since_refit = 0;
      std::vector<Affine2> m;
      if (fit_all(g.sums, &m)) g.motion = m;
    }
    const int bx = blocks[i].bx, by = blocks[i].by;
    for (int j : {bx > 0 ? i - 1 : -1, bx + 1 < nbx ? i + 1 : -1, by > 0 ? i - nbx : -1, by + 1 < nby ? i + nbx : -1}) {
      if (j < 0 || (*taken)[j] || !blocks[j].rigid) continue;
      if (motion_disagreement(g.motion, blocks[j].motion, blocks[j].corners) > o.merge_px) continue;
      (*taken)[j] = 1;
      queue.push_back(j);
    }
  }
  g.points = g.sums.empty() ? 0 : g.sums[0].n;
  return g;
}

// Merge by region growing, every rigid block not yet taken a seed; largest first.
std::vector<Region> grow_regions(const BlockGrid& grid, int F, const HypothesisOptions& o) {
  std::vector<Region> regions;
  std::vector<char> taken(grid.blocks.size(), 0);
  for (std::size_t seed = 0; seed < grid.blocks.size(); ++seed) {
    if (!grid.blocks[seed].rigid || taken[seed]) continue;
    Region g = grow_region(grid, seed, F, o, &taken);
    if (static_cast<int>(g.members.size()) >= o.min_blocks && fit_all(g.sums, &g.motion))
      regions.push_back(std::move(g));
  }
  std::sort(regions.begin(), regions.end(), [](const Region& a, const Region& b) { return a.points > b.points; });
  return regions;
}

// Merge regions that are apart but move alike (the background on both sides of an arm).
void merge_alike_regions(const HypothesisOptions& o, std::vector<Region>* all) {
  std::vector<Region>& regions = *all;
  for (std::size_t i = 0; i < regions.size(); ++i)
    for (std::size_t j = i + 1; j < regions.size();) {
      // Compared on the smaller region's own blocks (regions are sorted, j is smaller):
      // two affine maps that agree on a region may part far from it, which does not matter.
      if (motion_disagreement(regions[i].motion, regions[j].motion, regions[j].corners) <= o.global_merge_px) {
        Region& r = regions[i];
        r.members.insert(r.members.end(), regions[j].members.begin(), regions[j].members.end());
        r.corners.insert(r.corners.end(), regions[j].corners.begin(), regions[j].corners.end());
        add_all(regions[j].sums, &r.sums);
        r.points += regions[j].points;
        fit_all(r.sums, &r.motion);
        regions.erase(regions.begin() + static_cast<long>(j));
      } else {
        ++j;
      }
    }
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
  const int F = static_cast<int>(frames.size());
  const BlockGrid grid = block_motions(w, ref, frames, o);
  std::vector<Region> regions = grow_regions(grid, F, o);
  merge_alike_regions(o, &regions);

  const int B = grid.B;
  std::vector<MotionHypothesis> out;
  for (const Region& g : regions) {
    if (static_cast<int>(out.size()) >= o.max_hypotheses) break;
    MotionHypothesis h;
    h.motion = g.motion;
    h.support = cv::Mat::zeros(w.height(), w.width(), CV_8U);
    for (int m : g.members) h.support(cv::Rect(grid.blocks[m].bx * B, grid.blocks[m].by * B, B, B)).setTo(255);
    h.area = cv::countNonZero(h.support);
    out.push_back(std::move(h));
  }
  return out;
}

}  // namespace mn::acquire
