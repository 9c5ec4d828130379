// SPDX-License-Identifier: Apache-2.0
// Procedural textures: clothing (fabric noise, stripes, checks), skin, and a busy background.
//
// Every texture is a continuous-looking function of a point in its own (link-local or
// world) coordinates, so a texel moves exactly with its link; nothing is sampled from
// an image, so nothing needs downloading and any resolution is exact.
#pragma once

#include <cstdint>

#include "core/geometry.h"
#include "synth/rng.h"

namespace mn::synth {

/// Linear RGB-ish colour in 0..255 units (not yet rounded).
struct Rgbf {
  double r = 0.0, g = 0.0, b = 0.0;
};

/// Smooth value noise in [0, 1] at `p` (lattice spacing 1), keyed.
double value_noise(Vec2 p, std::uint64_t key);
/// Fractal sum of `octaves` value-noise layers, base spacing `scale`, in [0, 1].
double fbm(Vec2 p, double scale, int octaves, std::uint64_t key);

enum class Pattern { kFabric, kStripes, kChecks, kSkin };

/// A clothing or skin texture. All parameters are plain data: two textures with the
/// same fields are the same function.
struct Texture {
  Pattern pattern = Pattern::kFabric;
  Rgbf base;                 // main colour
  Rgbf second;               // stripe / check colour
  double period = 16.0;      // stripe / check period, local units
  double angle = 0.0;        // stripe direction, radians
  double noise_amp = 0.1;    // relative amplitude of the fabric noise
  double noise_scale = 8.0;  // its lattice spacing
  double weave_amp = 0.03;   // fine weave relative amplitude
  double weave_period = 3.5;
  std::uint64_t key = 0;  // noise key

  Rgbf eval(Vec2 p) const;
  bool operator==(const Texture& o) const;
};

/// A random clothing texture; `style` picks the pattern (0 fabric, 1 stripes, 2 checks),
/// `hue` in [0, 1) its base hue so that callers can keep links apart.
Texture random_clothing(Rng& rng, int style, double hue);
/// A skin texture (weak noise on a skin tone drawn from a small range).
Texture random_skin(Rng& rng);

/// A busy background: a wall of irregular coloured tiles with per-tile patterns
/// (stripes, dots, checks, plain), dark grout and strong fine noise.
struct BackgroundTexture {
  std::uint64_t key = 0;
  double cell_w = 46.0, cell_h = 34.0;
  Rgbf eval(Vec2 p) const;
};

/// HSV (h in [0, 1), s, v in [0, 1]) to 0..255 RGB.
Rgbf hsv(double h, double s, double v);

}  // namespace mn::synth
