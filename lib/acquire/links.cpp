// SPDX-License-Identifier: Apache-2.0
// Link extraction and fixed-support motion estimation (see links.h).
#include "acquire/links.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {

void describe_link(const cv::Mat& ref_rgb, Link* l) {
  const cv::Rect box = cv::boundingRect(l->mask);
  l->bbox = {box.x, box.y, box.width, box.height};
  l->shape = shape_from_mask(l->mask);
  std::vector<cv::Mat> ch;
  cv::split(ref_rgb(box), ch);
  ch.push_back(l->mask(box).clone());
  cv::merge(ch, l->texture);
}

std::vector<Link> extract_links(const cv::Mat& labels, int layer_count, const cv::Mat& ref_rgb, int min_area) {
  std::vector<Link> links;
  for (int k = 0; k < layer_count; ++k) {
    const cv::Mat layer = labels == k;
    cv::Mat cc, stats, centroids;
    const int n = cv::connectedComponentsWithStats(layer, cc, stats, centroids, 4, CV_32S);
    // Every component large enough, largest first: one layer may hold two regions that
    // moved alike over the EM's few frames (a plain upper arm and the head), and the
    // paper's largest component alone would lose the smaller one for good. Pieces of one
    // body are joined again once their motions over the window agree (merge_rigid_links).
    std::vector<int> order;
    for (int c = 1; c < n; ++c)
      if (stats.at<int>(c, cv::CC_STAT_AREA) >= min_area) order.push_back(c);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
      return stats.at<int>(a, cv::CC_STAT_AREA) > stats.at<int>(b, cv::CC_STAT_AREA);
    });
    for (int c : order) {
      Link l;
      l.layer = k;
      l.mask = cc == c;
      describe_link(ref_rgb, &l);
      links.push_back(std::move(l));
    }
  }
  return links;
}

std::vector<Link> inset_supports(const std::vector<Link>& links, int inset_px, int min_area) {
  std::vector<Link> out = links;
  if (inset_px <= 0) return out;
  const cv::Mat disc = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(2 * inset_px + 1, 2 * inset_px + 1));
  for (Link& l : out) {
    if (l.mask.empty()) continue;
    cv::Mat inside;
    // Outside the image is not support: a limb cut by the frame edge loses its rim there too.
    cv::erode(l.mask, inside, disc, cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, cv::Scalar(0));
    const int kept = cv::countNonZero(inside);
    if (kept >= min_area && 2 * kept >= cv::countNonZero(l.mask)) l.mask = inside;
  }
  return out;
}

int merge_rigid_links(const cv::Mat& ref_rgb, double tol_px, std::vector<Link>* links) {
  int merged = 0;
  for (std::size_t a = 0; a < links->size(); ++a)
    for (std::size_t b = a + 1; b < links->size();) {
      Link& big = (*links)[a];
      const Link& small = (*links)[b];
      // The smaller link's support, thinned, carried by both motions over the frames
      // valid in both.
      std::vector<Vec2> pts;
      for (int y = 0; y < small.mask.rows; y += 3)
        for (int x = 0; x < small.mask.cols; x += 3)
          if (small.mask.at<std::uint8_t>(y, x)) pts.push_back({double(x), double(y)});
      int common = 0;
      double worst = 0.0;
      for (std::size_t t = 0; t < big.motion.motion.size() && t < small.motion.motion.size(); ++t) {
        if (!big.motion.valid[t] || !small.motion.valid[t]) continue;
        ++common;
        for (const Vec2& p : pts)
          worst = std::max(worst, norm(big.motion.motion[t].apply(p) - small.motion.motion[t].apply(p)));
      }
      const int frames = static_cast<int>(big.motion.motion.size());
      if (common * 2 >= frames && worst <= tol_px) {
        big.mask |= small.mask;
        describe_link(ref_rgb, &big);
        links->erase(links->begin() + static_cast<long>(b));
        ++merged;
      } else {
        ++b;
      }
    }
  return merged;
}

namespace {

// The support's pixels at one pyramid level, evenly thinned to at most max_pixels.
PixelArrays level_support(const cv::Mat& mask, const cv::Mat& ref, int level, int max_pixels) {
  // At a coarser level a pixel is inside when most of its footprint is (> 200 of 255).
  cv::Mat m = mask;
  if (level > 0) cv::resize(mask, m, ref.size(), 0, 0, cv::INTER_AREA);
  const int count = cv::countNonZero(m > 200);
  const int step = std::max(1, static_cast<int>(std::ceil(static_cast<double>(count) / std::max(1, max_pixels))));
  PixelArrays px;
  int i = 0;
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x)
      if (m.at<std::uint8_t>(y, x) > 200 && (i++ % step) == 0)
        px.push(static_cast<float>(x), static_cast<float>(y), ref.at<float>(y, x), 1.0f);
  return px;
}

// A reference-frame point at pyramid level `level` (pyrDown maps x to (x + 0.5) / 2 - 0.5).
Vec2 point_to_level(Vec2 p, int level) {
  const double s = std::ldexp(1.0, -level);
  return {(p.x + 0.5) * s - 0.5, (p.y + 0.5) * s - 0.5};
}

