// SPDX-License-Identifier: Apache-2.0
// One pixel of add_layer_terms_row (layer_terms.h), shared by the reference and by the
// SIMD version's tail so that both compute exactly the same thing there. The order of
// operations is the EM's own (it was written with cv::Matx33d, whose products start
// from 0 and add term by term); the files that include this are compiled with
// -ffp-contract=off.
#pragma once

#include "kernels/layer_terms.h"

namespace mn::kernels::scalar {

inline double layer_terms_pixel(float r, float g, float b, int x, int y, const LayerTerms& t) {
  double v = 0.0;
  if (t.shape) {
    const double dx = x - t.mx, dy = y - t.my;
    v += t.shape_weight * (t.shape_log_norm - 0.5 * (t.ixx * dx * dx + 2 * t.ixy * dx * dy + t.iyy * dy * dy));
  }
  if (t.colour) {
    const double d[3] = {r - t.mean[0], g - t.mean[1], b - t.mean[2]};
    double dot = 0.0;
    for (int i = 0; i < 3; ++i) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += t.inverse[i * 3 + k] * d[k];
      dot += d[i] * s;
    }
    v += t.colour_weight * (t.colour_log_norm - 0.5 * dot);
  }
  return v;
}

}  // namespace mn::kernels::scalar
