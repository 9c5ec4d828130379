// SPDX-License-Identifier: Apache-2.0
// Per-cell adaptive Shi-Tomasi detection and forward-backward checked pyramidal KLT.
#include "acquire/features.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/video/tracking.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mn::acquire {
namespace {

struct Candidate {
  float response;
  int x, y;
  int cell;
};

// Buckets of accepted corners, so the min-distance test looks at neighbours only.
class MinDistanceGrid {
 public:
  MinDistanceGrid(int width, int height, double min_distance)
      : cell_(std::max(1.0, min_distance)),
        min_d2_(min_distance * min_distance),
        cols_(static_cast<int>(width / cell_) + 1),
        rows_(static_cast<int>(height / cell_) + 1),
        buckets_(static_cast<size_t>(cols_) * rows_) {}

  bool far_from_all(float x, float y) const {
    const int cx = static_cast<int>(x / cell_), cy = static_cast<int>(y / cell_);
    for (int gy = std::max(0, cy - 1); gy <= std::min(rows_ - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(cols_ - 1, cx + 1); ++gx)
        for (const cv::Point2f& p : buckets_[static_cast<size_t>(gy) * cols_ + gx]) {
          const double dx = p.x - x, dy = p.y - y;
          if (dx * dx + dy * dy < min_d2_) return false;
        }
    return true;
  }
  void add(float x, float y) {
    const int cx = static_cast<int>(x / cell_), cy = static_cast<int>(y / cell_);
    buckets_[static_cast<size_t>(cy) * cols_ + cx].emplace_back(x, y);
  }

 private:
  double cell_, min_d2_;
  int cols_, rows_;
  std::vector<std::vector<cv::Point2f>> buckets_;
};

bool inside(const cv::Point2f& p, int width, int height) {
  return p.x >= 0.f && p.y >= 0.f && p.x <= width - 1.f && p.y <= height - 1.f;
}

// One frame step for the tracks listed in `active`: LK from `from` to `to`, then
// back again; a track survives only if both directions converge and the round trip
// closes within fb_max_px. Survivors get their position in `to_pos`.
void track_step(const std::vector<cv::Mat>& from_pyr, const std::vector<cv::Mat>& to_pyr,
                const std::vector<cv::Point2f>& from_pos, const std::vector<cv::Point2f>* velocity,
                std::vector<cv::Point2f>& to_pos, std::vector<int>& active, int width, int height,
                const FeatureOptions& o) {
  if (active.empty()) return;
  const cv::Size win(o.lk_window, o.lk_window);
  const cv::TermCriteria crit(cv::TermCriteria::COUNT | cv::TermCriteria::EPS, o.lk_max_iterations, o.lk_epsilon);

  std::vector<cv::Point2f> prev(active.size()), next(active.size());
  for (size_t k = 0; k < active.size(); ++k) {
    prev[k] = from_pos[active[k]];
    next[k] = velocity ? prev[k] + (*velocity)[active[k]] : prev[k];
  }
  std::vector<uchar> status;
  std::vector<float> err;
  const int flags = velocity ? cv::OPTFLOW_USE_INITIAL_FLOW : 0;
  cv::calcOpticalFlowPyrLK(from_pyr, to_pyr, prev, next, status, err, win, o.pyramid_levels, crit, flags,
                           o.lk_min_eigenvalue);

  std::vector<int> forward_ok;
  std::vector<cv::Point2f> fwd;
  forward_ok.reserve(active.size());
  fwd.reserve(active.size());
  for (size_t k = 0; k < active.size(); ++k) {
    if (!status[k] || !(err[k] <= o.lk_max_error) || !inside(next[k], width, height)) continue;
    forward_ok.push_back(static_cast<int>(k));
    fwd.push_back(next[k]);
  }
  std::vector<cv::Point2f> back = fwd;  // the backward search starts where the forward one ended
  std::vector<int> survivors;
  if (!fwd.empty()) {
    cv::calcOpticalFlowPyrLK(to_pyr, from_pyr, fwd, back, status, err, win, o.pyramid_levels, crit, 0,
                             o.lk_min_eigenvalue);
    const double fb2 = o.fb_max_px * o.fb_max_px;
    for (size_t j = 0; j < fwd.size(); ++j) {
      const int k = forward_ok[j];
      const double dx = back[j].x - prev[k].x, dy = back[j].y - prev[k].y;
      if (!status[j] || !(dx * dx + dy * dy <= fb2)) continue;
      to_pos[active[k]] = fwd[j];
      survivors.push_back(active[k]);
    }
  }
  active.swap(survivors);
}

}  // namespace

std::vector<Vec2> detect_corners(const cv::Mat& gray, const FeatureOptions& o) {
  CV_Assert(gray.type() == CV_8UC1);
  const int width = gray.cols, height = gray.rows;
  cv::Mat response, dilated;
  cv::cornerMinEigenVal(gray, response, o.block_size, 3);
  cv::dilate(response, dilated, cv::Mat());  // 3x3 non-maximum suppression

  const int gx = std::max(1, o.grid_cols), gy = std::max(1, o.grid_rows);
  const int x0 = o.border_px, y0 = o.border_px;
  const int x1 = width - o.border_px, y1 = height - o.border_px;  // exclusive
  if (x1 <= x0 || y1 <= y0) return {};

  // Strongest first; ties broken by position so the result never depends on sort internals.
  auto stronger = [](const Candidate& a, const Candidate& b) {
    if (a.response != b.response) return a.response > b.response;
    if (a.y != b.y) return a.y < b.y;
    return a.x < b.x;
  };
  std::vector<Candidate> candidates;
  for (int cy = 0; cy < gy; ++cy) {
    for (int cx = 0; cx < gx; ++cx) {
      const int ax = x0 + (x1 - x0) * cx / gx, bx = x0 + (x1 - x0) * (cx + 1) / gx;
      const int ay = y0 + (y1 - y0) * cy / gy, by = y0 + (y1 - y0) * (cy + 1) / gy;
      if (bx <= ax || by <= ay) continue;
      double cell_max = 0.0;
      cv::minMaxLoc(response(cv::Range(ay, by), cv::Range(ax, bx)), nullptr, &cell_max);
      const float threshold = static_cast<float>(std::max(o.cell_quality * cell_max, o.min_eigenvalue));
      if (cell_max < threshold) continue;
      const size_t first = candidates.size();
      for (int y = ay; y < by; ++y) {
        const float* r = response.ptr<float>(y);
        const float* d = dilated.ptr<float>(y);
        for (int x = ax; x < bx; ++x)
          if (r[x] >= threshold && r[x] == d[x]) candidates.push_back({r[x], x, y, cy * gx + cx});
      }
      // A cell can use at most max_corners_per_cell; keeping 4x that many of its best
      // leaves room for the min-distance test and spares sorting thousands of maxima.
      const size_t keep = 4 * static_cast<size_t>(std::max(0, o.max_corners_per_cell));
      if (candidates.size() - first > keep) {
        std::nth_element(candidates.begin() + first, candidates.begin() + first + keep, candidates.end(), stronger);
        candidates.resize(first + keep);
      }
    }
  }
  std::sort(candidates.begin(), candidates.end(), stronger);

  std::vector<int> per_cell(static_cast<size_t>(gx) * gy, 0);
  MinDistanceGrid grid(width, height, o.min_distance);
  std::vector<Vec2> corners;
  for (const Candidate& c : candidates) {
    if (per_cell[c.cell] >= o.max_corners_per_cell) continue;
    const float x = static_cast<float>(c.x), y = static_cast<float>(c.y);
    if (o.min_distance > 0 && !grid.far_from_all(x, y)) continue;
    grid.add(x, y);
    ++per_cell[c.cell];
    corners.push_back({static_cast<double>(c.x), static_cast<double>(c.y)});
  }
  return corners;
}

TrackSet track_features(const FrameWindow& w, int ref, int t0, int t1, const FeatureOptions& o) {
  if (w.size() == 0) throw std::invalid_argument("track_features: empty window");
  if (!(0 <= t0 && t0 <= ref && ref <= t1 && t1 < w.size()))
    throw std::invalid_argument("track_features: need 0 <= t0 <= ref <= t1 < window size");
  const int width = w.width(), height = w.height();
  for (int t = t0; t <= t1; ++t)
    if (w.gray[t].type() != CV_8UC1 || w.gray[t].cols != width || w.gray[t].rows != height)
      throw std::invalid_argument("track_features: frames must be CV_8UC1 of one size");

  const std::vector<Vec2> corners = detect_corners(w.gray[ref], o);
  const int n = static_cast<int>(corners.size());
  const int frames = t1 - t0 + 1;
  // pos[t - t0][i]: track i in frame t.
  std::vector<std::vector<cv::Point2f>> pos(frames, std::vector<cv::Point2f>(n));
  for (int i = 0; i < n; ++i)
    pos[ref - t0][i] = cv::Point2f(static_cast<float>(corners[i].x), static_cast<float>(corners[i].y));

  const cv::Size win(o.lk_window, o.lk_window);
  auto pyramid = [&](int t) {
    std::vector<cv::Mat> pyr;
    cv::buildOpticalFlowPyramid(w.gray[t], pyr, win, o.pyramid_levels, true);
    return pyr;
  };
  const std::vector<cv::Mat> ref_pyr = pyramid(ref);

  // Forward first, then backward from the forward survivors only (a track must reach
  // both ends). Each frame's pyramid is built once; two are alive at a time.
  std::vector<int> alive(n);
  for (int i = 0; i < n; ++i) alive[i] = i;
  std::vector<cv::Point2f> velocity(n);
  for (int dir : {+1, -1}) {
    const int end = dir > 0 ? t1 : t0;
    std::fill(velocity.begin(), velocity.end(), cv::Point2f(0.f, 0.f));
    std::vector<cv::Mat> from_pyr = ref_pyr;
    for (int t = ref; t != end; t += dir) {
      std::vector<cv::Mat> to_pyr = pyramid(t + dir);
      const bool guess = o.predict_velocity && t != ref;
      track_step(from_pyr, to_pyr, pos[t - t0], guess ? &velocity : nullptr, pos[t + dir - t0], alive, width, height,
                 o);
      for (int i : alive) velocity[i] = pos[t + dir - t0][i] - pos[t - t0][i];
      from_pyr.swap(to_pyr);
    }
  }
  std::sort(alive.begin(), alive.end());

  TrackSet out;
  out.t0 = t0;
  out.t1 = t1;
  out.ref = ref;
  out.points.reserve(alive.size());
  for (int i : alive) {
    std::vector<Vec2> track(frames);
    for (int f = 0; f < frames; ++f) track[f] = {pos[f][i].x, pos[f][i].y};
    out.points.push_back(std::move(track));
  }
  return out;
}

}  // namespace mn::acquire
