// SPDX-License-Identifier: Apache-2.0
// gt.json and the ground-truth model (see ground_truth.h).
#include "synth/ground_truth.h"

#include <algorithm>
#include <nlohmann/json.hpp>

namespace mn::synth {

std::string gt_json(const Scene& scene, int frames) {
  nlohmann::ordered_json j;
  j["width"] = scene.width();
  j["height"] = scene.height();
  j["fps"] = 30;
  j["frames"] = frames;
  j["links"] = scene.link_names();
  j["static_links"] = scene.static_links();
  nlohmann::ordered_json joints = nlohmann::ordered_json::array();
  for (const SceneJoint& sj : scene.joints())
    joints.push_back({{"name", sj.name},
                      {"parent", scene.link_names()[sj.parent]},
                      {"child", scene.link_names()[sj.child]}});
  j["joints"] = joints;
  nlohmann::ordered_json positions = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < scene.joints().size(); ++k) {
    nlohmann::ordered_json track = nlohmann::ordered_json::array();
    for (int t = 0; t < frames; ++t) {
      const Vec2 p = scene.joint_position(static_cast<int>(k), t);
      track.push_back({p.x, p.y});
    }
    positions[scene.joints()[k].name] = track;
  }
  j["positions"] = positions;
  return j.dump();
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