// Link i's pin, nullptr when it has none.
const LinkPin* pin_of(const std::vector<LinkPin>& pins, int i) {
  return i < static_cast<int>(pins.size()) && pins[i].parent ? &pins[i] : nullptr;
}

bool pinned_at(const LinkPin& pin, int t) {
  return t < static_cast<int>(pin.parent->valid.size()) && t < static_cast<int>(pin.parent->motion.size()) &&
         pin.parent->valid[t];
}

}  // namespace

cv::Rect reachable_region(const std::vector<cv::Rect2d>& boxes, const std::vector<Affine2>& predicted, cv::Size frame,
                          int levels) {
  const cv::Rect whole(cv::Point(0, 0), frame);
  levels = std::max(1, levels);
  double x0 = 1e30, y0 = 1e30, x1 = -1e30, y1 = -1e30;
  for (std::size_t i = 0; i < boxes.size() && i < predicted.size(); ++i) {
    const cv::Rect2d& b = boxes[i];
    if (!(b.width > 0 && b.height > 0)) continue;  // an empty support reaches nothing
    for (const Vec2 c :
         {Vec2{b.x, b.y}, Vec2{b.x + b.width, b.y}, Vec2{b.x, b.y + b.height}, Vec2{b.x + b.width, b.y + b.height}}) {
      const Vec2 q = predicted[i].apply(c);
      x0 = std::min(x0, q.x), y0 = std::min(y0, q.y), x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
    }
  }
  if (!(x0 <= x1 && y0 <= y1)) return whole;  // no support (or a motion gone to NaN)
  // Each pyramid level's filters (pyrDown's 5 taps, Sobel's 3) reach about 3 of that
  // level's pixels past what they compute; 4 of the coarsest level's covers every level.
  const double grow = kReachPx + 4.0 * (1 << (levels - 1));
  const int align = 1 << (levels - 1);
  // Clamped in double before the cast, so that a far-off prediction stays defined.
  const auto down = [&](double v, int hi) {
    return static_cast<int>(std::clamp(std::floor((v - grow) / align) * align, 0.0, double(hi)));
  };
  const auto up = [&](double v, int hi) {
    return static_cast<int>(std::clamp(std::ceil((v + grow) / align) * align, 0.0, double(hi)));
  };
  const cv::Rect r(cv::Point(down(x0, frame.width), down(y0, frame.height)),
                   cv::Point(up(x1, frame.width), up(y1, frame.height)));
  if (r.width < 2 * align || r.height < 2 * align || r.area() > 0.5 * whole.area()) return whole;
  return r;
}

