// SPDX-License-Identifier: Apache-2.0
// gt.json and the ground-truth model (see ground_truth.h).
#include "synth/ground_truth.h"

#include <algorithm>

namespace mn::synth {

tools::GroundTruth ground_truth(const Scene& scene, int frames) {
  tools::GroundTruth gt;
  gt.width = scene.width();
  gt.height = scene.height();
  gt.fps = 30;
  gt.frames = frames;
  gt.links = scene.link_names();
  gt.static_links = scene.static_links();
  for (std::size_t k = 0; k < scene.joints().size(); ++k) {
    const SceneJoint& sj = scene.joints()[k];
    tools::GroundTruthJoint g{sj.name, scene.link_names()[sj.parent], scene.link_names()[sj.child], {}};
    for (int t = 0; t < frames; ++t) g.positions.push_back(scene.joint_position(static_cast<int>(k), t));
    gt.joints.push_back(std::move(g));
  }
  return gt;
}

Model gt_model(const Scene& scene, int ref, ConstRgbView clean, ImageView<const std::int16_t> labels,
               std::vector<LinkTexture>* textures) {
  Model m;
  m.width = scene.width();
  m.height = scene.height();
  m.reference_frame = ref;
  const int n = scene.link_count();
  std::vector<int> x0(n, clean.width), y0(n, clean.height), x1(n, -1), y1(n, -1);
  std::vector<double> sx(n, 0.0), sy(n, 0.0), area(n, 0.0);
  for (int y = 0; y < labels.height; ++y)
    for (int x = 0; x < labels.width; ++x) {
      const int l = labels.at(x, y);
      if (l < 0) continue;
      x0[l] = std::min(x0[l], x), y0[l] = std::min(y0[l], y);
      x1[l] = std::max(x1[l], x), y1[l] = std::max(y1[l], y);
      sx[l] += x, sy[l] += y, area[l] += 1.0;
    }
  if (textures) textures->assign(n, LinkTexture{});
  for (int l = 0; l < n; ++l) {
    ModelLink ml;
    ml.id = l;
    ml.parent = scene.parent(l);
    ml.area = area[l];
    if (area[l] > 0) {
      ml.bbox = {x0[l], y0[l], x1[l] - x0[l] + 1, y1[l] - y0[l] + 1};
      ml.centroid = {sx[l] / area[l], sy[l] / area[l]};
      ml.texture = "model_gt_link" + std::to_string(l) + ".png";
      if (textures) {
        LinkTexture& tex = (*textures)[l];
        tex.width = ml.bbox.w;
        tex.height = ml.bbox.h;
        tex.rgba.assign(static_cast<std::size_t>(tex.width) * tex.height * 4, 0);
        for (int y = 0; y < tex.height; ++y)
          for (int x = 0; x < tex.width; ++x) {
            std::uint8_t* px = &tex.rgba[(static_cast<std::size_t>(y) * tex.width + x) * 4];
            for (int c = 0; c < 3; ++c) px[c] = clean.at(x0[l] + x, y0[l] + y, c);
            px[3] = labels.at(x0[l] + x, y0[l] + y) == l ? 255 : 0;
          }
      }
    }
    m.links.push_back(ml);
  }
  for (std::size_t k = 0; k < scene.joints().size(); ++k) {
    const SceneJoint& sj = scene.joints()[k];
    ModelJoint mj;
    mj.parent = sj.parent;
    mj.child = sj.child;
    mj.position = scene.joint_position(static_cast<int>(k), ref);
    mj.confidence = 1.0;
    mj.coincidence_px = 0.0;
    m.joints.push_back(mj);
  }
  return m;
}

}  // namespace mn::synth
