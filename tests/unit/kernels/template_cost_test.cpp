// SPDX-License-Identifier: Apache-2.0
// The template cost (Eq. 24) on every compiled Highway target against its scalar
// reference: odd template sizes and vector tails, unaligned starts, padded frame strides,
// poses that push the template partly or wholly off the frame (exactly onto its last
// column and row too), NaN poses, and both the gather-free and the gathering paths;
// plus closed-form checks of the reference itself.
#include "kernels/template_cost.h"

#include <gtest/gtest.h>
#include <hwy/targets.h>
#include <hwy/tests/hwy_gtest.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "../expect_targets.h"

namespace mn::kernels {
namespace {

// A float frame with `pad` floats after each row and an unaligned start.
struct Frame {
  std::vector<float> store;
  PlaneF plane;
  Frame(int w, int h, int pad, std::uint32_t seed) : store(static_cast<std::size_t>((w + pad) * h + 1)) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> u(0.0f, 255.0f);
    for (float& v : store) v = u(rng);
    plane = {store.data() + 1, w, h, w + pad};
  }
  float at(int x, int y) const { return plane.data[y * plane.stride + x]; }
};

// A template as the tracker stores one: parallel arrays, one leading entry that is
// skipped when testing unaligned starts.
struct Template {
  std::vector<float> x, y, value, weight;
  void add(float px, float py, float v, float w) {
    x.push_back(px);
    y.push_back(py);
    value.push_back(v);
    weight.push_back(w);
  }
  Support support(std::size_t offset = 0) const {
    return {x.data() + offset, y.data() + offset, value.data() + offset, weight.data() + offset, x.size() - offset};
  }
};

// n pixels of a box `cols` wide, row by row from (0, 0): how real templates are laid
// out (and what the gather-free path is for).
Template GridTemplate(std::size_t n, int cols, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 255.0f), uw(0.0f, 1.0f);
  Template t;
  for (std::size_t i = 0; i < n; ++i)
    t.add(static_cast<float>(static_cast<int>(i) % cols), static_cast<float>(static_cast<int>(i) / cols), u(rng),
          uw(rng));
  return t;
}

// n pixels scattered over a box (every vector gathers).
Template ScatteredTemplate(std::size_t n, float size, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> up(0.0f, size), u(0.0f, 255.0f), uw(0.0f, 1.0f);
  Template t;
  for (std::size_t i = 0; i < n; ++i) t.add(up(rng), up(rng), u(rng), uw(rng));
  return t;
}

AffineF Translation(float tx, float ty) { return {1, 0, 0, 1, tx, ty}; }

// Candidate poses for a template about `size` pixels across in a w x h frame: near-rigid
// perturbations inside, the four edges, exactly onto the last column and row, wholly
// outside, a rotation, a mirror, and NaNs.
std::vector<AffineF> Poses(int w, int h, float size, std::uint32_t seed) {
  std::vector<AffineF> poses = {
      Translation(2.0f, 3.0f),
      Translation(2.25f, 3.5f),
      {1.02f, -0.05f, 0.04f, 0.97f, 3.3f, 2.1f},
      {0.98f, 0.06f, -0.07f, 1.01f, 4.7f, 5.2f},
      Translation(-0.5f * size, 1.0f),                                    // off the left edge
      Translation(static_cast<float>(w) - 0.5f * size, 1.0f),             // off the right edge
      Translation(1.0f, -0.5f * size),                                    // off the top
      Translation(1.0f, static_cast<float>(h) - 0.5f * size),             // off the bottom
      Translation(static_cast<float>(w - 1), static_cast<float>(h - 1)),  // first pixel exactly on the last one
      Translation(static_cast<float>(w) - size, 0.0f),                    // last column (x = size - 1) on x = w - 1
      Translation(-size - 5.0f, 2.0f),                                    // wholly outside
      Translation(1.0f, static_cast<float>(h) + 3.0f),                    // wholly outside
      {0.0f, -1.0f, 1.0f, 0.0f, size + 1.0f, 1.0f},                       // a quarter turn
      {-1.0f, 0.0f, 0.0f, 1.0f, static_cast<float>(w - 2), 1.5f},         // mirrored
      {NAN, 0.0f, 0.0f, 1.0f, 1.0f, 1.0f},
      {1.0f, 0.0f, 0.0f, 1.0f, NAN, NAN},
  };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> d(-0.04f, 0.04f), t(-3.0f, 3.0f);
  for (int k = 0; k < 24; ++k) poses.push_back({1 + d(rng), d(rng), d(rng), 1 + d(rng), 6.0f + t(rng), 6.0f + t(rng)});
  return poses;
}

double Rel(double a, double b) { return std::fabs(a - b) / std::max(1.0, std::max(std::fabs(a), std::fabs(b))); }

// How close to the reference a target must come. Where the target fuses multiply-adds it
// computes exactly the reference's sample points and values, and only the order of the
// sums differs. Targets without fused multiply-adds round the warp and the interpolation
// twice where the reference rounds once, which moves each sample point by an ulp or so:
// averaged away over a large template, but a few-pixel one's cost moves by a few 1e-5.
double Tolerance(std::int64_t target) { return (target & mn::test::unfused_targets()) != 0 ? 1e-4 : 1e-5; }

