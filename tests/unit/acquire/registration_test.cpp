// SPDX-License-Identifier: Apache-2.0
// Gauss-Newton registration (the M-step of Eq. 10) on analytically rendered images:
// a known affine motion of a textured patch is recovered to 1e-3 px.
#include "acquire/registration.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <opencv2/imgproc.hpp>

namespace mn::acquire {
namespace {

// A smooth texture (sum of sinusoids, wavelengths 20-40 px). Bilinear sampling still
// biases the least-squares optimum slightly; over a large patch whose sub-pixel phase
// varies (rotation, scale) that bias averages out to well below 1e-3 px.
double Texture(double x, double y) {
  return 128 + 40 * std::sin(0.315 * x + 0.075 * y) + 30 * std::cos(0.195 * y - 0.12 * x) +
         25 * std::sin(0.24 * x + 0.18 * y + 1.0);
}

// frame(M x) = ref(x): the frame holds the texture moved by M.
cv::Mat Render(int w, int h, const Affine2& motion) {
  const Affine2 inv = *motion.inverse();
  cv::Mat img(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const Vec2 p = inv.apply({static_cast<double>(x), static_cast<double>(y)});
      img.at<float>(y, x) = static_cast<float>(Texture(p.x, p.y));
    }
  return img;
}

std::vector<WeightedPixel> Patch(const cv::Mat& ref, int x0, int y0, int w, int h) {
  std::vector<WeightedPixel> px;
  for (int y = y0; y < y0 + h; ++y)
    for (int x = x0; x < x0 + w; ++x)
      px.push_back({static_cast<float>(x), static_cast<float>(y), ref.at<float>(y, x), 1.0f});
  return px;
}

double MaxDisplacementError(const Affine2& a, const Affine2& b, double x0, double y0, double w, double h) {
  double e = 0;
  for (Vec2 c : {Vec2{x0, y0}, Vec2{x0 + w, y0}, Vec2{x0, y0 + h}, Vec2{x0 + w, y0 + h}})
    e = std::max(e, norm(a.apply(c) - b.apply(c)));
  return e;
}

// make_grad_image's own Sobel pair against OpenCV's, bit for bit: random images from
// one pixel to a frame's size (rows and columns of 1-3 take the replicated borders
// only), and crops of a larger image copied out (on a view, cv::Sobel reads the parent
// image past the crop's edges, where make_grad_image replicates the edge).
TEST(Registration, SobelGradientsAreOpenCVsBitForBit) {
  cv::RNG rng(5);
  cv::Mat big(97, 131, CV_32F);
  rng.fill(big, cv::RNG::UNIFORM, 0.0, 255.0);
  std::vector<cv::Mat> images = {big, big(cv::Rect(3, 5, 40, 31)).clone(), big(cv::Rect(0, 0, 17, 2)).clone()};
  for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 1), cv::Size(1, 3), cv::Size(3, 2), cv::Size(5, 7),
                              cv::Size(16, 9), cv::Size(33, 17), cv::Size(320, 240), cv::Size(640, 480)}) {
    cv::Mat m(size, CV_32F);
    rng.fill(m, cv::RNG::UNIFORM, -300.0, 300.0);
    images.push_back(m);
    cv::Mat gray8(size, CV_8U), levels;
    rng.fill(gray8, cv::RNG::UNIFORM, 0, 256);
    gray8.convertTo(levels, CV_32F);
    images.push_back(levels);
  }
  for (const cv::Mat& image : images) {
    cv::Mat want_x, want_y;
    cv::Sobel(image, want_x, CV_32F, 1, 0, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
    cv::Sobel(image, want_y, CV_32F, 0, 1, 3, 1.0 / 8.0, 0, cv::BORDER_REPLICATE);
    const GradImage g = make_grad_image(image);
    const cv::Mat &got_x = g.gx, &got_y = g.gy;
    ASSERT_EQ(got_x.size(), image.size());
    ASSERT_EQ(got_y.size(), image.size());
    for (int y = 0; y < image.rows; ++y)
      for (int x = 0; x < image.cols; ++x) {
        // Compared as bits: -0 and +0 would pass a float comparison.
        ASSERT_EQ(std::memcmp(&got_x.at<float>(y, x), &want_x.at<float>(y, x), 4), 0)
            << image.size() << " gx at (" << x << ", " << y << "): " << got_x.at<float>(y, x) << " vs "
            << want_x.at<float>(y, x);
        ASSERT_EQ(std::memcmp(&got_y.at<float>(y, x), &want_y.at<float>(y, x), 4), 0)
            << image.size() << " gy at (" << x << ", " << y << "): " << got_y.at<float>(y, x) << " vs "
            << want_y.at<float>(y, x);
      }
  }
}

