// SPDX-License-Identifier: Apache-2.0
// A tracker from link textures (see from_textures.h).
#include "track/from_textures.h"

namespace mn::track {

std::unique_ptr<Tracker> tracker_for(const Model& m, const std::vector<cv::Mat>& rgba, const TrackerOptions& options,
                                     std::string* why) {
  std::vector<const std::uint8_t*> px;
  std::vector<std::ptrdiff_t> strides;
  for (std::size_t i = 0; i < rgba.size(); ++i) {
    if (rgba[i].type() != CV_8UC4) {
      if (why) *why = "link " + std::to_string(i) + "'s texture is not 8-bit RGBA";
      return nullptr;
    }
    px.push_back(rgba[i].ptr<std::uint8_t>());
    strides.push_back(static_cast<std::ptrdiff_t>(rgba[i].step));
  }
  std::vector<LinkTemplate> templates;
  if (std::string e = make_templates(m, px, strides, options.max_template_pixels, &templates); !e.empty()) {
    if (why) *why = e;
    return nullptr;
  }
  return Tracker::create(m, templates, options, why);
}

}  // namespace mn::track
