// SPDX-License-Identifier: Apache-2.0
// Support scores on hand-made masks with counted answers: a true link held whole by a
// larger model link, one split between two links and a gap, one that no link touches;
// and the refusals (other image size, other reference frame, a texture that is not its
// box, a true link without pixels).
#include "eval/supports.h"

#include <gtest/gtest.h>

#include <stdexcept>

namespace mn::tools {
namespace {

// A bundle of a 20x10 picture whose links are the given boxes, each wholly opaque.
ModelBundle Boxes(const std::vector<BoxI>& boxes, int reference_frame = 3) {
  ModelBundle b;
  b.model.width = 20;
  b.model.height = 10;
  b.model.reference_frame = reference_frame;
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    ModelLink l;
    l.id = static_cast<int>(i);
    l.bbox = boxes[i];
    b.model.links.push_back(l);
    b.textures.push_back(cv::Mat(boxes[i].h, boxes[i].w, CV_8UC4, cv::Scalar(10, 20, 30, 255)));
  }
  return b;
}

TEST(Supports, CountsWhereEachTrueLinkWent) {
  // Truth: a = columns 0-9, b = columns 10-19, c = column 0-1 of rows 0-1 (inside a).
  const ModelBundle truth = Boxes({{0, 0, 10, 10}, {10, 0, 10, 10}, {0, 0, 2, 2}});
  // Model: link 0 = columns 0-11, link 1 = columns 14-19; columns 12-13 in no link.
  const ModelBundle model = Boxes({{0, 0, 12, 10}, {14, 0, 6, 10}});
  const std::vector<SupportScore> s = score_supports(truth, model, {"a", "b", "c"});
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s[0].name, "a");
  EXPECT_EQ(s[0].area, 100);
  EXPECT_EQ(s[0].model_link, 0);
  EXPECT_DOUBLE_EQ(s[0].coverage, 1.0);
  EXPECT_DOUBLE_EQ(s[0].purity, 100.0 / 120.0);
  EXPECT_DOUBLE_EQ(s[0].elsewhere, 0.0);
  EXPECT_DOUBLE_EQ(s[0].unassigned, 0.0);
  // b: 20 px in link 0 (columns 10-11), 60 in link 1, 20 in neither.
  EXPECT_EQ(s[1].model_link, 1);
  EXPECT_DOUBLE_EQ(s[1].coverage, 0.6);
  EXPECT_DOUBLE_EQ(s[1].purity, 1.0);
  EXPECT_NEAR(s[1].elsewhere, 0.2, 1e-12);
  EXPECT_DOUBLE_EQ(s[1].unassigned, 0.2);
  EXPECT_EQ(s[2].area, 4);
  EXPECT_DOUBLE_EQ(s[2].purity, 4.0 / 120.0);
}

TEST(Supports, ATrueLinkNoModelLinkTouchesIsAllUnassigned) {
  const ModelBundle truth = Boxes({{15, 5, 5, 5}});
  const ModelBundle model = Boxes({{0, 0, 5, 5}});
  const std::vector<SupportScore> s = score_supports(truth, model, {});
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].name, "link0");  // no names given
  EXPECT_EQ(s[0].model_link, -1);
  EXPECT_DOUBLE_EQ(s[0].coverage, 0.0);
  EXPECT_DOUBLE_EQ(s[0].purity, 0.0);
  EXPECT_DOUBLE_EQ(s[0].unassigned, 1.0);
  EXPECT_NE(supports_to_table(s).find("link0"), std::string::npos);
}

TEST(Supports, AlphaIsTheSupport) {
  ModelBundle truth = Boxes({{0, 0, 10, 10}});
  // The texture's left half transparent: the true link is columns 5-9 only.
  truth.textures[0](cv::Rect(0, 0, 5, 10)).setTo(cv::Scalar(10, 20, 30, 0));
  const std::vector<SupportScore> s = score_supports(truth, Boxes({{0, 0, 5, 10}}), {});
  EXPECT_EQ(s[0].area, 50);
  EXPECT_DOUBLE_EQ(s[0].unassigned, 1.0);
}

TEST(Supports, IncomparableModelsAreRefused) {
  const ModelBundle truth = Boxes({{0, 0, 10, 10}});
  ModelBundle wider = Boxes({{0, 0, 10, 10}});
  wider.model.width = 40;
  EXPECT_THROW(score_supports(truth, wider, {}), std::runtime_error);
  EXPECT_THROW(score_supports(truth, Boxes({{0, 0, 10, 10}}, 4), {}), std::runtime_error);
  ModelBundle bad_texture = Boxes({{0, 0, 10, 10}});
  bad_texture.textures[0] = cv::Mat(3, 3, CV_8UC4, cv::Scalar::all(255));
  EXPECT_THROW(score_supports(truth, bad_texture, {}), std::runtime_error);
  ModelBundle outside = Boxes({{15, 0, 10, 10}});
  EXPECT_THROW(score_supports(truth, outside, {}), std::runtime_error);
  ModelBundle empty = Boxes({{0, 0, 10, 10}});
  empty.textures[0].setTo(cv::Scalar::all(0));
  EXPECT_THROW(score_supports(empty, truth, {}), std::runtime_error);
}

}  // namespace
}  // namespace mn::tools