TEST(Registration, RecoversAKnownAffineMotionOfATexturedPatch) {
  const cv::Mat ref = Render(240, 200, Affine2::identity());
  // A rotation of 3 degrees, 4% scale, a little shear and a (2.3, -1.7) px shift.
  const Affine2 truth = compose(Affine2::translation(2.3, -1.7), compose(Affine2::rotation_about(0.052, {120, 100}),
                                                                         Affine2{1.04, 0.01, -0.02, 0.98, 0, 0}));
  const GradImage frame = make_grad_image(Render(240, 200, truth));
  const auto px = Patch(ref, 40, 40, 160, 120);
  RegistrationOptions o;
  o.iterations = 30;
  o.min_step = 1e-7;
  const RegistrationResult r = register_affine(px, frame, Affine2::identity(), o);
  // The worst of the patch's four corners, where affine errors are largest.
  EXPECT_LT(MaxDisplacementError(r.motion, truth, 40, 40, 160, 120), 1e-3);
  EXPECT_LT(r.rms, 0.5);  // what bilinear sampling of this texture leaves
  EXPECT_DOUBLE_EQ(r.inside, 1.0);
}

TEST(Registration, SimilarityModelRecoversASimilarityAndStaysOne) {
  const cv::Mat ref = Render(240, 200, Affine2::identity());
  // Rotation of 4 degrees about the centre, 3% scale, a (1.6, 2.1) px shift.
  const Affine2 truth = compose(Affine2::translation(1.6, 2.1), compose(Affine2::rotation_about(0.07, {120, 100}),
                                                                        Affine2{1.03, 0, 0, 1.03, -3.6, -3.0}));
  const GradImage frame = make_grad_image(Render(240, 200, truth));
  const auto px = Patch(ref, 40, 40, 160, 120);
  RegistrationOptions o;
  o.model = MotionModel::kSimilarity;
  o.iterations = 30;
  o.min_step = 1e-7;
  // Started from an affine with shear: the result is the similarity, shear gone.
  const RegistrationResult r = register_affine(px, frame, Affine2{1.0, 0.02, 0.0, 0.97, 0, 0}, o);
  EXPECT_LT(MaxDisplacementError(r.motion, truth, 40, 40, 160, 120), 1e-3);
  EXPECT_NEAR(r.motion.a11, r.motion.a22, 1e-12);
  EXPECT_NEAR(r.motion.a12, -r.motion.a21, 1e-12);
}

TEST(Registration, SimilarityModelCannotFollowAShear) {
  // A 6% shear is outside the model: the fit stays a similarity and misses the corners
  // by about the shear's displacement, where the affine model recovers it.
  const cv::Mat ref = Render(240, 200, Affine2::identity());
  const Affine2 truth{1.0, 0.06, 0.0, 1.0, -6.0, 0.0};
  const GradImage frame = make_grad_image(Render(240, 200, truth));
  const auto px = Patch(ref, 40, 40, 160, 120);
  RegistrationOptions o;
  o.iterations = 30;
  o.min_step = 1e-7;
  const RegistrationResult affine = register_affine(px, frame, Affine2::identity(), o);
  o.model = MotionModel::kSimilarity;
  const RegistrationResult similar = register_affine(px, frame, Affine2::identity(), o);
  EXPECT_LT(MaxDisplacementError(affine.motion, truth, 40, 40, 160, 120), 1e-3);
  EXPECT_GT(MaxDisplacementError(similar.motion, truth, 40, 40, 160, 120), 1.0);
  EXPECT_NEAR(similar.motion.a11, similar.motion.a22, 1e-12);
  EXPECT_GT(similar.rms, 5 * affine.rms);
}

// Options that run Gauss-Newton to convergence, for the closed-form checks.
RegistrationOptions Converging(MotionModel model) {
  RegistrationOptions o;
  o.model = model;
  o.iterations = 30;
  o.min_step = 1e-7;
  return o;
}

// A similarity about a point p: p stays where it is.
Affine2 About(Vec2 p, const Affine2& linear) {
  return compose(Affine2::translation(p.x, p.y), compose(linear, Affine2::translation(-p.x, -p.y)));
}

TEST(Registration, PinnedSimilarityTurnsAboutThePinAndHoldsIt) {
  const cv::Mat ref = Render(240, 200, Affine2::identity());
  // Turned 3.4 degrees and scaled 3% about a point near the patch's corner, the way a
  // limb turns about its joint.
  const Vec2 pin{70, 60};
  const Affine2 truth = compose(Affine2::rotation_about(0.06, pin), About(pin, Affine2{1.03, 0, 0, 1.03, 0, 0}));
  const GradImage frame = make_grad_image(Render(240, 200, truth));
  const auto px = Patch(ref, 40, 40, 160, 120);
  RegistrationOptions o = Converging(MotionModel::kPinnedSimilarity);
  o.pin = pin;
  // Started from a shear about the pin: the result is the similarity, shear gone, and
  // the pin never left its place.
  const RegistrationResult r = register_affine(px, frame, About(pin, Affine2{1.0, 0.02, 0.0, 0.97, 0, 0}), o);
  EXPECT_LT(MaxDisplacementError(r.motion, truth, 40, 40, 160, 120), 1e-3);
  EXPECT_LT(norm(r.motion.apply(pin) - pin), 1e-9);
  EXPECT_NEAR(r.motion.a11, r.motion.a22, 1e-12);
  EXPECT_NEAR(r.motion.a12, -r.motion.a21, 1e-12);
}

