// SPDX-License-Identifier: Apache-2.0
// `marionette synth`: the ground truth is exact (joints coincide, texels land where the
// transforms say), output is deterministic, files keep the schema of docs/design.md, "Recorded input", there is
// enough joint motion to acquire from, and bad command lines fail cleanly.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "common/args.h"
#include "model/model_io.h"
#include "synth/render.h"
#include "synth/scene.h"
#include "synth/synth_command.h"

namespace mn::synth {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;

std::vector<std::string> AllScenes() { return Scene::names(); }

fs::path TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("mn_synth_test_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  return p;
}

/// Runs the subcommand with the given arguments (after "synth").
int RunSynth(std::vector<std::string> args) {
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  return tools::run_synth(static_cast<int>(argv.size()), argv.data());
}

std::string ReadFile(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

double LinkAngle(const Affine2& a) { return std::atan2(a.a21, a.a11); }

struct Frame {
  std::vector<std::uint8_t> rgb;
  std::vector<std::int16_t> labels;
  int w = 0, h = 0;
  const std::uint8_t* px(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * w + x) * 3]; }
  int label(int x, int y) const { return labels[static_cast<std::size_t>(y) * w + x]; }
};

Frame Render(const Scene& s, int t) {
  Frame f;
  f.w = s.width(), f.h = s.height();
  f.rgb.assign(static_cast<std::size_t>(f.w) * f.h * 3, 0);
  f.labels.assign(static_cast<std::size_t>(f.w) * f.h, -2);
  s.render(t, RgbView::packed(f.rgb.data(), f.w, f.h, 3),
           ImageView<std::int16_t>::packed(f.labels.data(), f.w, f.h, 1));
  return f;
}

/// True when every pixel within `r` of (x, y) (a (2r+1)^2 block) has label `l`.
bool Interior(const Frame& f, int x, int y, int l, int r = 2) {
  if (x < r || y < r || x >= f.w - r || y >= f.h - r) return false;
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx)
      if (f.label(x + dx, y + dy) != l) return false;
  return true;
}

// ---------------------------------------------------------------------------------
// Exactness of the ground truth.

TEST(SynthGroundTruth, JointPointCarriedByParentAndChildCoincide) {
  for (const auto& name : AllScenes()) {
    SCOPED_TRACE(name);
    for (const SceneOptions& o : {SceneOptions{}, SceneOptions{320, 240, 7, true}}) {
      const Scene s = Scene::build(name, o);
      ASSERT_FALSE(s.joints().empty());
      for (int t : {0, 10, 37, 59, 299}) {
        const auto tf = s.link_transforms(t);
        for (std::size_t k = 0; k < s.joints().size(); ++k) {
          const SceneJoint& j = s.joints()[k];
          ASSERT_EQ(s.parent(j.child), j.parent);
          const Vec2 via_parent = tf[j.parent].apply(j.in_parent);
          const Vec2 via_child = tf[j.child].apply(j.in_child);
          EXPECT_NEAR(via_parent.x, via_child.x, 1e-9) << j.name << " t=" << t;
          EXPECT_NEAR(via_parent.y, via_child.y, 1e-9) << j.name << " t=" << t;
          const Vec2 gt = s.joint_position(static_cast<int>(k), t);
          EXPECT_NEAR(gt.x, via_parent.x, 1e-9);
          EXPECT_NEAR(gt.y, via_parent.y, 1e-9);
        }
      }
    }
  }
}

TEST(SynthGroundTruth, GtJsonPositionsEqualTheJointsCarriedByTheLinks) {
  for (const auto& name : AllScenes()) {
    SCOPED_TRACE(name);
    const fs::path dir = TempDir("gtpos_" + name);
    ASSERT_EQ(RunSynth({name, "--out", dir.string(), "--frames", "60", "--size", "160x120", "--seed", "3"}), 0);
    const auto gt = nlohmann::json::parse(ReadFile(dir / "gt.json"));
    const Scene s = Scene::build(name, {160, 120, 3, false});
    for (int t : {0, 10, 37, 59}) {
      const auto tf = s.link_transforms(t);
      for (const SceneJoint& j : s.joints()) {
        const auto& p = gt["positions"][j.name][t];
        const Vec2 via_child = tf[j.child].apply(j.in_child);
        EXPECT_NEAR(p[0].get<double>(), via_child.x, 1e-9) << j.name << " t=" << t;
        EXPECT_NEAR(p[1].get<double>(), via_child.y, 1e-9) << j.name << " t=" << t;
      }
    }
    fs::remove_all(dir);
  }
}

