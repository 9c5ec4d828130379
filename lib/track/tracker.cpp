// SPDX-License-Identifier: Apache-2.0
// The particle-filter tracker (see tracker.h).
#include "track/tracker.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <utility>

#include "kernels/template_cost.h"
#include "kernels/warp_kernels_scalar.h"

namespace mn::track {
namespace {

// A link's usual cost is a slow running mean: the weight of each good frame's own cost.
constexpr double kBaselineWeight = 0.05;
constexpr double kBaselineKeep = 1 - kBaselineWeight;
static_assert(kBaselineKeep == 0.95, "the same double as the literal it replaces");
// A child whose centroid is this close to its joint (px) has no joint-to-centroid axis.
constexpr double kCentroidOnJointPx = 1e-6;
// Room for the arena's 64-byte alignment of every carved array, with margin.
constexpr std::size_t kCarveSlackBytes = 64 * (16 + 4 * kMaxLinks);

kernels::AffineF to_f(const Affine2& a) {
  return {static_cast<float>(a.a11), static_cast<float>(a.a12), static_cast<float>(a.a21),
          static_cast<float>(a.a22), static_cast<float>(a.tx),  static_cast<float>(a.ty)};
}

// splitmix64: small, fast, and the same sequence on every platform.
std::uint64_t next_u64(std::uint64_t* s) {
  std::uint64_t z = (*s += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}
double uniform01(std::uint64_t* s) { return (next_u64(s) >> 11) * (1.0 / 9007199254740992.0); }
double normal(std::uint64_t* s) {
  // Box-Muller; one of the pair is enough here.
  const double u1 = std::max(uniform01(s), 1e-300), u2 = uniform01(s);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

template <typename T>
T* carve(Arena* a, std::size_t count) {
  T* p = a->allocate_array<T>(count);
  return p;
}

// The temperature beta at which exp(-beta (c - min)) keeps `target` effective particles
// (ESS = (sum w)^2 / sum w^2 falls from n at beta = 0 as beta grows): log-bisection.
double annealing_beta(const float* c, int n, double target, double* w) {
  float lo_c = std::numeric_limits<float>::max();
  for (int k = 0; k < n; ++k) lo_c = std::min(lo_c, c[k]);
  auto ess = [&](double beta) {
    double s = 0, s2 = 0;
    for (int k = 0; k < n; ++k) {
      w[k] = std::exp(-beta * (c[k] - lo_c));
      s += w[k];
      s2 += w[k] * w[k];
    }
    return s * s / std::max(s2, 1e-300);
  };
  double lo = -14.0, hi = 6.0;  // log10 beta
  if (ess(std::pow(10.0, hi)) >= target) return std::pow(10.0, hi);
  for (int it = 0; it < 24; ++it) {
    const double mid = 0.5 * (lo + hi);
    (ess(std::pow(10.0, mid)) > target ? lo : hi) = mid;
  }
  const double beta = std::pow(10.0, lo);
  ess(beta);  // leaves the weights of the chosen beta in w
  return beta;
}

// Why `templates` cannot track `m` with `options`, or "" when they can.
std::string check_inputs(const Model& m, const std::vector<LinkTemplate>& templates, const TrackerOptions& options) {
  if (const std::string v = validate_model(m); !v.empty()) return "invalid model: " + v;
  if (templates.size() != m.links.size()) return "need one template per link";
  if (options.particles < 2) return "need at least 2 particles";
  if (m.width < 2 || m.height < 2) return "frames must be at least 2x2 pixels";
  for (std::size_t i = 0; i < templates.size(); ++i) {
    const LinkTemplate& tm = templates[i];
    const std::size_t k = tm.x.size();
    if (tm.y.size() != k || tm.value.size() != k || tm.weight.size() != k)
      return "link " + std::to_string(m.links[i].id) + "'s template arrays differ in length";
    double z = 0;
    for (float w : tm.weight) z += w;
    // A link with nothing to match would wander, and hold recovery back for ever.
    if (k == 0 || !(z > 0)) return "link " + std::to_string(m.links[i].id) + " has an empty template";
  }
  return {};
}

// Tips: how far each child's support reaches from its joint along its axis.
void set_tips(KinematicChain* chain, const std::vector<LinkTemplate>& templates) {
  for (int c = 0; c < chain->n; ++c) {
    ChainLink& l = chain->links[c];
    if (l.parent < 0) continue;
    const LinkTemplate& tm = templates[static_cast<std::size_t>(l.model_index)];
    if (norm(l.centroid - l.joint) < kCentroidOnJointPx)
      set_axis_from_support(&l, tm.x.data(), tm.y.data(), tm.x.size());
    double reach = 0;
    for (std::size_t k = 0; k < tm.x.size(); ++k)
      reach = std::max(reach, (tm.x[k] - l.joint.x) * l.axis.x + (tm.y[k] - l.joint.y) * l.axis.y);
    if (reach > 0) l.tip = l.joint + reach * l.axis;
  }
}

}  // namespace

std::string make_templates(const Model& m, const std::vector<const std::uint8_t*>& rgba,
                           const std::vector<std::ptrdiff_t>& strides, int max_pixels, std::vector<LinkTemplate>* out) {
  out->assign(m.links.size(), {});
  if (rgba.size() != m.links.size() || strides.size() != m.links.size())
    return "need one texture per link (" + std::to_string(m.links.size()) + "), got " + std::to_string(rgba.size());
  for (std::size_t i = 0; i < m.links.size(); ++i) {
    const BoxI& b = m.links[i].bbox;
    if (!rgba[i] || b.w <= 0 || b.h <= 0) return "link " + std::to_string(m.links[i].id) + " has no texture";
    int support = 0;
    for (int v = 0; v < b.h; ++v)
      for (int u = 0; u < b.w; ++u) support += rgba[i][v * strides[i] + 4 * u + 3] > 0;
    if (support == 0) return "link " + std::to_string(m.links[i].id) + "'s texture is fully transparent";
    // An even grid subsample: every step-th pixel each way.
    const int step = std::max(1, static_cast<int>(std::ceil(std::sqrt(double(support) / std::max(1, max_pixels)))));
    LinkTemplate& t = (*out)[i];
    for (int v = 0; v < b.h; v += step)
      for (int u = 0; u < b.w; u += step) {
        const std::uint8_t* px = rgba[i] + v * strides[i] + 4 * u;
        if (px[3] == 0) continue;
        t.x.push_back(static_cast<float>(b.x + u));
        t.y.push_back(static_cast<float>(b.y + v));
        // The gray the frames get from the library's own conversion (core/pixel_format.h:
        // (77 R + 150 G + 29 B + 128) >> 8), so that template and frame agree exactly.
        t.value.push_back(static_cast<float>((77 * px[0] + 150 * px[1] + 29 * px[2] + 128) >> 8));
        t.weight.push_back(px[3] / 255.0f);
      }
  }
  return {};
}

std::unique_ptr<Tracker> Tracker::create(const Model& m, const std::vector<LinkTemplate>& templates,
                                         const TrackerOptions& options, std::string* why) {
  auto fail = [&](std::string reason) {
    if (why) *why = std::move(reason);
    return std::unique_ptr<Tracker>();
  };
  if (std::string e = check_inputs(m, templates, options); !e.empty()) return fail(e);
  std::unique_ptr<Tracker> t(new Tracker());
  t->model_ = m;
  t->cfg_ = options;
  if (std::string e = build_chain(m, &t->chain_); !e.empty()) return fail(e);
  t->width_ = m.width;
  t->height_ = m.height;
  t->n_ = options.particles;
  set_tips(&t->chain_, templates);
  if (std::string e = t->carve_arena(templates); !e.empty()) return fail(e);
  t->rng_ = options.seed;
  t->reset();
  return t;
}

std::string Tracker::carve_arena(const std::vector<LinkTemplate>& templates) {
  const std::size_t px = static_cast<std::size_t>(width_) * height_;
  std::size_t tmpl_floats = 0;
  for (const LinkTemplate& tm : templates) tmpl_floats += 4 * tm.x.size();
  const std::size_t n = static_cast<std::size_t>(n_);
  const std::size_t bytes = 3 * px * sizeof(float) + 2 * n * sizeof(ChainState) + 2 * n * kMaxLinks * sizeof(Affine2) +
                            n * sizeof(kernels::AffineF) + n * sizeof(float) + 3 * n * sizeof(double) +
                            tmpl_floats * sizeof(float) + kCarveSlackBytes;
  arena_ = std::make_unique<Arena>(bytes);
  if (!arena_->valid()) return "cannot allocate the tracker's " + std::to_string(bytes) + " bytes";
  Arena* a = arena_.get();
  frame_ = carve<float>(a, px);
  gx_ = carve<float>(a, px);
  gy_ = carve<float>(a, px);
  particles_ = carve<ChainState>(a, n);
  scratch_ = carve<ChainState>(a, n);
  world_ = carve<Affine2>(a, n * kMaxLinks);
  world_scratch_ = carve<Affine2>(a, n * kMaxLinks);
  poses_ = carve<kernels::AffineF>(a, n);
  costs_ = carve<float>(a, n);
  weights_ = carve<double>(a, n);
  particle_cost_ = carve<double>(a, n);
  cost_scratch_ = carve<double>(a, n);
  for (int c = 0; c < chain_.n; ++c) {
    const LinkTemplate& tm = templates[static_cast<std::size_t>(chain_.links[c].model_index)];
    const std::size_t k = tm.x.size();
    float* buf = carve<float>(a, 4 * k);
    if (!buf) return "the tracker's arena is too small (a bug)";
    std::copy(tm.x.begin(), tm.x.end(), buf);
    std::copy(tm.y.begin(), tm.y.end(), buf + k);
    std::copy(tm.value.begin(), tm.value.end(), buf + 2 * k);
    std::copy(tm.weight.begin(), tm.weight.end(), buf + 3 * k);
    tmpl_[c] = {buf, buf + k, buf + 2 * k, buf + 3 * k, k};
  }
  if (!cost_scratch_ || !frame_) return "the tracker's arena is too small (a bug)";
  return {};
}

void Tracker::reset(const ChainState& start) {
  estimate_ = previous_ = last_good_ = start;
  for (double& c : cost_baseline_) c = -1;
  for (int k = 0; k < n_; ++k) particles_[k] = start;
  lost_.reset();
}

void Tracker::load_frame(const std::uint8_t* gray, std::ptrdiff_t stride) {
  const int w = width_, h = height_;
  for (int y = 0; y < h; ++y) {
    const std::uint8_t* row = gray + y * stride;
    float* out = frame_ + static_cast<std::ptrdiff_t>(y) * w;
    for (int x = 0; x < w; ++x) out[x] = row[x];
  }
  // Sobel / 8 (the central-difference slope, smoothed across), borders replicated: the
  // gradients registration uses, without OpenCV's temporary buffers in the frame loop.
  // The interior has no clamping, so that the compiler vectorises it; the two border
  // columns are done apart.
  for (int y = 0; y < h; ++y) {
    const float* up = frame_ + static_cast<std::ptrdiff_t>(std::max(y - 1, 0)) * w;
    const float* mid = frame_ + static_cast<std::ptrdiff_t>(y) * w;
    const float* dn = frame_ + static_cast<std::ptrdiff_t>(std::min(y + 1, h - 1)) * w;
    float* __restrict ox = gx_ + static_cast<std::ptrdiff_t>(y) * w;
    float* __restrict oy = gy_ + static_cast<std::ptrdiff_t>(y) * w;
    auto at = [&](int x, int l, int r) {
      ox[x] = ((up[r] - up[l]) + 2.0f * (mid[r] - mid[l]) + (dn[r] - dn[l])) * 0.125f;
      oy[x] = ((dn[l] - up[l]) + 2.0f * (dn[x] - up[x]) + (dn[r] - up[r])) * 0.125f;
    };
    at(0, 0, std::min(1, w - 1));
    for (int x = 1; x < w - 1; ++x) {
      ox[x] = ((up[x + 1] - up[x - 1]) + 2.0f * (mid[x + 1] - mid[x - 1]) + (dn[x + 1] - dn[x - 1])) * 0.125f;
      oy[x] = ((dn[x - 1] - up[x - 1]) + 2.0f * (dn[x] - up[x]) + (dn[x + 1] - up[x + 1])) * 0.125f;
    }
    if (w > 1) at(w - 1, w - 2, w - 1);
  }
}

void Tracker::stage(int i, double spread) {
  const ChainLink& l = chain_.links[i];
  const int pc = param_count(chain_, i);
  const double sd_root[4] = {cfg_.root_shift_px, cfg_.root_shift_px, cfg_.root_angle, cfg_.root_log_scale};
  const double sd_child[2] = {cfg_.child_angle, cfg_.child_log_scale};
  const double* sd = l.parent < 0 ? sd_root : sd_child;
  for (int k = 0; k < n_; ++k) {
    double* q = particles_[k].q[i];
    for (int d = 0; d < pc; ++d) q[d] += spread * sd[d] * normal(&rng_);
    const Affine2 local = local_transform(l, q);
    Affine2* row = world_ + static_cast<std::ptrdiff_t>(k) * kMaxLinks;
    row[i] = l.parent < 0 ? local : compose(row[l.parent], local);
    poses_[k] = to_f(row[i]);
  }
  const kernels::PlaneF plane{frame_, width_, height_, width_};
  kernels::template_costs(tmpl_[i], plane, poses_, static_cast<std::size_t>(n_), cfg_.outside_residual, costs_);
  for (int k = 0; k < n_; ++k) particle_cost_[k] += costs_[k];
  annealing_beta(costs_, n_, cfg_.effective_share * n_, weights_);

  // Systematic resampling: one uniform offset, n evenly spaced pointers into the CDF.
  double total = 0;
  for (int k = 0; k < n_; ++k) total += weights_[k];
  const double step = total / n_;
  double u = uniform01(&rng_) * step, cum = weights_[0];
  int src = 0;
  for (int k = 0; k < n_; ++k) {
    while (cum < u && src < n_ - 1) cum += weights_[++src];
    scratch_[k] = particles_[src];
    std::memcpy(world_scratch_ + static_cast<std::ptrdiff_t>(k) * kMaxLinks,
                world_ + static_cast<std::ptrdiff_t>(src) * kMaxLinks, sizeof(Affine2) * kMaxLinks);
    cost_scratch_[k] = particle_cost_[src];
    u += step;
  }
  std::swap(particles_, scratch_);
  std::swap(world_, world_scratch_);
  std::swap(particle_cost_, cost_scratch_);
}

void Tracker::refine(ChainState* p) {
  const kernels::PlaneF image{frame_, width_, height_, width_}, gx{gx_, width_, height_, width_},
      gy{gy_, width_, height_, width_};
  Affine2 world[kMaxLinks];
  for (int i = 0; i < chain_.n; ++i) {
    const ChainLink& l = chain_.links[i];
    const int pc = param_count(chain_, i);
    const Affine2 parent = l.parent < 0 ? Affine2::identity() : world[l.parent];
    double* q = p->q[i];
    auto world_of = [&](const double* qq) { return compose(parent, local_transform(l, qq)); };
    kernels::CostSums cur = kernels::huber_cost(tmpl_[i], image, to_f(world_of(q)), cfg_.huber);
    for (int it = 0; it < cfg_.refine_iterations && cur.weight > 0; ++it) {
      kernels::NormalEquations ne;
      kernels::gauss_newton_sums(tmpl_[i], image, gx, gy, to_f(world_of(q)), cfg_.huber, &ne);
      Eigen::Matrix<double, 6, 6> H;
      Eigen::Matrix<double, 6, 1> g;
      for (int r = 0, k = 0; r < 6; ++r) {
        for (int c = 0; c <= r; ++c, ++k) H(r, c) = H(c, r) = ne.h[k];
        g[r] = ne.g[r];
      }
      // How the affine parameters move with the link's own (central differences).
      Eigen::Matrix<double, 6, 4> D = Eigen::Matrix<double, 6, 4>::Zero();
      for (int d = 0; d < pc; ++d) {
        double qp[4], qm[4];
        std::copy(q, q + 4, qp);
        std::copy(q, q + 4, qm);
        const double h = 1e-5;
        qp[d] += h;
        qm[d] -= h;
        const auto a = world_of(qp).params(), b = world_of(qm).params();
        for (int r = 0; r < 6; ++r) D(r, d) = (a[r] - b[r]) / (2 * h);
      }
      // Fixed-size throughout (no heap in the frame loop): a child's two unused columns
      // are zero, and a unit diagonal there keeps the system solvable with a zero step.
      Eigen::Matrix4d Hq = D.transpose() * H * D;
      const Eigen::Vector4d gq = D.transpose() * g;
      for (int d = 0; d < 4; ++d) Hq(d, d) = d < pc ? Hq(d, d) * (1.0 + 1e-6) + 1e-9 : 1.0;
      const Eigen::Vector4d dq = Hq.ldlt().solve(gq);
      if (!dq.allFinite()) break;
      bool accepted = false;
      for (double s = 1.0; s >= 0.125 && !accepted; s *= 0.5) {
        double cand[4];
        for (int d = 0; d < 4; ++d) cand[d] = q[d] + (d < pc ? s * dq[d] : 0.0);
        const kernels::CostSums c = kernels::huber_cost(tmpl_[i], image, to_f(world_of(cand)), cfg_.huber);
        if (c.weight >= 0.5 * cur.weight &&
            c.cost / std::max(c.weight, 1e-12) < cur.cost / std::max(cur.weight, 1e-12)) {
          std::copy(cand, cand + 4, q);
          cur = c;
          accepted = true;
        }
      }
      if (!accepted) break;
    }
    world[i] = world_of(q);
  }
}

double Tracker::confidence(const Affine2* world, double* worst_link) const {
  // Per link, the alpha-weighted share of template pixels the frame matches within
  // inlier_residual (outside the frame counts as a miss); links count equally, as in Eq. 24.
  double sum = 0;
  for (int i = 0; i < chain_.n; ++i) {
    const kernels::Support& s = tmpl_[i];
    const Affine2& a = world[i];
    double in = 0, all = 0;
    const kernels::AffineF f = to_f(a);
    const kernels::PlaneF plane{frame_, width_, height_, width_};
    for (std::size_t k = 0; k < s.n; ++k) {
      all += s.weight[k];
      float v;
      if (kernels::scalar::sample(plane, kernels::scalar::warp_x(f, s.x[k], s.y[k]),
                                  kernels::scalar::warp_y(f, s.x[k], s.y[k]), &v) &&
          std::fabs(v - s.value[k]) <= cfg_.inlier_residual)
        in += s.weight[k];
    }
    const double share = all > 0 ? in / all : 0.0;
    sum += share;
    *worst_link = i == 0 ? share : std::min(*worst_link, share);
  }
  return chain_.n ? sum / chain_.n : 0.0;
}

const Pose& Tracker::track(const std::uint8_t* gray, std::ptrdiff_t stride, int frame, std::int64_t t_us) {
  load_frame(gray, stride);
  // While LOST, a frame that found every link again is confirmed in the next one by a
  // search of the usual width around what it found: searching widely again would
  // scatter the particles off the user just found (the search's wide noise on a root
  // alone moves a whole arm), and recovery would wait for two lucky frames in a row.
  // Likewise a frame that found every link's inlier share again, if not yet its usual
  // cost, is refined at the usual width for up to max_near_frames frames.
  const bool searching = lost_.lost() && !lost_.near(cfg_.max_near_frames);
  sample(predict(searching), searching);
  refine_best();
  Affine2 world[kMaxLinks];
  measure_estimate(world);
  double worst_link = 0;
  const double conf = confidence(world, &worst_link);
  update_state(conf, worst_link, searching);
  make_pose(world, conf, frame, t_us);
  return pose_;
}

double Tracker::predict(bool searching) {
  if (searching) {
    // Search widely: half the particles restart at the last good pose every frame, the
    // other half go on from where the last frame's search (or failed confirmation) left
    // them, so that the search covers both "where the user was" and what has drifted from it.
    for (int k = 0; k < n_; k += 2) particles_[k] = last_good_;
    return cfg_.recovery_spread;
  }
  if (lost_.lost()) {
    for (int k = 0; k < n_; ++k) particles_[k] = estimate_;  // from what the last frame found
    return 1.0;
  }
  // Constant velocity: every particle moves by the estimate's last (damped) motion.
  for (int k = 0; k < n_; ++k)
    for (int i = 0; i < chain_.n; ++i)
      for (int d = 0; d < 4; ++d)
        particles_[k].q[i][d] += cfg_.velocity_damping * (estimate_.q[i][d] - previous_.q[i][d]);
  return 1.0;
}

void Tracker::sample(double spread, bool searching) {
  // While searching, a second, narrower annealing layer (Deutscher et al.) settles what
  // the wide one found before the refinement, which only converges from near by.
  for (double layer_spread : {spread, searching ? 1.0 : 0.0}) {
    if (layer_spread <= 0) break;
    for (int k = 0; k < n_; ++k) particle_cost_[k] = 0;
    for (int i = 0; i < chain_.n; ++i) stage(i, layer_spread);
  }
}

void Tracker::refine_best() {
  int best = 0;
  for (int k = 1; k < n_; ++k)
    if (particle_cost_[k] < particle_cost_[best]) best = k;
  ChainState refined = particles_[best];
  refine(&refined);
  particles_[best] = refined;
  previous_ = estimate_;
  estimate_ = refined;
}

void Tracker::measure_estimate(Affine2* world) {
  chain_transforms(chain_, estimate_, world);
  const kernels::PlaneF plane{frame_, width_, height_, width_};
  for (int i = 0; i < chain_.n; ++i) {
    const kernels::AffineF f = to_f(world[i]);
    float c = 0;
    kernels::template_costs(tmpl_[i], plane, &f, 1, cfg_.outside_residual, &c);
    est_cost_[i] = c;
  }
}

bool Tracker::costs_back() const {
  bool back = true;
  for (int i = 0; i < chain_.n; ++i)
    back = back && (cost_baseline_[i] < 0 ||  // lost before any good frame: nothing to compare with
                    est_cost_[i] <= cfg_.recover_cost_ratio * cost_baseline_[i] + cfg_.recover_cost_floor);
  return back;
}

void Tracker::update_state(double confidence, double worst_link, bool searching) {
  if (lost_.lost()) {
    // Back only when every link is found again, not just the big ones: a background
    // that matches must not vouch for an arm that does not.
    // And each link's Eq. 24 cost must be back near what it was while tracking went
    // well: a plain sleeve laid over any region of its colour matches most of its
    // pixels within the inlier band, but not at its usual cost.
    if (lost_.lost_frame(worst_link >= cfg_.recover_confidence, costs_back(), searching))
      previous_ = estimate_;  // no velocity across the gap
    return;
  }
  if (confidence >= cfg_.lost_confidence) {
    last_good_ = estimate_;
    // Each link's usual cost, a slow running mean (the first good frame starts it).
    for (int i = 0; i < chain_.n; ++i)
      cost_baseline_[i] =
          cost_baseline_[i] < 0 ? est_cost_[i] : kBaselineKeep * cost_baseline_[i] + kBaselineWeight * est_cost_[i];
  }
  if (lost_.tracked_frame(confidence < cfg_.lost_confidence, cfg_.lost_after)) estimate_ = previous_ = last_good_;
}

void Tracker::make_pose(Affine2* world, double confidence, int frame, std::int64_t t_us) {
  // While LOST the pose says where the user was last seen, not where the search is: a
  // gesture client that ignores the state still gets no wild jumps.
  if (lost_.lost()) chain_transforms(chain_, last_good_, world);
  chain_pose(chain_, model_, world, &pose_);
  pose_.frame = frame;
  pose_.t_us = t_us;
  pose_.confidence = confidence;
  pose_.state = lost_.lost() ? TrackState::kLost : TrackState::kTracking;
}

}  // namespace mn::track