TEST(Registration, PinnedSimilarityCannotSlideOffThePin) {
  // The patch shifted by (2.5, -1) px: the free similarity follows it; held at a pin
  // that init puts 4 px to the left of where the shift takes it, the fit keeps the pin
  // there and misses the patch, by about the shift.
  const cv::Mat ref = Render(240, 200, Affine2::identity());
  const Affine2 truth = Affine2::translation(2.5, -1.0);
  const GradImage frame = make_grad_image(Render(240, 200, truth));
  const auto px = Patch(ref, 40, 40, 160, 120);
  RegistrationOptions o = Converging(MotionModel::kSimilarity);
  const RegistrationResult free = register_affine(px, frame, Affine2::identity(), o);
  o.model = MotionModel::kPinnedSimilarity;
  o.pin = {120, 100};
  const Affine2 init = Affine2::translation(-1.5, -1.0);
  const RegistrationResult held = register_affine(px, frame, init, o);
  EXPECT_LT(MaxDisplacementError(free.motion, truth, 40, 40, 160, 120), 1e-3);
  EXPECT_LT(norm(held.motion.apply(o.pin) - init.apply(o.pin)), 1e-9);
  EXPECT_GT(MaxDisplacementError(held.motion, truth, 40, 40, 160, 120), 2.0);
  EXPECT_GT(held.rms, 5 * free.rms);
}

TEST(Registration, CoarseToFineRecoversALargeShift) {
  const Affine2 truth = Affine2::translation(9.5, -6.25);
  const cv::Mat ref8 = [] {
    cv::Mat f = Render(256, 192, Affine2::identity()), u;
    f.convertTo(u, CV_8U);
    return u;
  }();
  cv::Mat fr8;
  Render(256, 192, truth).convertTo(fr8, CV_8U);
  const auto ref_pyr = grad_pyramid(ref8, 3);
  const auto fr_pyr = grad_pyramid(fr8, 3);
  Affine2 m = Affine2::identity();
  for (int l = 2; l >= 0; --l) {
    const int s = 1 << l;
    const auto px = Patch(ref_pyr[l].image, 64 / s, 48 / s, 128 / s, 96 / s);
    m = affine_from_level(register_affine(px, fr_pyr[l], affine_to_level(m, l), {}).motion, l);
  }
  // 8-bit rounding of the images limits this one to a few hundredths of a pixel.
  EXPECT_LT(MaxDisplacementError(m, truth, 64, 48, 128, 96), 0.05);
}

TEST(Registration, LevelConversionRoundTripsAndMatchesPyrDownCentres) {
  const Affine2 m{1.1, -0.2, 0.15, 0.95, 12.5, -3.0};
  for (int l = 0; l < 4; ++l) {
    const Affine2 back = affine_from_level(affine_to_level(m, l), l);
    const auto p = back.params(), q = m.params();
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(p[i], q[i], 1e-12);
  }
  // A pure shift of 4 px at level 0 is a 2 px shift at level 1 (pixel centres map x -> (x + 0.5) / 2 - 0.5).
  const Affine2 t = affine_to_level(Affine2::translation(4, 0), 1);
  EXPECT_NEAR(t.tx, 2.0, 1e-12);
  EXPECT_NEAR(t.apply({10, 10}).x, 12.0, 1e-12);
}

TEST(Registration, WeightsRestrictTheSupport) {
  // Left half moves by +2 px, right half by -2 px; weighting one half recovers its motion.
  const int w = 200, h = 120;
  cv::Mat ref(h, w, CV_32F), frame(h, w, CV_32F);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      ref.at<float>(y, x) = static_cast<float>(Texture(x, y));
      frame.at<float>(y, x) = static_cast<float>(x < w / 2 ? Texture(x - 2, y) : Texture(x + 2, y));
    }
  const GradImage f = make_grad_image(frame);
  std::vector<WeightedPixel> px = Patch(ref, 20, 20, 160, 80);
  for (auto& p : px) p.weight = p.x < 90 ? 1.0f : 0.0f;
  RegistrationOptions o;
  o.iterations = 20;
  const RegistrationResult r = register_affine(px, f, Affine2::identity(), o);
  EXPECT_NEAR(r.motion.apply({50, 60}).x, 52.0, 0.01);
}

}  // namespace
}  // namespace mn::acquire
