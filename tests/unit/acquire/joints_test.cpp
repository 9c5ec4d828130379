// SPDX-License-Identifier: Apache-2.0
// Joint candidates against closed-form truths: Eq. 16 fixed points, Eq. 17 coincidence, Eq. 19-21.
#include "acquire/joints.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

namespace mn::acquire {
namespace {

// The affine map x -> L (x - p) + p, which keeps p fixed.
Affine2 about(Vec2 p, double l11, double l12, double l21, double l22) {
  Affine2 m{l11, l12, l21, l22, 0.0, 0.0};
  const Vec2 lp = m.apply_linear(p);
  m.tx = p.x - lp.x;
  m.ty = p.y - lp.y;
  return m;
}

// A body motion shared by both links: a general affine map that changes with t.
Affine2 common_motion(int t) {
  const double s = 1.0 + 0.1 * std::sin(0.3 * t);
  const double r = 0.2 * std::cos(0.17 * t);
  const double shear = 0.05 * std::sin(0.11 * t);
  return {s * std::cos(r), -s * std::sin(r) + shear, s * std::sin(r),
          s * std::cos(r), 7.0 * t - 30.0,           -4.0 * std::sin(0.5 * t)};
}

// Two links joined at p: link a rotates about p, link b rotates and scales anisotropically
// about p, both inside the common motion. Frame 0 is the reference (identity for both).
struct Pair {
  MotionTrack a, b;
};

Pair jointed_pair(Vec2 p, int frames) {
  Pair pair;
  for (int t = 0; t < frames; ++t) {
    Affine2 ma = Affine2::identity(), mb = Affine2::identity();
    if (t > 0) {
      const Affine2 g = common_motion(t);
      const double alpha = 0.6 * std::sin(0.21 * t + 0.4);
      const double beta = -0.5 * std::cos(0.13 * t);
      const double c = std::cos(beta), s = std::sin(beta);
      const double sx = 1.0 + 0.15 * std::sin(0.07 * t);  // foreshortening along x
      ma = g * Affine2::rotation_about(alpha, p);
      mb = g * about(p, sx * c, -sx * s, s, c);
    }
    pair.a.motion.push_back(ma);
    pair.b.motion.push_back(mb);
    pair.a.valid.push_back(true);
    pair.b.valid.push_back(true);
  }
  return pair;
}

// 20 frames: link a still, link b turning about p by `rate` radians a frame.
Pair turning_pair(Vec2 p, double rate) {
  Pair pair;
  for (int t = 0; t < 20; ++t) {
    pair.a.motion.push_back(Affine2::identity());
    pair.b.motion.push_back(Affine2::rotation_about(rate * t, p));
    pair.a.valid.push_back(true);
    pair.b.valid.push_back(true);
  }
  return pair;
}

LinkShape shape_at(Vec2 mean, double cxx, double cxy, double cyy) { return {mean, cxx, cxy, cyy, 100.0}; }

TEST(EstimateJoint, RecoversTheCommonFixedPointExactly) {
  const Vec2 p{312.25, 187.5};
  const Pair pair = jointed_pair(p, 40);
  const LinkShape shape = shape_at({300, 200}, 400, 0, 100);
  const JointCandidate j = estimate_joint(2, 5, pair.a, pair.b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.a, 2);
  EXPECT_EQ(j.b, 5);
  EXPECT_EQ(j.frames, 40);
  EXPECT_NEAR(j.position.x, p.x, 1e-9);
  EXPECT_NEAR(j.position.y, p.y, 1e-9);
  EXPECT_NEAR(j.coincidence_px, 0.0, 1e-9);
  EXPECT_TRUE(std::isfinite(j.log_confidence));
}

TEST(EstimateJoint, IsTheSameJointWhicheverOrder) {
  const Pair pair = jointed_pair({100, 50}, 25);
  // Add an off-joint perturbation so the coincidence is not trivially zero.
  Pair noisy = pair;
  noisy.b.motion[7].tx += 3.0;
  noisy.b.motion[11].ty -= 2.0;
  const LinkShape sa = shape_at({90, 60}, 300, 20, 80);
  const LinkShape sb = shape_at({130, 40}, 500, -40, 60);
  const JointCandidate ab = estimate_joint(0, 1, noisy.a, noisy.b, sa, sb, JointOptions{});
  const JointCandidate ba = estimate_joint(1, 0, noisy.b, noisy.a, sb, sa, JointOptions{});
  ASSERT_TRUE(ab.solvable && ba.solvable);
  EXPECT_GT(ab.coincidence_px, 0.1);
  EXPECT_NEAR(ab.position.x, ba.position.x, 1e-9);
  EXPECT_NEAR(ab.position.y, ba.position.y, 1e-9);
  EXPECT_NEAR(ab.coincidence_px, ba.coincidence_px, 1e-12);
  EXPECT_NEAR(ab.s_a, ba.s_b, 1e-12);
  EXPECT_NEAR(ab.s_b, ba.s_a, 1e-12);
  EXPECT_NEAR(ab.log_confidence, ba.log_confidence, 1e-12);
  // One area: which link turned is not taken from the order they come in.
  EXPECT_NEAR(ab.relative_motion_px, ba.relative_motion_px, 1e-12);
}

TEST(EstimateJoint, TranslationNoiseAveragesOutWithMoreFrames) {
  const Vec2 p{250, 140};
  const double sigma = 0.5;
  const LinkShape shape = shape_at(p, 400, 0, 400);
  auto mean_error = [&](int frames, double* mean_d) {
    std::mt19937 rng(1234 + frames);
    std::normal_distribution<double> noise(0.0, sigma);
    double err = 0.0, d = 0.0;
    const int trials = 30;
    for (int k = 0; k < trials; ++k) {
      Pair pair = jointed_pair(p, frames);
      for (int t = 1; t < frames; ++t) {  // the reference frame is exact by definition
        pair.a.motion[t].tx += noise(rng);
        pair.a.motion[t].ty += noise(rng);
        pair.b.motion[t].tx += noise(rng);
        pair.b.motion[t].ty += noise(rng);
      }
      const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
      EXPECT_TRUE(j.solvable);
      err += norm(j.position - p);
      d += j.coincidence_px;
    }
    *mean_d = d / trials;
    return err / trials;
  };
  double d_few = 0.0, d_many = 0.0;
  const double few = mean_error(10, &d_few);
  const double many = mean_error(250, &d_many);
  // The error falls like 1/sqrt(frames): a factor 5 between 10 and 250 frames.
  EXPECT_GT(few, 0.05);
  EXPECT_LT(many, 0.4 * few);
  // Residual of the two links' independent noise: sqrt(E|n_a - n_b|^2) = 2 sigma.
  EXPECT_NEAR(d_many, 2.0 * sigma, 0.1 * 2.0 * sigma);
}

TEST(EstimateJoint, PureRelativeTranslationHasNoJoint) {
  MotionTrack a, b;
  for (int t = 0; t < 30; ++t) {
    const Affine2 g = t == 0 ? Affine2::identity() : common_motion(t);
    a.motion.push_back(g);
    b.motion.push_back(Affine2::translation(2.0 * t, -1.0 * t) * g);
    a.valid.push_back(true);
    b.valid.push_back(true);
  }
  const LinkShape shape = shape_at({100, 100}, 100, 0, 100);
  const JointCandidate j = estimate_joint(0, 1, a, b, shape, shape, JointOptions{});
  EXPECT_FALSE(j.solvable);
  EXPECT_EQ(j.frames, 30);
  EXPECT_EQ(j.log_confidence, -std::numeric_limits<double>::infinity());
}

TEST(EstimateJoint, DeformationAlongOneAxisOnlyHasNoJoint) {
  // Link b only stretches along x about p: any point on the vertical line through p is a
  // fixed point, so the joint is not determined.
  const Vec2 p{80, 90};
  MotionTrack a, b;
  for (int t = 0; t < 20; ++t) {
    const Affine2 g = t == 0 ? Affine2::identity() : common_motion(t);
    a.motion.push_back(g);
    b.motion.push_back(g * about(p, 1.0 + 0.02 * t, 0.0, 0.0, 1.0));
    a.valid.push_back(true);
    b.valid.push_back(true);
  }
  const LinkShape shape = shape_at(p, 100, 0, 100);
  EXPECT_FALSE(estimate_joint(0, 1, a, b, shape, shape, JointOptions{}).solvable);
}

TEST(EstimateJoint, SmallButRealRotationIsSolved) {
  const Vec2 p{400, 300};
  const Pair pair = turning_pair(p, 0.005);  // at most ~5 degrees
  const MotionTrack &a = pair.a, &b = pair.b;
  // A forearm-sized support (40 px standard deviation) turns by ~3 px RMS: enough.
  const LinkShape shape = shape_at(p, 1600, 0, 1600);
  const JointCandidate j = estimate_joint(0, 1, a, b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_GT(j.relative_motion_px, JointOptions{}.min_relative_px);
  EXPECT_NEAR(j.position.x, p.x, 1e-6);
  EXPECT_NEAR(j.position.y, p.y, 1e-6);
}

TEST(EstimateJoint, TinyRotationIsSolvedWhenTurningIsNotAsked) {
  // Eq. 16 itself needs no more than the rotation floor: 0.002 rad a frame about p (at
  // most ~2 degrees) pins p exactly once the 2 px turning test is off.
  const Vec2 p{400, 300};
  const Pair pair = turning_pair(p, 0.002);
  const MotionTrack &a = pair.a, &b = pair.b;
  const LinkShape shape = shape_at(p, 100, 0, 100);
  JointOptions any_turn;
  any_turn.min_relative_px = 0.0;
  const JointCandidate j = estimate_joint(0, 1, a, b, shape, shape, any_turn);
  ASSERT_TRUE(j.solvable);
  EXPECT_NEAR(j.position.x, p.x, 1e-6);
  EXPECT_NEAR(j.position.y, p.y, 1e-6);
  EXPECT_FALSE(estimate_joint(0, 1, a, b, shape, shape, JointOptions{}).solvable);
}

TEST(EstimateJoint, LinksThatHardlyTurnedHaveNoJoint) {
  // The same exact rotation about p, but by at most ~1 degree: the smaller link's pixels
  // (10 px standard deviation) move 0.16 px RMS relative to the other, which estimation
  // noise matches anywhere. Its measure is reported even so, for the trace.
  const Vec2 p{400, 300};
  const Pair pair = turning_pair(p, 0.001);
  const MotionTrack &a = pair.a, &b = pair.b;
  const LinkShape small{p, 100, 0, 100, 400};
  const LinkShape large{{300, 300}, 4000, 0, 4000, 50000};
  const JointCandidate j = estimate_joint(0, 1, a, b, large, small, JointOptions{});
  EXPECT_FALSE(j.solvable);
  EXPECT_EQ(j.log_confidence, -std::numeric_limits<double>::infinity());
  // sqrt(mean_t theta_t^2 * (100 + 100)): theta_t = 0.001 t, t = 0..19.
  double mean_sq = 0.0;
  for (int t = 0; t < 20; ++t) mean_sq += 0.001 * t * 0.001 * t / 20.0;
  EXPECT_NEAR(j.relative_motion_px, std::sqrt(mean_sq * 200.0), 1e-3);
  JointOptions lenient;
  lenient.min_relative_px = 0.0;
  EXPECT_TRUE(estimate_joint(0, 1, a, b, large, small, lenient).solvable);
}

TEST(EstimateJoint, FramesWhereOneRegistrationSlippedAreSetAside) {
  // Link b's motion is 20-30 px wrong in the last 6 of 40 frames (a registration lost
  // far from the reference): without them the joint is exact, with them it is not.
  const Vec2 p{200, 150};
  Pair pair = jointed_pair(p, 40);
  for (int t = 34; t < 40; ++t) {
    pair.b.motion[t].tx += 20.0 + t - 34;
    pair.b.motion[t].ty -= 25.0;
  }
  const LinkShape shape = shape_at(p, 900, 0, 900);
  const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.frames, 40);
  EXPECT_EQ(j.inlier_frames, 34);
  EXPECT_NEAR(j.position.x, p.x, 1e-6);
  EXPECT_NEAR(j.position.y, p.y, 1e-6);
  EXPECT_NEAR(j.coincidence_px, 0.0, 1e-6);

  JointOptions every_frame;
  every_frame.outlier_rounds = 0;
  const JointCandidate all = estimate_joint(0, 1, pair.a, pair.b, shape, shape, every_frame);
  ASSERT_TRUE(all.solvable);
  EXPECT_EQ(all.inlier_frames, 40);
  EXPECT_GT(all.coincidence_px, 5.0);
  EXPECT_GT(norm(all.position - p), 1.0);
}

TEST(EstimateJoint, ASlipOfAFewPixelsIsSetAsideToo) {
  // Link b's motion 5 px off in 5 of 40 frames (a limb slid along its plain sleeve). The
  // least-squares joint through every frame takes part of the slip, so those frames' error
  // falls under the old 5 px floor, but not under the 3 px one: set aside, the joint is
  // exact again.
  const Vec2 p{200, 150};
  Pair pair = jointed_pair(p, 40);
  for (int t = 20; t < 25; ++t) pair.b.motion[t].tx += 5.0;
  const LinkShape shape = shape_at(p, 900, 0, 900);
  const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.inlier_frames, 35);
  EXPECT_NEAR(j.position.x, p.x, 1e-6);
  EXPECT_NEAR(j.position.y, p.y, 1e-6);
  JointOptions old_floor;
  old_floor.min_outlier_px = 5.0;
  const JointCandidate kept = estimate_joint(0, 1, pair.a, pair.b, shape, shape, old_floor);
  EXPECT_EQ(kept.inlier_frames, 40);
  EXPECT_GT(norm(kept.position - p), 0.1);
}

TEST(EstimateJoint, MostFramesDisagreeingIsNoJointToRescue) {
  // When more than a third of the frames disagree, they are the pair's motion, not
  // slips: all of them stay in Eq. 16-17 and the coincidence shows it.
  const Vec2 p{200, 150};
  Pair pair = jointed_pair(p, 40);
  for (int t = 26; t < 40; ++t) pair.b.motion[t].tx += 2.0 * (t - 16);  // 14 of 40: 20-46 px
  const LinkShape shape = shape_at(p, 900, 0, 900);
  const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.inlier_frames, 40);
  EXPECT_GT(j.coincidence_px, JointOptions{}.min_outlier_px);
}

