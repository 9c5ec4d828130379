// SPDX-License-Identifier: Apache-2.0
// Refining supports over the whole window: a patch of background that a link's support
// took in goes back to the background, a patch no motion explains is set aside (and a
// limb no motion explains is dropped), pixels left unassigned join the link whose
// motion explains them, and two pieces of one body are merged into one link, even with
// a gap between them; after the joints, pixels no link holds are adopted by the moving
// links, the motions kept.
#include "acquire/support_refine.h"

#include <gtest/gtest.h>

#include "moving_disc.h"

namespace mn::acquire {
namespace {

using namespace moving_disc;  // NOLINT: the fixture's names read best unqualified

// The disc's exact pixels at the reference frame (DiscMask is a pixel smaller all round).
cv::Mat TrueDisc() {
  cv::Mat m = cv::Mat::zeros(kH, kW, CV_8U);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x)
      if (norm(Vec2{double(x), double(y)} - kCentre) < kRadius) m.at<std::uint8_t>(y, x) = 255;
  return m;
}

// The refine stage and the merge stage after it, as acquisition runs them.
long RefineAndMerge(const FrameWindow& w, std::vector<Link>* links, const RefineOptions& o = {},
                    const cv::Mat& unassigned = cv::Mat()) {
  const long moved = refine_link_supports(w, kRef, 400, o, LinkMotionOptions{}, unassigned, links);
  merge_explained_links(w, kRef, ExplainedMergeOptions{}, o, LinkMotionOptions{}, links);
  return moved;
}

// A link with the disc's true motion over the window.
Link DiscLink(const cv::Mat& mask, const FrameWindow& w) {
  Link l = StillLink(mask, w);
  for (int i = 0; i < kFrames; ++i) l.motion.motion[i] = DiscMotion(i);
  return l;
}

TEST(SupportRefine, GivesBackgroundTheDiscTookInBack) {
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  // The disc's support has swallowed a 24x24 patch of background on its right.
  cv::Mat grabbed = disc.clone();
  grabbed(cv::Rect(static_cast<int>(kCentre.x + kRadius) - 4, static_cast<int>(kCentre.y) - 12, 24, 24)).setTo(255);
  std::vector<Link> links = {StillLink(~grabbed, w), DiscLink(grabbed, w)};
  const long moved = RefineAndMerge(w, &links);
  EXPECT_GT(moved, 300);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_GT(Iou(links[1].mask, disc), 0.95) << cv::countNonZero(links[1].mask) << " px";
  EXPECT_GT(Iou(links[0].mask, ~disc), 0.99);
  // The motions were re-estimated on the new supports and are still the true ones.
  EXPECT_LT(norm(links[1].motion.motion[29].apply(kCentre) - DiscMotion(29).apply(kCentre)), 0.3);
}

TEST(SupportRefine, SetsAsideWhatNoMotionExplains) {
  // The disc's support has swallowed a band beside it that flickers (as background the
  // disc covers and uncovers does, to both motions): neither the disc's motion nor the
  // background's explains it, so it is the disc's by no evidence, and kept, it would
  // drag the disc's motion.
  FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  cv::Mat band = cv::Mat::zeros(disc.size(), CV_8U);
  band(cv::Rect(static_cast<int>(kCentre.x + kRadius), static_cast<int>(kCentre.y) - 15, 14, 30)).setTo(255);
  cv::RNG rng(7);
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat noise(disc.size(), CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    noise.copyTo(w.gray[t], band);
    cv::Mat noise3;
    cv::cvtColor(noise, noise3, cv::COLOR_GRAY2BGR);
    noise3.copyTo(w.rgb[t], band);
  }
  const std::vector<Link> before = {StillLink(~(disc | band), w), DiscLink(disc | band, w)};
  std::vector<Link> links = before;
  RefineAndMerge(w, &links);
  ASSERT_EQ(links.size(), 2u);
  const int n = cv::countNonZero(band);
  EXPECT_LT(cv::countNonZero(links[1].mask & band), n / 10) << n << " px in the band";
  // The background takes the band's edge, where the averaging box reaches its own pixels
  // (measured: 54 of 420 px).
  EXPECT_LT(cv::countNonZero(links[0].mask & band), n / 4);
  EXPECT_GT(Iou(links[1].mask, disc), 0.95);
  EXPECT_LT(norm(links[1].motion.motion[29].apply(kCentre) - DiscMotion(29).apply(kCentre)), 0.3);
  // With nothing set aside the band stays with the disc.
  RefineOptions keep;
  keep.set_aside_ratio = 0;
  links = before;
  RefineAndMerge(w, &links, keep);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_GT(cv::countNonZero(links[1].mask & band), n / 2) << n << " px in the band";
}

TEST(SupportRefine, DropsALimbNoMotionExplains) {
  // Three limbs: the disc's two halves, which its motion explains, and a flickering band
  // beside it (a piece of background a limb swept over, split off on its own).
  FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  cv::Mat left = disc.clone();
  left(cv::Rect(static_cast<int>(kCentre.x), 0, kW - static_cast<int>(kCentre.x), kH)).setTo(0);
  cv::Mat band = cv::Mat::zeros(disc.size(), CV_8U);
  band(cv::Rect(static_cast<int>(kCentre.x + kRadius) + 4, static_cast<int>(kCentre.y) - 15, 14, 30)).setTo(255);
  cv::RNG rng(11);
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat noise(disc.size(), CV_8U);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 256);
    noise.copyTo(w.gray[t], band);
  }
  const std::vector<Link> before = {StillLink(~(disc | band), w), DiscLink(left, w), DiscLink(disc & ~left, w),
                                    StillLink(band, w)};
  std::vector<Link> links = before;
  EXPECT_EQ(drop_unexplained_limbs(w, kRef, LimbDropOptions{}, RefineOptions{}, &links), 1);
  ASSERT_EQ(links.size(), 3u);
  EXPECT_EQ(cv::countNonZero(links[1].mask != left), 0);
  EXPECT_EQ(cv::countNonZero(links[2].mask != (disc & ~left)), 0);
  // With two limbs only (no median to judge by), nothing is dropped.
  links = {before[0], before[1], before[3]};
  EXPECT_EQ(drop_unexplained_limbs(w, kRef, LimbDropOptions{}, RefineOptions{}, &links), 0);
  EXPECT_EQ(links.size(), 3u);
}

