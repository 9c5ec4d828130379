// SPDX-License-Identifier: Apache-2.0
// Procedural textures (see texture.h).
#include "synth/texture.h"

#include <algorithm>
#include <cmath>

namespace mn::synth {

namespace {

constexpr double kTwoPi = 6.283185307179586;

double fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
double clamp01(double v) { return std::min(1.0, std::max(0.0, v)); }
double soft_square(double phase) { return 0.5 + 0.5 * std::max(-1.0, std::min(1.0, 3.0 * std::sin(kTwoPi * phase))); }
Rgbf mix(const Rgbf& a, const Rgbf& b, double w) {
  return {a.r + (b.r - a.r) * w, a.g + (b.g - a.g) * w, a.b + (b.b - a.b) * w};
}
Rgbf scale(const Rgbf& a, double m) { return {a.r * m, a.g * m, a.b * m}; }

}  // namespace

double value_noise(Vec2 p, std::uint64_t key) {
  const double fx = std::floor(p.x), fy = std::floor(p.y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  const double tx = fade(p.x - fx), ty = fade(p.y - fy);
  const double v00 = lattice_unit(ix, iy, key), v10 = lattice_unit(ix + 1, iy, key);
  const double v01 = lattice_unit(ix, iy + 1, key), v11 = lattice_unit(ix + 1, iy + 1, key);
  const double a = v00 + (v10 - v00) * tx, b = v01 + (v11 - v01) * tx;
  return a + (b - a) * ty;
}

double fbm(Vec2 p, double scale_px, int octaves, std::uint64_t key) {
  double sum = 0.0, weight = 0.0, w = 1.0, s = 1.0 / scale_px;
  for (int o = 0; o < octaves; ++o) {
    sum += w * value_noise({p.x * s, p.y * s}, key + static_cast<std::uint64_t>(o) * 0x9e37ULL);
    weight += w;
    w *= 0.5;
    s *= 2.0;
  }
  return sum / weight;
}

Rgbf hsv(double h, double s, double v) {
  h = h - std::floor(h);
  const double c = v * s, hp = h * 6.0;
  const double x = c * (1.0 - std::fabs(std::fmod(hp, 2.0) - 1.0));
  double r = 0, g = 0, b = 0;
  if (hp < 1)
    r = c, g = x;
  else if (hp < 2)
    r = x, g = c;
  else if (hp < 3)
    g = c, b = x;
  else if (hp < 4)
    g = x, b = c;
  else if (hp < 5)
    r = x, b = c;
  else
    r = c, b = x;
  const double m = v - c;
  return {255.0 * (r + m), 255.0 * (g + m), 255.0 * (b + m)};
}

Rgbf Texture::eval(Vec2 p) const {
  const double n = fbm(p, noise_scale, 3, key) - 0.5;
  if (pattern == Pattern::kSkin) return scale(base, 1.0 + 2.0 * noise_amp * n);
  const double weave = std::sin(kTwoPi * p.x / weave_period) * std::sin(kTwoPi * p.y / weave_period);
  const double m = 1.0 + 2.0 * noise_amp * n + weave_amp * weave;
  if (pattern == Pattern::kFabric) return scale(base, m);
  const double c = std::cos(angle), s = std::sin(angle);
  const double u = (c * p.x + s * p.y) / period;
  switch (pattern) {
    case Pattern::kStripes: return scale(mix(base, second, soft_square(u)), m);
    case Pattern::kChecks: {
      const double v = (-s * p.x + c * p.y) / period;
      return scale(mix(base, second, 0.5 * (soft_square(u) + soft_square(v))), m);
    }
    default: return scale(base, m);
  }
}

bool Texture::operator==(const Texture& o) const {
  auto same = [](const Rgbf& a, const Rgbf& b) { return a.r == b.r && a.g == b.g && a.b == b.b; };
  return pattern == o.pattern && same(base, o.base) && same(second, o.second) && period == o.period &&
         angle == o.angle && noise_amp == o.noise_amp && noise_scale == o.noise_scale && weave_amp == o.weave_amp &&
         weave_period == o.weave_period && key == o.key;
}

Texture random_clothing(Rng& rng, int style, double hue) {
  Texture t;
  t.pattern = style == 1 ? Pattern::kStripes : style == 2 ? Pattern::kChecks : Pattern::kFabric;
  const double sat = rng.uniform(0.35, 0.7), val = rng.uniform(0.4, 0.75);
  t.base = hsv(hue, sat, val);
  // The second colour: a shifted hue, lighter or darker, so patterns read as cloth.
  const double dv = rng.uniform() < 0.5 ? rng.uniform(-0.3, -0.15) : rng.uniform(0.15, 0.25);
  t.second = hsv(hue + rng.uniform(-0.12, 0.12), sat * rng.uniform(0.5, 1.0), clamp01(val + dv));
  t.period = rng.uniform(10.0, 18.0);
  t.angle = rng.uniform(-0.3, 0.3) + (rng.uniform() < 0.5 ? 0.0 : 1.5707963267948966);
  t.noise_amp = rng.uniform(0.06, 0.12);
  t.noise_scale = rng.uniform(5.0, 10.0);
  t.weave_amp = rng.uniform(0.02, 0.05);
  t.weave_period = rng.uniform(3.0, 4.5);
  t.key = rng.next();
  return t;
}

Texture random_skin(Rng& rng) {
  Texture t;
  t.pattern = Pattern::kSkin;
  t.base = hsv(rng.uniform(0.04, 0.09), rng.uniform(0.3, 0.5), rng.uniform(0.65, 0.9));
  t.second = t.base;
  t.noise_amp = 0.05;
  t.noise_scale = rng.uniform(6.0, 10.0);
  t.weave_amp = 0.0;
  t.key = rng.next();
  return t;
}

namespace {

/// One background tile's look, a pure function of (key, col, row).
struct Tile {
  std::uint64_t key = 0;
  std::int64_t col = 0, row = 0;
  bool valid = false;
  Rgbf c, c2;
  int kind = 0;
  double period = 0, ang = 0, ca = 1, sa = 0;
  std::uint64_t ck = 0;
};

void make_tile(std::uint64_t key, std::int64_t col, std::int64_t row, Tile* t) {
  t->key = key, t->col = col, t->row = row, t->valid = true;
  t->ck = hash_combine(hash_combine(key, static_cast<std::uint64_t>(col)), static_cast<std::uint64_t>(row));
  Rng cell(t->ck);
  t->c = hsv(cell.uniform(), cell.uniform(0.25, 0.9), cell.uniform(0.25, 0.95));
  t->c2 = hsv(cell.uniform(), cell.uniform(0.2, 0.9), cell.uniform(0.15, 0.95));
  t->kind = cell.below(5);
  t->period = cell.uniform(4.0, 9.0);
  t->ang = cell.uniform(0.0, 3.14159);
  t->ca = std::cos(t->ang), t->sa = std::sin(t->ang);
}

}  // namespace

Rgbf BackgroundTexture::eval(Vec2 p) const {
  // Brick-like rows of tiles, each row shifted by its own random offset.
  const double rowf = std::floor(p.y / cell_h);
  const auto row = static_cast<std::int64_t>(rowf);
  const double xoff = lattice_unit(row, -7, key) * cell_w;
  const double colf = std::floor((p.x + xoff) / cell_w);
  const auto col = static_cast<std::int64_t>(colf);
  const double u = (p.x + xoff) - colf * cell_w, v = p.y - rowf * cell_h;  // px inside the tile
  // Neighbouring samples mostly fall in the same tile: remember the last one (a pure
  // cache: the tile is a function of its key, so results do not depend on call order).
  thread_local Tile tile;
  if (!tile.valid || tile.key != key || tile.col != col || tile.row != row) make_tile(key, col, row, &tile);
  Rgbf c = tile.c;
  const Rgbf& c2 = tile.c2;
  const double period = tile.period;
  switch (tile.kind) {
    case 1:  // stripes
      c = mix(c, c2, soft_square((tile.ca * u + tile.sa * v) / period));
      break;
    case 2: {  // dots
      const double du = std::fmod(u, period) - 0.5 * period, dv = std::fmod(v, period) - 0.5 * period;
      c = mix(c, c2, clamp01(1.5 - std::sqrt(du * du + dv * dv) / (0.25 * period)));
      break;
    }
    case 3:  // fine checks
      c = mix(c, c2, 0.5 * (soft_square(u / period) + soft_square(v / period)));
      break;
    case 4:  // blotches
      c = mix(c, c2, clamp01(3.0 * (fbm(p, 7.0, 2, tile.ck) - 0.5) + 0.5));
      break;
    default: break;
  }
  // Dark grout between tiles.
  const double edge = std::min(std::min(u, cell_w - u), std::min(v, cell_h - v));
  c = scale(c, 0.35 + 0.65 * clamp01(edge - 0.8));
  // Strong fine-grained grain over everything.
  const double grain = 44.0 * (value_noise({p.x / 2.2, p.y / 2.2}, key ^ 0x5151ULL) - 0.5) +
                       30.0 * (fbm(p, 14.0, 2, key ^ 0xa3a3ULL) - 0.5);
  return {c.r + grain, c.g + grain, c.b + grain};
}

}  // namespace mn::synth
