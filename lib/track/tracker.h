// SPDX-License-Identifier: Apache-2.0
// Model-based tracking (paper Sect. 5): the acquired model follows the user frame by
// frame with a particle filter over the kinematic chain's parameters (chain.h).
//
// Per frame:
//  1. prediction: every particle moves by the estimate's last velocity (damped);
//  2. partitioned sampling down the tree (MacCormick & Isard; the remedy for the
//     exponential particle count of plain sampling): the roots first, then each child
//     given its parent, each stage adding noise to one link's parameters only, weighing
//     the particles by that link's term of Eq. 24 and resampling (systematic). The
//     weights are annealed (Deutscher et al., ref. [38]): the temperature is chosen per
//     stage so that a fixed share of the particles stays effective, whatever the cost
//     scale of the link (texture contrast, noise);
//  3. a short local refinement of the best particle: Gauss-Newton on each link's own
//     parameters, parents first, through the affine normal equations of
//     kernels::gauss_newton_sums (the same chain rule as registration's similarity model);
//  4. confidence: the alpha-weighted share of template pixels that match the frame
//     within `inlier_residual`. Below `lost_confidence` for `lost_after` frames the
//     state becomes LOST: the particles are then re-seeded each frame around the last
//     good pose, widely, until every link's own share holds above `recover_confidence`
//     and every link's cost is back near its usual one, for two frames: the first such
//     frame is confirmed by a search of the usual width around what it found, not by a
//     second wide one. A LOST pose carries the last good pose (and the state says it is lost).
//
// Memory: everything the frame loop touches (particles, transforms, template pixels,
// the float frame and its gradients) is carved from one arena at creation; track()
// performs no heap allocation (tests/unit/track counts them).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/arena.h"
#include "kernels/warp_kernels.h"
#include "model/model.h"
#include "track/chain.h"
#include "track/lost_state.h"
#include "track/pose.h"

namespace mn::track {

struct TrackerOptions {
  int particles = 160;
  int max_template_pixels = 1000;  // per link, about: an even grid subsample beyond this
  // Noise per stage (standard deviations): a root's translation (px), rotation (rad) and
  // log scale; a child's rotation about its joint (rad) and log stretch along its axis.
  double root_shift_px = 2.5;
  double root_angle = 0.01;
  double root_log_scale = 0.008;
  double child_angle = 0.06;
  double child_log_scale = 0.02;
  double velocity_damping = 0.7;   // share of the last frame's motion carried forward
  double effective_share = 0.3;    // annealing: the share of particles kept effective per stage
  int refine_iterations = 8;       // Gauss-Newton steps per link on the best particle
  float huber = 25.0f;             // gray levels: the refinement's robust loss turns linear beyond this
  float outside_residual = 60.0f;  // gray levels charged for a template pixel outside the frame
  float inlier_residual = 25.0f;   // gray levels: a pixel matching within this counts for confidence
  double lost_confidence = 0.35;
  int lost_after = 3;  // frames below lost_confidence before the state is LOST
  double recover_confidence = 0.7;
  double recover_cost_ratio = 2.0;   // ... and every link's cost within this of its usual one
  double recover_cost_floor = 40.0;  // ... plus this (gray levels squared: noise's own share)
  double recovery_spread = 4.0;      // noise multiple while LOST and searching (not while confirming)
  // While LOST, a frame whose search found every link's inlier share again but not yet
  // its usual cost is followed by up to this many frames searched at the usual width
  // around it (the wide search finds a forearm roughly, and searching widely again would
  // scatter it); then the wide search resumes.
  int max_near_frames = 3;
  std::uint64_t seed = 1;
};

/// One link's template: reference-frame pixel positions, gray values and alpha (Eq. 24's J_i, lambda_i).
struct LinkTemplate {
  std::vector<float> x, y, value, weight;
};

/// Templates from the model's RGBA link textures (`textures[i]` for m.links[i], CV_8UC4
/// as RGBA, the link's bbox in size; alpha is the support), subsampled on an even grid to
/// about `max_pixels` each (the grid step is the one that gets closest from below on a full box). Empty string on
/// success, else which texture is unusable.
std::string make_templates(const Model& m, const std::vector<const std::uint8_t*>& rgba,
                           const std::vector<std::ptrdiff_t>& strides, int max_pixels, std::vector<LinkTemplate>* out);

class Tracker {
 public:
  /// The tracker for `m` on width x height frames, or nullptr with the reason in *why.
  /// `templates[i]` belongs to m.links[i].
  static std::unique_ptr<Tracker> create(const Model& m, const std::vector<LinkTemplate>& templates,
                                         const TrackerOptions& options, std::string* why);

