// SPDX-License-Identifier: Apache-2.0
// The state the acquisition stages share (see state.h).
#include "acquire/stages/state.h"

#include <algorithm>

namespace mn::acquire::stages {

AcquireState::AcquireState(const FrameWindow& window, const AcquireOptions& options)
    : w(window),
      o(options),
      start(std::chrono::steady_clock::now()),
      nf(std::max(1, options.nf)),
      T(window.size()),
      ref(reference_position(options, window.size())) {}

bool AcquireState::fail(Failure f, std::string why) {
  r.failure = f;
  r.reason = std::move(why);
  return false;
}

void sort_largest_first(std::vector<Link>* links) {
  std::stable_sort(links->begin(), links->end(),
                   [](const Link& a, const Link& b) { return a.shape.area > b.shape.area; });
}

void AcquireState::tidy() {
  sort_largest_first(&r.links);
  merge_rigid_links(w.rgb[ref], o.split_merge_px, &r.links);
}

SplitOptions AcquireState::split_options() const {
  SplitOptions split = o.split;
  if (!split.trace) split.trace = o.trace;
  return split;
}

RefineOptions AcquireState::refine_options() const {
  RefineOptions refine = o.refine;
  if (!refine.trace) refine.trace = o.trace;
  return refine;
}

}  // namespace mn::acquire::stages
