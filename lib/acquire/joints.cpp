// SPDX-License-Identifier: Apache-2.0
// Joint location, coincidence and confidence for link pairs (paper Eq. 16-21).
#include "acquire/joints.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

bool valid_at(const MotionTrack& m, int t) {
  return t < static_cast<int>(m.motion.size()) && t < static_cast<int>(m.valid.size()) && m.valid[t];
}

// A_ij = A_i - A_j and t_ij = t_i - t_j of Eq. 16: the residual of Eq. 15 at x is A_ij x + t_ij.
struct RelativeMotion {
  Eigen::Matrix2d a;
  Eigen::Vector2d t;
};

RelativeMotion relative(const Affine2& i, const Affine2& j) {
  RelativeMotion r;
  r.a << i.a11 - j.a11, i.a12 - j.a12, i.a21 - j.a21, i.a22 - j.a22;
  r.t << i.tx - j.tx, i.ty - j.ty;
  return r;
}

// The two links' motions a joint is estimated from.
struct PairMotion {
  const MotionTrack& ma;
  const MotionTrack& mb;
};

std::vector<int> frames_valid_in_both(const PairMotion& p) {
  const int n = static_cast<int>(std::min(p.ma.motion.size(), p.mb.motion.size()));
  std::vector<int> both;
  for (int t = 0; t < n; ++t)
    if (valid_at(p.ma, t) && valid_at(p.mb, t)) both.push_back(t);
  return both;
}

// Eq. 16 over the frames `used`, or false when they do not pin the point down.
//
// Why an unsolvable candidate is the right answer, not a guess: when A_i = A_j in every
// frame (the links only translate relative to each other) the residual A_ij x + t_ij is
// the same for every x, so every point is an equally good (or bad) joint and Eq. 16 has
// no unique solution. Such a pair is either one rigid body split in two or two bodies
// sliding past each other; neither has an observable rotational joint. The same holds
// along one direction when the relative deformation has rank one. Reporting -inf keeps
// the pair out of the tree, and a later window with relative rotation can find the
// joint (the paper's Sect. 7: extraction "has to be delayed until relative motion
// occurs"), instead of placing it wherever rounding noise happens to put it.
bool solve(const PairMotion& p, const std::vector<int>& used, const JointOptions& params, Eigen::Vector2d* x) {
  Eigen::Matrix2d normal = Eigen::Matrix2d::Zero();
  Eigen::Vector2d rhs = Eigen::Vector2d::Zero();
  for (int t : used) {
    const RelativeMotion r = relative(p.ma.motion[t], p.mb.motion[t]);
    normal += r.a.transpose() * r.a;
    rhs += r.a.transpose() * r.t;
  }
  const Eigen::Matrix2d mean_normal = normal / static_cast<double>(used.size());
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(mean_normal, Eigen::EigenvaluesOnly);
  const double floor = params.min_relative_rotation * params.min_relative_rotation;
  if (!(eig.eigenvalues()(0) >= floor)) return false;  // ascending order
  // The matrix is symmetric positive definite here, so LDLT is exact and stable.
  *x = -normal.ldlt().solve(rhs);
  return true;
}

// Where the two links carry x in frame t, apart: the residual of Eq. 15.
double residual(const PairMotion& p, int t, const Eigen::Vector2d& x) {
  const RelativeMotion r = relative(p.ma.motion[t], p.mb.motion[t]);
  return (r.a * x + r.t).norm();
}

// A frame in which one link's registration slipped to a wrong minimum (a fast leg far
// from the reference) carries the joint tens of pixels off and drags x* with it. Such
// frames are set aside from `used`, and Eq. 16-17 use the rest, while a slip stays the
// exception: a piece of background that the forearm covers for a third of the window is not.
void set_aside_slips(const PairMotion& p, const std::vector<int>& both, const JointOptions& params,
                     std::vector<int>* used, Eigen::Vector2d* x) {
  const int frames = static_cast<int>(both.size());
  for (int round = 0; round < params.outlier_rounds; ++round) {
    std::vector<double> e;
    for (int t : both) e.push_back(residual(p, t, *x));
    std::vector<double> sorted = e;
    std::nth_element(sorted.begin(), sorted.begin() + frames / 2, sorted.end());  // the upper median
    const double cutoff = std::max(params.outlier_factor * sorted[frames / 2], params.min_outlier_px);
    std::vector<int> kept;
    for (int i = 0; i < frames; ++i)
      if (e[i] <= cutoff) kept.push_back(both[i]);
    const double least = std::max(static_cast<double>(params.min_frames), params.min_inlier_share * frames);
    if (kept == *used || static_cast<double>(kept.size()) < least) break;
    Eigen::Vector2d next;
    if (!solve(p, kept, params, &next)) break;
    *used = kept;
    *x = next;
  }
}

// How far link s turned about x relative to the other, RMS over its support and the
// frames: E|A_ij (p - x)|^2 = tr(A Sigma A^T) + |A (mu - x)|^2 over its pixels p.
double turned(const PairMotion& p, const std::vector<int>& used, const Eigen::Vector2d& x, const LinkShape& s) {
  Eigen::Matrix2d cov;
  cov << s.cxx, s.cxy, s.cxy, s.cyy;
  const Eigen::Vector2d off(s.mean.x - x(0), s.mean.y - x(1));
  double turn_sq = 0.0;
  for (int t : used) {
    const RelativeMotion r = relative(p.ma.motion[t], p.mb.motion[t]);
    turn_sq += (r.a * cov * r.a.transpose()).trace() + (r.a * off).squaredNorm();
  }
  return std::sqrt(turn_sq / static_cast<double>(used.size()));
}

