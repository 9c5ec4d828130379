// SPDX-License-Identifier: Apache-2.0
// The acquisition pipeline (see acquire.h).
#include "acquire/acquire.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "kernels/warp_kernels.h"

namespace mn::acquire {

const char* failure_str(Failure f) {
  switch (f) {
    case Failure::kNone: return "ok";
    case Failure::kTooFewFrames: return "too few frames";
    case Failure::kFramesDiffer: return "frames differ in size";
    case Failure::kTooDark: return "frames too dark";
    case Failure::kSaturated: return "frames saturated";
    case Failure::kNoMotion: return "nothing moved";
    case Failure::kTooFewTracks: return "too few tracks";
    case Failure::kNoRelativeMotion: return "not enough relative motion";
    case Failure::kNoJoints: return "no joints found";
    case Failure::kCount: break;
  }
  return "unknown failure";
}

namespace {

AcquireResult fail(AcquireResult r, Failure f, std::string why) {
  r.failure = f;
  r.reason = std::move(why);
  return r;
}

// The frames' brightness and change, to refuse windows no segmentation can use.
// Colour is needed at the reference frame `ref` only; elsewhere it may be absent.
Failure check_window(const FrameWindow& w, int need, int ref, std::string* why) {
  if (w.size() < need || w.rgb.size() != w.gray.size()) {
    *why = "need at least " + std::to_string(need) + " frames, got " + std::to_string(w.size());
    return Failure::kTooFewFrames;
  }
  for (int t = 0; t < w.size(); ++t) {
    const bool colour_ok =
        (t != ref && w.rgb[t].empty()) || (w.rgb[t].size() == w.gray[0].size() && w.rgb[t].type() == CV_8UC3);
    if (w.gray[t].size() != w.gray[0].size() || w.gray[t].type() != CV_8UC1 || !colour_ok) {
      *why = "frame " + std::to_string(w.first_index + t) + " differs in size or type from the first";
      return Failure::kFramesDiffer;
    }
  }
  double mean = 0, stddev_sum = 0, change = 0;
  for (int t = 0; t < w.size(); ++t) {
    cv::Scalar m, s;
    cv::meanStdDev(w.gray[t], m, s);
    mean += m[0];
    stddev_sum += s[0];
    if (t > 0) change = std::max(change, cv::norm(w.gray[t], w.gray[t - 1], cv::NORM_INF));
  }
  mean /= w.size();
  if (mean < 12.0) {
    *why = "the picture is too dark (mean brightness " + std::to_string(static_cast<int>(mean)) + " of 255)";
    return Failure::kTooDark;
  }
  if (mean > 243.0 && stddev_sum / w.size() < 8.0) {
    *why = "the picture is saturated (mean brightness " + std::to_string(static_cast<int>(mean)) + " of 255)";
    return Failure::kSaturated;
  }
  if (change == 0.0) {
    *why = "all frames are identical: nothing moved";
    return Failure::kNoMotion;
  }
  return Failure::kNone;
}

// Links largest first (the background first, and the larger of two rigid pieces keeps
// its motion when they merge); stable, so that equal areas keep their order.
void sort_largest_first(std::vector<Link>* links) {
  std::stable_sort(links->begin(), links->end(),
                   [](const Link& a, const Link& b) { return a.shape.area > b.shape.area; });
}

// The cluster motion to window frame t (identity at ref), from a TrackClusters motion indexed by t - t0.
std::vector<MotionTrack> cluster_motions_over_window(const TrackClusters& c, int t0, int T) {
  std::vector<MotionTrack> out(c.k);
  for (int k = 0; k < c.k; ++k) {
    out[k].motion.assign(T, Affine2::identity());
    out[k].valid.assign(T, false);
    for (std::size_t i = 0; i < c.motion[k].motion.size(); ++i) {
      const int t = t0 + static_cast<int>(i);
      out[k].motion[t] = c.motion[k].motion[i];
      out[k].valid[t] = i < c.motion[k].valid.size() ? c.motion[k].valid[i] : true;
    }
  }
  return out;
}

// The two passes start from the same hypotheses, but EM may let a region end up in
// a different layer in each (two hypotheses competing for one limb). Give every
// backward layer the index of the forward layer it overlaps most, when that is mutual.
void match_backward_layers(const cv::Mat& fwd, int K, cv::Mat* bwd) {
  std::vector<std::vector<int>> overlap(K, std::vector<int>(K, 0));
  for (int y = 0; y < fwd.rows; ++y)
    for (int x = 0; x < fwd.cols; ++x) {
      const int a = fwd.at<int>(y, x), b = bwd->at<int>(y, x);
      if (a >= 0 && b >= 0) ++overlap[a][b];
    }
  std::vector<int> map(K);
  for (int b = 0; b < K; ++b) {
    int best_a = b;
    for (int a = 0; a < K; ++a)
      if (overlap[a][b] > overlap[best_a][b]) best_a = a;
    int best_b_for_a = b;
    for (int b2 = 0; b2 < K; ++b2)
      if (overlap[best_a][b2] > overlap[best_a][best_b_for_a]) best_b_for_a = b2;
    map[b] = overlap[best_a][b] > 0 && best_b_for_a == b ? best_a : b;
  }
  for (int y = 0; y < bwd->rows; ++y)
    for (int x = 0; x < bwd->cols; ++x) {
      int& l = bwd->at<int>(y, x);
      if (l >= 0) l = map[l];
    }
}

// Mean squared residual I_0(x) - I_f(M_f(x)) over points and pass frames, a robust
// (Huber) one so that occlusion does not decide.
double photometric_cost(const FrameWindow& w, int ref, const std::vector<int>& frames,
                        const std::vector<Affine2>& motion, const std::vector<Vec2>& pts) {
  double sum = 0.0;
  long n = 0;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const cv::Mat& img = w.gray[frames[f]];
    for (const Vec2& p : pts) {
      const Vec2 q = motion[f].apply(p);
      float v;
      if (!sample_bilinear_as<std::uint8_t>(img, q.x, q.y, &v)) continue;
      const double r = std::fabs(w.gray[ref].at<std::uint8_t>(static_cast<int>(p.y), static_cast<int>(p.x)) - v);
      sum += r <= 10.0 ? r * r : 10.0 * (2 * r - 10.0);
      ++n;
    }
  }
  return n ? sum / n : 0.0;
}

// Layers that are one region (two hypotheses for the background, say) are merged,
// the smaller into the larger, in both passes' labels before they are combined, so
// that the passes do not disagree about which duplicate a pixel belongs to. The
// smaller layer is a duplicate when the larger one's motion carries its pixels where
// its own motion does, or explains them (almost) as well: an untextured patch fits
// any motion, and a layer that exists only there is no region of its own.
void merge_equal_layers(const FrameWindow& w, int ref, const LayerPass& fwd, const LayerPass& bwd, double tol_px,
                        cv::Mat* la, cv::Mat* lb) {
  const int K = static_cast<int>(fwd.motion.size());
  std::vector<std::vector<Vec2>> pts(K);
  for (int y = 0; y < la->rows; y += 3)
    for (int x = 0; x < la->cols; x += 3) {
      const int a = la->at<int>(y, x), b = lb->at<int>(y, x);
      if (a >= 0) pts[a].push_back({double(x), double(y)});
      if (b >= 0 && b != a) pts[b].push_back({double(x), double(y)});
    }
  std::vector<int> into(K);
  for (int k = 0; k < K; ++k) into[k] = k;
  // Largest first, so that every layer is compared with the big ones it may belong to.
  std::vector<int> order(K);
  for (int k = 0; k < K; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](int a, int b) { return pts[a].size() > pts[b].size(); });
  for (int ia = 0; ia < K; ++ia)
    for (int ib = ia + 1; ib < K; ++ib) {
      const int keep = order[ia], gone = order[ib];
      if (into[keep] != keep || into[gone] != gone || pts[keep].empty() || pts[gone].empty()) continue;
      const double apart = std::max(motion_disagreement(fwd.motion[keep], fwd.motion[gone], pts[gone]),
                                    motion_disagreement(bwd.motion[keep], bwd.motion[gone], pts[gone]));
      bool same = apart <= tol_px;
      // The photometric test only for motions that are close anyway: a plain sleeve
      // explains itself almost as well under a wrong motion, yet it moves.
      if (!same && apart <= 3.0 * tol_px) {
        const double own = photometric_cost(w, ref, fwd.frames, fwd.motion[gone], pts[gone]) +
                           photometric_cost(w, ref, bwd.frames, bwd.motion[gone], pts[gone]);
        const double other = photometric_cost(w, ref, fwd.frames, fwd.motion[keep], pts[gone]) +
                             photometric_cost(w, ref, bwd.frames, bwd.motion[keep], pts[gone]);
        same = other <= 1.25 * own + 8.0;
      }
      if (same) {
        into[gone] = keep;
        pts[keep].insert(pts[keep].end(), pts[gone].begin(), pts[gone].end());
        pts[gone].clear();
      }
    }
  for (cv::Mat* m : {la, lb})
    for (int y = 0; y < m->rows; ++y)
      for (int x = 0; x < m->cols; ++x) {
        int& l = m->at<int>(y, x);
        if (l >= 0) l = into[l];
      }
}

}  // namespace