// Both versions on every pose; a sentinel after the outputs checks nothing is written past them.
void ExpectMatchesReference(const Support& s, const PlaneF& frame, const std::vector<AffineF>& poses,
                            const std::string& what) {
  const std::size_t count = poses.size();
  std::vector<float> simd(count + 1, -7.0f), ref(count + 1, -7.0f);
  template_costs(s, frame, poses.data(), count, 90.0f, simd.data());
  template_costs_reference(s, frame, poses.data(), count, 90.0f, ref.data());
  const double tolerance = Tolerance(template_cost_target());
  for (std::size_t k = 0; k < count; ++k) EXPECT_LT(Rel(simd[k], ref[k]), tolerance) << what << " pose " << k;
  EXPECT_EQ(simd[count], -7.0f) << what << ": wrote past the outputs";
}

class TemplateCost : public hwy::TestWithParamTarget {};
HWY_TARGET_INSTANTIATE_TEST_SUITE_P(TemplateCost);

TEST_P(TemplateCost, DispatchesToTheTargetUnderTest) { EXPECT_EQ(template_cost_target(), GetParam()); }

TEST_P(TemplateCost, GridTemplatesMatchReference) {
  for (std::size_t n : {1, 3, 7, 8, 9, 16, 17, 33, 1001, 4097})
    for (int cols : {5, 40, 64})
      for (std::size_t offset : {0, 1}) {
        if (offset >= n) continue;
        const Frame frame(97, 61, 3, 7 + static_cast<std::uint32_t>(n));
        const Template t = GridTemplate(n + offset, cols, 3 + static_cast<std::uint32_t>(n));
        const float size = static_cast<float>(std::min<std::size_t>(static_cast<std::size_t>(cols), n));
        ExpectMatchesReference(
            t.support(offset), frame.plane, Poses(97, 61, size, 11),
            "grid n " + std::to_string(n) + " cols " + std::to_string(cols) + " offset " + std::to_string(offset));
      }
}

TEST_P(TemplateCost, ScatteredTemplatesMatchReference) {
  for (std::size_t n : {1, 3, 17, 1001, 20001})
    for (std::size_t offset : {0, 1}) {
      if (offset >= n) continue;
      const Frame frame(53, 40, 5, 5);
      const Template t = ScatteredTemplate(n + offset, 30.0f, 9 + static_cast<std::uint32_t>(n));
      ExpectMatchesReference(t.support(offset), frame.plane, Poses(53, 40, 30.0f, 13),
                             "scattered n " + std::to_string(n) + " offset " + std::to_string(offset));
    }
}

TEST_P(TemplateCost, SmallFramesMatchReference) {
  // Frames narrower than a vector: the gather-free window never fits.
  for (int w : {2, 3, 9, 17})
    for (int h : {2, 3}) {
      const Frame frame(w, h, 1, 17 + static_cast<std::uint32_t>(w));
      const Template t = GridTemplate(37, 6, 2);
      ExpectMatchesReference(t.support(), frame.plane, Poses(w, h, 6.0f, 19),
                             "frame " + std::to_string(w) + "x" + std::to_string(h));
    }
}

TEST_P(TemplateCost, ClosedFormsHold) {
  // The closed forms below, through the dispatched version.
  const Frame frame(64, 48, 2, 3);
  Template t;
  for (int y = 0; y < 20; ++y)
    for (int x = 0; x < 23; ++x)
      t.add(static_cast<float>(x), static_cast<float>(y), frame.at(x + 10, y + 5) + 4.0f, 1.0f);
  const AffineF poses[] = {Translation(10.0f, 5.0f), Translation(-100.0f, 5.0f), {NAN, 0, 0, 1, 0, 0}};
  float out[3];
  template_costs(t.support(), frame.plane, poses, 3, 30.0f, out);
  EXPECT_NEAR(out[0], 16.0f, 1e-3f);
  EXPECT_FLOAT_EQ(out[1], 900.0f);
  EXPECT_FLOAT_EQ(out[2], 900.0f);
}

TEST_P(TemplateCost, NoPosesWritesNothing) {
  const Frame frame(16, 16, 0, 1);
  const Template t = GridTemplate(10, 5, 1);
  float out = -1.0f;
  template_costs(t.support(), frame.plane, nullptr, 0, 1.0f, &out);
  EXPECT_EQ(out, -1.0f);
}

// ------------------------------------------------------------------ the reference itself

// A template cut from the frame at (x0, y0): the box's pixels, their values plus `offset`.
Template CutFrom(const Frame& f, int x0, int y0, int cols, int rows, float offset) {
  Template t;
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x)
      t.add(static_cast<float>(x), static_cast<float>(y), f.at(x0 + x, y0 + y) + offset, 0.5f + 0.01f * x);
  return t;
}

TEST(TemplateCostReference, TemplateCutFromTheFrameCostsNothingWhereItWasCut) {
  const Frame frame(40, 30, 3, 1);
  const Template t = CutFrom(frame, 7, 4, 11, 9, 0.0f);
  const AffineF at = Translation(7.0f, 4.0f);
  float out = -1.0f;
  template_costs_reference(t.support(), frame.plane, &at, 1, 50.0f, &out);
  EXPECT_EQ(out, 0.0f);
}

