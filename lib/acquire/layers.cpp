// SPDX-License-Identifier: Apache-2.0
// Layered EM motion segmentation (see layers.h for the model and its equations).
#include "acquire/layers.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "acquire/registration.h"
#include "kernels/layer_terms.h"
#include "kernels/warp_kernels.h"

namespace mn::acquire {
namespace {

constexpr double kLog2Pi = 1.8378770664093453;

// The images of one pyramid level.
struct Level {
  int w = 0, h = 0;
  GradImage ref;
  cv::Mat ref_rgb[3];             // the reference's colour channels, CV_32F planes
  std::vector<GradImage> frames;  // one per pass frame
};

// Residual log-likelihood sum_f log N(r_if; sigma_i) of Eq. 3 for every pixel of one
// layer, with frames where the warped point leaves the image counted at the outlier
// density so that leaving the frame favours no layer.
void residual_loglik(const Level& lv, const std::vector<Affine2>& motion, double sigma, double outlier_log,
                     cv::Mat* out) {
  const float inv2s2 = static_cast<float>(0.5 / (sigma * sigma));
  const float log_norm = static_cast<float>(-0.5 * kLog2Pi - std::log(sigma));
  out->create(lv.h, lv.w, CV_32F);
  out->setTo(0);
  for (std::size_t f = 0; f < lv.frames.size(); ++f) {
    const kernels::PlaneF frame = plane_of(lv.frames[f].image);
    const kernels::AffineF m = affine_f(motion[f]);
    for (int y = 0; y < lv.h; ++y)
      kernels::gaussian_loglik_row(lv.ref.image.ptr<float>(y), y, lv.w, frame, m, log_norm, inv2s2,
                                   static_cast<float>(outlier_log), out->ptr<float>(y));
  }
}

// Adds a layer's shape and colour terms (Eq. 5, 6) to its log-likelihood plane.
void add_shape_color(const Level& lv, const kernels::LayerTerms& t, cv::Mat* ll) {
  if (!t.shape && !t.colour) return;
  for (int y = 0; y < lv.h; ++y)
    kernels::add_layer_terms_row(lv.ref_rgb[0].ptr<float>(y), lv.ref_rgb[1].ptr<float>(y), lv.ref_rgb[2].ptr<float>(y),
                                 y, lv.w, t, ll->ptr<float>(y));
}

// Mean-field E-step: lambda_k(x) proportional to L_k(x) exp(beta * sum of the
// neighbours' lambda_k), iterated (the MRF prior of [5]). Each sweep reads the previous
// one's posteriors only (a Jacobi sweep); it writes row y back once row y + 1 no longer
// needs it, so two rows of scratch per label do instead of a second set of planes.
void mean_field(const std::vector<cv::Mat>& loglik, int sweeps, double beta, std::vector<cv::Mat>* lambda) {
  const int n = static_cast<int>(loglik.size());
  const int h = loglik[0].rows, w = loglik[0].cols;
  const bool warm = lambda->size() == loglik.size() && (*lambda)[0].size() == loglik[0].size();
  if (!warm) lambda->assign(n, cv::Mat());
  // One continuous layout for every plane, as the kernel wants.
  for (int k = 0; k < n; ++k) {
    cv::Mat& q = (*lambda)[k];
    if (!warm)
      q = cv::Mat(h, w, CV_32F, cv::Scalar(1.0f / n));
    else if (!q.isContinuous())
      q = q.clone();
  }
  std::vector<float> rows(static_cast<std::size_t>(2) * n * w);
  std::vector<const float*> llp(n), qp(n);
  std::vector<float*> out(n);
  for (int k = 0; k < n; ++k) {
    llp[k] = loglik[k].ptr<float>();
    qp[k] = (*lambda)[k].ptr<float>();
  }
  auto row_of = [&](int y, int k) { return rows.data() + (static_cast<std::size_t>(y % 2) * n + k) * w; };
  for (int s = 0; s <= sweeps; ++s) {
    // The first sweep of a cold start is the likelihood alone.
    const float b = static_cast<float>(s == 0 && !warm ? 0.0 : beta);
    for (int y = 0; y < h; ++y) {
      for (int k = 0; k < n; ++k) out[k] = row_of(y, k);
      kernels::mean_field_row({llp.data(), qp.data(), out.data(), n, w, h, w}, y, b);
      if (y > 0)
        for (int k = 0; k < n; ++k) std::copy_n(row_of(y - 1, k), w, (*lambda)[k].ptr<float>(y - 1));
    }
    for (int k = 0; k < n; ++k) std::copy_n(row_of(h - 1, k), w, (*lambda)[k].ptr<float>(h - 1));
  }
}

// The shape and colour parts of Psi (Eq. 7) from the current posteriors (moments
// weighted by lambda), with the inverses and weights the E-step adds them with; a term
// is off when it is not used or its covariance is singular.
kernels::LayerTerms estimate_model(const Level& lv, const cv::Mat& lambda, int level, const LayerOptions& o) {
  kernels::LayerTerms m;
  m.shape_weight = o.use_shape ? o.shape_weight : 0.0;
  m.colour_weight = o.use_color ? o.color_weight : 0.0;
  double sw = 0, sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  cv::Vec3d c1(0, 0, 0);
  cv::Matx33d c2 = cv::Matx33d::zeros();
  for (int y = 0; y < lv.h; ++y) {
    const float* l = lambda.ptr<float>(y);
    const float *r = lv.ref_rgb[0].ptr<float>(y), *g = lv.ref_rgb[1].ptr<float>(y), *b = lv.ref_rgb[2].ptr<float>(y);
    for (int x = 0; x < lv.w; ++x) {
      const double w = l[x];
      if (w < 1e-4) continue;
      sw += w;
      sx += w * x;
      sy += w * y;
      sxx += w * x * x;
      sxy += w * x * y;
      syy += w * y * y;
      const cv::Vec3d c(r[x], g[x], b[x]);
      c1 += w * c;
      c2 += w * (c * c.t());
    }
  }
  if (sw < 8.0) return m;  // too small to say anything about its shape or colour
  const double s = std::ldexp(1.0, -level);
  m.mx = sx / sw;
  m.my = sy / sw;
  const double cxx = sxx / sw - m.mx * m.mx + o.shape_floor * s * s;
  const double cyy = syy / sw - m.my * m.my + o.shape_floor * s * s;
  const double cxy = sxy / sw - m.mx * m.my;
  const double det = cxx * cyy - cxy * cxy;
  if (det > 1e-9) {
    m.ixx = cyy / det;
    m.iyy = cxx / det;
    m.ixy = -cxy / det;
    m.shape_log_norm = -std::log(2 * M_PI) - 0.5 * std::log(det);
    m.shape = m.shape_weight > 0;
  }
  const cv::Vec3d mean = c1 / sw;
  cv::Matx33d cov = c2 * (1.0 / sw) - mean * mean.t();
  for (int i = 0; i < 3; ++i) cov(i, i) += o.color_floor;
  const double cdet = cv::determinant(cov);
  if (cdet > 1e-9) {
    const cv::Matx33d inverse = cov.inv();
    for (int i = 0; i < 3; ++i) {
      m.mean[i] = mean[i];
      for (int k = 0; k < 3; ++k) m.inverse[i * 3 + k] = inverse(i, k);
    }
    m.colour_log_norm = -1.5 * kLog2Pi - 0.5 * std::log(cdet);
    m.colour = m.colour_weight > 0;
  }
  return m;
}

// The pixels whose posterior is at least min_weight, into `px` (whose storage is reused).
void support_pixels(const Level& lv, const cv::Mat& lambda, double min_weight, PixelArrays* px) {
  px->clear();
  for (int y = 0; y < lv.h; ++y) {
    const float* l = lambda.ptr<float>(y);
    const float* i0 = lv.ref.image.ptr<float>(y);
    for (int x = 0; x < lv.w; ++x)
      if (l[x] >= min_weight) px->push(static_cast<float>(x), static_cast<float>(y), i0[x], l[x]);
  }
}

// Pyramids of the reference (gray + colour) and of every pass frame.
std::vector<Level> build_levels(const FrameWindow& w, int ref, const std::vector<int>& frames, int levels) {
  const int F = static_cast<int>(frames.size());
  std::vector<Level> lv(levels);
  const auto ref_g = grad_pyramid(w.gray[ref], levels);
  const auto ref_c = float_pyramid(w.rgb[ref], levels);
  std::vector<std::vector<GradImage>> fr;
  for (int f : frames) fr.push_back(grad_pyramid(w.gray[f], levels));
  for (int l = 0; l < levels; ++l) {
    lv[l].ref = ref_g[l];
    cv::split(ref_c[l], lv[l].ref_rgb);
    lv[l].w = ref_g[l].width();
    lv[l].h = ref_g[l].height();
    for (int f = 0; f < F; ++f) lv[l].frames.push_back(fr[f][l]);
  }
  return lv;
}

// What the EM refines from level to level.
struct EmState {
  std::vector<std::vector<Affine2>> motion;  // per layer and frame, level-0 coordinates throughout
  std::vector<double> sigma;                 // per layer
  std::vector<cv::Mat> lambda;               // K layers + outliers, at the current level
};

// The caller's posteriors at the coarsest level, or none when they do not fit.
std::vector<cv::Mat> starting_lambda(const std::vector<cv::Mat>* init_lambda, int K, const Level& coarsest) {
  std::vector<cv::Mat> lambda;
  if (init_lambda && static_cast<int>(init_lambda->size()) == K + 1)
    for (const cv::Mat& m : *init_lambda) {
      cv::Mat small;
      cv::resize(m, small, cv::Size(coarsest.w, coarsest.h), 0, 0, cv::INTER_AREA);
      lambda.push_back(small);
    }
  return lambda;
}

// A layer's motion over the pass frames at pyramid level l.
std::vector<Affine2> motion_at_level(const std::vector<Affine2>& motion, int l, int F) {
  std::vector<Affine2> ml(F);
  for (int f = 0; f < F; ++f) ml[f] = affine_to_level(motion[f], l);
  return ml;
}

// The E-step at level l, the shape and colour terms with it once `models` are known;
// `ll` is its scratch.
void e_step(const Level& L, int l, const std::vector<kernels::LayerTerms>* models, const LayerOptions& o,
            double outlier_log, std::vector<cv::Mat>* ll, EmState* s) {
  const int K = static_cast<int>(s->motion.size());
  const int F = static_cast<int>(L.frames.size());
  ll->resize(K + 1);
  for (int k = 0; k < K; ++k) {
    residual_loglik(L, motion_at_level(s->motion[k], l, F), s->sigma[k], outlier_log, &(*ll)[k]);
    if (models) add_shape_color(L, (*models)[k], &(*ll)[k]);
  }
  double out = F * outlier_log;
  if (models && o.use_shape) out += -o.shape_weight * std::log(static_cast<double>(L.w) * L.h);
  if (models && o.use_color) out += -o.color_weight * 3.0 * std::log(256.0);
  (*ll)[K].create(L.h, L.w, CV_32F);
  (*ll)[K].setTo(static_cast<float>(out));
  mean_field(*ll, o.mrf_iterations, o.mrf_beta, &s->lambda);
}

// M-step (Eq. 10): every layer and frame registered independently.
void register_layers(const Level& L, int l, const LayerOptions& o, PixelArrays* px, EmState* s) {
  RegistrationOptions ro;
  ro.iterations = o.gn_iterations;
  const int K = static_cast<int>(s->motion.size());
  const int F = static_cast<int>(L.frames.size());
  for (int k = 0; k < K; ++k) {
    support_pixels(L, s->lambda[k], o.min_weight, px);
    if (px->size() < 12) continue;
    for (int f = 0; f < F; ++f) {
      const RegistrationResult r = register_affine(px->view(), L.frames[f], affine_to_level(s->motion[k][f], l), ro);
      s->motion[k][f] = affine_from_level(r.motion, l);
    }
  }
}

// Psi (Eq. 7): sigma from the weighted residuals, shape and colour moments.
void update_psi(const Level& L, int l, const LayerOptions& o, PixelArrays* px, EmState* s,
                std::vector<kernels::LayerTerms>* models) {
  const int K = static_cast<int>(s->motion.size());
  const int F = static_cast<int>(L.frames.size());
  for (int k = 0; k < K; ++k) {
    const std::vector<Affine2> ml = motion_at_level(s->motion[k], l, F);
    // Weighted squared residuals over the pixels that carry the layer at all.
    support_pixels(L, s->lambda[k], 1e-3, px);
    const kernels::Support support = px->view();
    double wsq = 0, wsum = 0;
    for (int f = 0; f < F; ++f) {
      const kernels::CostSums c = kernels::huber_cost(support, plane_of(L.frames[f].image), affine_f(ml[f]), 1e30f);
      wsq += c.sq;
      wsum += c.weight;
    }
    if (wsum > 8.0) s->sigma[k] = std::max(o.min_sigma, std::sqrt(wsq / wsum));
    (*models)[k] = estimate_model(L, s->lambda[k], l, o);
  }
}

// EM at pyramid level l, from the coarser level's posteriors (or a first E-step).
void em_at_level(const Level& L, int l, const LayerOptions& o, double outlier_log, EmState* s) {
  if (!s->lambda.empty() && s->lambda[0].cols != L.w)
    for (auto& m : s->lambda) {
      cv::Mat up;
      cv::resize(m, up, cv::Size(L.w, L.h), 0, 0, cv::INTER_LINEAR);
      m = up;
    }
  std::vector<kernels::LayerTerms> models(s->motion.size());
  std::vector<cv::Mat> ll;  // reused by every E-step of this level
  PixelArrays px;           // and by every layer's M-step
  if (s->lambda.empty()) e_step(L, l, nullptr, o, outlier_log, &ll, s);
  const int iters = l < static_cast<int>(o.iterations.size()) ? o.iterations[l] : o.iterations.back();
  for (int it = 0; it < iters; ++it) {
    register_layers(L, l, o, &px, s);
    update_psi(L, l, o, &px, s, &models);
    e_step(L, l, &models, o, outlier_log, &ll, s);
  }
}

}  // namespace

LayerPass segment_layers(const FrameWindow& w, int ref, const std::vector<int>& frames,
                         const std::vector<std::vector<Affine2>>& init, const LayerOptions& o,
                         const std::vector<cv::Mat>* init_lambda) {
  // The mean-field kernel keeps a pixel's labels on the stack: at most kMaxLabels with the outliers.
  const int K = std::min(static_cast<int>(init.size()), kernels::kMaxLabels - 1);
  const int levels = std::max(1, o.levels);
  const std::vector<Level> lv = build_levels(w, ref, frames, levels);
  EmState s;
  s.motion.assign(init.begin(), init.begin() + K);
  s.sigma.assign(K, 8.0);
  s.lambda = starting_lambda(init_lambda, K, lv[levels - 1]);
  const double outlier_log = std::log(o.outlier_residual);
  for (int l = levels - 1; l >= 0; --l) em_at_level(lv[l], l, o, outlier_log, &s);

  LayerPass pass;
  pass.width = lv[0].w;
  pass.height = lv[0].h;
  pass.lambda = s.lambda;
  pass.motion = s.motion;
  pass.sigma = s.sigma;
  pass.frames = frames;
  return pass;
}

cv::Mat pass_labels(const LayerPass& p) {
  const int n = static_cast<int>(p.lambda.size());
  cv::Mat labels(p.height, p.width, CV_32S);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x) {
      int best = 0;
      for (int k = 1; k < n; ++k)
        if (p.lambda[k].at<float>(y, x) > p.lambda[best].at<float>(y, x)) best = k;
      labels.at<int>(y, x) = best == n - 1 ? -1 : best;
    }
  return labels;
}

cv::Mat intersect_passes(const LayerPass& forward, const LayerPass& backward) {
  return combine_labels(pass_labels(forward), pass_labels(backward));
}

cv::Mat combine_labels(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat out(a.size(), CV_32S);
  for (int y = 0; y < a.rows; ++y)
    for (int x = 0; x < a.cols; ++x) {
      // Occlusion makes a pixel an outlier in the pass whose frames hide it, and only in
      // that one (Sect. 3.3): then the other pass decides. Two passes that name different
      // layers are a genuine ambiguity: outlier.
      const int la = a.at<int>(y, x), lb = b.at<int>(y, x);
      out.at<int>(y, x) = la == lb ? la : la < 0 ? lb : lb < 0 ? la : -1;
    }
  return out;
}

}  // namespace mn::acquire
