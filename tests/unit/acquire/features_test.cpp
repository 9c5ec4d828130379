// SPDX-License-Identifier: Apache-2.0
// Feature tracks on textures warped by known affine motions: accuracy, coverage of
// weak texture, nothing on flat regions, and the forward-backward check at a boundary.
#include "acquire/features.h"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

#ifndef MN_SHARED_DIR
#define MN_SHARED_DIR "../shared"
#endif

namespace mn::acquire {
namespace {

constexpr int kWidth = 640, kHeight = 480, kFrames = 9, kRef = 4;

cv::Matx23d ToCv(const Affine2& a) { return {a.a11, a.a12, a.tx, a.a21, a.a22, a.ty}; }

// Smoothed uniform noise: a deterministic texture with corners everywhere.
cv::Mat ProceduralTexture(uint64_t seed, double blur_sigma = 1.5) {
  cv::Mat noise(kHeight, kWidth, CV_32F);
  cv::RNG rng(seed);
  rng.fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, noise, cv::Size(), blur_sigma);
  cv::Mat out;
  cv::normalize(noise, noise, 0, 255, cv::NORM_MINMAX);
  noise.convertTo(out, CV_8U);
  return out;
}

// frame(x) = texture(motion^-1 x): the texture moves by `motion` from the reference frame.
cv::Mat Warp(const cv::Mat& texture, const Affine2& motion) {
  cv::Mat out;
  cv::warpAffine(texture, out, ToCv(*motion.inverse()), texture.size(), cv::INTER_CUBIC | cv::WARP_INVERSE_MAP,
                 cv::BORDER_REFLECT101);
  return out;
}

Affine2 BackgroundMotion(int t) {
  const double d = t - kRef;
  const double s = 1.0 + 0.004 * d;
  const Affine2 zoom{s, 0, 0, s, 320 * (1 - s), 240 * (1 - s)};
  return Affine2::translation(1.5 * d, -0.8 * d) * Affine2::rotation_about(0.01 * d, {320, 240}) * zoom;
}

FrameWindow WindowOf(const std::vector<cv::Mat>& frames) {
  FrameWindow w;
  for (const cv::Mat& f : frames) {
    w.gray.push_back(f);
    cv::Mat rgb;
    cv::cvtColor(f, rgb, cv::COLOR_GRAY2RGB);
    w.rgb.push_back(rgb);
  }
  return w;
}

FrameWindow MovingTexture(const cv::Mat& texture) {
  std::vector<cv::Mat> frames;
  for (int t = 0; t < kFrames; ++t) frames.push_back(Warp(texture, BackgroundMotion(t)));
  return WindowOf(frames);
}

double Median(std::vector<double> v) {
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

// Largest miss (px) of track i against a motion, over all frames.
double WorstMiss(const TrackSet& s, int i, Affine2 (*motion)(int)) {
  double worst = 0.0;
  for (int t = s.t0; t <= s.t1; ++t)
    worst = std::max(worst, norm(s.points[i][t - s.t0] - motion(t).apply(s.at_ref(i))));
  return worst;
}

void ExpectTracksFollow(const cv::Mat& texture, const char* what) {
  const FrameWindow w = MovingTexture(texture);
  const TrackSet s = track_features(w, kRef, 0, kFrames - 1);
  EXPECT_EQ(s.t0, 0);
  EXPECT_EQ(s.t1, kFrames - 1);
  EXPECT_EQ(s.ref, kRef);
  EXPECT_GT(s.size(), 300) << what;
  std::vector<double> errors;
  for (int i = 0; i < s.size(); ++i) {
    ASSERT_EQ(static_cast<int>(s.points[i].size()), kFrames);
    for (int t = 0; t < kFrames; ++t)
      if (t != kRef) errors.push_back(norm(s.points[i][t] - BackgroundMotion(t).apply(s.at_ref(i))));
  }
  ASSERT_FALSE(errors.empty());
  EXPECT_LT(Median(errors), 0.1) << what;
}

TEST(TrackFeatures, FollowAKnownAffineMotionOfARealTexture) {
  const std::string path = std::string(MN_SHARED_DIR) + "/data/skimage-data/textures/brick.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  cv::Mat brick = cv::imread(path, cv::IMREAD_GRAYSCALE);
  ASSERT_FALSE(brick.empty()) << path;
  cv::resize(brick, brick, cv::Size(kWidth, kHeight), 0, 0, cv::INTER_CUBIC);
  ExpectTracksFollow(brick, "brick.png");
}

TEST(TrackFeatures, FollowAKnownAffineMotionOfAProceduralTexture) {
  ExpectTracksFollow(ProceduralTexture(3), "procedural");
}

TEST(TrackFeatures, FlatRegionGetsNoTracks) {
  const cv::Rect flat(380, 260, 200, 160);
  std::vector<cv::Mat> frames;
  const cv::Mat texture = ProceduralTexture(4);
  for (int t = 0; t < kFrames; ++t) {
    frames.push_back(Warp(texture, BackgroundMotion(t)));
    frames.back()(flat).setTo(128);
  }
  const TrackSet s = track_features(WindowOf(frames), kRef, 0, kFrames - 1);
  EXPECT_GT(s.size(), 200);
  // Corners on the rim of the flat area are allowed; its interior has nothing to track.
  const cv::Rect interior(flat.x + 8, flat.y + 8, flat.width - 16, flat.height - 16);
  int inside = 0;
  for (int i = 0; i < s.size(); ++i) inside += interior.contains(cv::Point2d(s.at_ref(i).x, s.at_ref(i).y));
  EXPECT_EQ(inside, 0);
}

TEST(TrackFeatures, WeakTextureNextToBusyTextureStillGetsCorners) {
  // Left half full contrast, right half at 12% contrast, gradients ~1.5 gray levels/px
  // (a plain sleeve next to a busy background): one global threshold leaves it empty.
  cv::Mat image = ProceduralTexture(5);
  cv::Mat right = image(cv::Rect(kWidth / 2, 0, kWidth / 2, kHeight));
  right.convertTo(right, CV_8U, 0.12, 112);
  const std::vector<Vec2> corners = detect_corners(image);
  int on_right = 0;
  for (Vec2 c : corners) on_right += c.x >= kWidth / 2 + 8;
  EXPECT_GT(on_right, static_cast<int>(corners.size()) / 4) << "of " << corners.size();

  FeatureOptions global;  // the same detector with one cell: the pitfall
  global.grid_cols = global.grid_rows = 1;
  global.max_corners_per_cell = static_cast<int>(corners.size());
  int on_right_global = 0;
  for (Vec2 c : detect_corners(image, global)) on_right_global += c.x >= kWidth / 2 + 8;
  EXPECT_LT(on_right_global, on_right / 4);
}

Affine2 PatchMotion(int t) {
  const double d = t - kRef;
  return Affine2::translation(-2.2 * d, 1.6 * d);
}

// A patch of another texture pasted over the background and moving on its own.
FrameWindow PatchWindow(const cv::Rect& patch) {
  const cv::Mat background = ProceduralTexture(6), foreground = ProceduralTexture(7);
  std::vector<cv::Mat> frames;
  for (int t = 0; t < kFrames; ++t) {
    cv::Mat frame = Warp(background, BackgroundMotion(t));
    const cv::Mat moved = Warp(foreground, PatchMotion(t));
    const Affine2 back = *PatchMotion(t).inverse();
    for (int y = 0; y < kHeight; ++y)
      for (int x = 0; x < kWidth; ++x) {
        const Vec2 r = back.apply({static_cast<double>(x), static_cast<double>(y)});
        if (r.x >= patch.x && r.x < patch.x + patch.width && r.y >= patch.y && r.y < patch.y + patch.height)
          frame.at<uchar>(y, x) = moved.at<uchar>(y, x);
      }
    frames.push_back(frame);
  }
  return WindowOf(frames);
}

TEST(TrackFeatures, ForwardBackwardCheckDropsTracksStraddlingAMotionBoundary) {
  const cv::Rect patch(150, 120, 200, 150);
  const FrameWindow w = PatchWindow(patch);
  auto count = [&](const FeatureOptions& o, int& either, int& on_patch) {
    const TrackSet s = track_features(w, kRef, 0, kFrames - 1, o);
    either = on_patch = 0;
    for (int i = 0; i < s.size(); ++i) {
      const bool bg = WorstMiss(s, i, BackgroundMotion) < 0.3, fg = WorstMiss(s, i, PatchMotion) < 0.3;
      either += bg || fg;
      on_patch += fg;
    }
    return s.size();
  };
  int either = 0, on_patch = 0;
  const int total = count(FeatureOptions{}, either, on_patch);
  EXPECT_GT(on_patch, 50);
  EXPECT_GT(total - on_patch, 200);
  EXPECT_GT(either, 0.97 * total) << either << " of " << total << " follow one of the motions";

  FeatureOptions unchecked;  // the same tracker without the FB and error checks
  unchecked.fb_max_px = 1e9;
  unchecked.lk_max_error = 1e9;
  int either_unchecked = 0, on_patch_unchecked = 0;
  const int total_unchecked = count(unchecked, either_unchecked, on_patch_unchecked);
  EXPECT_GT(total_unchecked - either_unchecked, 2 * (total - either) + 5)
      << "the check must remove most tracks that follow neither motion";
}

TEST(TrackFeatures, RejectsBadRanges) {
  const FrameWindow w = MovingTexture(ProceduralTexture(8));
  EXPECT_THROW(track_features(w, 5, 6, 8), std::invalid_argument);
  EXPECT_THROW(track_features(w, 4, 0, kFrames), std::invalid_argument);
  EXPECT_THROW(track_features(FrameWindow{}, 0, 0, 0), std::invalid_argument);
  const TrackSet single = track_features(w, 4, 4, 4);  // just the reference frame
  EXPECT_GT(single.size(), 100);
  EXPECT_EQ(single.frames(), 1);
}

}  // namespace
}  // namespace mn::acquire
