// SPDX-License-Identifier: Apache-2.0
// Track features and cluster tracks (paper Sect. 3.2): KLT tracks through the reference
// frame, grouped by Eq. 11 into rigidly moving regions with their affine motions.
#include <algorithm>

#include "acquire/stages/state.h"

namespace mn::acquire::stages {
namespace {

// Fewer feature tracks than this and there is too little texture or light to go on.
constexpr int kMinTracks = 30;

// The cluster motion to window frame t (identity at ref), from a TrackClusters motion indexed by t - t0.
std::vector<MotionTrack> cluster_motions_over_window(const TrackClusters& c, int t0, int T) {
  std::vector<MotionTrack> out(c.k);
  for (int k = 0; k < c.k; ++k) {
    out[k].motion.assign(T, Affine2::identity());
    out[k].valid.assign(T, false);
    for (std::size_t i = 0; i < c.motion[k].motion.size(); ++i) {
      const int t = t0 + static_cast<int>(i);
      out[k].motion[t] = c.motion[k].motion[i];
      out[k].valid[t] = i < c.motion[k].valid.size() ? c.motion[k].valid[i] : true;
    }
  }
  return out;
}

}  // namespace

bool track_features(AcquireState& s) {
  s.t0 = std::max(0, s.ref - std::max(s.nf, s.o.track_half_span));
  s.t1 = std::min(s.T - 1, s.ref + std::max(s.nf, s.o.track_half_span));
  s.tracks = acquire::track_features(s.w, s.ref, s.t0, s.t1, s.o.features);
  s.r.tracks = s.tracks.size();
  if (s.tracks.size() < kMinTracks)
    return s.fail(Failure::kTooFewTracks,
                  "only " + std::to_string(s.tracks.size()) + " feature tracks survived: too little texture or light");
  return true;
}

bool cluster_tracks(AcquireState& s) {
  s.clusters = acquire::cluster_tracks(s.tracks, s.o.layers, s.o.clusters);
  s.r.clusters = s.clusters.k;
  s.cluster_motions = cluster_motions_over_window(s.clusters, s.t0, s.T);
  return true;
}

}  // namespace mn::acquire::stages