namespace {

// One link's walk outwards from the reference, frame by frame.
struct Walk {
  std::vector<PixelArrays> support;  // per level, as the kernels read it
  const MotionTrack* seed = nullptr;
  std::vector<double> rms, inside;
  Affine2 prev, prev2;
};

// Every link's motion reset to the reference frame alone, and its walk: supports, seed
// and box (of its support's pixels, reference frame, into `boxes`).
std::vector<Walk> start_walks(const FrameWindow& w, int ref, const std::vector<MotionTrack>& init,
                              const LinkMotionOptions& o, int levels, std::vector<Link>* links,
                              std::vector<cv::Rect2d>* boxes) {
  const int T = w.size();
  const int L = static_cast<int>(links->size());
  // The supports read the reference's intensities only: no gradients.
  const std::vector<cv::Mat> ref_pyr = float_pyramid(w.gray[ref], levels);
  boxes->assign(L, cv::Rect2d());
  std::vector<Walk> walks(L);
  for (int i = 0; i < L; ++i) {
    Link& link = (*links)[i];
    link.motion.motion.assign(T, Affine2::identity());
    link.motion.valid.assign(T, false);
    link.motion.valid[ref] = true;
    Walk& wk = walks[i];
    wk.support.resize(levels);
    for (int l = 0; l < levels; ++l) wk.support[l] = level_support(link.mask, ref_pyr[l], l, o.max_pixels);
    const cv::Rect box = cv::boundingRect(link.mask);
    (*boxes)[i] = cv::Rect2d(box.x, box.y, box.width, box.height);
    wk.seed = link.layer >= 0 && link.layer < static_cast<int>(init.size()) ? &init[link.layer] : nullptr;
    wk.rms.assign(T, 0.0);
    wk.inside.assign(T, 1.0);
  }
  return walks;
}

// The seed for frame t: the layers' motion where EM knows it, else constant-velocity
// extrapolation of the last two frames (the last one alone on the first step).
Affine2 predicted_motion(const Walk& wk, int t, bool first_step) {
  const Affine2& p = wk.prev;
  const Affine2& q = wk.prev2;
  Affine2 m = first_step ? p : Affine2{2 * p.a11 - q.a11, 2 * p.a12 - q.a12, 2 * p.a21 - q.a21,
                                       2 * p.a22 - q.a22, 2 * p.tx - q.tx,   2 * p.ty - q.ty};
  if (wk.seed && t < static_cast<int>(wk.seed->valid.size()) && wk.seed->valid[t]) m = wk.seed->motion[t];
  return m;
}

// A link's motion in frame t, registered coarse to fine from `m` on `pyr`, the pyramid
// of the crop `region` of the frame (motions stay in frame coordinates; the crop's
// origin is taken off and put back around each registration).
Affine2 register_link(const Walk& wk, const std::vector<GradImage>& pyr, const cv::Rect& region, int levels,
                      const LinkMotionOptions& o, const LinkPin* pin, int t, Affine2 m, RegistrationResult* r) {
  RegistrationOptions ro = o.registration;
  if (pin && pinned_at(*pin, t)) {
    // Start where the parent puts the joint; the registration keeps it there.
    const Vec2 want = pin->parent->motion[t].apply(pin->point), got = m.apply(pin->point);
    m.tx += want.x - got.x;
    m.ty += want.y - got.y;
    ro.model = MotionModel::kPinnedSimilarity;
  } else if (pin) {
    // Nothing to hold it to (the frame ends invalid), but the next frame is predicted
    // from this one: a similarity, as the pinned frames are, takes no shear in.
    ro.model = MotionModel::kSimilarity;
  }
  for (int l = levels - 1; l >= 0; --l) {
    const double ox = std::ldexp(region.x, -l), oy = std::ldexp(region.y, -l);
    const Affine2 in_crop = Affine2::translation(-ox, -oy) * affine_to_level(m, l);
    ro.pin = point_to_level(pin ? pin->point : Vec2{}, l);
    *r = register_affine(wk.support[l].view(), pyr[l], in_crop, ro);
    m = affine_from_level(Affine2::translation(ox, oy) * r->motion, l);
  }
  return m;
}

// Every link's motion in frame t, the step after t - dir.
void walk_frame(const FrameWindow& w, int ref, int t, int dir, const LinkMotionOptions& o, int levels,
                const std::vector<cv::Rect2d>& boxes, const std::vector<LinkPin>& pins, std::vector<Walk>* walks,
                std::vector<Link>* links) {
  const int L = static_cast<int>(walks->size());
  std::vector<Affine2> predicted(L);
  for (int i = 0; i < L; ++i) predicted[i] = predicted_motion((*walks)[i], t, t == ref + dir);
  // With crop_to_reach, only the part of the frame the links can reach gets a pyramid:
  // a limb's part in the split stage needs a few percent of it, and the pyramids were
  // most of that stage's time.
  const cv::Rect region = o.crop_to_reach ? reachable_region(boxes, predicted, w.gray[t].size(), levels)
                                          : cv::Rect(cv::Point(0, 0), w.gray[t].size());
  const std::vector<GradImage> pyr = grad_pyramid(w.gray[t](region), levels);
  for (int i = 0; i < L; ++i) {
    Walk& wk = (*walks)[i];
    RegistrationResult r;
    const Affine2 m = register_link(wk, pyr, region, levels, o, pin_of(pins, i), t, predicted[i], &r);
    (*links)[i].motion.motion[t] = m;
    wk.rms[t] = r.rms;
    wk.inside[t] = r.inside;
    wk.prev2 = wk.prev;
    wk.prev = m;
  }
}

// Validity: a frame whose residual is far above this link's typical one has lost it
// (occluded, out of the frame, or a wrong local minimum).
void mark_valid(int ref, const LinkMotionOptions& o, const std::vector<Walk>& walks, const std::vector<LinkPin>& pins,
                std::vector<Link>* links) {
  const int L = static_cast<int>(walks.size());
  for (int i = 0; i < L; ++i) {
    const Walk& wk = walks[i];
    const int T = static_cast<int>(wk.rms.size());
    std::vector<double> sorted;
    for (int t = 0; t < T; ++t)
      if (t != ref) sorted.push_back(wk.rms[t]);
    double limit = o.max_rms;
    if (limit <= 0.0 && !sorted.empty()) {
      std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
      limit = 3.5 * std::max(2.0, sorted[sorted.size() / 2]);
    }
    const LinkPin* pin = pin_of(pins, i);
    for (int t = 0; t < T; ++t)
      if (t != ref)
        (*links)[i].motion.valid[t] =
            wk.rms[t] <= limit && wk.inside[t] >= o.min_inside && (!pin || pinned_at(*pin, t));
  }
}

}  // namespace

void estimate_link_motions(const FrameWindow& w, int ref, const std::vector<MotionTrack>& init,
                           const LinkMotionOptions& o, std::vector<Link>* links, const std::vector<LinkPin>& pins) {
  const int T = w.size();
  const int levels = std::max(1, o.levels);
  std::vector<cv::Rect2d> boxes;
  std::vector<Walk> walks = start_walks(w, ref, init, o, levels, links, &boxes);
  // Frames in the outer loop, links in the inner one: one frame's pyramid is alive at a
  // time, not the whole window's.
  for (int dir : {+1, -1}) {
    for (Walk& wk : walks) wk.prev = wk.prev2 = Affine2::identity();
    for (int t = ref + dir; t >= 0 && t < T; t += dir)
      walk_frame(w, ref, t, dir, o, levels, boxes, pins, &walks, links);
  }
  mark_valid(ref, o, walks, pins, links);
}

}  // namespace mn::acquire