TEST(SynthGroundTruth, SizeScalesTheWholeSceneUniformlyAboutTheCentre) {
  const Scene big = Scene::build("upper-body", {640, 480, 5, false});
  const Scene wide = Scene::build("upper-body", {400, 240, 5, false});  // scale 0.5, centred
  for (int t : {0, 33}) {
    for (std::size_t k = 0; k < big.joints().size(); ++k) {
      const Vec2 a = big.joint_position(static_cast<int>(k), t), b = wide.joint_position(static_cast<int>(k), t);
      EXPECT_NEAR(b.x, 0.5 * (a.x - 319.5) + 199.5, 1e-9);
      EXPECT_NEAR(b.y, 0.5 * (a.y - 239.5) + 119.5, 1e-9);
    }
  }
}

TEST(SynthRender, InteriorTexelsEqualTheLinkTextureAtTheInverseTransformedPixelCentre) {
  for (const auto& name : AllScenes()) {
    SCOPED_TRACE(name);
    const Scene s = Scene::build(name, {});
    for (int t : {0, 10, 37, 59}) {
      const Frame f = Render(s, t);
      const auto tf = s.link_transforms(t);
      std::vector<int> checked(s.link_count(), 0), moved_differs(s.link_count(), 0);
      int mismatches = 0;
      for (int y = 2; y < f.h - 2; y += 3)
        for (int x = 2; x < f.w - 2; x += 3) {
          const int l = f.label(x, y);
          if (l < 0 || !Interior(f, x, y, l)) continue;
          const Affine2 inv = *tf[l].inverse();
          const Rgb8 want = s.texture_colour(l, inv.apply({double(x), double(y)}));
          const std::uint8_t* got = f.px(x, y);
          if (got[0] != want[0] || got[1] != want[1] || got[2] != want[2]) ++mismatches;
          ++checked[l];
          // The check has teeth: the texture sampled 1.5 px away mostly differs.
          const Rgb8 off = s.texture_colour(l, inv.apply({x + 1.5, y + 1.0}));
          if (off != want) ++moved_differs[l];
        }
      EXPECT_EQ(mismatches, 0) << "t=" << t;
      for (int l = 0; l < s.link_count(); ++l) {
        EXPECT_GE(checked[l], 15) << s.link_names()[l] << " t=" << t;
        EXPECT_GT(moved_differs[l], checked[l] / 3) << s.link_names()[l] << " t=" << t;
      }
    }
  }
}

TEST(SynthRender, InteriorBackgroundFollowsTheCamera) {
  for (const auto& name : {"upper-body", "zoom"}) {
    SCOPED_TRACE(name);
    const Scene s = Scene::build(name, {});
    for (int t : {0, 45}) {
      const Frame f = Render(s, t);
      const Affine2 inv = *s.background_transform(t).inverse();
      int checked = 0;
      for (int y = 2; y < f.h - 2; y += 7)
        for (int x = 2; x < f.w - 2; x += 7) {
          if (!Interior(f, x, y, -1)) continue;
          const Rgb8 want = quantize(s.background_colour(inv.apply({double(x), double(y)})));
          const std::uint8_t* got = f.px(x, y);
          ASSERT_TRUE(got[0] == want[0] && got[1] == want[1] && got[2] == want[2]) << x << "," << y;
          ++checked;
        }
      EXPECT_GT(checked, 1000);
    }
  }
}

