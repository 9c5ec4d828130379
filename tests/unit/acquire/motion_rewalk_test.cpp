// SPDX-License-Identifier: Apache-2.0
// rewalk_link_motions on the moving disc: a motion that slipped after the EM's frames
// is walked again and replaced; a walk worse than the motion it would replace is not
// taken; the background is left alone.
#include "acquire/motion_rewalk.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "moving_disc.h"

namespace mn::acquire {
namespace {

using namespace moving_disc;

// The disc as a link, its motion the truth except from `slip_from` on, where it lags the
// disc by 6 px along its drift (what a registration sliding along a plain limb leaves).
Link DiscLink(const FrameWindow& w, int slip_from) {
  Link l = StillLink(DiscMask(), w);
  for (int t = 0; t < kFrames; ++t) {
    l.motion.motion[t] = DiscMotion(t);
    if (t >= slip_from) l.motion.motion[t] = compose(Affine2::translation(-5.5, -2.4), DiscMotion(t));
  }
  return l;
}

TEST(RewalkLinkMotions, ASlippedMotionIsWalkedAgainFromTheEmsFrames) {
  const FrameWindow w = Render(Affine2::identity(), true);
  std::vector<Link> links = {DiscLink(w, 18)};
  ASSERT_GT(WorstOnDisc(links[0].motion.motion[25], DiscMotion(25)), 5.0);
  std::vector<std::string> lines;
  const int taken = rewalk_link_motions(w, kRef, 4, RewalkOptions{}, LinkMotionOptions{}, &links,
                                        [&](const char* line) { lines.emplace_back(line); });
  EXPECT_EQ(taken, 1);
  ASSERT_EQ(lines.size(), 1u);
  std::printf("%s\n", lines[0].c_str());
  EXPECT_NE(lines[0].find("walked afresh from the EM's frames: walked afresh"), std::string::npos) << lines[0];
  double worst = 0.0;
  for (int t = 0; t < kFrames; ++t) worst = std::max(worst, WorstOnDisc(links[0].motion.motion[t], DiscMotion(t)));
  EXPECT_LT(worst, 0.1);
}

TEST(RewalkLinkMotions, AWalkThatExplainsTheSupportWorseIsNotTaken) {
  const FrameWindow w = Render(Affine2::identity(), true);
  // The disc's exact motion, and a walk without Gauss-Newton steps, which carries the
  // EM frames' (still) motion on by constant velocity while the disc moves off.
  std::vector<Link> links = {DiscLink(w, kFrames)};
  LinkMotionOptions no_steps;
  no_steps.registration.iterations = 0;
  std::vector<std::string> lines;
  EXPECT_EQ(rewalk_link_motions(w, kRef, 4, RewalkOptions{}, no_steps, &links,
                                [&](const char* line) { lines.emplace_back(line); }),
            0);
  ASSERT_EQ(lines.size(), 1u);
  std::printf("%s\n", lines[0].c_str());
  double before = 0, after = 0;
  ASSERT_EQ(
      std::sscanf(lines[0].c_str(), "rewalk: link 0 (%*f px) costs %lf as it was, %lf walked afresh", &before, &after),
      2)
      << lines[0];
  EXPECT_GT(after, before + 1.0) << "the walk without steps should explain the moving disc far worse";
  EXPECT_NE(lines[0].find(": kept"), std::string::npos) << lines[0];
  for (int t = 0; t < kFrames; ++t) EXPECT_EQ(WorstOnDisc(links[0].motion.motion[t], DiscMotion(t)), 0.0);
}

TEST(RewalkLinkMotions, TheBackgroundIsNotWalked) {
  const FrameWindow w = Render(Affine2::identity(), true);
  // A link over max_limb_share of the picture keeps even a slipped motion: here the
  // share is set under the disc's.
  std::vector<Link> slipped = {DiscLink(w, 18)};
  RewalkOptions small;
  small.max_limb_share = 0.5 * slipped[0].shape.area / (kW * kH);
  EXPECT_EQ(rewalk_link_motions(w, kRef, 4, small, LinkMotionOptions{}, &slipped), 0);
  EXPECT_GT(WorstOnDisc(slipped[0].motion.motion[25], DiscMotion(25)), 5.0);
}

}  // namespace
}  // namespace mn::acquire