// Eq. 17 and Eq. 18-21 for the solvable joint x over the frames `used`, into c.
void score(const PairMotion& p, const std::vector<int>& used, const Eigen::Vector2d& x, const LinkShape& sa,
           const LinkShape& sb, const JointOptions& params, JointCandidate* c) {
  // Eq. 17 from the per-frame residuals rather than the expanded quadratic, which would
  // subtract large, nearly equal numbers when the joint is good.
  double sum_sq = 0.0;
  for (int t : used) {
    const double e = residual(p, t, x);
    sum_sq += e * e;
  }
  c->solvable = true;
  c->position = {x(0), x(1)};
  c->coincidence_px = std::sqrt(sum_sq / static_cast<double>(used.size()));
  c->s_a = mahalanobis_half(sa, c->position);
  c->s_b = mahalanobis_half(sb, c->position);
  // Eq. 18-21 in the log domain: c = (1/a_d) e^{-a_d d} (1/a_s^2) e^{-a_s (s_a + s_b)}.
  // The paper's densities carry 1/a rather than a as their factor; with fixed a_d, a_s
  // that is a constant shift and cannot change which edges the tree keeps.
  c->log_confidence = -std::log(params.a_d) - params.a_d * c->coincidence_px - 2.0 * std::log(params.a_s) -
                      params.a_s * (c->s_a + c->s_b);
}

}  // namespace

LinkShape shape_from_mask(const cv::Mat& mask) {
  LinkShape s;
  if (mask.empty()) return s;
  // binaryImage = true: every nonzero pixel weighs 1, whatever its value.
  const cv::Moments m = cv::moments(mask, /*binaryImage=*/true);
  if (m.m00 <= 0.0) return s;
  s.area = m.m00;
  s.mean = {m.m10 / m.m00, m.m01 / m.m00};
  s.cxx = m.mu20 / m.m00;
  s.cxy = m.mu11 / m.m00;
  s.cyy = m.mu02 / m.m00;
  return s;
}

double mahalanobis_half(const LinkShape& shape, Vec2 x) {
  if (!(shape.area > 0.0)) return std::numeric_limits<double>::infinity();
  const double sxx = shape.cxx + kPixelFootprintVariance;
  const double syy = shape.cyy + kPixelFootprintVariance;
  const double sxy = shape.cxy;
  const double det = sxx * syy - sxy * sxy;
  // A valid covariance plus the footprint term has det >= (1/12)^2; anything else is a
  // malformed hand-made shape, for which no finite distance is meaningful.
  if (!(det > 0.0)) return std::numeric_limits<double>::infinity();
  const double dx = x.x - shape.mean.x, dy = x.y - shape.mean.y;
  // (x - mu)ᵀ Sigma^-1 (x - mu) with the 2x2 inverse written out.
  const double q = (syy * dx * dx - 2.0 * sxy * dx * dy + sxx * dy * dy) / det;
  return 0.5 * q;
}

JointCandidate estimate_joint(int a, int b, const MotionTrack& ma, const MotionTrack& mb, const LinkShape& sa,
                              const LinkShape& sb, const JointOptions& params) {
  JointCandidate c;
  c.a = a;
  c.b = b;
  c.log_confidence = -std::numeric_limits<double>::infinity();

  const PairMotion p{ma, mb};
  const std::vector<int> both = frames_valid_in_both(p);
  const int frames = static_cast<int>(both.size());
  c.frames = frames;
  if (frames < std::max(1, params.min_frames)) return c;

  std::vector<int> used = both;
  c.inlier_frames = frames;
  Eigen::Vector2d x;
  if (!solve(p, used, params, &x)) return c;
  set_aside_slips(p, both, params, &used, &x);
  c.inlier_frames = static_cast<int>(used.size());

  // Of two links of one area, the one that turned less, whichever order they came in.
  c.relative_motion_px = sa.area < sb.area   ? turned(p, used, x, sa)
                         : sb.area < sa.area ? turned(p, used, x, sb)
                                             : std::min(turned(p, used, x, sa), turned(p, used, x, sb));
  // Two links that kept still relative to each other (a patch of background the arm
  // passes over, against the background) put x* wherever their estimation noise meets;
  // its d is small precisely because nothing moved. Such a pair has no joint to find.
  if (c.relative_motion_px < params.min_relative_px) return c;
  score(p, used, x, sa, sb, params, &c);
  return c;
}

std::vector<JointCandidate> all_joint_candidates(const std::vector<MotionTrack>& tracks,
                                                 const std::vector<LinkShape>& shapes, const JointOptions& params) {
  const int links = static_cast<int>(std::min(tracks.size(), shapes.size()));
  std::vector<JointCandidate> out;
  out.reserve(static_cast<size_t>(links) * static_cast<size_t>(std::max(links - 1, 0)) / 2);
  for (int i = 0; i < links; ++i)
    for (int j = i + 1; j < links; ++j)
      out.push_back(estimate_joint(i, j, tracks[i], tracks[j], shapes[i], shapes[j], params));
  return out;
}

}  // namespace mn::acquire