TEST(SynthRender, ZoomCameraScalesLinksAndBackground) {
  const Scene s = Scene::build("zoom", {});
  double lo = 1e9, hi = 0;
  for (int t = 0; t < 300; ++t) {
    const double k = std::sqrt(s.background_transform(t).determinant());
    const double torso = std::sqrt(s.link_transform(0, t).determinant());
    lo = std::min(lo, k), hi = std::max(hi, k);
    // The torso is static with the background: same scale, fixed offset in world coordinates.
    EXPECT_NEAR(torso / k, std::sqrt(s.link_transform(0, 0).determinant() / s.background_transform(0).determinant()),
                1e-12);
  }
  EXPECT_LT(lo, 0.85);
  EXPECT_GT(hi, 1.15);
}

TEST(SynthRender, LabelsAreTheTopmostLinkContainingThePixelCentre) {
  const Scene s = Scene::build("upper-body", {});
  const Frame f = Render(s, 20);
  const auto tf = s.link_transforms(20);
  const auto& order = s.draw_order();
  std::vector<int> area(s.link_count(), 0);
  for (int y = 0; y < f.h; y += 2)
    for (int x = 0; x < f.w; x += 2) {
      int want = -1;
      for (auto it = order.rbegin(); it != order.rend(); ++it)
        if (s.contains(*it, tf[*it].inverse()->apply({double(x), double(y)}))) {
          want = *it;
          break;
        }
      ASSERT_EQ(f.label(x, y), want) << x << "," << y;
      if (want >= 0) ++area[want];
    }
  for (int l = 0; l < s.link_count(); ++l) EXPECT_GT(area[l], 200) << s.link_names()[l];
}

// ---------------------------------------------------------------------------------
// Determinism and options.

TEST(SynthDeterminism, SameSeedSameBytesDifferentSeedDifferentFrames) {
  const Scene a = Scene::build("sway", {320, 240, 9, false});
  const Scene b = Scene::build("sway", {320, 240, 9, false});
  const Scene c = Scene::build("sway", {320, 240, 10, false});
  EXPECT_EQ(Render(a, 13).rgb, Render(b, 13).rgb);
  EXPECT_NE(Render(a, 13).rgb, Render(c, 13).rgb);
  EXPECT_NE(a.joint_position(0, 13).x, c.joint_position(0, 13).x);

  const fs::path d1 = TempDir("det1"), d2 = TempDir("det2"), d3 = TempDir("det3");
  const std::vector<std::string> opts = {"--frames", "4",  "--size",    "160x120", "--noise", "4",
                                         "--jpeg",   "80", "--flicker", "--seed",  "21"};
  auto run = [&](const fs::path& d, const std::string& seed) {
    std::vector<std::string> args = {"arm", "--out", d.string()};
    args.insert(args.end(), opts.begin(), opts.end());
    args.back() = seed;
    return RunSynth(args);
  };
  ASSERT_EQ(run(d1, "21"), 0);
  ASSERT_EQ(run(d2, "21"), 0);
  ASSERT_EQ(run(d3, "22"), 0);
  for (const char* f : {"frames/0000.png", "frames/0003.png", "gt.json", "model_gt.json", "model_gt_link1.png"}) {
    EXPECT_EQ(ReadFile(d1 / f), ReadFile(d2 / f)) << f;
    EXPECT_FALSE(ReadFile(d1 / f).empty()) << f;
  }
  EXPECT_NE(ReadFile(d1 / "frames/0000.png"), ReadFile(d3 / "frames/0000.png"));
  for (const auto& d : {d1, d2, d3}) fs::remove_all(d);
}

TEST(SynthOptions, SameSleeveSharesOneTextureFunctionDefaultDoesNot) {
  for (const auto& [name, upper, lower] :
       std::vector<std::tuple<std::string, std::string, std::string>>{{"upper-body", "l_upper", "l_fore"},
                                                                      {"upper-body", "r_upper", "r_fore"},
                                                                      {"arm", "upper", "fore"},
                                                                      {"walker-leg", "thigh", "shin"}}) {
    SCOPED_TRACE(name + " " + upper);
    for (std::uint64_t seed : {1, 2, 3}) {
      const Scene same = Scene::build(name, {640, 480, seed, true});
      const Scene dflt = Scene::build(name, {640, 480, seed, false});
      const int u = same.link_index(upper), l = same.link_index(lower);
      ASSERT_GE(u, 0);
      ASSERT_GE(l, 0);
      EXPECT_TRUE(same.cloth(u) == same.cloth(l));
      EXPECT_FALSE(dflt.cloth(u) == dflt.cloth(l));
      int differ = 0;
      for (int i = 0; i < 200; ++i) {
        const Vec2 p{-20.0 + 0.37 * i, -40.0 + 0.61 * i};
        EXPECT_EQ(quantize(same.cloth(u).eval(p)), quantize(same.cloth(l).eval(p)));
        if (quantize(dflt.cloth(u).eval(p)) != quantize(dflt.cloth(l).eval(p))) ++differ;
      }
      EXPECT_GT(differ, 150);
    }
  }
}