TEST(SupportRefine, UnassignedPixelsJoinTheLinkThatExplainsThem) {
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  // EM left a band of the disc unassigned.
  cv::Mat band = cv::Mat::zeros(disc.size(), CV_8U);
  band(cv::Rect(static_cast<int>(kCentre.x) - 10, 0, 20, kH)).setTo(255);
  band &= disc;
  std::vector<Link> links = {StillLink(~disc, w), DiscLink(disc & ~band, w)};
  RefineAndMerge(w, &links, RefineOptions{}, band);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_GT(Iou(links[1].mask, disc), 0.95);
}

// After the joints: pixels no link holds (an EM fragment, not even an outlier) join the
// moving link whose motion explains them; the background adopts nothing, and no motion
// is touched.
TEST(SupportRefine, OrphanPixelsAreAdoptedByMovingLinksAndTheMotionsKept) {
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  // The disc's right third and a strip of background beside it are in no link.
  cv::Mat orphan = cv::Mat::zeros(disc.size(), CV_8U);
  orphan(cv::Rect(static_cast<int>(kCentre.x) + 12, 0, 50, kH)).setTo(255);
  std::vector<Link> links = {StillLink(~disc & ~orphan, w), DiscLink(disc & ~orphan, w)};
  const std::vector<Link> before = links;
  const long adopted = adopt_orphan_pixels(w, kRef, RefineOptions{}, &links);
  ASSERT_EQ(links.size(), 2u);
  // The disc gets its third back (measured: 1309 of its 1604 orphans; the rest lie where
  // its edge sweeps, which its motion does not explain either) and none of the strip.
  const int disc_orphans = cv::countNonZero(orphan & disc);
  EXPECT_GT(cv::countNonZero(links[1].mask & orphan & disc), disc_orphans * 3 / 4);
  EXPECT_LE(cv::countNonZero(links[1].mask & ~disc), disc_orphans / 100);
  EXPECT_EQ(cv::countNonZero(links[0].mask != before[0].mask), 0);  // the background (over 10%) adopts nothing
  EXPECT_EQ(adopted, cv::countNonZero(links[1].mask & orphan));
  EXPECT_EQ(links[1].shape.area, cv::countNonZero(links[1].mask));  // described again
  for (int t = 0; t < kFrames; ++t)
    for (int i = 0; i < 2; ++i) {
      const Affine2& a = links[i].motion.motion[t];
      const Affine2& b = before[i].motion.motion[t];
      EXPECT_TRUE(a.a11 == b.a11 && a.a12 == b.a12 && a.a21 == b.a21 && a.a22 == b.a22 && a.tx == b.tx && a.ty == b.ty)
          << "link " << i << " frame " << t;
    }
}

