// SPDX-License-Identifier: Apache-2.0
// Track clustering: sequential RANSAC of multi-frame affine motions, merging of equal
// motions, Eq. 11 reassignment, least-squares motions (see track_cluster.h).
#include "acquire/track_cluster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <stdexcept>

namespace mn::acquire {

double eq11_distance(const std::vector<Vec2>& a, const std::vector<Vec2>& b, double alpha) {
  if (a.size() != b.size()) throw std::invalid_argument("eq11_distance: tracks of different lengths");
  const size_t frames = a.size();
  if (frames == 0) return 0.0;
  double mean = 0.0;
  for (size_t t = 0; t < frames; ++t) mean += norm(a[t] - b[t]);
  mean /= static_cast<double>(frames);
  double relative = 0.0;
  for (size_t t = 0; t < frames; ++t) {
    const double d = norm(a[t] - b[t]) - mean;
    relative += d * d;
  }
  double velocity = 0.0;
  for (size_t t = 0; t + 1 < frames; ++t) {
    const Vec2 dv = (a[t + 1] - a[t]) - (b[t + 1] - b[t]);
    velocity += dv.x * dv.x + dv.y * dv.y;
  }
  return relative + alpha * velocity;
}

std::optional<Affine2> fit_affine(const std::vector<Vec2>& from, const std::vector<Vec2>& to,
                                  const std::vector<double>* weights) {
  const size_t n = from.size();
  if (to.size() != n || (weights && weights->size() != n)) return std::nullopt;
  auto weight = [&](size_t i) { return weights ? (*weights)[i] : 1.0; };
  // Centred coordinates keep the normal equations well conditioned at image scale.
  double sw = 0.0;
  Vec2 mp, mq;
  int used = 0;
  for (size_t i = 0; i < n; ++i) {
    const double w = weight(i);
    if (!(w >= 0.0)) return std::nullopt;
    if (w == 0.0) continue;
    ++used;
    sw += w;
    mp = mp + w * from[i];
    mq = mq + w * to[i];
  }
  if (used < 3) return std::nullopt;
  mp = (1.0 / sw) * mp;
  mq = (1.0 / sw) * mq;
  double sxx = 0, sxy = 0, syy = 0;           // scatter of `from`
  double uxx = 0, uxy = 0, uyx = 0, uyy = 0;  // cross terms to . from^T
  for (size_t i = 0; i < n; ++i) {
    const double w = weight(i);
    if (w == 0.0) continue;
    const Vec2 p = from[i] - mp, q = to[i] - mq;
    sxx += w * p.x * p.x;
    sxy += w * p.x * p.y;
    syy += w * p.y * p.y;
    uxx += w * q.x * p.x;
    uxy += w * q.x * p.y;
    uyx += w * q.y * p.x;
    uyy += w * q.y * p.y;
  }
  const double det = sxx * syy - sxy * sxy;
  const double trace = sxx + syy;
  // Collinear (or coincident) points: the scatter's smaller eigenvalue vanishes
  // relative to the larger one (det ~ l_min * l_max, trace ~ l_max).
  if (!(trace > 0.0) || !(det > 1e-10 * trace * trace)) return std::nullopt;
  const double i11 = syy / det, i12 = -sxy / det, i22 = sxx / det;
  Affine2 a;
  a.a11 = uxx * i11 + uxy * i12;
  a.a12 = uxx * i12 + uxy * i22;
  a.a21 = uyx * i11 + uyy * i12;
  a.a22 = uyx * i12 + uyy * i22;
  const Vec2 am = a.apply_linear(mp);
  a.tx = mq.x - am.x;
  a.ty = mq.y - am.y;
  return a;
}

double motion_difference(const MotionTrack& a, const MotionTrack& b, const std::vector<Vec2>& support) {
  double worst = 0.0;
  const size_t frames = std::min(a.motion.size(), b.motion.size());
  for (size_t f = 0; f < frames; ++f)
    for (const Vec2& p : support) worst = std::max(worst, norm(a.motion[f].apply(p) - b.motion[f].apply(p)));
  return worst;
}

namespace {

// Plain modulo keeps the sequence identical across standard libraries (the
// distributions of <random> are implementation-defined); the bias is negligible here.
class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  size_t below(size_t n) { return static_cast<size_t>(engine_() % n); }
  double unit() { return static_cast<double>(engine_() >> 11) * (1.0 / 9007199254740992.0); }