TEST(SynthOptions, NoiseFlickerJpegAndBlankChangeOnlyWhatTheySay) {
  const fs::path clean = TempDir("clean"), noisy = TempDir("noisy");
  ASSERT_EQ(RunSynth({"upper-body", "--out", clean.string(), "--frames", "6", "--size", "320x240"}), 0);
  ASSERT_EQ(RunSynth({"upper-body", "--out", noisy.string(), "--frames", "6", "--size", "320x240", "--noise", "6",
                      "--blank", "2:3"}),
            0);
  const cv::Mat a = cv::imread((clean / "frames/0001.png").string(), cv::IMREAD_UNCHANGED);
  const cv::Mat b = cv::imread((noisy / "frames/0001.png").string(), cv::IMREAD_UNCHANGED);
  ASSERT_EQ(a.type(), CV_8UC3);
  ASSERT_EQ(a.cols, 320);
  ASSERT_EQ(a.rows, 240);
  cv::Mat diff;
  a.convertTo(diff, CV_64F);
  cv::Mat bd;
  b.convertTo(bd, CV_64F);
  cv::Scalar mean, sd;
  const cv::Mat delta = bd - diff;
  cv::meanStdDev(delta.reshape(1), mean, sd);
  EXPECT_NEAR(mean[0], 0.0, 0.3);
  EXPECT_NEAR(sd[0], 6.0, 0.6);
  for (int t = 0; t < 6; ++t) {
    char n[32];
    std::snprintf(n, sizeof n, "frames/%04d.png", t);
    const cv::Mat m = cv::imread((noisy / n).string(), cv::IMREAD_COLOR);
    EXPECT_EQ(cv::countNonZero(m.reshape(1)) == 0, t >= 2 && t <= 4) << t;
  }
  // The reference model's textures are the clean frame even with noise.
  EXPECT_EQ(ReadFile(clean / "model_gt_link0.png"), ReadFile(noisy / "model_gt_link0.png"));
  const auto gt = nlohmann::json::parse(ReadFile(noisy / "gt.json"));
  EXPECT_EQ(gt["positions"]["l_elbow"].size(), 6u);

  const fs::path flick = TempDir("flicker"), jpg = TempDir("jpeg");
  ASSERT_EQ(RunSynth({"upper-body", "--out", flick.string(), "--frames", "6", "--size", "320x240", "--flicker"}), 0);
  ASSERT_EQ(RunSynth({"upper-body", "--out", jpg.string(), "--frames", "2", "--size", "320x240", "--jpeg", "30"}), 0);
  std::vector<double> means;
  for (int t = 0; t < 6; ++t) {
    char n[32];
    std::snprintf(n, sizeof n, "frames/%04d.png", t);
    const cv::Mat c = cv::imread((clean / n).string()), f = cv::imread((flick / n).string());
    means.push_back(cv::mean(f.reshape(1))[0] / cv::mean(c.reshape(1))[0]);
  }
  EXPECT_GT(*std::max_element(means.begin(), means.end()) - *std::min_element(means.begin(), means.end()), 0.02);
  const cv::Mat j = cv::imread((jpg / "frames/0001.png").string());
  EXPECT_GT(cv::norm(j, a, cv::NORM_L1) / (320.0 * 240 * 3), 1.0);  // JPEG artefacts at Q30
  for (const auto& d : {clean, noisy, flick, jpg}) fs::remove_all(d);
}

// ---------------------------------------------------------------------------------
// Files and their schema.

