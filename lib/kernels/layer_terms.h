// SPDX-License-Identifier: Apache-2.0
// The E-step's shape and colour terms of one layer (Eq. 5 and 6, as weighted
// log-likelihoods), added to a row of that layer's log-likelihood.
//
// For a pixel (x, y) of colour c:
//   shape  = shape_weight  * (shape_log_norm  - 1/2 (p - m)^T S^-1 (p - m)),  p = (x, y)
//   colour = colour_weight * (colour_log_norm - 1/2 (c - mc)^T C^-1 (c - mc))
// summed in double and added to the row as a float. The scalar reference
// (layer_terms_reference.cpp) defines the arithmetic, in the order the EM has always
// used; the Highway version (layer_terms_hwy.cpp) does the same operations in the same
// order, and both files are compiled without contracting multiply-adds, so that the
// two agree bit for bit on every target (tests/unit/kernels/layer_terms_test.cpp).
#pragma once

#include <cstdint>

namespace mn::kernels {

struct LayerTerms {
  bool shape = false;                                                                      // the shape term is added
  double shape_weight = 0, mx = 0, my = 0, ixx = 0, ixy = 0, iyy = 0, shape_log_norm = 0;  // S^-1 = [ixx ixy; ixy iyy]
  bool colour = false;                                                                     // the colour term is added
  double colour_weight = 0, colour_log_norm = 0;
  double mean[3] = {}, inverse[9] = {};  // mc and C^-1 (row-major)
};

/// out[x] += float(shape + colour) for x in [0, width) of row y, the pixel's colour
/// read from three planar rows (r, g, b).
void add_layer_terms_row(const float* r, const float* g, const float* b, int y, int width, const LayerTerms& t,
                         float* out);
void add_layer_terms_row_reference(const float* r, const float* g, const float* b, int y, int width,
                                   const LayerTerms& t, float* out);

/// The Highway target add_layer_terms_row dispatches to on this CPU (for tests).
std::int64_t layer_terms_target();

}  // namespace mn::kernels
