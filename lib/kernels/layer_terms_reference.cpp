// SPDX-License-Identifier: Apache-2.0
// The scalar reference of the E-step's shape and colour terms (see layer_terms.h).
#include "kernels/layer_terms.h"
#include "kernels/layer_terms_scalar.h"

namespace mn::kernels {

void add_layer_terms_row_reference(const float* r, const float* g, const float* b, int y, int width,
                                   const LayerTerms& t, float* out) {
  for (int x = 0; x < width; ++x) out[x] += static_cast<float>(scalar::layer_terms_pixel(r[x], g[x], b[x], x, y, t));
}

}  // namespace mn::kernels