TEST(SynthFiles, GtJsonAndModelKeepTheirContracts) {
  for (const auto& name : AllScenes()) {
    SCOPED_TRACE(name);
    const fs::path dir = TempDir("schema_" + name);
    ASSERT_EQ(RunSynth({name, "--out", dir.string(), "--frames", "12", "--size", "320x240"}), 0);
    const auto gt = nlohmann::json::parse(ReadFile(dir / "gt.json"));
    std::set<std::string> keys;
    for (auto it = gt.begin(); it != gt.end(); ++it) keys.insert(it.key());
    EXPECT_EQ(keys, (std::set<std::string>{"width", "height", "fps", "frames", "links", "static_links", "joints",
                                           "positions"}));
    EXPECT_EQ(gt["width"], 320);
    EXPECT_EQ(gt["height"], 240);
    EXPECT_EQ(gt["fps"], 30);
    EXPECT_EQ(gt["frames"], 12);
    const Scene s = Scene::build(name, {320, 240, 1, false});
    EXPECT_EQ(gt["links"].get<std::vector<std::string>>(), s.link_names());
    const std::vector<std::string> statics = gt["static_links"].get<std::vector<std::string>>();
    if (name == "upper-body" || name == "zoom")
      EXPECT_EQ(statics, std::vector<std::string>{"torso"});
    else
      EXPECT_TRUE(statics.empty());
    ASSERT_EQ(gt["joints"].size(), s.joints().size());
    EXPECT_EQ(gt["positions"].size(), s.joints().size());
    for (const auto& j : gt["joints"]) {
      std::set<std::string> jk;
      for (auto it = j.begin(); it != j.end(); ++it) jk.insert(it.key());
      EXPECT_EQ(jk, (std::set<std::string>{"name", "parent", "child"}));
      const auto& track = gt["positions"][j["name"].get<std::string>()];
      ASSERT_EQ(track.size(), 12u);
      for (const auto& p : track) {
        ASSERT_EQ(p.size(), 2u);
        EXPECT_TRUE(p[0].is_number_float() && p[1].is_number_float());
      }
    }
    if (name == "upper-body") {
      EXPECT_EQ(gt["joints"][1]["name"], "l_elbow");
      EXPECT_EQ(gt["joints"][1]["parent"], "l_upper");
      EXPECT_EQ(gt["joints"][1]["child"], "l_fore");
    }

    Model m;
    std::string error;
    ASSERT_EQ(load_model((dir / "model_gt.json").string(), &m, &error), Status::kOk) << error;
    EXPECT_EQ(m.reference_frame, 10);
    EXPECT_EQ(m.width, 320);
    ASSERT_EQ(m.links.size(), s.link_names().size());
    ASSERT_EQ(m.joints.size(), s.joints().size());
    const Frame f = Render(s, 10);
    for (const ModelLink& l : m.links) {
      EXPECT_EQ(l.parent, s.parent(l.id));
      ASSERT_GT(l.area, 0) << l.id;
      EXPECT_EQ(l.texture, "model_gt_link" + std::to_string(l.id) + ".png");
      const cv::Mat tex = cv::imread((dir / l.texture).string(), cv::IMREAD_UNCHANGED);
      ASSERT_EQ(tex.type(), CV_8UC4);
      ASSERT_EQ(tex.cols, l.bbox.w);
      ASSERT_EQ(tex.rows, l.bbox.h);
      double area = 0, cx = 0, cy = 0;
      for (int y = 0; y < tex.rows; ++y)
        for (int x = 0; x < tex.cols; ++x) {
          const cv::Vec4b v = tex.at<cv::Vec4b>(y, x);
          const int ix = l.bbox.x + x, iy = l.bbox.y + y;
          const bool mine = f.label(ix, iy) == l.id;
          ASSERT_EQ(v[3], mine ? 255 : 0);
          if (!mine) continue;
          area += 1, cx += ix, cy += iy;
          ASSERT_EQ(v[2], f.px(ix, iy)[0]);  // BGRA on disk, clean RGB render
          ASSERT_EQ(v[0], f.px(ix, iy)[2]);
        }
      EXPECT_EQ(area, l.area);
      EXPECT_NEAR(cx / area, l.centroid.x, 1e-9);
      EXPECT_NEAR(cy / area, l.centroid.y, 1e-9);
    }
    for (std::size_t k = 0; k < m.joints.size(); ++k) {
      EXPECT_EQ(m.joints[k].parent, s.joints()[k].parent);
      EXPECT_EQ(m.joints[k].child, s.joints()[k].child);
      EXPECT_NEAR(m.joints[k].position.x, gt["positions"][s.joints()[k].name][10][0].get<double>(), 1e-9);
      EXPECT_EQ(m.joints[k].confidence, 1.0);
    }
    fs::remove_all(dir);
  }
}

