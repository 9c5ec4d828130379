// SPDX-License-Identifier: Apache-2.0
// The One Euro filter against closed-form truths (a first-order low-pass when beta is
// 0: its step response and its ramp lag v * tau), its speed adaptation (less lag on a
// ramp with a larger beta, less jitter on a still point), timestamps that do not
// advance, and PoseSmoother's resets on a lost pose and on changed joint or tip ids.
#include "track/one_euro.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

namespace mn::track {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kRate = 30.0;  // Hz, the kiosk camera's

OneEuroOptions LowPassOnly(double cutoff_hz) {
  OneEuroOptions p;
  p.min_cutoff_hz = cutoff_hz;
  p.beta = 0;
  return p;
}

TEST(OneEuroFilter, FirstSamplePassesThroughAndAConstantStaysConstant) {
  OneEuroFilter f;
  EXPECT_EQ(f.filter(42.5, 10.0), 42.5);
  for (int i = 1; i < 300; ++i) EXPECT_NEAR(f.filter(42.5, 10.0 + i / kRate), 42.5, 1e-12) << "sample " << i;
  f.reset();
  EXPECT_EQ(f.filter(-7.0, 20.0), -7.0);  // after a reset, the first sample passes through again
}

// beta = 0, cutoff 1 Hz: time constant tau = 1 / (2 pi) s. After one tau about 40% of
// the step remains at 30 Hz (37% for a continuous filter), after six under 1%.
TEST(OneEuroFilter, AStepConvergesMonotonicallyOverAFewTimeConstants) {
  OneEuroFilter f(LowPassOnly(1.0));
  const double tau = 1.0 / (2 * kPi);
  f.filter(0.0, 0.0);
  double previous = 0;
  bool checked_one_tau = false, checked_six_tau = false;
  for (int i = 1; i <= 60; ++i) {
    const double t = i / kRate;
    const double y = f.filter(100.0, t);
    EXPECT_GE(y, previous) << "not monotone at sample " << i;
    EXPECT_LE(y, 100.0) << "overshoot at sample " << i;
    previous = y;
    if (!checked_one_tau && t >= tau) {
      EXPECT_GT(100.0 - y, 30.0) << "converged too fast: not filtering at 1 Hz";
      checked_one_tau = true;
    }
    if (!checked_six_tau && t >= 6 * tau) {
      EXPECT_LT(100.0 - y, 1.0) << "still " << 100.0 - y << "% away after six time constants";
      checked_six_tau = true;
    }
  }
  EXPECT_TRUE(checked_one_tau && checked_six_tau);
}

// With beta = 0 the cutoff never moves: the output is y += alpha (x - y) with the
// closed-form alpha = 1 / (1 + 1 / (2 pi fc Te)) for each sample's own period Te.
TEST(OneEuroFilter, WithoutBetaItIsAFirstOrderLowPassWithTheClosedFormAlpha) {
  const double fc = 2.5;
  OneEuroFilter f(LowPassOnly(fc));
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> period(0.005, 0.05), value(-50, 50);
  double t = 3.0, x = value(rng);
  double expected = x;
  EXPECT_EQ(f.filter(x, t), expected);
  for (int i = 0; i < 500; ++i) {
    const double te = period(rng);
    t += te;
    x = value(rng);
    const double alpha = 1.0 / (1.0 + 1.0 / (2 * kPi * fc * te));
    expected += alpha * (x - expected);
    ASSERT_NEAR(f.filter(x, t), expected, 1e-9) << "sample " << i;
  }
}

// The steady lag behind x = v t, once the start has died away (3 s = 19 time constants).
double RampLag(double beta) {
  OneEuroOptions p;
  p.beta = beta;
  OneEuroFilter f(p);
  const double v = 200.0;  // px/s: a slow arm movement
  double y = 0, x = 0;
  for (int i = 0; i <= 90; ++i) {
    x = v * i / kRate;
    y = f.filter(x, i / kRate);
  }
  return x - y;
}

TEST(OneEuroFilter, ALargerBetaLagsLessOnARamp) {
  const double lag0 = RampLag(0), lag_default = RampLag(0.007), lag_high = RampLag(0.05);
  // A first-order low-pass trails a ramp by v * tau = 200 / (2 pi) px, discrete or not.
  EXPECT_NEAR(lag0, 200.0 / (2 * kPi), 0.1);
  EXPECT_LT(lag_default, 0.5 * lag0) << lag_default << " vs " << lag0;
  EXPECT_LT(lag_high, 0.5 * lag_default) << lag_high << " vs " << lag_default;
  EXPECT_GT(lag_high, 0.0);  // it still follows from behind, no overshoot
}

// A still point with 2 px of Gaussian tracker noise: the defaults keep the cutoff near
// 1 Hz, which at 30 Hz leaves sqrt(alpha / (2 - alpha)) ~ 0.32 of the noise's standard
// deviation (more here, as the noise's own speed raises the cutoff); we ask for at
// least a 2.4-fold reduction and no bias.
TEST(OneEuroFilter, JitterOnAStillPointIsReducedAtLeastTwoPointFourFold) {
  OneEuroFilter f;
  std::mt19937 rng(12345);
  std::normal_distribution<double> noise(0.0, 2.0);
  double in_sq = 0, out_sq = 0, out_sum = 0;
  int n = 0;
  for (int i = 0; i < 600; ++i) {
    const double x = 320.0 + noise(rng);
    const double y = f.filter(x, i / kRate);
    if (i < 60) continue;  // the first sample passes through: let the start die away
    in_sq += (x - 320.0) * (x - 320.0);
    out_sq += (y - 320.0) * (y - 320.0);
    out_sum += y - 320.0;
    ++n;
  }
  const double in_sd = std::sqrt(in_sq / n), out_sd = std::sqrt(out_sq / n);
  EXPECT_GT(in_sd / out_sd, 2.4) << "input sd " << in_sd << " px, output sd " << out_sd << " px";
  EXPECT_NEAR(out_sum / n, 0.0, 0.5);
}

TEST(OneEuroFilter, ARepeatedOrEarlierTimestampChangesNothing) {
  OneEuroFilter f, twin;
  f.filter(0.0, 1.0);
  twin.filter(0.0, 1.0);
  const double y = f.filter(10.0, 1.0 + 1 / kRate);
  twin.filter(10.0, 1.0 + 1 / kRate);
  EXPECT_EQ(f.filter(500.0, 1.0 + 1 / kRate), y);  // same time: no period to divide by
  EXPECT_EQ(f.filter(-500.0, 0.5), y);             // earlier: a reordered sample
  // The state is untouched: the filter goes on exactly as one that never saw them.
  for (int i = 2; i < 10; ++i) {
    const double a = f.filter(10.0 + i, 1.0 + i / kRate), b = twin.filter(10.0 + i, 1.0 + i / kRate);
    ASSERT_TRUE(std::isfinite(a));
    EXPECT_EQ(a, b) << "sample " << i;
  }
}

// A pose with one joint (parent, child) at (x, 50) and one tip of `tip_link` at (x + 10, 60).
Pose OnePoint(int frame, double x, int parent = 0, int child = 1, int tip_link = 2) {
  Pose p;
  p.frame = frame;
  p.t_us = 1000000 + static_cast<std::int64_t>(frame) * 33333;
  p.n_joints = 1;
  p.joints[0] = {parent, child, {x, 50}};
  p.n_tips = 1;
  p.tips[0] = {tip_link, {x + 10, 60}};
  return p;
}

// Five still poses at x = 0, then the returned pose at x = 100 after smoothing.
Pose JumpAfterStill(PoseSmoother* s, Pose jump) {
  for (int i = 0; i < 5; ++i) {
    Pose p = OnePoint(i, 0);
    s->smooth(&p);
  }
  s->smooth(&jump);
  return jump;
}

TEST(PoseSmoother, SmoothsJointsAndTipsAcrossFrames) {
  PoseSmoother s;
  const Pose p = JumpAfterStill(&s, OnePoint(5, 100));
  EXPECT_GT(p.joints[0].position.x, 0.0);
  EXPECT_LT(p.joints[0].position.x, 90.0);  // held back by the filter
  EXPECT_NEAR(p.joints[0].position.y, 50.0, 1e-9);
  EXPECT_GT(p.tips[0].position.x, 10.0);
  EXPECT_LT(p.tips[0].position.x, 100.0);
}

TEST(PoseSmoother, ALostPoseResetsEveryFilter) {
  PoseSmoother s;
  for (int i = 0; i < 5; ++i) {
    Pose p = OnePoint(i, 0);
    s.smooth(&p);
  }
  Pose lost = OnePoint(5, 555);
  lost.state = TrackState::kLost;
  s.smooth(&lost);
  EXPECT_EQ(lost.joints[0].position.x, 555.0);  // a lost pose is passed on as it is
  Pose back = OnePoint(6, 100);
  s.smooth(&back);
  EXPECT_EQ(back.joints[0].position.x, 100.0);  // not dragged towards the pose before the loss
  EXPECT_EQ(back.tips[0].position.x, 110.0);
}

TEST(PoseSmoother, AChangedJointOrTipIdStartsAfresh) {
  PoseSmoother s;
  const Pose p = JumpAfterStill(&s, OnePoint(5, 100, 0, 3, 4));
  EXPECT_EQ(p.joints[0].position.x, 100.0);
  EXPECT_EQ(p.tips[0].position.x, 110.0);
  PoseSmoother only_tip_changed;
  const Pose q = JumpAfterStill(&only_tip_changed, OnePoint(5, 100, 0, 1, 4));
  EXPECT_LT(q.joints[0].position.x, 90.0);  // same joint: still smoothed
  EXPECT_EQ(q.tips[0].position.x, 110.0);
}

// A joint keeps its filter when another joint disappears and it moves to another slot.
TEST(PoseSmoother, AJointKeepsItsFilterWhenItMovesSlot) {
  PoseSmoother s;
  for (int i = 0; i < 5; ++i) {
    Pose p = OnePoint(i, 0);
    p.n_joints = 2;
    p.joints[1] = {1, 2, {200, 80}};
    s.smooth(&p);
  }
  Pose p = OnePoint(5, 0);
  p.joints[0] = {1, 2, {300, 80}};  // joint 0-1 gone, 1-2 now in slot 0
  s.smooth(&p);
  EXPECT_GT(p.joints[0].position.x, 200.0);  // not pulled towards joint 0-1's x = 0
  EXPECT_LT(p.joints[0].position.x, 290.0);  // and not reset to the raw 300
  p = OnePoint(6, 0);
  p.n_joints = 2;
  p.joints[0] = {1, 2, {300, 80}};
  p.joints[1] = {0, 5, {40, 40}};  // a new joint passes through
  s.smooth(&p);
  EXPECT_EQ(p.joints[1].position.x, 40.0);
}

TEST(PoseSmoother, WhenDisabledPosesPassUntouchedAndNothingCarriesOver) {
  PoseSmoother s;
  for (int i = 0; i < 5; ++i) {
    Pose p = OnePoint(i, 0);
    s.smooth(&p);
  }
  s.set_enabled(false);
  EXPECT_FALSE(s.enabled());
  Pose p = OnePoint(5, 100);
  s.smooth(&p);
  EXPECT_EQ(p.joints[0].position.x, 100.0);
  s.set_enabled(true);
  Pose q = OnePoint(6, 200);
  s.smooth(&q);
  EXPECT_EQ(q.joints[0].position.x, 200.0);  // the x = 0 poses before disabling are forgotten
}

}  // namespace
}  // namespace mn::track