TEST(EstimateJoint, TooFewCommonFramesIsUnsolvable) {
  Pair pair = jointed_pair({10, 20}, 6);
  for (int t = 2; t < 6; ++t) pair.b.valid[t] = false;  // only frames 0 and 1 in common
  const LinkShape shape = shape_at({10, 20}, 100, 0, 100);
  const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
  EXPECT_EQ(j.frames, 2);
  EXPECT_FALSE(j.solvable);
  JointOptions lenient;
  lenient.min_frames = 2;
  EXPECT_TRUE(estimate_joint(0, 1, pair.a, pair.b, shape, shape, lenient).solvable);
}

TEST(EstimateJoint, SkipsFramesInvalidInEitherTrack) {
  const Vec2 p{-20.5, 333.0};
  Pair pair = jointed_pair(p, 30);
  // Garbage where either track is unknown: it must not leak into the solution.
  for (int t : {3, 8, 9}) {
    pair.a.valid[t] = false;
    pair.a.motion[t] = {5.0, 2.0, -1.0, 0.1, 999.0, -777.0};
  }
  for (int t : {9, 15, 22}) {
    pair.b.valid[t] = false;
    pair.b.motion[t] = Affine2::translation(1e4, 1e4);
  }
  // A valid flag list shorter than the motions marks the tail unknown.
  pair.b.motion.push_back(Affine2::translation(-5e3, 0.0));
  pair.a.motion.push_back(Affine2::identity());
  pair.a.valid.push_back(true);
  const LinkShape shape = shape_at(p, 100, 0, 100);
  const JointCandidate j = estimate_joint(0, 1, pair.a, pair.b, shape, shape, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.frames, 30 - 5);
  EXPECT_NEAR(j.position.x, p.x, 1e-9);
  EXPECT_NEAR(j.position.y, p.y, 1e-9);
  EXPECT_NEAR(j.coincidence_px, 0.0, 1e-9);
}