int reference_position(const AcquireOptions& o, int window_frames) {
  const int nf = std::max(1, o.nf);
  const int ref = o.reference >= 0 ? o.reference : std::min(10, window_frames / 2);
  return std::max(nf, std::min(ref, window_frames - 1 - nf));  // (a window too short is refused anyway)
}

AcquireResult acquire_model(const FrameWindow& w, const AcquireOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  auto report = [&](const char* stage, double done) {
    if (o.progress) o.progress(stage, done);
  };
  AcquireResult r;
  std::string why;
  const int nf = std::max(1, o.nf);
  const int T = w.size();
  const int ref = reference_position(o, T);
  if (Failure f = check_window(w, 2 * nf + 1, ref, &why); f != Failure::kNone) return fail(std::move(r), f, why);
  const int t0 = std::max(0, ref - std::max(nf, o.track_half_span));
  const int t1 = std::min(T - 1, ref + std::max(nf, o.track_half_span));

  report("tracking features", 0.0);
  const TrackSet tracks = track_features(w, ref, t0, t1, o.features);
  r.tracks = tracks.size();
  if (tracks.size() < 30)
    return fail(std::move(r), Failure::kTooFewTracks,
                "only " + std::to_string(tracks.size()) + " feature tracks survived: too little texture or light");

  report("clustering tracks", 0.15);
  const TrackClusters clusters = cluster_tracks(tracks, o.layers, o.clusters);
  r.clusters = clusters.k;
  const std::vector<MotionTrack> seeds = cluster_motions_over_window(clusters, t0, T);

  // Hypotheses for the layers: split-and-merge regions of the dense flow, then every
  // track cluster whose motion none of them explains on its tracks.
  std::vector<int> fwd, bwd, pass_frames;
  for (int i = 1; i <= nf; ++i) {
    fwd.push_back(ref + i);
    bwd.push_back(ref - i);
  }
  pass_frames = fwd;
  pass_frames.insert(pass_frames.end(), bwd.begin(), bwd.end());
  report("motion hypotheses", 0.2);
  // The regions may be found over a longer span than the EM uses (a slow upper arm
  // moves little in +-N_F frames); 8 frames measured worse than 4, so it defaults to N_F.
  std::vector<int> hyp_frames = pass_frames;
  for (int i = nf + 1; i <= o.hypothesis_span; ++i)
    for (int f : {ref + i, ref - i})
      if (f >= 0 && f < T) hyp_frames.push_back(f);
  std::vector<std::vector<Affine2>> hyp;
  for (const MotionHypothesis& h : motion_hypotheses(w, ref, hyp_frames, o.hypotheses)) {
    hyp.emplace_back(h.motion.begin(), h.motion.begin() + static_cast<long>(pass_frames.size()));
    const cv::Moments mo = cv::moments(h.support, true);
    const Vec2 c{mo.m10 / std::max(1.0, mo.m00), mo.m01 / std::max(1.0, mo.m00)};
    const Vec2 d = h.motion[nf - 1].apply(c) - c;
    tracef(o.trace, "hypothesis %zu: area %.0f centre (%.0f, %.0f) moves (%.2f, %.2f) px by frame +%d", hyp.size() - 1,
           h.area, c.x, c.y, d.x, d.y, nf);
  }
  for (int k = 0; k < clusters.k; ++k) {
    std::vector<Vec2> members;
    for (int i = 0; i < tracks.size(); ++i)
      if (clusters.label[i] == k) members.push_back(tracks.at_ref(i));
    std::vector<Affine2> m;
    for (int f : pass_frames) m.push_back(seeds[k].motion[f]);
    const bool explained = std::any_of(hyp.begin(), hyp.end(), [&](const std::vector<Affine2>& h) {
      return motion_disagreement(h, m, members) <= o.hypotheses.global_merge_px;
    });
    if (!explained && static_cast<int>(hyp.size()) < o.hypotheses.max_hypotheses + 4) hyp.push_back(m);
  }
  if (o.layers > 0 && static_cast<int>(hyp.size()) > o.layers) hyp.resize(o.layers);
  // The mean-field kernel holds a pixel's labels on the stack (the outliers are one more).
  if (static_cast<int>(hyp.size()) > kernels::kMaxLabels - 1) hyp.resize(kernels::kMaxLabels - 1);
  if (hyp.size() < 2)
    return fail(std::move(r), Failure::kNoRelativeMotion,
                "everything moved as one region: move your arms relative to your body");
  const int K = static_cast<int>(hyp.size());
  tracef(o.trace, "%d layer hypotheses (%d track clusters)", K, clusters.k);
  std::vector<std::vector<Affine2>> init_fwd(K), init_bwd(K);
  for (int k = 0; k < K; ++k) {
    init_fwd[k].assign(hyp[k].begin(), hyp[k].begin() + nf);
    init_bwd[k].assign(hyp[k].begin() + nf, hyp[k].end());
  }

  report("segmenting layers (forward)", 0.25);
  LayerPass forward = segment_layers(w, ref, fwd, init_fwd, o.em);
  // The forward pass is kept as its labels and, for seeding the backward pass, its
  // posteriors at the coarsest level (where that pass starts): the full-resolution
  // planes would double the peak memory while the backward pass runs.
  cv::Mat fwd_labels = pass_labels(forward);
  std::vector<cv::Mat> seed_lambda;
  {
    cv::Size coarse(w.width(), w.height());
    for (int l = 1; l < o.em.levels; ++l) coarse = {(coarse.width + 1) / 2, (coarse.height + 1) / 2};
    for (const cv::Mat& m : forward.lambda) {
      cv::Mat small;
      cv::resize(m, small, coarse, 0, 0, cv::INTER_AREA);
      seed_lambda.push_back(small);
    }
    forward.lambda.clear();
  }
  report("segmenting layers (backward)", 0.45);
  // The backward pass starts from the forward posteriors: the same region keeps the
  // same layer, and only what occlusion changes moves.
  LayerPass backward = segment_layers(w, ref, bwd, init_bwd, o.em, &seed_lambda);
  cv::Mat bwd_labels = pass_labels(backward);
  backward.lambda.clear();
  const cv::Mat fwd_raw = fwd_labels.clone(), bwd_raw = bwd_labels.clone();  // for the trace
  match_backward_layers(fwd_labels, K, &bwd_labels);
  merge_equal_layers(w, ref, forward, backward, o.hypotheses.global_merge_px, &fwd_labels, &bwd_labels);
  r.labels = combine_labels(fwd_labels, bwd_labels);
  if (o.trace)
    for (int k = -1; k < K; ++k)
      tracef(o.trace, "layer %d: %d px forward, %d backward, %d after merging and intersecting; sigma %.1f / %.1f", k,
             cv::countNonZero(fwd_raw == k), cv::countNonZero(bwd_raw == k), cv::countNonZero(r.labels == k),
             k >= 0 ? forward.sigma[k] : 0.0, k >= 0 ? backward.sigma[k] : 0.0);

  // The EM's motions seed the link motions at the pass frames; the track clusters'
  // cannot, since layers no longer correspond to clusters.
  std::vector<MotionTrack> refined(K);
  for (int k = 0; k < K; ++k) {
    refined[k].motion.assign(T, Affine2::identity());
    refined[k].valid.assign(T, false);
    for (int i = 0; i < nf; ++i) {
      refined[k].motion[fwd[i]] = forward.motion[k][i];
      refined[k].motion[bwd[i]] = backward.motion[k][i];
      refined[k].valid[fwd[i]] = refined[k].valid[bwd[i]] = true;
    }
  }

  report("extracting links", 0.65);
  // The least link, in pixels (never under 16, however small the frame).
  const int min_area = std::max(16, static_cast<int>(o.min_link_area * w.width() * w.height()));
  r.links = extract_links(r.labels, K, w.rgb[ref], min_area);
  if (r.links.empty())
    return fail(std::move(r), Failure::kNoRelativeMotion,
                "no region moved coherently: move your arms relative to your body");
  sort_largest_first(&r.links);
  estimate_link_motions(w, ref, refined, o.link_motion, &r.links);
  merge_rigid_links(w.rgb[ref], o.rigid_merge_px, &r.links);
  // EM saw only +-N_F frames; over the whole window a part that moved with its
  // neighbour there (or that EM could not place at all) may move on its own.
  report("splitting links", 0.8);
  const cv::Mat unassigned = r.labels < 0;
  SplitOptions split = o.split;
  if (!split.trace) split.trace = o.trace;
  // A part split off (or adopted), or a support refined, may be a piece of a link EM
  // did find, whose motion it shares up to the small part's less certain estimate.
  auto tidy = [&] {
    sort_largest_first(&r.links);
    merge_rigid_links(w.rgb[ref], o.split_merge_px, &r.links);
  };
  // The hinge candidates wait for the pass after the refinement, when a limb's support
  // is whole: offered here as well they found nothing more and took 6% longer.
  SplitOptions first = split;
  first.hinge_candidates = false;
  if (split_nonrigid_links(w, ref, min_area, first, o.link_motion, unassigned, &r.links) > 0) tidy();
  // Every link now has a motion over the whole window: its pixels are judged again by it.
  report("refining supports", 0.85);
  RefineOptions refine = o.refine;
  if (!refine.trace) refine.trace = o.trace;
  const long moved = refine_link_supports(w, ref, min_area, refine, o.link_motion, unassigned, &r.links);
  tracef(o.trace, "refinement moved %ld pixels between links", moved);
  if (moved > 0) tidy();
  // Limbs, their supports now whole (even a whole arm in a zooming window, of which EM
  // and the split stage saw a piece), are offered their hinges.
  if (split.max_splits > 0 && split.hinge_candidates) {
    SplitOptions hinges = split;
    hinges.hinges_only = true;
    if (split_nonrigid_links(w, ref, min_area, hinges, o.link_motion, cv::Mat(), &r.links) > 0) {
      tidy();
      if (refine_link_supports(w, ref, min_area, refine, o.link_motion, unassigned, &r.links) > 0) tidy();
    }
  }
  // A piece of background a limb swept over, which no motion explains, is no limb.
  if (o.refine.rounds > 0) drop_unexplained_limbs(w, ref, refine, &r.links);
  if (r.links.size() < 2)
    return fail(std::move(r), Failure::kNoRelativeMotion,
                "fewer than two regions moved differently: move your arms relative to your body");
  // The supports are final: each limb's motion walked afresh from the EM's frames, in
  // case a slip from an earlier support was carried through the re-estimations.
  const int rewalked = rewalk_link_motions(w, ref, nf, o.rewalk, o.link_motion, &r.links, o.trace);
  tracef(o.trace, "%d limbs took their motions walked afresh", rewalked);

  report("estimating joints", 0.9);
  std::vector<MotionTrack> motions;
  std::vector<LinkShape> shapes;
  for (const Link& l : r.links) {
    motions.push_back(l.motion);
    shapes.push_back(l.shape);
  }
  r.candidates = all_joint_candidates(motions, shapes, o.joint);
  std::vector<Link> similar;  // the supports' insides with their similarity motions
  if (o.similarity_joints) {
    // The supports' insides (their rims mix in what lay beside them) under the
    // 4-parameter model, started from the affine motions; per pair the more confident
    // candidate decides. Neither wins everywhere on the scene matrix: affine on the whole
    // supports holds the shin of a receding walker and the noisy sleeves, similarity on
    // the insides puts most joints within 0.1 px. The similarity candidates alone, or
    // the affine motions on the insides too, lost joints on 9 of the 28 cases.
    similar = inset_supports(r.links, o.joint_support_inset_px, min_area);
    LinkMotionOptions so = o.link_motion;
    so.registration.model = MotionModel::kSimilarity;
    estimate_link_motions(w, ref, motions, so, &similar);
    std::vector<MotionTrack> similar_motions;
    for (const Link& l : similar) similar_motions.push_back(l.motion);
    const std::vector<JointCandidate> alt = all_joint_candidates(similar_motions, shapes, o.joint);
    for (std::size_t i = 0; i < alt.size(); ++i)
      if (alt[i].solvable && (!r.candidates[i].solvable || alt[i].log_confidence > r.candidates[i].log_confidence)) {
        tracef(o.trace, "joint %d-%d from similarities: d %.2f px (affine %.2f)", alt[i].a, alt[i].b,
               alt[i].coincidence_px, r.candidates[i].coincidence_px);
        r.candidates[i] = alt[i];
      }
  }
  KinematicTree tree = build_tree(static_cast<int>(r.links.size()), r.candidates, o.tree, 0);
  // The joints below the first again, with their middle links held at the joint above.
  const int rejoined =
      pin_and_rejoin(w, ref, r.links, similar, o.link_motion, o.joint, o.tree, o.pinned_joints, &tree, o.trace);
  tracef(o.trace, "%d joints taken from links held at their parents' joints", rejoined);
  // The joints are settled; what the tracker will match is each link's whole support.
  const long adopted = adopt_orphan_pixels(w, ref, refine, &r.links);
  tracef(o.trace, "%ld pixels no link held were adopted", adopted);

  Model& m = r.model;
  m.width = w.width();
  m.height = w.height();
  m.reference_frame = w.first_index + ref;
  for (std::size_t i = 0; i < r.links.size(); ++i) {
    const Link& l = r.links[i];
    ModelLink ml;
    ml.id = static_cast<int>(i);
    ml.parent = tree.parent[i];
    ml.bbox = l.bbox;
    ml.centroid = l.shape.mean;
    ml.area = l.shape.area;
    ml.texture = "link" + std::to_string(i) + ".png";
    m.links.push_back(ml);
    r.textures.push_back(l.texture);
  }
  // Confidence relative to the best possible (d = 0 on both supports' centres), so 1 is perfect.
  const double best_log = -std::log(o.joint.a_d) - 2.0 * std::log(o.joint.a_s);
  for (const JointCandidate& j : tree.joints)
    m.joints.push_back({j.a, j.b, j.position, std::exp(j.log_confidence - best_log), j.coincidence_px});
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report("done", 1.0);
  if (m.joints.empty())
    return fail(std::move(r), Failure::kNoJoints,
                "found " + std::to_string(r.links.size()) +
                    " moving regions but no joints between them: bend your "
                    "elbows and shoulders");
  return r;
}

}  // namespace mn::acquire