TEST(SynthFiles, RewritingADirectoryLeavesExactlyTheNewSequence) {
  const fs::path dir = TempDir("rewrite");
  ASSERT_EQ(RunSynth({"upper-body", "--out", dir.string(), "--frames", "9", "--size", "160x120"}), 0);
  ASSERT_EQ(RunSynth({"arm", "--out", dir.string(), "--frames", "4", "--size", "160x120", "--ref", "50"}), 0);
  std::set<std::string> frames, extra;
  for (const auto& e : fs::directory_iterator(dir / "frames")) frames.insert(e.path().filename().string());
  EXPECT_EQ(frames, (std::set<std::string>{"0000.png", "0001.png", "0002.png", "0003.png"}));
  for (const auto& e : fs::directory_iterator(dir)) extra.insert(e.path().filename().string());
  EXPECT_EQ(extra, (std::set<std::string>{"frames", "gt.json", "model_gt.json", "model_gt_link0.png",
                                          "model_gt_link1.png", "model_gt_link2.png"}));
  Model m;
  std::string error;
  ASSERT_EQ(load_model((dir / "model_gt.json").string(), &m, &error), Status::kOk) << error;
  EXPECT_EQ(m.reference_frame, 3);  // --ref clamped to the last frame
  fs::remove_all(dir);
}

// ---------------------------------------------------------------------------------
// Motion: enough to acquire from, never too much.

TEST(SynthMotion, EveryJointRotatesMoreThanTenDegreesInTheFirstSixtyFrames) {
  for (const auto& name : AllScenes())
    for (std::uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8}) {
      SCOPED_TRACE(name + " seed " + std::to_string(seed));
      const Scene s = Scene::build(name, {640, 480, seed, false});
      for (const SceneJoint& j : s.joints()) {
        double lo = 1e9, hi = -1e9, prev = 0, unwrap = 0;
        for (int t = 0; t < 60; ++t) {
          const auto tf = s.link_transforms(t);
          double rel = LinkAngle(tf[j.child]) - LinkAngle(tf[j.parent]);
          if (t > 0) {
            while (rel + unwrap - prev > kPi) unwrap -= 2 * kPi;
            while (rel + unwrap - prev < -kPi) unwrap += 2 * kPi;
          }
          rel += unwrap;
          prev = rel;
          lo = std::min(lo, rel), hi = std::max(hi, rel);
        }
        EXPECT_GT((hi - lo) * 180 / kPi, 10.0) << j.name;
      }
    }
}

TEST(SynthMotion, HandsStayInsideTheFrameAndMoveSmoothlyForThreeHundredFrames) {
  for (const auto& name : {"upper-body", "arm", "sway", "zoom"})
    for (std::uint64_t seed : {1, 2, 3, 4, 5, 6, 7, 8}) {
      SCOPED_TRACE(std::string(name) + " seed " + std::to_string(seed));
      const Scene s = Scene::build(name, {640, 480, seed, false});
      std::vector<int> hands;
      for (int l = 0; l < s.link_count(); ++l)
        if (s.link_names()[l].find("fore") != std::string::npos) hands.push_back(l);
      ASSERT_FALSE(hands.empty());
      std::vector<Vec2> last(s.link_count());
      double fastest = 0;
      for (int t = 0; t < 300; ++t) {
        const auto tf = s.link_transforms(t);
        for (int l : hands) {
          const Vec2 p = tf[l].apply({0, 88});  // hand centre in the forearm frame
          EXPECT_TRUE(p.x > 15 && p.x < 625 && p.y > 15 && p.y < 465) << "t=" << t << " " << p.x << "," << p.y;
          if (t > 0) fastest = std::max(fastest, norm(p - last[l]));
          last[l] = p;
        }
      }
      EXPECT_LT(fastest, 8.0);
      EXPECT_GT(fastest, 1.5);
    }
}