TEST(EstimateJoint, ConfidenceMatchesEquations18To21OnAHandValue) {
  // Frames come in pairs with the same relative motion and translation offsets +e and -e
  // on link b: the offsets cancel in Eq. 16 (x* stays p) and each leaves |e| of residual,
  // so with K pairs plus the reference frame d = |e| sqrt(2K / (2K + 1)).
  const Vec2 p{50, 60};
  const Vec2 e{0.3, -0.4};  // |e| = 0.5
  const int pairs = 12;
  MotionTrack a{{Affine2::identity()}, {true}}, b{{Affine2::identity()}, {true}};
  for (int k = 1; k <= pairs; ++k) {
    for (double sign : {1.0, -1.0}) {
      const Affine2 rb = Affine2::rotation_about(0.05 * k, p);
      a.motion.push_back(Affine2::rotation_about(-0.03 * k, p));
      b.motion.push_back(Affine2::translation(sign * e.x, sign * e.y) * rb);
      a.valid.push_back(true);
      b.valid.push_back(true);
    }
  }
  // Shapes chosen so that, with the 1/12 px^2 footprint term, s_a = 0.5 * 2^2 / 2 = 1 and
  // s_b = 0.5 * 4^2 / 4 = 2.
  const double f = kPixelFootprintVariance;
  const LinkShape sa = shape_at({p.x - 2.0, p.y}, 2.0 - f, 0.0, 7.0);
  const LinkShape sb = shape_at({p.x, p.y + 4.0}, 9.0, 0.0, 4.0 - f);
  const JointCandidate j = estimate_joint(0, 1, a, b, sa, sb, JointOptions{});
  ASSERT_TRUE(j.solvable);
  EXPECT_EQ(j.frames, 2 * pairs + 1);
  EXPECT_NEAR(j.position.x, p.x, 1e-9);
  EXPECT_NEAR(j.position.y, p.y, 1e-9);
  const double d = 0.5 * std::sqrt(24.0 / 25.0);
  EXPECT_NEAR(j.coincidence_px, d, 1e-12);
  EXPECT_NEAR(j.s_a, 1.0, 1e-12);
  EXPECT_NEAR(j.s_b, 2.0, 1e-12);
  // log c = -log a_d - a_d d - 2 log a_s - a_s (s_a + s_b), a_d = a_s = 1.5.
  const double expected = -3.0 * std::log(1.5) - 1.5 * d - 1.5 * 3.0;
  EXPECT_NEAR(j.log_confidence, expected, 1e-12);
  EXPECT_NEAR(j.log_confidence, -6.4512422, 1e-6);  // the same, written out
}

