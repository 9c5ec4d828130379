// SPDX-License-Identifier: Apache-2.0
// The rasteriser (see render.h).
#include "synth/render.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace mn::synth {

namespace {

// A pixel footprint (half-diagonal 0.707 px) and its 4x4 subsamples lie within this
// distance of the centre.
constexpr double kMargin = 0.75;
constexpr int kSub = 4;

struct LinkState {
  int link = -1;
  Affine2 inv;                            // image -> local
  double scale = 1.0;                     // image px per local unit
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // image bounding box, expanded by the margin
  bool in_box(double x, double y) const { return x >= x0 && x <= x1 && y >= y0 && y <= y1; }
};

void local_box(const std::vector<Shape>& shapes, double* x0, double* y0, double* x1, double* y1) {
  *x0 = *y0 = 1e300;
  *x1 = *y1 = -1e300;
  for (const Shape& s : shapes) {
    double lx0, ly0, lx1, ly1;
    if (s.kind == Shape::Kind::kCapsule) {
      lx0 = std::min(s.a.x, s.b.x) - s.radius, lx1 = std::max(s.a.x, s.b.x) + s.radius;
      ly0 = std::min(s.a.y, s.b.y) - s.radius, ly1 = std::max(s.a.y, s.b.y) + s.radius;
    } else {
      lx0 = s.a.x - s.b.x, lx1 = s.a.x + s.b.x, ly0 = s.a.y - s.b.y, ly1 = s.a.y + s.b.y;
    }
    *x0 = std::min(*x0, lx0), *y0 = std::min(*y0, ly0), *x1 = std::max(*x1, lx1), *y1 = std::max(*y1, ly1);
  }
}

Rgbf add(const Rgbf& a, const Rgbf& b) { return {a.r + b.r, a.g + b.g, a.b + b.b}; }

}  // namespace

Renderer::Renderer(const Scene& scene) : scene_(scene) {}

void Renderer::render(int t, RgbView out, ImageView<std::int16_t> labels) {
  const int w = scene_.width(), h = scene_.height();
  if (out.width != w || out.height != h || out.channels != 3)
    throw std::invalid_argument("Renderer::render: output view must be the scene's size with 3 channels");
  const bool want_labels = !labels.empty();
  if (want_labels && (labels.width != w || labels.height != h || labels.channels != 1))
    throw std::invalid_argument("Renderer::render: label view must be the scene's size with 1 channel");

  const Affine2 bg = scene_.background_transform(t);
  const Affine2 bg_inv = *bg.inverse();
  if (!scene_.camera_moves() && background_.empty()) {
    background_.resize(static_cast<std::size_t>(w) * h);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        background_[static_cast<std::size_t>(y) * w + x] =
            scene_.background_colour(bg_inv.apply({double(x), double(y)}));
  }

  // Per-link inverse transforms and image boxes, topmost first.
  const std::vector<Affine2> tf = scene_.link_transforms(t);
  std::vector<LinkState> top_down;
  const auto& order = scene_.draw_order();
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    LinkState s;
    s.link = *it;
    const Affine2& a = tf[*it];
    s.inv = *a.inverse();
    s.scale = std::sqrt(std::fabs(a.determinant()));
    double lx0, ly0, lx1, ly1;
    local_box(scene_.shapes(*it), &lx0, &ly0, &lx1, &ly1);
    s.x0 = s.y0 = 1e300;
    s.x1 = s.y1 = -1e300;
    for (Vec2 c : {Vec2{lx0, ly0}, Vec2{lx1, ly0}, Vec2{lx0, ly1}, Vec2{lx1, ly1}}) {
      const Vec2 p = a.apply(c);
      s.x0 = std::min(s.x0, p.x), s.y0 = std::min(s.y0, p.y), s.x1 = std::max(s.x1, p.x), s.y1 = std::max(s.y1, p.y);
    }
    s.x0 -= 1.0, s.y0 -= 1.0, s.x1 += 1.0, s.y1 += 1.0;
    top_down.push_back(s);
  }

  // The colour of one (sub)sample: the topmost link containing it, else the background.
  auto sample = [&](double x, double y) -> Rgbf {
    for (const LinkState& s : top_down) {
      if (!s.in_box(x, y)) continue;
      const Vec2 local = s.inv.apply({x, y});
      if (scene_.contains(s.link, local)) return scene_.colour(s.link, local);
    }
    return scene_.background_colour(bg_inv.apply({x, y}));
  };

  for (int y = 0; y < h; ++y) {
    std::uint8_t* row = out.row(y);
    std::int16_t* lrow = want_labels ? labels.row(y) : nullptr;
    for (int x = 0; x < w; ++x) {
      const double px = x, py = y;
      int label = -1;
      bool partial = false;
      const LinkState* exact = nullptr;
      Vec2 exact_local;
      for (const LinkState& s : top_down) {
        if (!s.in_box(px, py)) continue;
        const Vec2 local = s.inv.apply({px, py});
        const double d = scene_.signed_distance(s.link, local) * s.scale;
        if (d < 0.0 && label < 0) label = s.link;
        if (d >= kMargin) continue;  // footprint wholly outside this link
        if (d <= -kMargin && !partial) {
          exact = &s;
          exact_local = local;
          break;
        }
        partial = true;
        if (label >= 0) break;
      }
      Rgbf c;
      if (exact) {
        c = scene_.colour(exact->link, exact_local);
      } else if (partial) {
        c = {};
        for (int sy = 0; sy < kSub; ++sy)
          for (int sx = 0; sx < kSub; ++sx)
            c = add(c, sample(px + (sx + 0.5) / kSub - 0.5, py + (sy + 0.5) / kSub - 0.5));
        const double inv_n = 1.0 / (kSub * kSub);
        c = {c.r * inv_n, c.g * inv_n, c.b * inv_n};
      } else if (!background_.empty()) {
        c = background_[static_cast<std::size_t>(y) * w + x];
      } else {
        c = scene_.background_colour(bg_inv.apply({px, py}));
      }
      const Rgb8 q = quantize(c);
      row[3 * x] = q[0], row[3 * x + 1] = q[1], row[3 * x + 2] = q[2];
      if (lrow) lrow[x] = static_cast<std::int16_t>(label);
    }
  }
}

void Scene::render(int t, RgbView out, ImageView<std::int16_t> labels) const {
  Renderer r(*this);
  r.render(t, out, labels);
}

}  // namespace mn::synth