TEST(TemplateCostReference, ConstantOffsetCostsItsSquare) {
  const Frame frame(40, 30, 0, 2);
  const Template t = CutFrom(frame, 3, 2, 13, 7, -2.5f);
  const AffineF at = Translation(3.0f, 2.0f);
  float out = -1.0f;
  template_costs_reference(t.support(), frame.plane, &at, 1, 50.0f, &out);
  EXPECT_NEAR(out, 6.25f, 1e-4f);
}

TEST(TemplateCostReference, AllOutsideCostsTheOutsideResidualSquared) {
  const Frame frame(40, 30, 0, 3);
  const Template t = CutFrom(frame, 0, 0, 10, 10, 0.0f);
  const AffineF poses[] = {Translation(-20.0f, 0.0f), Translation(0.0f, 30.5f), {NAN, NAN, NAN, NAN, NAN, NAN}};
  float out[3];
  template_costs_reference(t.support(), frame.plane, poses, 3, 12.0f, out);
  for (float c : out) EXPECT_FLOAT_EQ(c, 144.0f);
}

TEST(TemplateCostReference, PartlyOutsideMixesBoth) {
  // A 4-pixel row with residual 0 inside; shifted so that its last pixel lands exactly on
  // x = w - 1 (still inside), then one further (one pixel outside).
  const Frame frame(10, 5, 0, 4);
  Template t;
  for (int x = 0; x < 4; ++x) t.add(static_cast<float>(x), 0.0f, frame.at(6 + x, 2), 1.0f);
  const AffineF poses[] = {Translation(6.0f, 2.0f), Translation(7.0f, 2.0f)};
  float out[2];
  template_costs_reference(t.support(), frame.plane, poses, 2, 10.0f, out);
  EXPECT_NEAR(out[0], 0.0f, 1e-6f);
  double expect = 100.0;  // the pixel past x = 9
  for (int x = 0; x < 3; ++x) expect += std::pow(frame.at(6 + x, 2) - frame.at(7 + x, 2), 2);
  EXPECT_NEAR(out[1], expect / 4.0, 1e-3);
}

TEST(TemplateCostReference, ZeroWeightsCostNothing) {
  const Frame frame(20, 20, 0, 5);
  Template t = CutFrom(frame, 0, 0, 5, 5, 9.0f);
  std::fill(t.weight.begin(), t.weight.end(), 0.0f);
  const AffineF poses[] = {Translation(1.0f, 1.0f), Translation(-50.0f, 0.0f)};
  float out[2] = {-1.0f, -1.0f};
  template_costs_reference(t.support(), frame.plane, poses, 2, 30.0f, out);
  EXPECT_EQ(out[0], 0.0f);
  EXPECT_EQ(out[1], 0.0f);
  const Template empty;
  template_costs_reference(empty.support(), frame.plane, poses, 2, 30.0f, out);
  EXPECT_EQ(out[0], 0.0f);
}

TEST(TemplateCostReference, WeightsAreRespected) {
  // Residuals 1, 3 and 100; the last pixel has weight 0 and must not count.
  std::vector<float> img(8 * 8, 10.0f);
  const PlaneF p{img.data(), 8, 8, 8};
  Template t;
  t.add(1, 1, 11.0f, 3.0f);
  t.add(2, 1, 13.0f, 1.0f);
  t.add(3, 1, 110.0f, 0.0f);
  const AffineF identity;
  float out = -1.0f;
  template_costs_reference(t.support(), p, &identity, 1, 5.0f, &out);
  EXPECT_FLOAT_EQ(out, (3.0f * 1.0f + 1.0f * 9.0f) / 4.0f);
}

// The tracker's costs must not depend on which SIMD target runs: every target with fused multiply-adds
// returns the same bits (the sums keep 16 partials whatever the width), on grid and
// scattered templates with tails of every length.
TEST(TemplateCostTargets, EveryFmaTargetGivesTheSameBits) {
  const Frame frame(97, 61, 3, 21);
  std::vector<Template> templates;
  for (std::size_t n : {1, 7, 16, 17, 1023, 1025, 4097}) templates.push_back(GridTemplate(n, 40, 5));
  templates.push_back(ScatteredTemplate(20001, 30.0f, 6));
  const std::vector<AffineF> poses = Poses(97, 61, 40.0f, 17);
  mn::test::expect_same_bits_on_fma_targets([&](std::int64_t target) {
    EXPECT_EQ(template_cost_target(), target);
    std::vector<std::uint64_t> bits;
    for (const Template& tmpl : templates) {
      std::vector<float> costs(poses.size());
      template_costs(tmpl.support(), frame.plane, poses.data(), poses.size(), 90.0f, costs.data());
      for (float c : costs) {
        std::uint32_t b;
        std::memcpy(&b, &c, sizeof b);
        bits.push_back(b);
      }
    }
    return bits;
  });
}

}  // namespace
}  // namespace mn::kernels