TEST(EstimateJoint, ConfidenceFallsWithDistanceFromSupportsAndWithCoincidence) {
  const Vec2 p{200, 200};
  const Pair exact = jointed_pair(p, 30);
  Pair off = exact;
  for (int t = 1; t < 30; t += 2) off.b.motion[t].tx += 2.0;
  const LinkShape near_a = shape_at({p.x + 5, p.y}, 200, 0, 50);
  const LinkShape near_b = shape_at({p.x, p.y - 5}, 50, 0, 200);
  const LinkShape far_a = shape_at({p.x + 40, p.y}, 200, 0, 50);
  const LinkShape far_b = shape_at({p.x, p.y - 40}, 50, 0, 200);
  const JointOptions params;
  const JointCandidate best = estimate_joint(0, 1, exact.a, exact.b, near_a, near_b, params);
  const JointCandidate far = estimate_joint(0, 1, exact.a, exact.b, far_a, far_b, params);
  const JointCandidate loose = estimate_joint(0, 1, off.a, off.b, near_a, near_b, params);
  ASSERT_TRUE(best.solvable && far.solvable && loose.solvable);
  EXPECT_GT(far.s_a, best.s_a);
  EXPECT_GT(far.s_b, best.s_b);
  EXPECT_GT(loose.coincidence_px, best.coincidence_px + 0.5);
  EXPECT_GT(best.log_confidence, far.log_confidence);
  EXPECT_GT(best.log_confidence, loose.log_confidence);
}

