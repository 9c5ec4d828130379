// SPDX-License-Identifier: Apache-2.0
// Eq. 11 on hand-computed tracks, least-squares affine fits, and track clustering on
// synthetic tracks with known per-frame affine motions (big background, small limbs).
#include "acquire/track_cluster.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <string>

namespace mn::acquire {
namespace {

using Track = std::vector<Vec2>;

// --- Eq. 11 -------------------------------------------------------------------------

TEST(Eq11Distance, HandComputedThreeFrames) {
  // Distances 4, 5, 4 (mean 13/3): (1/9 + 4/9 + 1/9) = 2/3. Velocities of a are
  // (3,0), (-3,0), b is still: 9 + 9 = 18.
  const Track a{{0, 0}, {3, 0}, {0, 0}};
  const Track b{{0, 4}, {0, 4}, {0, 4}};
  EXPECT_NEAR(eq11_distance(a, b, 0.0), 2.0 / 3.0, 1e-12);
  EXPECT_NEAR(eq11_distance(a, b, 1.0), 2.0 / 3.0 + 18.0, 1e-12);
  EXPECT_NEAR(eq11_distance(a, b, 0.5), 2.0 / 3.0 + 9.0, 1e-12);
}

TEST(Eq11Distance, RigidRotationKeepsDistanceButNotVelocity) {
  // Two points of one body turning 90 degrees a frame about the origin: their distance
  // stays 1 (first term 0), but velocities differ by (1,-1) then (1,1): 2 + 2 = 4.
  const Track a{{1, 0}, {0, 1}, {-1, 0}};
  const Track b{{2, 0}, {0, 2}, {-2, 0}};
  EXPECT_NEAR(eq11_distance(a, b, 0.0), 0.0, 1e-12);
  EXPECT_NEAR(eq11_distance(a, b, 1.0), 4.0, 1e-12);
  EXPECT_NEAR(eq11_distance(a, b, 2.5), 10.0, 1e-12);
}

TEST(Eq11Distance, SymmetricZeroOnItselfAndTranslationInvariant) {
  std::mt19937 rng(7);
  std::normal_distribution<double> g(0.0, 5.0);
  Track a(6), b(6);
  for (int t = 0; t < 6; ++t) {
    a[t] = {g(rng), g(rng)};
    b[t] = {g(rng), g(rng)};
  }
  const double d = eq11_distance(a, b, 0.7);
  EXPECT_GT(d, 0.0);
  EXPECT_NEAR(eq11_distance(b, a, 0.7), d, 1e-12);
  EXPECT_EQ(eq11_distance(a, a, 0.7), 0.0);
  // A common, frame-dependent shift of both tracks changes neither term.
  Track as = a, bs = b;
  for (int t = 0; t < 6; ++t) {
    const Vec2 shift{100.0 + 3.0 * t * t, -40.0 + 7.0 * t};
    as[t] = as[t] + shift;
    bs[t] = bs[t] + shift;
  }
  EXPECT_NEAR(eq11_distance(as, bs, 0.7), d, 1e-9);
}

TEST(Eq11Distance, RejectsTracksOfDifferentLength) {
  EXPECT_THROW(eq11_distance(Track(3), Track(4), 1.0), std::invalid_argument);
}

// --- fit_affine ---------------------------------------------------------------------

void ExpectAffineNear(const Affine2& a, const Affine2& b, double tol) {
  const auto pa = a.params(), pb = b.params();
  for (int k = 0; k < 6; ++k) EXPECT_NEAR(pa[k], pb[k], tol) << "parameter " << k;
}

TEST(FitAffine, RecoversAKnownAffineFromThreeAndFromManyPoints) {
  const Affine2 truth{1.05, -0.2, 0.15, 0.93, 12.5, -7.25};
  const std::vector<Vec2> three{{10, 20}, {300, 40}, {120, 400}};
  std::vector<Vec2> to;
  for (Vec2 p : three) to.push_back(truth.apply(p));
  auto fit = fit_affine(three, to);
  ASSERT_TRUE(fit.has_value());
  ExpectAffineNear(*fit, truth, 1e-9);

  std::vector<Vec2> many, many_to;
  for (int i = 0; i < 50; ++i) {
    many.push_back({13.0 * i, 480.0 - 7.0 * (i % 11) * i / 5.0});
    many_to.push_back(truth.apply(many.back()));
  }
  fit = fit_affine(many, many_to);
  ASSERT_TRUE(fit.has_value());
  ExpectAffineNear(*fit, truth, 1e-9);
}

TEST(FitAffine, ZeroWeightOutliersAreIgnoredAndWeightsActLikeRepeats) {
  const Affine2 truth{0.9, 0.1, -0.05, 1.1, -3.0, 4.0};
  std::vector<Vec2> from, to;
  std::vector<double> w;
  for (int i = 0; i < 20; ++i) {
    from.push_back({20.0 * i, 5.0 * i + 30.0 * (i % 3)});
    to.push_back(truth.apply(from.back()));
    w.push_back(1.0);
  }
  for (int i = 0; i < 5; ++i) {  // gross outliers
    from.push_back({50.0 * i, 100.0});
    to.push_back({1000.0, -500.0 * i});
    w.push_back(0.0);
  }
  auto fit = fit_affine(from, to, &w);
  ASSERT_TRUE(fit.has_value());
  ExpectAffineNear(*fit, truth, 1e-9);
  // Unweighted, the outliers must spoil it (so the weights did the work).
  auto spoiled = fit_affine(from, to);
  ASSERT_TRUE(spoiled.has_value());
  EXPECT_GT(std::fabs(spoiled->tx - truth.tx), 1.0);

  // Weight 2 on a point equals listing it twice.
  const std::vector<Vec2> f4{{0, 0}, {10, 0}, {0, 10}, {10, 10}};
  const std::vector<Vec2> t4{{1, 1}, {12, 0}, {0, 9}, {13, 13}};
  const std::vector<double> w4{2, 1, 1, 1};
  std::vector<Vec2> f5 = f4, t5 = t4;
  f5.push_back(f4[0]);
  t5.push_back(t4[0]);
  auto weighted = fit_affine(f4, t4, &w4);
  auto repeated = fit_affine(f5, t5);
  ASSERT_TRUE(weighted && repeated);
  ExpectAffineNear(*weighted, *repeated, 1e-12);
}

TEST(FitAffine, DegenerateInputFailsCleanly) {
  const std::vector<Vec2> line{{0, 0}, {1, 1}, {2, 2}, {5, 5}};
  EXPECT_FALSE(fit_affine(line, line).has_value());
  const std::vector<Vec2> two{{0, 0}, {1, 0}};
  EXPECT_FALSE(fit_affine(two, two).has_value());
  const std::vector<Vec2> same{{3, 4}, {3, 4}, {3, 4}};
  EXPECT_FALSE(fit_affine(same, same).has_value());
  EXPECT_FALSE(fit_affine(two, line).has_value());  // sizes differ
  // Only collinear points carry weight.
  const std::vector<Vec2> four{{0, 0}, {1, 0}, {2, 0}, {0, 5}};
  const std::vector<double> w{1, 1, 1, 0};
  EXPECT_FALSE(fit_affine(four, four, &w).has_value());
  const std::vector<double> negative{1, 1, 1, -1};
  EXPECT_FALSE(fit_affine(four, four, &negative).has_value());
}

// --- cluster_tracks -----------------------------------------------------------------

constexpr int kFrames = 9, kRef = 4;

// Ground-truth motion of a group at frame t (identity at the reference frame).
struct GroupMotion {
  double rotation_per_frame;  // radians, about `centre`
  Vec2 centre;
  Vec2 velocity;  // px per frame
  double scale_per_frame;

