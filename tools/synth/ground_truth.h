// SPDX-License-Identifier: Apache-2.0
// Ground truth of a generated sequence: gt.json's text and the perfect model at a reference frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "common/ground_truth.h"
#include "core/image.h"
#include "model/model.h"
#include "synth/scene.h"

namespace mn::synth {

/// The ground truth of `frames` frames of `scene` (gt.json's content, docs/design.md,
/// "Recorded input"): image
/// size, fps 30, links, static links, joints and every joint's position at every frame.
tools::GroundTruth ground_truth(const Scene& scene, int frames);

/// A link texture as model_gt_link<id>.png holds it: its visible support's bounding box,
/// 4 channels R G B A (alpha 255 on the support).
struct LinkTexture {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgba;
};

/// The model a perfect acquisition would output at reference frame `ref`: one link per
/// scene link (id = index) with the bbox / centroid / area of its visible support in
/// `labels` (topmost-link image of the clean frame), one joint per scene joint at its
/// true position. `textures` receives each link's RGBA crop of `clean` (empty when the
/// link is not visible); ModelLink::texture is set to "model_gt_link<id>.png" then.
Model gt_model(const Scene& scene, int ref, ConstRgbView clean, ImageView<const std::int16_t> labels,
               std::vector<LinkTexture>* textures);

}  // namespace mn::synth