TEST(AllJointCandidates, FindsTheJointsOfAChain) {
  // Link 0 is a static background; link 1 swings about p1 on it, link 2 about p2 on link 1.
  const Vec2 p1{300, 120}, p2{300, 220};
  std::vector<MotionTrack> tracks(3);
  for (int t = 0; t < 40; ++t) {
    const Affine2 m1 = Affine2::rotation_about(0.5 * std::sin(0.2 * t), p1);
    const Affine2 m2 = m1 * Affine2::rotation_about(0.8 * std::sin(0.13 * t + 0.3) - 0.8 * std::sin(0.3), p2);
    tracks[0].motion.push_back(Affine2::identity());
    tracks[1].motion.push_back(m1);
    tracks[2].motion.push_back(m2);
    for (MotionTrack& m : tracks) m.valid.push_back(true);
  }
  const std::vector<LinkShape> shapes{shape_at({320, 240}, 34133, 0, 19200), shape_at({300, 170}, 30, 0, 800),
                                      shape_at({300, 270}, 30, 0, 800)};
  const std::vector<JointCandidate> c = all_joint_candidates(tracks, shapes, JointOptions{});
  ASSERT_EQ(c.size(), 3u);
  EXPECT_EQ(c[0].a, 0);
  EXPECT_EQ(c[0].b, 1);
  EXPECT_EQ(c[1].a, 0);
  EXPECT_EQ(c[1].b, 2);
  EXPECT_EQ(c[2].a, 1);
  EXPECT_EQ(c[2].b, 2);
  EXPECT_NEAR(norm(c[0].position - p1), 0.0, 1e-9);
  EXPECT_NEAR(norm(c[2].position - p2), 0.0, 1e-9);
  EXPECT_NEAR(c[0].coincidence_px, 0.0, 1e-9);
  EXPECT_NEAR(c[2].coincidence_px, 0.0, 1e-9);
  // The background and the forearm share no fixed point.
  ASSERT_TRUE(c[1].solvable);
  EXPECT_GT(c[1].coincidence_px, 5.0);
  EXPECT_LT(c[1].log_confidence, c[0].log_confidence);
  EXPECT_LT(c[1].log_confidence, c[2].log_confidence);
}

