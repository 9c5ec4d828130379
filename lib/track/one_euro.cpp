// SPDX-License-Identifier: Apache-2.0
// The One Euro filter and the pose smoother built on it (see one_euro.h). The
// filter follows the paper's Algorithm 1, with the sampling period from timestamps.
#include "track/one_euro.h"

#include <algorithm>
#include <cmath>

namespace mn::track {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The smoothing factor of a first-order low-pass with cutoff `cutoff_hz` sampled every
// `te` seconds: alpha = 1 / (1 + tau / Te), tau = 1 / (2 pi fc) (the paper's Eq. for alpha).
double smoothing_factor(double te, double cutoff_hz) {
  const double tau = 1.0 / (2.0 * kPi * cutoff_hz);
  return 1.0 / (1.0 + tau / te);
}

}  // namespace

double OneEuroFilter::filter(double x, double t_seconds) {
  if (!has_sample_) {
    has_sample_ = true;
    x_hat_ = x;
    dx_hat_ = 0;
    t_ = t_seconds;
    return x;
  }
  const double te = t_seconds - t_;
  if (!(te > 0)) return x_hat_;  // repeated or earlier timestamp (or NaN): no period
  t_ = t_seconds;
  // The paper's speed estimate: the new sample against the previous filtered value.
  const double dx = (x - x_hat_) / te;
  dx_hat_ += smoothing_factor(te, options_.d_cutoff_hz) * (dx - dx_hat_);
  const double cutoff = options_.min_cutoff_hz + options_.beta * std::fabs(dx_hat_);
  x_hat_ += smoothing_factor(te, cutoff) * (x - x_hat_);
  return x_hat_;
}

PoseSmoother::PoseSmoother(OneEuroOptions options) : options_(options) {
  for (auto& f : joints_) f.x = f.y = OneEuroFilter(options_);
  for (auto& f : tips_) f.x = f.y = OneEuroFilter(options_);
}

void PoseSmoother::reset() {
  n_joints_ = 0;
  n_tips_ = 0;
}

void PoseSmoother::set_enabled(bool enabled) {
  if (!enabled) reset();
  enabled_ = enabled;
}

void PoseSmoother::match(const Key* keys, int n, PointFilters* filters, int* n_live) const {
  const PointFilters previous = *filters;  // fixed size, on the stack: no allocation
  bool taken[kMaxLinks] = {};
  for (int i = 0; i < n; ++i) {
    PointFilter& f = (*filters)[i];
    int found = -1;
    for (int j = 0; j < *n_live && found < 0; ++j)
      if (!taken[j] && previous[j].key.a == keys[i].a && previous[j].key.b == keys[i].b) found = j;
    if (found >= 0) {
      taken[found] = true;
      f = previous[found];
    } else {
      f.key = keys[i];
      f.x.reset();
      f.y.reset();
    }
  }
  *n_live = n;
}

void PoseSmoother::smooth(Pose* p) {
  if (!enabled_) return;
  if (p->state == TrackState::kLost) {
    reset();
    return;
  }
  const double t = static_cast<double>(p->t_us) * 1e-6;
  Key keys[kMaxLinks];
  const int n_joints = std::clamp(p->n_joints, 0, kMaxLinks);
  for (int i = 0; i < n_joints; ++i) keys[i] = {p->joints[i].parent, p->joints[i].child};
  match(keys, n_joints, &joints_, &n_joints_);
  for (int i = 0; i < n_joints; ++i) {
    Vec2& q = p->joints[i].position;
    q = {joints_[i].x.filter(q.x, t), joints_[i].y.filter(q.y, t)};
  }
  const int n_tips = std::clamp(p->n_tips, 0, kMaxLinks);
  for (int i = 0; i < n_tips; ++i) keys[i] = {p->tips[i].link, -1};
  match(keys, n_tips, &tips_, &n_tips_);
  for (int i = 0; i < n_tips; ++i) {
    Vec2& q = p->tips[i].position;
    q = {tips_[i].x.filter(q.x, t), tips_[i].y.filter(q.y, t)};
  }
}

}  // namespace mn::track