 private:
  std::mt19937_64 engine_;
};

double squared(double v) { return v * v; }

class Clusterer {
 public:
  Clusterer(const TrackSet& tracks, const ClusterOptions& o)
      : tr_(tracks), o_(o), n_(tracks.size()), frames_(tracks.frames()), ref_(tracks.ref - tracks.t0), rng_(o.seed) {
    ref_pos_.resize(n_);
    for (int i = 0; i < n_; ++i) ref_pos_[i] = tracks.at_ref(i);
  }

  TrackClusters run(int k) {
    std::vector<std::vector<int>> clusters = sequential_ransac();
    std::vector<MotionTrack> motions;
    for (const auto& c : clusters) motions.push_back(fit_motion(c));
    merge_while(clusters, motions, [&](double diff, size_t count) {
      (void)count;
      return diff <= o_.merge_tol_px;
    });
    refine(clusters, motions);
    if (k > 0) merge_while(clusters, motions, [&](double, size_t count) { return count > static_cast<size_t>(k); });
    return finish(clusters, motions);
  }

 private:
  const Vec2& at(int i, int f) const { return tr_.points[i][f]; }

  // Worst miss of track i under a per-frame motion (early exit beyond `limit`).
  double worst_miss(int i, const std::vector<Affine2>& m, double limit) const {
    double worst = 0.0;
    for (int f = 0; f < frames_; ++f) {
      if (f == ref_) continue;
      const Vec2 d = m[f].apply(ref_pos_[i]) - at(i, f);
      worst = std::max(worst, d.x * d.x + d.y * d.y);
      if (worst > limit * limit) break;
    }
    return std::sqrt(worst);
  }

  std::vector<int> inliers_of(const std::vector<Affine2>& m, const std::vector<int>& candidates) const {
    std::vector<int> in;
    for (int i : candidates)
      if (worst_miss(i, m, o_.ransac_tol_px) <= o_.ransac_tol_px) in.push_back(i);
    return in;
  }

  // Least-squares motion of a set of tracks; a translation when they are collinear.
  MotionTrack fit_motion(const std::vector<int>& members) const {
    MotionTrack m;
    m.motion.assign(frames_, Affine2::identity());
    m.valid.assign(frames_, !members.empty());
    std::vector<Vec2> from, to;
    for (int i : members) from.push_back(ref_pos_[i]);
    for (int f = 0; f < frames_; ++f) {
      if (f == ref_ || members.empty()) continue;
      to.clear();
      for (int i : members) to.push_back(at(i, f));
      if (auto a = fit_affine(from, to)) {
        m.motion[f] = *a;
      } else {
        Vec2 shift;
        for (size_t j = 0; j < from.size(); ++j) shift = shift + (to[j] - from[j]);
        shift = (1.0 / static_cast<double>(from.size())) * shift;
        m.motion[f] = Affine2::translation(shift.x, shift.y);
      }
    }
    return m;
  }

  // Three tracks for a hypothesis: the 2nd and 3rd usually near the 1st, so that
  // small regions (limbs) get hypotheses of their own.
  bool sample_triple(const std::vector<int>& remaining, int out[3]) {
    const size_t r = remaining.size();
    out[0] = remaining[rng_.below(r)];
    if (rng_.unit() < o_.local_sampling) {
      std::vector<std::pair<double, int>> near;
      near.reserve(r);
      for (int j : remaining) {
        if (j == out[0]) continue;
        const Vec2 d = ref_pos_[j] - ref_pos_[out[0]];
        near.emplace_back(d.x * d.x + d.y * d.y, j);
      }
      const size_t m = std::min<size_t>(near.size(), static_cast<size_t>(std::max(2, o_.neighbours)));
      if (m < 2) return false;
      std::nth_element(near.begin(), near.begin() + (m - 1), near.end());
      const size_t a = rng_.below(m);
      size_t b = rng_.below(m - 1);
      if (b >= a) ++b;
      out[1] = near[a].second;
      out[2] = near[b].second;
    } else {
      out[1] = remaining[rng_.below(r)];
      out[2] = remaining[rng_.below(r)];
      if (out[1] == out[0] || out[2] == out[0] || out[1] == out[2]) return false;
    }
    const Vec2 u = ref_pos_[out[1]] - ref_pos_[out[0]], v = ref_pos_[out[2]] - ref_pos_[out[0]];
    return 0.5 * std::fabs(u.x * v.y - u.y * v.x) >= o_.min_triangle_area;
  }

