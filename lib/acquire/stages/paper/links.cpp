// SPDX-License-Identifier: Apache-2.0
// Extract links (paper Sect. 3.3): the connected components of the final layers, and
// their motions over the whole window re-estimated with the supports fixed.
#include <algorithm>

#include "acquire/stages/state.h"

namespace mn::acquire::stages {
namespace {

// The least link in pixels, however small the frame.
constexpr int kMinLinkPixels = 16;

}  // namespace

bool extract_links(AcquireState& s) {
  s.min_area = std::max(kMinLinkPixels, static_cast<int>(s.o.min_link_area * s.w.width() * s.w.height()));
  s.r.links = acquire::extract_links(s.r.labels, s.K, s.w.rgb[s.ref], s.min_area);
  if (s.r.links.empty())
    return s.fail(Failure::kNoRelativeMotion, "no region moved coherently: move your arms relative to your body");
  sort_largest_first(&s.r.links);
  estimate_link_motions(s.w, s.ref, s.layer_motions, s.o.link_motion, &s.r.links);
  merge_rigid_links(s.w.rgb[s.ref], s.o.rigid_merge_px, &s.r.links);
  return true;
}

}  // namespace mn::acquire::stages