  Affine2 at(int t) const {
    const double d = t - kRef;
    const double s = 1.0 + scale_per_frame * d;
    const Affine2 scale{s, 0, 0, s, centre.x * (1 - s), centre.y * (1 - s)};
    return Affine2::translation(velocity.x * d, velocity.y * d) *
           Affine2::rotation_about(rotation_per_frame * d, centre) * scale;
  }
};

struct Scene {
  TrackSet tracks;
  std::vector<int> truth;  // group per track, -1 = gross outlier
  std::vector<GroupMotion> groups;
};

// Background (~1000 tracks over the image) drifts and zooms slightly; limb 1 swings
// about its shoulder; limb 2 moves almost like the background (1 px/frame apart), so
// it is the one to merge with it when only two clusters are asked for.
Scene MakeScene(uint64_t seed, double noise_px = 0.2) {
  Scene s;
  s.groups = {
      {0.002, {320, 240}, {0.6, -0.3}, 0.002},  // background
      {0.05, {200, 150}, {1.0, 0.5}, 0.0},      // limb 1
      {0.0, {430, 330}, {-0.4, 0.5}, 0.002},    // limb 2: background + (-1, +0.8) px/frame
  };
  struct Box {
    double x, y, w, h;
    int count;
  };
  const Box boxes[] = {{0, 0, 640, 480, 1000}, {200, 150, 70, 35, 30}, {400, 310, 60, 40, 30}};
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px), jump(0.0, 3.0);
  s.tracks.t0 = 0;
  s.tracks.t1 = kFrames - 1;
  s.tracks.ref = kRef;
  for (int g = 0; g < 3; ++g) {
    for (int n = 0; n < boxes[g].count;) {
      const Vec2 p{boxes[g].x + u(rng) * boxes[g].w, boxes[g].y + u(rng) * boxes[g].h};
      // The background is occluded by the limbs.
      if (g == 0 && ((p.x >= 195 && p.x <= 275 && p.y >= 145 && p.y <= 190) ||
                     (p.x >= 395 && p.x <= 465 && p.y >= 305 && p.y <= 355)))
        continue;
      Track track(kFrames);
      for (int t = 0; t < kFrames; ++t) {
        const Vec2 q = s.groups[g].at(t).apply(p);
        track[t] = t == kRef ? p : Vec2{q.x + noise(rng), q.y + noise(rng)};
      }
      s.tracks.points.push_back(track);
      s.truth.push_back(g);
      ++n;
    }
  }
  for (int n = 0; n < 32; ++n) {  // ~3% gross outliers: random walks
    Track track(kFrames);
    track[kRef] = {u(rng) * 640, u(rng) * 480};
    for (int t = kRef + 1; t < kFrames; ++t) track[t] = track[t - 1] + Vec2{jump(rng), jump(rng)};
    for (int t = kRef - 1; t >= 0; --t) track[t] = track[t + 1] + Vec2{jump(rng), jump(rng)};
    s.tracks.points.push_back(track);
    s.truth.push_back(-1);
  }
  return s;
}

// The cluster holding most of each true group.
std::vector<int> MajorityCluster(const Scene& s, const TrackClusters& c, int groups) {
  std::vector<int> best(groups, -1);
  for (int g = 0; g < groups; ++g) {
    std::map<int, int> votes;
    for (size_t i = 0; i < s.truth.size(); ++i)
      if (s.truth[i] == g && c.label[i] >= 0) ++votes[c.label[i]];
    int most = 0;
    for (auto [label, n] : votes)
      if (n > most) most = n, best[g] = label;
  }
  return best;
}

double FractionRight(const Scene& s, const TrackClusters& c, const std::vector<int>& group_to_cluster) {
  int right = 0;
  for (size_t i = 0; i < s.truth.size(); ++i) {
    const int expected = s.truth[i] < 0 ? -1 : group_to_cluster[s.truth[i]];
    right += c.label[i] == expected;
  }
  return static_cast<double>(right) / static_cast<double>(s.truth.size());
}

// "group g -> cluster:count ..." lines, for failure messages.
std::string Confusion(const Scene& s, const TrackClusters& c) {
  std::map<std::pair<int, int>, int> n;
  for (size_t i = 0; i < s.truth.size(); ++i) ++n[{s.truth[i], c.label[i]}];
  std::string out;
  for (auto [key, count] : n)
    out += "\n  group " + std::to_string(key.first) + " -> cluster " + std::to_string(key.second) + ": " +
           std::to_string(count);
  return out;
}

// Largest and rms miss (px) of a motion against an exact one, over a group's
// reference-frame points and all frames.
struct Miss {
  double worst = 0.0, rms = 0.0;
};
Miss MissOver(const Scene& s, int group, const MotionTrack& m, const std::vector<Affine2>& exact) {
  Miss miss;
  int n = 0;
  for (size_t i = 0; i < s.truth.size(); ++i) {
    if (s.truth[i] != group) continue;
    const Vec2 p = s.tracks.at_ref(static_cast<int>(i));
    for (int t = 0; t < kFrames; ++t) {
      const double d = norm(m.motion[t].apply(p) - exact[t].apply(p));
      miss.worst = std::max(miss.worst, d);
      miss.rms += d * d;
      ++n;
    }
  }
  miss.rms = std::sqrt(miss.rms / std::max(1, n));
  return miss;
}

std::vector<Affine2> TrueMotion(const GroupMotion& g) {
  std::vector<Affine2> m;
  for (int t = 0; t < kFrames; ++t) m.push_back(g.at(t));
  return m;
}

// The best any clustering can do: least squares on the true members' noisy tracks.
std::vector<Affine2> OracleMotion(const Scene& s, int group) {
  std::vector<Affine2> m;
  for (int t = 0; t < kFrames; ++t) {
    std::vector<Vec2> from, to;
    for (size_t i = 0; i < s.truth.size(); ++i)
      if (s.truth[i] == group) {
        from.push_back(s.tracks.at_ref(static_cast<int>(i)));
        to.push_back(s.tracks.points[i][t]);
      }
    m.push_back(*fit_affine(from, to));
  }
  return m;
}

TEST(ClusterTracks, FindsBackgroundAndTwoSmallLimbs) {
  const Scene s = MakeScene(11);
  const TrackClusters c = cluster_tracks(s.tracks, 0, ClusterOptions{});
  ASSERT_EQ(c.k, 3);
  ASSERT_EQ(c.motion.size(), 3u);
  ASSERT_EQ(c.sizes.size(), 3u);
  ASSERT_EQ(c.label.size(), s.truth.size());
  const std::vector<int> map = MajorityCluster(s, c, 3);
  EXPECT_EQ(map[0], 0) << "the background is the biggest cluster";
  EXPECT_NE(map[1], map[2]);
  EXPECT_NE(map[1], map[0]);
  EXPECT_GT(FractionRight(s, c, map), 0.98) << Confusion(s, c);

  for (int g = 0; g < 3; ++g) {
    const MotionTrack& m = c.motion[map[g]];
    ASSERT_EQ(static_cast<int>(m.motion.size()), kFrames);
    EXPECT_EQ(m.motion[kRef].params(), Affine2::identity().params());
    // As good as least squares on the true members (the best any labelling can do) ...
    EXPECT_LT(MissOver(s, g, m, OracleMotion(s, g)).worst, 0.05) << "group " << g << Confusion(s, c);
    // ... which with 0.2 px noise is within 0.05 px rms of the truth for ~1000 tracks.
    // For 30 tracks the statistics allow no better than ~0.09 px rms, and the worst
    // point of either support (image corners, limb ends) sits at 2-3 times the rms.
    const Miss truth = MissOver(s, g, m, TrueMotion(s.groups[g]));
    EXPECT_LT(truth.rms, g == 0 ? 0.05 : 0.15) << "group " << g;
    EXPECT_LT(truth.worst, g == 0 ? 0.1 : 0.3) << "group " << g;
  }
  int counted = 0;
  for (int l : c.label) counted += l >= 0;
  EXPECT_EQ(counted, c.sizes[0] + c.sizes[1] + c.sizes[2]);
}

TEST(ClusterTracks, AskingForTwoMergesTheMostAlikeMotions) {
  const Scene s = MakeScene(11);
  const TrackClusters c = cluster_tracks(s.tracks, 2, ClusterOptions{});
  ASSERT_EQ(c.k, 2);
  const std::vector<int> map = MajorityCluster(s, c, 3);
  EXPECT_EQ(map[0], map[2]) << "limb 2 moves most like the background";
  EXPECT_NE(map[0], map[1]);
  EXPECT_GT(FractionRight(s, c, map), 0.98);
}

TEST(ClusterTracks, AskingForMoreThanTheDataHoldReturnsWhatItFound) {
  const Scene s = MakeScene(11);
  const TrackClusters c = cluster_tracks(s.tracks, 6, ClusterOptions{});
  EXPECT_EQ(c.k, 3);
}

TEST(ClusterTracks, DeterministicForASeedAndRobustAcrossSeeds) {
  const Scene s = MakeScene(5);
  ClusterOptions o;
  o.seed = 42;
  const TrackClusters a = cluster_tracks(s.tracks, 0, o);
  const TrackClusters b = cluster_tracks(s.tracks, 0, o);
  ASSERT_EQ(a.label, b.label);
  ASSERT_EQ(a.k, b.k);
  for (int c = 0; c < a.k; ++c)
    for (int t = 0; t < kFrames; ++t) EXPECT_EQ(a.motion[c].motion[t].params(), b.motion[c].motion[t].params());
  for (uint64_t seed : {1u, 2u, 3u}) {
    o.seed = seed;
    const TrackClusters r = cluster_tracks(s.tracks, 0, o);
    EXPECT_EQ(r.k, 3) << "seed " << seed;
    EXPECT_GT(FractionRight(s, r, MajorityCluster(s, r, 3)), 0.98) << "seed " << seed;
  }
}

TEST(ClusterTracks, OneRigidMotionIsOneCluster) {
  TrackSet t;
  t.t0 = 0;
  t.t1 = 4;
  t.ref = 2;
  const Affine2 step = Affine2::translation(2, -1) * Affine2::rotation_about(0.01, {320, 240});
  for (int i = 0; i < 200; ++i) {
    const Vec2 p{3.0 * i, 17.0 * (i % 28)};
    Track track(5);
    track[2] = p;
    track[3] = step.apply(p);
    track[4] = step.apply(track[3]);
    track[1] = step.inverse()->apply(p);
    track[0] = step.inverse()->apply(track[1]);
    t.points.push_back(track);
  }
  const TrackClusters c = cluster_tracks(t, 0, ClusterOptions{});
  ASSERT_EQ(c.k, 1);
  EXPECT_EQ(c.sizes[0], 200);
  ExpectAffineNear(c.motion[0].motion[3], step, 1e-9);
}

TEST(ClusterTracks, EmptyInputGivesNoClusters) {
  TrackSet t;
  t.t0 = 0;
  t.t1 = 3;
  t.ref = 1;
  const TrackClusters c = cluster_tracks(t, 0, ClusterOptions{});
  EXPECT_EQ(c.k, 0);
  EXPECT_TRUE(c.label.empty());
}

}  // namespace
}  // namespace mn::acquire