  std::vector<std::vector<int>> sequential_ransac() {
    std::vector<std::vector<int>> clusters;
    std::vector<int> remaining(n_);
    std::iota(remaining.begin(), remaining.end(), 0);
    const int min_size = std::max(3, o_.min_cluster_size);
    std::vector<Affine2> hyp(frames_);
    while (static_cast<int>(remaining.size()) >= min_size && static_cast<int>(clusters.size()) < o_.max_clusters) {
      std::vector<int> best;
      for (int it = 0; it < o_.ransac_iterations; ++it) {
        int s[3];
        if (!sample_triple(remaining, s)) continue;
        const std::vector<Vec2> from{ref_pos_[s[0]], ref_pos_[s[1]], ref_pos_[s[2]]};
        bool ok = true;
        for (int f = 0; f < frames_ && ok; ++f) {
          if (f == ref_) {
            hyp[f] = Affine2::identity();
            continue;
          }
          const auto a = fit_affine(from, {at(s[0], f), at(s[1], f), at(s[2], f)});
          if (a) hyp[f] = *a;
          ok = a.has_value();
        }
        if (!ok) continue;
        std::vector<int> in = inliers_of(hyp, remaining);
        if (in.size() <= best.size()) continue;
        // Local optimisation: three close tracks extrapolate poorly over a whole limb,
        // so refit on the consensus and grow it until it stops changing.
        for (int lo = 0; lo < 4; ++lo) {
          const std::vector<int> grown = inliers_of(fit_motion(in).motion, remaining);
          if (grown.size() <= in.size()) break;
          in = grown;
        }
        best = std::move(in);
      }
      if (static_cast<int>(best.size()) < min_size) break;
      clusters.push_back(best);
      std::vector<char> taken(n_, 0);
      for (int i : best) taken[i] = 1;
      remaining.erase(std::remove_if(remaining.begin(), remaining.end(), [&](int i) { return taken[i] != 0; }),
                      remaining.end());
    }
    return clusters;
  }

  std::vector<Vec2> support_of(const std::vector<int>& a, const std::vector<int>& b) const {
    std::vector<Vec2> s;
    for (int i : a) s.push_back(ref_pos_[i]);
    for (int i : b) s.push_back(ref_pos_[i]);
    return s;
  }

  // Merges the most alike pair (smallest motion_difference over the union support)
  // while `keep_merging(difference, cluster_count)` says so.
  template <typename Pred>
  void merge_while(std::vector<std::vector<int>>& clusters, std::vector<MotionTrack>& motions, Pred keep_merging) {
    while (clusters.size() > 1) {
      double best = std::numeric_limits<double>::infinity();
      size_t bi = 0, bj = 0;
      for (size_t i = 0; i < clusters.size(); ++i)
        for (size_t j = i + 1; j < clusters.size(); ++j) {
          const double d = motion_difference(motions[i], motions[j], support_of(clusters[i], clusters[j]));
          if (d < best) best = d, bi = i, bj = j;
        }
      if (!keep_merging(best, clusters.size())) break;
      clusters[bi].insert(clusters[bi].end(), clusters[bj].begin(), clusters[bj].end());
      std::sort(clusters[bi].begin(), clusters[bi].end());
      clusters.erase(clusters.begin() + static_cast<std::ptrdiff_t>(bj));
      motions.erase(motions.begin() + static_cast<std::ptrdiff_t>(bj));
      motions[bi] = fit_motion(clusters[bi]);
    }
  }

