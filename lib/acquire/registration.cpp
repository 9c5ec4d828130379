// SPDX-License-Identifier: Apache-2.0
// Gauss-Newton affine registration with backtracking line search (see registration.h).
#include "acquire/registration.h"

#include <Eigen/Dense>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "kernels/sobel.h"
#include "kernels/warp_kernels.h"

namespace mn::acquire {

GradImage make_grad_image(const cv::Mat& image32f) {
  CV_Assert(image32f.type() == CV_32F);
  GradImage g;
  g.image = image32f;
  g.gx.create(image32f.size(), CV_32F);
  g.gy.create(image32f.size(), CV_32F);
  if (!image32f.empty())
    kernels::sobel_pair(image32f.ptr<float>(), static_cast<std::ptrdiff_t>(image32f.step1()), image32f.cols,
                        image32f.rows, g.gx.ptr<float>(), g.gy.ptr<float>(), static_cast<std::ptrdiff_t>(g.gx.step1()));
  return g;
}

std::vector<cv::Mat> float_pyramid(const cv::Mat& image8u, int levels) {
  std::vector<cv::Mat> out;
  // 8-bit to float, element by element (the channels stay): cv::Mat::convertTo's own
  // set-up cost more than the conversion on the small crops of the link walk.
  CV_Assert(image8u.depth() == CV_8U);
  cv::Mat cur(image8u.size(), CV_MAKETYPE(CV_32F, image8u.channels()));
  const int row_elements = image8u.cols * image8u.channels();
  for (int y = 0; y < image8u.rows; ++y) {
    const std::uint8_t* src = image8u.ptr<std::uint8_t>(y);
    float* dst = cur.ptr<float>(y);
    for (int i = 0; i < row_elements; ++i) dst[i] = src[i];
  }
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

std::vector<GradImage> grad_pyramid(const cv::Mat& gray8u, int levels) {
  std::vector<GradImage> out;
  for (const cv::Mat& level : float_pyramid(gray8u, levels)) out.push_back(make_grad_image(level));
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

kernels::PlaneF plane_of(const cv::Mat& m) {
  return {m.ptr<float>(), m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step1())};
}

kernels::AffineF affine_f(const Affine2& m) {
  return {static_cast<float>(m.a11), static_cast<float>(m.a12), static_cast<float>(m.a21),
          static_cast<float>(m.a22), static_cast<float>(m.tx),  static_cast<float>(m.ty)};
}

namespace {

Affine2 apply_step(const Affine2& m, const Eigen::Matrix<double, 6, 1>& d, double a) {
  return {m.a11 + a * d[0], m.a12 + a * d[1], m.a21 + a * d[2], m.a22 + a * d[3], m.tx + a * d[4], m.ty + a * d[5]};
}

// Columns: how (a, b, tx, ty) of the similarity [[a, -b], [b, a]] + t move the affine
// parameters (A11, A12, A21, A22, t1, t2).
const Eigen::Matrix<double, 6, 4> kSimilarityBasis = (Eigen::Matrix<double, 6, 4>() << 1, 0, 0, 0,  //
                                                      0, -1, 0, 0,                                  //
                                                      0, 1, 0, 0,                                   //
                                                      1, 0, 0, 0,                                   //
                                                      0, 0, 1, 0,                                   //
                                                      0, 0, 0, 1)
                                                         .finished();

// Columns: how (a, b) of a similarity [[a, -b], [b, a]] that holds the pin p in place
// (t = q - A p) move the affine parameters: dA as above, dt = -dA p.
Eigen::Matrix<double, 6, 2> pinned_basis(Vec2 p) {
  Eigen::Matrix<double, 6, 2> b;
  b << 1, 0,      //
      0, -1,      //
      0, 1,       //
      1, 0,       //
      -p.x, p.y,  //
      -p.y, -p.x;
  return b;
}

// Solves the Gauss-Newton step restricted to the columns of `basis` (with damping).
template <int K>
Eigen::Matrix<double, 6, 1> subspace_step(const Eigen::Matrix<double, 6, 6>& H, const Eigen::Matrix<double, 6, 1>& g,
                                          const Eigen::Matrix<double, 6, K>& basis, double damping) {
  const Eigen::Matrix<double, K, K> Hs = basis.transpose() * H * basis;
  Eigen::Matrix<double, K, K> Hd = Hs;
  for (int i = 0; i < K; ++i) Hd(i, i) += damping * Hs(i, i) + 1e-9;
  return basis * Hd.ldlt().solve(basis.transpose() * g);
}

Affine2 starting_motion(const Affine2& init, const RegistrationOptions& o) {
  if (o.model == MotionModel::kAffine) return init;
  Affine2 s = nearest_similarity(init).to_affine();
  if (o.model == MotionModel::kPinnedSimilarity) {
    const Vec2 want = init.apply(o.pin), got = s.apply(o.pin);
    s.tx += want.x - got.x;
    s.ty += want.y - got.y;
  }
  return s;
}

}  // namespace

RegistrationResult register_affine(const std::vector<WeightedPixel>& pixels, const GradImage& frame,
                                   const Affine2& init, const RegistrationOptions& o) {
  PixelArrays arrays;
  for (const auto& p : pixels) arrays.push(p.x, p.y, p.value, p.weight);
  return register_affine(arrays.view(), frame, init, o);
}

RegistrationResult register_affine(const kernels::Support& support, const GradImage& frame, const Affine2& init,
                                   const RegistrationOptions& o) {
  RegistrationResult res;
  res.motion = starting_motion(init, o);
  double total_weight = 0.0;
  double cx = 0.0, cy = 0.0;
  for (std::size_t i = 0; i < support.n; ++i) {
    total_weight += support.weight[i];
    cx += support.weight[i] * support.x[i];
    cy += support.weight[i] * support.y[i];
  }
  if (support.n == 0 || total_weight <= 0.0 || frame.width() < 2 || frame.height() < 2) return res;
  cx /= total_weight;
  cy /= total_weight;
  // The support's extent, to turn a parameter step into a displacement for the stop test.
  double radius2 = 1.0;
  for (std::size_t i = 0; i < support.n; ++i)
    radius2 = std::max(radius2, (support.x[i] - cx) * (support.x[i] - cx) + (support.y[i] - cy) * (support.y[i] - cy));
  const double radius = std::sqrt(radius2);

  const kernels::PlaneF image = plane_of(frame.image), gx = plane_of(frame.gx), gy = plane_of(frame.gy);
  const float huber = static_cast<float>(o.huber_px);
  kernels::CostSums cur = kernels::huber_cost(support, image, affine_f(res.motion), huber);
  for (int it = 0; it < o.iterations; ++it) {
    const Affine2& m = res.motion;
    kernels::NormalEquations ne;
    kernels::gauss_newton_sums(support, image, gx, gy, affine_f(m), huber, &ne);
    Eigen::Matrix<double, 6, 6> H;
    Eigen::Matrix<double, 6, 1> g;
    for (int i = 0, k = 0; i < 6; ++i) {
      for (int j = 0; j <= i; ++j, ++k) H(i, j) = H(j, i) = ne.h[k];
      g[i] = ne.g[i];
    }
    Eigen::Matrix<double, 6, 1> d;
    if (o.model == MotionModel::kSimilarity) {
      // The similarity's step (da, db, dtx, dty) moves the affine parameters by P times it.
      d = subspace_step<4>(H, g, kSimilarityBasis, o.damping);
    } else if (o.model == MotionModel::kPinnedSimilarity) {
      d = subspace_step<2>(H, g, pinned_basis(o.pin), o.damping);
    } else {
      for (int i = 0; i < 6; ++i) H(i, i) += o.damping * H(i, i) + 1e-9;
      d = H.ldlt().solve(g);
    }
    if (!d.allFinite()) break;
    // Backtracking: accept the first step length that lowers the cost.
    bool accepted = false;
    for (double step = 1.0; step >= 0.125; step *= 0.5) {
      const Affine2 cand = apply_step(m, d, step);
      const kernels::CostSums t = kernels::huber_cost(support, image, affine_f(cand), huber);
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
