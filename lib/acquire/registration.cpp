// SPDX-License-Identifier: Apache-2.0
// Gauss-Newton affine registration with backtracking line search (see registration.h).
#include "acquire/registration.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {

GradImage make_grad_image(const cv::Mat& image32f) {
  GradImage g;
  g.image = image32f;
  // Sobel's 3x3 kernel sums to 8 times the central difference's slope.
  cv::Sobel(image32f, g.gx, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  cv::Sobel(image32f, g.gy, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
  return g;
}

std::vector<GradImage> grad_pyramid(const cv::Mat& gray8u, int levels) {
  std::vector<GradImage> out;
  cv::Mat cur;
  gray8u.convertTo(cur, CV_32F);
  for (int l = 0; l < levels; ++l) {
    out.push_back(make_grad_image(cur));
    if (l + 1 < levels) {
      cv::Mat next;
      cv::pyrDown(cur, next);
      cur = next;
    }
  }
  return out;
}

std::vector<cv::Mat> color_pyramid(const cv::Mat& rgb8u, int levels) {
  std::vector<cv::Mat> out;
  cv::Mat cur;
  rgb8u.convertTo(cur, CV_32FC3);
  for (int l = 0; l < levels; ++l) {
    out.push_back(cur);
    if (l + 1 < levels) {
      cv::Mat next;
      cv::pyrDown(cur, next);
      cur = next;
    }
  }
  return out;
}

namespace {
// Level coordinates from level-0 coordinates: x_l = s x + (s - 1) / 2 with s = 2^-level.
Affine2 level_map(int level) {
  const double s = std::ldexp(1.0, -level);
  return {s, 0.0, 0.0, s, 0.5 * (s - 1.0), 0.5 * (s - 1.0)};
}
}  // namespace

Affine2 affine_to_level(const Affine2& m, int level) {
  const Affine2 s = level_map(level);
  return compose(s, compose(m, *s.inverse()));
}

Affine2 affine_from_level(const Affine2& m, int level) {
  const Affine2 s = level_map(level);
  return compose(*s.inverse(), compose(m, s));
}

namespace {

struct CostTerms {
  double cost = 0.0, weight = 0.0, sq = 0.0, sq_weight = 0.0;
};

double huber(double r, double c) {
  const double a = std::fabs(r);
  return a <= c ? 0.5 * r * r : c * (a - 0.5 * c);
}

CostTerms evaluate(const std::vector<WeightedPixel>& px, const GradImage& f, const Affine2& m, double c) {
  CostTerms t;
  for (const auto& p : px) {
    const Vec2 q = m.apply({p.x, p.y});
    float v;
    if (!sample_bilinear(f.image, q.x, q.y, &v)) continue;
    const double r = p.value - v;
    t.cost += p.weight * huber(r, c);
    t.weight += p.weight;
    t.sq += p.weight * r * r;
  }
  return t;
}

Affine2 apply_step(const Affine2& m, const Eigen::Matrix<double, 6, 1>& d, double a) {
  return {m.a11 + a * d[0], m.a12 + a * d[1], m.a21 + a * d[2], m.a22 + a * d[3], m.tx + a * d[4], m.ty + a * d[5]};
}

}  // namespace

RegistrationResult register_affine(const std::vector<WeightedPixel>& pixels, const GradImage& frame,
                                   const Affine2& init, const RegistrationOptions& o) {
  RegistrationResult res;
  res.motion = init;
  double total_weight = 0.0;
  double cx = 0.0, cy = 0.0;
  for (const auto& p : pixels) {
    total_weight += p.weight;
    cx += p.weight * p.x;
    cy += p.weight * p.y;
  }
  if (pixels.empty() || total_weight <= 0.0) return res;
  cx /= total_weight;
  cy /= total_weight;
  // The support's extent, to turn a parameter step into a displacement for the stop test.
  double radius = 1.0;
  for (const auto& p : pixels) radius = std::max(radius, std::hypot(p.x - cx, p.y - cy));

  CostTerms cur = evaluate(pixels, frame, res.motion, o.huber_px);
  for (int it = 0; it < o.iterations; ++it) {
    Eigen::Matrix<double, 6, 6> H = Eigen::Matrix<double, 6, 6>::Zero();
    Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
    const Affine2& m = res.motion;
    for (const auto& p : pixels) {
      const Vec2 q = m.apply({p.x, p.y});
      float v = 0.f, gx = 0.f, gy = 0.f;
      if (!sample_bilinear(frame.image, q.x, q.y, &v)) continue;
      sample_bilinear(frame.gx, q.x, q.y, &gx);
      sample_bilinear(frame.gy, q.x, q.y, &gy);
      const double r = p.value - v;
      // IRLS weight of the Huber loss.
      const double a = std::fabs(r);
      const double w = p.weight * (a <= o.huber_px ? 1.0 : o.huber_px / a);
      Eigen::Matrix<double, 6, 1> J;
      J << gx * p.x, gx * p.y, gy * p.x, gy * p.y, gx, gy;
      H.selfadjointView<Eigen::Lower>().rankUpdate(J, w);
      g += w * r * J;
    }
    H = H.selfadjointView<Eigen::Lower>();
    for (int i = 0; i < 6; ++i) H(i, i) += o.damping * H(i, i) + 1e-9;
    const Eigen::Matrix<double, 6, 1> d = H.ldlt().solve(g);
    if (!d.allFinite()) break;
    // Backtracking: accept the first step length that lowers the cost.
    bool accepted = false;
    for (double step = 1.0; step >= 0.125; step *= 0.5) {
      const Affine2 cand = apply_step(m, d, step);
      const CostTerms t = evaluate(pixels, frame, cand, o.huber_px);
      // Compare mean costs over what stayed inside, guarding against steps that push the support out.
      if (t.weight >= 0.5 * cur.weight && t.cost / std::max(t.weight, 1e-12) < cur.cost / std::max(cur.weight, 1e-12)) {
        res.motion = cand;
        cur = t;
        accepted = true;
        ++res.iterations;
        const double moved = step * (std::hypot(d[4], d[5]) + radius * d.head<4>().cwiseAbs().maxCoeff());
        if (moved < o.min_step) it = o.iterations;
        break;
      }
    }
    if (!accepted) break;
  }
  res.cost = cur.cost / std::max(cur.weight, 1e-12);
  res.rms = std::sqrt(cur.sq / std::max(cur.weight, 1e-12));
  res.inside = cur.weight / total_weight;
  return res;
}

}  // namespace mn::acquire