  // Mean Eq. 11 distance of track i to the eq11_members members of `members` nearest
  // to it at the reference frame (itself excluded); infinite when even the nearest
  // member is farther than max_member_gap_px.
  double local_eq11(int i, const std::vector<int>& members, std::vector<std::pair<double, int>>& scratch) const {
    scratch.clear();
    for (int j : members) {
      if (j == i) continue;
      const Vec2 d = ref_pos_[j] - ref_pos_[i];
      scratch.emplace_back(d.x * d.x + d.y * d.y, j);
    }
    const double inf = std::numeric_limits<double>::infinity();
    if (scratch.empty()) return inf;
    const size_t m = std::min(scratch.size(), static_cast<size_t>(std::max(1, o_.eq11_members)));
    std::nth_element(scratch.begin(), scratch.begin() + (m - 1), scratch.end());
    double nearest = inf, sum = 0.0;
    for (size_t q = 0; q < m; ++q) nearest = std::min(nearest, scratch[q].first);
    if (nearest > squared(o_.max_member_gap_px)) return inf;
    for (size_t q = 0; q < m; ++q) sum += eq11_distance(tr_.points[i], tr_.points[scratch[q].second], o_.alpha);
    return sum / static_cast<double>(m);
  }

  void drop_small(std::vector<std::vector<int>>& clusters) const {
    const size_t min_size = static_cast<size_t>(std::max(3, o_.min_cluster_size));
    clusters.erase(std::remove_if(clusters.begin(), clusters.end(),
                                  [&](const std::vector<int>& c) { return c.size() < min_size; }),
                   clusters.end());
  }

  // Jacobi-style reassignment (all tracks against the previous clusters) until stable.
  void refine(std::vector<std::vector<int>>& clusters, std::vector<MotionTrack>& motions) {
    std::vector<std::pair<double, int>> scratch;
    std::vector<int> next(n_, -1);
    for (int it = 0; it < o_.refine_iterations; ++it) {
      // Clusters too small to be trusted give their tracks up before reassignment.
      drop_small(clusters);
      motions.clear();
      for (const auto& c : clusters) motions.push_back(fit_motion(c));
      for (int i = 0; i < n_; ++i) {
        double best = std::numeric_limits<double>::infinity();
        next[i] = -1;
        for (size_t c = 0; c < clusters.size(); ++c) {
          if (worst_miss(i, motions[c].motion, o_.refine_gate_px) > o_.refine_gate_px) continue;
          const double d = local_eq11(i, clusters[c], scratch);
          if (d < best) best = d, next[i] = static_cast<int>(c);
        }
      }
      std::vector<std::vector<int>> updated(clusters.size());
      for (int i = 0; i < n_; ++i)
        if (next[i] >= 0) updated[next[i]].push_back(i);
      const bool stable = updated == clusters;
      clusters.swap(updated);
      if (stable) break;
    }
    drop_small(clusters);
    motions.clear();
    for (const auto& c : clusters) motions.push_back(fit_motion(c));
  }

  TrackClusters finish(std::vector<std::vector<int>>& clusters, std::vector<MotionTrack>& motions) const {
    std::vector<size_t> order(clusters.size());
    std::iota(order.begin(), order.end(), 0);
    // Largest first; equal sizes by first member, so the order is deterministic.
    std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
      if (clusters[a].size() != clusters[b].size()) return clusters[a].size() > clusters[b].size();
      return clusters[a].front() < clusters[b].front();
    });
    TrackClusters out;
    out.label.assign(n_, -1);
    out.k = static_cast<int>(clusters.size());
    for (size_t c = 0; c < order.size(); ++c) {
      for (int i : clusters[order[c]]) out.label[i] = static_cast<int>(c);
      out.sizes.push_back(static_cast<int>(clusters[order[c]].size()));
      MotionTrack m = motions[order[c]];
      if (ref_ >= 0 && ref_ < frames_) m.motion[ref_] = Affine2::identity();
      out.motion.push_back(std::move(m));
    }
    return out;
  }

  const TrackSet& tr_;
  const ClusterOptions& o_;
  int n_, frames_, ref_;
  Rng rng_;
  std::vector<Vec2> ref_pos_;
};

}  // namespace

TrackClusters cluster_tracks(const TrackSet& tracks, int k, const ClusterOptions& o) {
  if (tracks.ref < tracks.t0 || tracks.ref > tracks.t1)
    throw std::invalid_argument("cluster_tracks: reference frame outside [t0, t1]");
  for (const auto& p : tracks.points)
    if (static_cast<int>(p.size()) != tracks.frames())
      throw std::invalid_argument("cluster_tracks: a track does not span [t0, t1]");
  return Clusterer(tracks, o).run(k);
}

}  // namespace mn::acquire