TEST(LinkShapeTest, FilledRectangleHasTheKnownMoments) {
  cv::Mat mask = cv::Mat::zeros(40, 60, CV_8U);
  mask(cv::Rect(10, 5, 20, 8)).setTo(255);  // columns 10..29, rows 5..12
  const LinkShape s = shape_from_mask(mask);
  EXPECT_DOUBLE_EQ(s.area, 160.0);
  EXPECT_NEAR(s.mean.x, 19.5, 1e-9);
  EXPECT_NEAR(s.mean.y, 8.5, 1e-9);
  // Pixel centres of a w-wide run: variance (w^2 - 1) / 12; the area's w^2 / 12 is this
  // plus the footprint term.
  EXPECT_NEAR(s.cxx, (20.0 * 20.0 - 1.0) / 12.0, 1e-9);
  EXPECT_NEAR(s.cyy, (8.0 * 8.0 - 1.0) / 12.0, 1e-9);
  EXPECT_NEAR(s.cxy, 0.0, 1e-9);
  EXPECT_NEAR(s.cxx + kPixelFootprintVariance, 20.0 * 20.0 / 12.0, 1e-9);
}

TEST(LinkShapeTest, AnyNonzeroValueCountsAsSupport) {
  cv::Mat mask = cv::Mat::zeros(10, 10, CV_8U);
  mask.at<uchar>(2, 3) = 1;
  mask.at<uchar>(6, 7) = 200;
  const LinkShape s = shape_from_mask(mask);
  EXPECT_DOUBLE_EQ(s.area, 2.0);
  EXPECT_NEAR(s.mean.x, 5.0, 1e-12);
  EXPECT_NEAR(s.mean.y, 4.0, 1e-12);
  EXPECT_NEAR(s.cxy, 4.0, 1e-12);  // ((3-5)(2-4) + (7-5)(6-4)) / 2
}