TEST(SynthMotion, WalkerWalksAcrossAndAway) {
  const Scene s = Scene::build("walker-leg", {});
  const auto t0 = s.link_transform(0, 0), t100 = s.link_transform(0, 100);
  const double s0 = std::sqrt(t0.determinant()), s100 = std::sqrt(t100.determinant());
  EXPECT_NEAR(s0, 1.0, 0.06);
  EXPECT_NEAR(s100 / s0, 0.6, 0.05);
  EXPECT_GT(t100.tx - t0.tx, 100.0);  // walks to the right
  EXPECT_LT(t100.ty, t0.ty);          // and towards the horizon
}

// ---------------------------------------------------------------------------------
// Bad command lines.

TEST(SynthCommand, BadOptionsAreUsageErrors) {
  const std::string out = TempDir("bad").string();
  const std::vector<std::vector<std::string>> bad = {
      {},
      {"no-such-scene", "--out", out},
      {"arm"},
      {"arm", "--out", out, "--frames", "0"},
      {"arm", "--out", out, "--frames", "ten"},
      {"arm", "--out", out, "--noise", "-1"},
      {"arm", "--out", out, "--jpeg", "0"},
      {"arm", "--out", out, "--jpeg", "101"},
      {"arm", "--out", out, "--size", "640"},
      {"arm", "--out", out, "--blank", "5"},
      {"arm", "--out", out, "--blank", "5:0"},
      {"arm", "--out", out, "--blank", "-1:2"},
      {"arm", "--out", out, "--frames", "10", "--blank", "8:3"},
      {"arm", "--out", out, "--ref", "-2"},
      {"arm", "--out", out, "--bogus"},
      {"arm", "extra", "--out", out},
  };
  for (const auto& args : bad) {
    std::string joined;
    for (const auto& a : args) joined += a + " ";
    EXPECT_THROW(RunSynth(args), tools::UsageError) << joined;
  }
  try {
    RunSynth({"no-such-scene", "--out", out});
  } catch (const tools::UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("upper-body, walker-leg, arm, sway, zoom"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THROW(Scene::build("nope", {}), std::invalid_argument);
}

TEST(SynthCommand, UnwritableOutputIsARuntimeErrorNamingThePath) {
  const fs::path file = TempDir("plainfile");
  std::ofstream(file) << "x";
  const std::string out = (file / "sub").string();
  try {
    RunSynth({"arm", "--out", out, "--frames", "2", "--size", "64x48"});
    FAIL() << "expected an error";
  } catch (const tools::UsageError&) {
    FAIL() << "not a usage error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(out), std::string::npos) << e.what();
  }
  fs::remove_all(file);
}

TEST(SynthCommand, CliExitCodes) {
  const std::string cli = std::string(MN_BIN_DIR) + "/marionette";
  if (!fs::exists(cli)) GTEST_SKIP() << cli << " not built";
  const fs::path file = TempDir("cli_file");
  std::ofstream(file) << "x";
  const fs::path good = TempDir("cli_good");
  auto run = [](const std::string& cmd) {
    const int rc = std::system((cmd + " >/dev/null 2>&1").c_str());
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  };
  EXPECT_EQ(run(cli + " synth bogus --out " + good.string()), 2);
  EXPECT_EQ(run(cli + " synth arm --out " + good.string() + " --jpeg 0"), 2);
  EXPECT_EQ(run(cli + " synth arm --frames 2 --size 64x48 --out " + (file / "x").string()), 1);
  EXPECT_EQ(run(cli + " synth arm --frames 2 --size 64x48 --out " + good.string()), 0);
  EXPECT_TRUE(fs::exists(good / "frames/0001.png"));
  fs::remove_all(file);
  fs::remove_all(good);
}

}  // namespace
}  // namespace mn::synth
