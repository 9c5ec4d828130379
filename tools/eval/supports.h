// SPDX-License-Identifier: Apache-2.0
// How well a model's link supports cover the true links (`marionette eval --supports`):
// for every link of a ground-truth model (the synth's model_gt.json, whose textures'
// alpha is each true link's visible support in the reference frame), the model link
// that holds most of its pixels, how much of it that link holds (coverage), how much
// of that link it is (purity), and how much of it other links or no link hold.
//
// The joints of Table 1 say whether acquisition succeeded; these figures say where a
// support went wrong when it did not: a limb's end left to the background, a band of
// edge pixels no link took, a piece of background inside a limb.
#pragma once

#include <string>
#include <vector>

#include "model/model_bundle.h"

namespace mn::tools {

struct SupportScore {
  std::string name;         // the true link's name (gt.json's `links`, same order), or "link<i>"
  int area = 0;             // its pixels
  int model_link = -1;      // the model link holding most of them; -1 when no link holds any
  double coverage = 0.0;    // share of the true link's pixels in that model link
  double purity = 0.0;      // share of that model link's pixels that are this true link's
  double elsewhere = 0.0;   // share of the true link's pixels in other model links
  double unassigned = 0.0;  // share in no model link (coverage + elsewhere + unassigned = 1)
};

/// One score per link of `truth`, named by `names` when it has one name per link.
/// Throws std::runtime_error when the two models are of different image sizes or
/// reference frames (their supports are then not comparable), or when a true link has
/// no pixels.
std::vector<SupportScore> score_supports(const ModelBundle& truth, const ModelBundle& model,
                                         const std::vector<std::string>& names);

/// The scores as a table, one row per true link, for after Table 1.
std::string supports_to_table(const std::vector<SupportScore>& scores);
/// The scores as a JSON array, one object per true link (`eval --json`'s "supports").
std::string supports_to_json(const std::vector<SupportScore>& scores);

}  // namespace mn::tools