  /// Starts again from `start` (default: the reference pose) with the particles around it.
  void reset(const ChainState& start = {});

  /// Tracks one 8-bit gray frame (the model's size). Allocation-free.
  const Pose& track(const std::uint8_t* gray, std::ptrdiff_t stride, int frame, std::int64_t t_us);

  const Pose& pose() const { return pose_; }
  const ChainState& estimate() const { return estimate_; }
  const KinematicChain& chain() const { return chain_; }
  /// Eq. 24's per-link mean squared residual at the estimate (after the last track()).
  double link_cost(int chain_index) const { return est_cost_[chain_index]; }
  std::size_t arena_bytes() const { return arena_ ? arena_->capacity() : 0; }

 private:
  Tracker() = default;
  /// The arena and every buffer of the frame loop, the templates copied in; "" or why not.
  std::string carve_arena(const std::vector<LinkTemplate>& templates);
  void load_frame(const std::uint8_t* gray, std::ptrdiff_t stride);
  /// Moves the particles for this frame (tracker.h, step 1, or the LOST search's
  /// re-seeding) and returns the noise multiple to sample with.
  double predict(bool searching);
  /// The annealing layers of partitioned sampling (step 2) at `spread`.
  void sample(double spread, bool searching);
  void stage(int link, double spread);
  /// The best particle, refined (step 3), becomes the estimate.
  void refine_best();
  void refine(ChainState* p);
  /// The estimate's world transforms into `world` and each link's cost into est_cost_.
  void measure_estimate(Affine2* world);
  /// Whether every link's cost is back near its usual one (a LOST frame's second test).
  bool costs_back() const;
  /// Step 4: the frame's confidence moves the LOST state on.
  void update_state(double confidence, double worst_link, bool searching);
  /// The pose message for the frame: the estimate's pose, or the last good one while LOST.
  void make_pose(Affine2* world, double confidence, int frame, std::int64_t t_us);
  /// The mean over links of their matching share; *worst_link gets the lowest share.
  double confidence(const Affine2* world, double* worst_link) const;

  Model model_;
  KinematicChain chain_;
  TrackerOptions cfg_;
  int width_ = 0, height_ = 0, n_ = 0;
  std::unique_ptr<Arena> arena_;
  // Arena-backed buffers.
  float *frame_ = nullptr, *gx_ = nullptr, *gy_ = nullptr;
  ChainState *particles_ = nullptr, *scratch_ = nullptr;
  Affine2 *world_ = nullptr, *world_scratch_ = nullptr;  // n_ x kMaxLinks
  kernels::AffineF* poses_ = nullptr;
  float* costs_ = nullptr;
  double *weights_ = nullptr, *particle_cost_ = nullptr, *cost_scratch_ = nullptr;
  kernels::Support tmpl_[kMaxLinks];
  // The estimate and its history.
  ChainState estimate_, previous_, last_good_;
  double est_cost_[kMaxLinks] = {};
  double cost_baseline_[kMaxLinks] = {};  // per link, its usual cost while tracking goes well
  LostState lost_;
  std::uint64_t rng_ = 1;
  Pose pose_;
};

}  // namespace mn::track
