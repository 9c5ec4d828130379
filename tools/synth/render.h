// SPDX-License-Identifier: Apache-2.0
// The rasteriser: textured, layered links over the background, anti-aliased only at edges.
//
// Each pixel takes the colour of the topmost link containing its centre, sampled once at
// the centre in that link's local coordinates (T^-1 of the pixel centre), whenever its
// whole footprint lies inside that link and outside every link drawn above it. Pixels
// near a boundary are 4x4 supersampled instead. So an interior pixel of link L equals
// Scene::texture_colour(L, T_L^-1(centre)) exactly, which is what the tests check.
#pragma once

#include <cstdint>
#include <vector>

#include "core/image.h"
#include "synth/scene.h"

namespace mn::synth {

class Renderer {
 public:
  explicit Renderer(const Scene& scene);

  /// Renders clean frame t into `out` (scene size, 3 channels R G B); fills `labels`
  /// (scene size, 1 channel) with the topmost link index at each pixel centre, -1 for
  /// background, when it is non-empty. Reuses the background between calls when the
  /// camera is fixed.
  void render(int t, RgbView out, ImageView<std::int16_t> labels = {});

 private:
  const Scene& scene_;
  std::vector<Rgbf> background_;  // cached when the camera is fixed
};

}  // namespace mn::synth
