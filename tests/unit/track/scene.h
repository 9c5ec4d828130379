// SPDX-License-Identifier: Apache-2.0
// A small rendered arm for the tracker's tests: a textured, still background (link 0),
// an upper arm (1) hanging from a shoulder and a forearm (2) from the elbow, each a
// textured rectangle. Frames are rendered exactly from chain parameters, so the truth
// of every joint is known.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "track/chain.h"
#include "track/tracker.h"

namespace mn::track::testing {

struct ArmScene {
  static constexpr int kW = 320, kH = 240;
  Model model;
  KinematicChain chain;
  std::vector<LinkTemplate> templates;

  static float texture(int link, double x, double y) {
    // Smooth, link-specific patterns (wavelengths 9-20 px): textured enough to register.
    const double k = 1.0 + 0.37 * link;
    return static_cast<float>(128 + 45 * std::sin(0.33 * k * x + 0.21 * y + link) +
                              35 * std::cos(0.19 * x - 0.29 * k * y + 2 * link));
  }
  // The rectangles in reference coordinates: upper arm [150,170] x [60,120], forearm [150,170] x [120,180].
  static bool inside(int link, double x, double y) {
    if (link == 1) return x >= 150 && x <= 170 && y >= 60 && y < 120;
    if (link == 2) return x >= 150 && x <= 170 && y >= 120 && y <= 180;
    return true;
  }

  ArmScene() {
    model.width = kW;
    model.height = kH;
    model.reference_frame = 0;
    model.links = {{0, -1, {0, 0, kW, kH}, {160, 120}, double(kW * kH), "link0.png"},
                   {1, 0, {150, 60, 21, 60}, {160, 90}, 1260, "link1.png"},
                   {2, 1, {150, 120, 21, 61}, {160, 150}, 1281, "link2.png"}};
    model.joints = {{0, 1, {160, 60}, 0.9, 0.1}, {1, 2, {160, 120}, 0.9, 0.1}};
    build_chain(model, &chain);
    // Templates straight from the reference rendering: what acquisition would give.
    const std::vector<std::uint8_t> ref = render(ChainState{});
    templates.resize(3);
    for (int l = 0; l < 3; ++l) {
      const BoxI& b = model.links[l].bbox;
      for (int y = b.y; y < b.y + b.h; ++y)
        for (int x = b.x; x < b.x + b.w; ++x) {
          if (owner(ChainState{}, x, y) != l) continue;
          LinkTemplate& t = templates[l];
          t.x.push_back(float(x));
          t.y.push_back(float(y));
          t.value.push_back(ref[y * kW + x]);
          t.weight.push_back(1.0f);
        }
    }
  }

  // Which link shows at pixel (x, y) under p: the forearm over the upper arm over the background.
  int owner(const ChainState& p, double x, double y, double* rx = nullptr, double* ry = nullptr) const {
    Affine2 inv[3];
    inverses(p, inv);
    Vec2 r;
    const int l = owner_of(inv, x, y, &r);
    if (rx) *rx = r.x;
    if (ry) *ry = r.y;
    return l;
  }

  // The chain's world-to-link transforms under p.
  void inverses(const ChainState& p, Affine2* inv) const {
    Affine2 w[kMaxLinks];
    chain_transforms(chain, p, w);
    for (int l = 0; l < 3; ++l) inv[l] = *w[l].inverse();
  }
  // owner() given those transforms; r: the pixel in the owner's reference coordinates.
  static int owner_of(const Affine2* inv, double x, double y, Vec2* r) {
    for (int l : {2, 1}) {
      *r = inv[l].apply({x, y});
      if (inside(l, r->x, r->y)) return l;
    }
    *r = inv[0].apply({x, y});
    return 0;
  }

  std::vector<std::uint8_t> render(const ChainState& p) const {
    Affine2 inv[3];
    inverses(p, inv);  // once per frame, not per pixel
    std::vector<std::uint8_t> img(kW * kH);
    for (int y = 0; y < kH; ++y)
      for (int x = 0; x < kW; ++x) {
        Vec2 r;
        const int l = owner_of(inv, x, y, &r);
        img[y * kW + x] = static_cast<std::uint8_t>(std::lround(std::clamp(texture(l, r.x, r.y), 0.0f, 255.0f)));
      }
    return img;
  }

  // A swing of both joints from the reference pose (t = 0): shoulder +-0.5 rad over 40
  // frames, elbow +-0.7 rad over 28.
  static ChainState motion(int t) {
    ChainState p;
    p.q[1][0] = 0.5 * std::sin(2 * M_PI * t / 40.0);
    p.q[2][0] = 0.7 * std::sin(2 * M_PI * t / 28.0);
    return p;
  }
};

}  // namespace mn::track::testing