TEST(LinkShapeTest, EmptyMaskHasNoSupportAndNoDistance) {
  const LinkShape s = shape_from_mask(cv::Mat::zeros(8, 8, CV_8U));
  EXPECT_EQ(s.area, 0.0);
  EXPECT_EQ(mahalanobis_half(s, {4, 4}), std::numeric_limits<double>::infinity());
}

TEST(Mahalanobis, IsZeroAtTheMeanAndMatchesAHandInverse) {
  // Sigma + I/12 = [[4, 1], [1, 2]], inverse = [[2, -1], [-1, 4]] / 7.
  const double f = kPixelFootprintVariance;
  const LinkShape s = shape_at({10, -5}, 4.0 - f, 1.0, 2.0 - f);
  EXPECT_EQ(mahalanobis_half(s, {10, -5}), 0.0);
  // v = (1, 2): vᵀ Sigma^-1 v = (2 - 4 + 16) / 7 = 2.
  EXPECT_NEAR(mahalanobis_half(s, {11, -3}), 1.0, 1e-12);
  // Symmetric about the mean.
  EXPECT_NEAR(mahalanobis_half(s, {9, -7}), 1.0, 1e-12);
}

TEST(Mahalanobis, ADegenerateLineIsRegularisedByThePixelFootprint) {
  // A diagonal one-pixel line has a rank-one covariance of its centres.
  cv::Mat mask = cv::Mat::zeros(20, 20, CV_8U);
  for (int i = 0; i < 9; ++i) mask.at<uchar>(i + 3, i + 3) = 1;
  const LinkShape s = shape_from_mask(mask);
  EXPECT_NEAR(s.cxx * s.cyy - s.cxy * s.cxy, 0.0, 1e-9);
  // One step across the line, (1, -1): an eigenvector of eigenvalue 0 + 1/12, so
  // s = 0.5 * 2 * 12 = 12. Along the line it is far smaller.
  const double across = mahalanobis_half(s, {s.mean.x + 1, s.mean.y - 1});
  EXPECT_NEAR(across, 12.0, 1e-9);
  EXPECT_LT(mahalanobis_half(s, {s.mean.x + 1, s.mean.y + 1}), 0.2);
}

}  // namespace
}  // namespace mn::acquire
