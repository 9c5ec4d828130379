// SPDX-License-Identifier: Apache-2.0
// Support coverage of a model against a ground-truth model (see supports.h).
#include "eval/supports.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

namespace mn::tools {
namespace {

// Each link's support as a full-image mask: its texture's alpha placed at its box.
std::vector<cv::Mat> link_masks(const ModelBundle& b, const char* which) {
  const cv::Rect image(0, 0, b.model.width, b.model.height);
  if (b.textures.size() != b.model.links.size())
    throw std::runtime_error(std::string(which) + " model has " + std::to_string(b.textures.size()) + " textures for " +
                             std::to_string(b.model.links.size()) + " links");
  std::vector<cv::Mat> masks;
  for (std::size_t i = 0; i < b.model.links.size(); ++i) {
    const BoxI& box = b.model.links[i].bbox;
    const cv::Rect r(box.x, box.y, box.w, box.h);
    const cv::Mat& t = b.textures[i];
    if (t.type() != CV_8UC4 || t.cols != box.w || t.rows != box.h || (r & image) != r)
      throw std::runtime_error(std::string(which) + " model's link " + std::to_string(i) +
                               ": its texture is not an RGBA image of its box inside the picture");
    cv::Mat alpha;
    cv::extractChannel(t, alpha, 3);
    cv::Mat m = cv::Mat::zeros(image.size(), CV_8U);
    m(r).setTo(255, alpha > 0);
    masks.push_back(m);
  }
  return masks;
}

}  // namespace

std::vector<SupportScore> score_supports(const ModelBundle& truth, const ModelBundle& model,
                                         const std::vector<std::string>& names) {
  if (truth.model.width != model.model.width || truth.model.height != model.model.height)
    throw std::runtime_error("the ground-truth model is " + std::to_string(truth.model.width) + "x" +
                             std::to_string(truth.model.height) + ", the model " + std::to_string(model.model.width) +
                             "x" + std::to_string(model.model.height));
  if (truth.model.reference_frame != model.model.reference_frame)
    throw std::runtime_error("the ground-truth model's supports are of frame " +
                             std::to_string(truth.model.reference_frame) + ", the model's of frame " +
                             std::to_string(model.model.reference_frame));
  const std::vector<cv::Mat> true_masks = link_masks(truth, "the ground-truth");
  const std::vector<cv::Mat> model_masks = link_masks(model, "the");
  cv::Mat any = cv::Mat::zeros(truth.model.height, truth.model.width, CV_8U);
  for (const cv::Mat& m : model_masks) any |= m;
  std::vector<int> model_area;
  for (const cv::Mat& m : model_masks) model_area.push_back(cv::countNonZero(m));

  std::vector<SupportScore> scores;
  for (std::size_t i = 0; i < true_masks.size(); ++i) {
    SupportScore s;
    s.name = names.size() == true_masks.size() ? names[i] : "link" + std::to_string(i);
    s.area = cv::countNonZero(true_masks[i]);
    if (s.area == 0) throw std::runtime_error("the ground-truth model's " + s.name + " has no pixels");
    int best = 0;
    for (std::size_t j = 0; j < model_masks.size(); ++j) {
      const int n = cv::countNonZero(true_masks[i] & model_masks[j]);
      if (n > best) best = n, s.model_link = static_cast<int>(j);
    }
    const int none = cv::countNonZero(true_masks[i] & ~any);
    s.coverage = static_cast<double>(best) / s.area;
    s.purity = s.model_link >= 0 ? static_cast<double>(best) / model_area[s.model_link] : 0.0;
    s.unassigned = static_cast<double>(none) / s.area;
    // The rest is in some other link. (Acquired supports do not overlap; were two to, a
    // pixel in both would still count once.)
    s.elsewhere = 1.0 - s.coverage - s.unassigned;
    scores.push_back(s);
  }
  return scores;
}

std::string supports_to_table(const std::vector<SupportScore>& scores) {
  std::ostringstream out;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%-14s%8s%6s%10s%8s%11s%12s\n", "support", "area", "link", "coverage", "purity",
                "elsewhere", "unassigned");
  out << buf;
  for (const SupportScore& s : scores) {
    std::snprintf(buf, sizeof buf, "%-14.14s%8d%6d%10.3f%8.3f%11.3f%12.3f\n", s.name.c_str(), s.area, s.model_link,
                  s.coverage, s.purity, s.elsewhere, s.unassigned);
    out << buf;
  }
  return out.str();
}

std::string supports_to_json(const std::vector<SupportScore>& scores) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (const SupportScore& s : scores)
    a.push_back({{"name", s.name},
                 {"area", s.area},
                 {"link", s.model_link},
                 {"coverage", s.coverage},
                 {"purity", s.purity},
                 {"elsewhere", s.elsewhere},
                 {"unassigned", s.unassigned}});
  return a.dump();
}

}  // namespace mn::tools
