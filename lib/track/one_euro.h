// SPDX-License-Identifier: Apache-2.0
// The One Euro filter (Casiez, Roussel, Vogel, "1 € Filter: A Simple Speed-based
// Low-pass Filter for Noisy Input in Interactive Systems", CHI 2012), which smooths the
// pose stream for the gesture client: a first-order low-pass whose cutoff rises with
// the signal's speed, so a still hand does not jitter and a moving one does not lag.
// PoseSmoother applies it to every joint and tip of a Pose.
#pragma once

#include <array>

#include "track/pose.h"

namespace mn::track {

/// Defaults for image coordinates in pixels at camera rates (~30 Hz):
/// - min_cutoff 1 Hz: the cutoff of a still point. Tracker jitter is spread over the whole
///   0-15 Hz band of a 30 Hz camera, so 1 Hz removes most of it, at the cost of a
///   ~160 ms time constant that only slow motion sees.
/// - beta 0.05 per (px/s): a limb moving at ~100 px/s raises the cutoff to ~6 Hz (time
///   constant ~27 ms, under a frame), so the pose keeps up; a still point's 2 px jitter is
///   still cut about 2.5-fold (one_euro_test). Beta is in units of 1/pixel: retune it if
///   positions are ever normalised.
/// - d_cutoff 1 Hz: the paper's recommendation for the speed estimate; lower makes the
///   cutoff react late to a start, higher lets the jitter itself raise the cutoff.
struct OneEuroOptions {
  double min_cutoff_hz = 1.0;
  // Per px/s of joint speed. The 1 euro demo's 0.007 lags a moving elbow by pixels, and
  // a beta large enough to take the lag away would hardly smooth a still point's jitter.
  double beta = 0.05;
  double d_cutoff_hz = 1.0;
};

/// One scalar signal. Cutoffs must be positive. Timestamps are seconds on any clock;
/// the sampling period is taken from consecutive timestamps, so irregular rates are fine.
class OneEuroFilter {
 public:
  explicit OneEuroFilter(OneEuroOptions options = {}) : options_(options) {}

  /// The filtered value of sample `x` taken at `t_seconds`. The first sample after
  /// construction or reset() passes through. A timestamp that does not increase (a
  /// repeated or reordered sample) changes nothing and returns the last output: there
  /// is no sampling period to divide by.
  double filter(double x, double t_seconds);
  /// Forgets the signal: the next sample passes through.
  void reset() { has_sample_ = false; }

  const OneEuroOptions& options() const { return options_; }

 private:
  OneEuroOptions options_;
  bool has_sample_ = false;
  double x_hat_ = 0;   // last output
  double dx_hat_ = 0;  // last filtered speed, units per second
  double t_ = 0;       // timestamp of the last output
};

/// Smooths the joints and tips of successive poses in place, one 2-D filter pair per
/// joint (keyed by parent and child link) and per tip (keyed by link). Link poses pass
/// through: the gesture client reads joints and tips, and smoothing angles would need
/// wrap-around handling for no user. All state is in fixed arrays: smooth() never
/// allocates.
class PoseSmoother {
 public:
  explicit PoseSmoother(OneEuroOptions options = {});

  /// Smooths p's joints and tips using p->t_us. A lost pose is left as it is and every
  /// filter forgets its signal, so the pose after a loss is not dragged towards the pose
  /// before it; a joint or tip whose key was not in the previous pose starts afresh
  /// (its first sample passes through), whatever slot it sits in.
  void smooth(Pose* p);
  /// Forgets every joint and tip.
  void reset();

  /// When disabled, smooth() leaves poses untouched and forgets its state, so that
  /// enabling it again never smooths across the disabled stretch.
  void set_enabled(bool enabled);
  bool enabled() const { return enabled_; }

 private:
  struct Key {
    int a = -1, b = -1;  // joint: parent, child; tip: link, -1
  };
  struct PointFilter {
    Key key;
    OneEuroFilter x, y;
  };
  using PointFilters = std::array<PointFilter, kMaxLinks>;

  // Reorders `filters` (the previous pose's `*n_live` points) to follow `keys` (this
  // pose's n points), with a fresh filter for each key the previous pose did not have.
  void match(const Key* keys, int n, PointFilters* filters, int* n_live) const;

  OneEuroOptions options_;
  bool enabled_ = true;
  PointFilters joints_, tips_;
  int n_joints_ = 0, n_tips_ = 0;
};

}  // namespace mn::track