TEST(SupportRefine, MergesTwoPiecesOfOneBody) {
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  cv::Mat left = disc.clone();
  left(cv::Rect(static_cast<int>(kCentre.x), 0, kW - static_cast<int>(kCentre.x), kH)).setTo(0);
  const cv::Mat right = disc & ~left;
  std::vector<Link> links = {StillLink(~disc, w), DiscLink(left, w), DiscLink(right, w)};
  RefineAndMerge(w, &links);
  ASSERT_EQ(links.size(), 2u) << "the two halves move as one";
  EXPECT_GT(Iou(links[1].mask, disc), 0.95);
}

TEST(SupportRefine, MergesTwoPiecesOfOneBodyAcrossAGap) {
  // The halves 10 px apart, the band between them given to the background (outliers of
  // a noisy window do that): the merge test still compares them. The merge stage runs
  // alone, so that only it can join them.
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  cv::Mat left = disc.clone(), right = disc.clone();
  const int cx = static_cast<int>(kCentre.x);
  left(cv::Rect(cx - 5, 0, kW - (cx - 5), kH)).setTo(0);
  right(cv::Rect(0, 0, cx + 5, kH)).setTo(0);
  ExplainedMergeOptions o;
  std::vector<Link> links = {StillLink(~(left | right), w), DiscLink(left, w), DiscLink(right, w)};
  EXPECT_EQ(merge_explained_links(w, kRef, o, RefineOptions{}, LinkMotionOptions{}, &links), 1);
  ASSERT_EQ(links.size(), 2u) << "the two halves move as one";
  EXPECT_EQ(cv::countNonZero(links[1].mask), cv::countNonZero(left | right));
  EXPECT_LT(norm(links[1].motion.motion[29].apply(kCentre) - DiscMotion(29).apply(kCentre)), 0.3);
  // At the reach this stage had (3 px), they stay apart.
  o.merge_reach_px = 3;
  links = {StillLink(~(left | right), w), DiscLink(left, w), DiscLink(right, w)};
  EXPECT_EQ(merge_explained_links(w, kRef, o, RefineOptions{}, LinkMotionOptions{}, &links), 0);
  EXPECT_EQ(links.size(), 3u);
}

TEST(SupportRefine, KeepsTwoBodiesThatMoveApart) {
  // The same disc against the still background: never merged into it.
  const FrameWindow w = Render(Affine2::identity(), true);
  const cv::Mat disc = TrueDisc();
  std::vector<Link> links = {StillLink(~disc, w), DiscLink(disc, w)};
  RefineAndMerge(w, &links);
  ASSERT_EQ(links.size(), 2u);
  EXPECT_GT(Iou(links[1].mask, disc), 0.95);
}

}  // namespace
}  // namespace mn::acquire
