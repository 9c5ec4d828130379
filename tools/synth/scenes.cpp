// SPDX-License-Identifier: Apache-2.0
// The five scenes (paper Figs. 3, 4, 5, 7): bodies, clothing and motion (see scene.h).
//
// Design space is 640x480, y down. Link frames: the torso's origin is the chest centre;
// an upper arm's is its midpoint (the shoulder is at (0, -42)); a forearm's is the
// elbow; the thigh's is the hip; the shin's is the knee. Angle 0 hangs a limb straight
// down; positive angles swing it towards image left. "l_" / "r_" are the subject's own
// left / right: facing the camera, the left arm appears on the image's right.
#include <cmath>
#include <optional>
#include <stdexcept>

#include "synth/rng.h"
#include "synth/scene.h"

namespace mn::synth {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kTwoPi = 6.283185307179586;
constexpr double kGolden = 0.6180339887498949;

Shape capsule(Vec2 a, Vec2 b, double r, int material = 0) { return {Shape::Kind::kCapsule, a, b, r, material}; }
Shape ellipse(Vec2 c, double rx, double ry, int material = 0) {
  return {Shape::Kind::kEllipse, c, {rx, ry}, 0.0, material};
}

std::vector<Shape> torso_shapes() {
  return {capsule({0, -30}, {0, 220}, 58),     // trunk, running off the bottom of the frame
          capsule({-50, -50}, {50, -50}, 27),  // shoulders
          capsule({0, -98}, {0, -70}, 13, 1),  // neck (skin)
          ellipse({0, -136}, 29, 37, 1)};      // head (skin)
}
constexpr double kUpperHalf = 42.0;
const Vec2 kHandCentre{0, 88};
std::vector<Shape> upper_arm_shapes() { return {capsule({0, -kUpperHalf}, {0, kUpperHalf}, 15)}; }
std::vector<Shape> forearm_shapes() { return {capsule({0, 0}, {0, 74}, 12), ellipse(kHandCentre, 11, 15, 1)}; }

}  // namespace

/// Builds scenes through Scene's private members.
class SceneBuilder {
 public:
  SceneBuilder(const std::string& name, const SceneOptions& o) : o_(o), rng_(mix64(o.seed) ^ 0x5eed5eedULL) {
    s_.name_ = name;
    s_.width_ = o.width;
    s_.height_ = o.height;
    const double k = std::min(o.width / 640.0, o.height / 480.0);
    s_.design_scale_ = k;
    // Design pixel centre (319.5, 239.5) goes to the output's centre.
    s_.placement_ = {k, 0.0, 0.0, k, 0.5 * (o.width - 1) - k * 319.5, 0.5 * (o.height - 1) - k * 239.5};
    // The subject's position and size vary a little with the seed (about the frame centre).
    const double js = rng_.uniform(0.95, 1.05), jx = rng_.uniform(-12.0, 12.0), jy = rng_.uniform(-8.0, 8.0);
    s_.body_ = {js, 0.0, 0.0, js, 319.5 * (1 - js) + jx, 239.5 * (1 - js) + jy};
    s_.background_.key = rng_.next();
    s_.background_.cell_w = rng_.uniform(40.0, 52.0);
    s_.background_.cell_h = rng_.uniform(30.0, 38.0);
    Rng tex(rng_.next());
    skin_ = random_skin(tex);
    tex_rng_ = tex;
    hue0_ = tex_rng_.uniform();
  }

  Rng& rng() { return rng_; }

  /// A link with its cloth (style: -1 random, weighted towards plain fabric).
  int add_link(const std::string& name, std::vector<Shape> shapes, std::optional<Texture> second_material = {}) {
    Scene::Link l;
    l.name = name;
    l.shapes = std::move(shapes);
    const int idx = static_cast<int>(s_.links_.size());
    const double r = tex_rng_.uniform();
    const int style = r < 0.55 ? 0 : r < 0.8 ? 1 : 2;
    l.materials.push_back(random_clothing(tex_rng_, style, hue0_ + kGolden * idx));
    l.materials.push_back(second_material ? *second_material : skin_);
    s_.links_.push_back(std::move(l));
    s_.link_names_.push_back(name);
    return idx;
  }

  void set_root(int link, std::function<Similarity2(double)> motion) {
    s_.links_[link].root_motion = std::move(motion);
  }

  /// Joint `name` hanging `child` from `parent`; angle = rest + sum of waves.
  void add_joint(const std::string& name, int parent, int child, Vec2 in_parent, Vec2 in_child, double rest,
                 std::vector<Wave> waves) {
    s_.links_[child].parent = parent;
    s_.links_[child].joint = static_cast<int>(s_.joints_.size());
    s_.joints_.push_back({name, parent, child, in_parent, in_child});
    s_.motions_.push_back({rest, std::move(waves)});
  }

  /// A wave with seed-jittered amplitude (+-15%), period (+-12%) and a random phase.
  Wave wave(double amp_deg, double period) {
    Wave w;
    w.amp = rng_.jitter(amp_deg, 0.15) * kDeg;
    w.period = rng_.jitter(period, 0.12);
    w.phase = rng_.uniform(0.0, kTwoPi);
    return w;
  }

  /// Shoulder + elbow of one arm. side = +1 swings the arm out to image left (the
  /// subject's right arm), -1 to image right.
  void add_arm(int torso, const std::string& upper_name, const std::string& fore_name, const std::string& shoulder_name,
               const std::string& elbow_name, double side, double p_shoulder, double p_elbow) {
    const int upper = add_link(upper_name, upper_arm_shapes());
    const int fore = add_link(fore_name, forearm_shapes());
    if (o_.same_sleeve) share_cloth(upper, fore);
    add_joint(shoulder_name, torso, upper, {-side * 60.0, -50.0}, {0, -kUpperHalf}, side * 42.0 * kDeg,
              {wave(side * 22.0, p_shoulder), wave(side * 4.0, p_shoulder * 0.43)});
    add_joint(elbow_name, upper, fore, {0, kUpperHalf}, {0, 0}, side * 38.0 * kDeg,
              {wave(side * 25.0, p_elbow), wave(side * 5.0, p_elbow * 0.47)});
  }

  Scene finish(std::vector<std::string> statics, std::vector<int> draw_order) {
    s_.static_links_ = std::move(statics);
    s_.draw_order_ = std::move(draw_order);
    return std::move(s_);
  }

  /// `to` wears exactly `from`'s cloth (--same-sleeve).
  void share_cloth(int from, int to) { s_.links_[to].materials[0] = s_.links_[from].materials[0]; }
  void set_camera(std::function<Similarity2(double)> camera) { s_.camera_ = std::move(camera); }

 private:
  SceneOptions o_;
  Rng rng_;
  Rng tex_rng_{0};
  Texture skin_;
  double hue0_ = 0.0;
  Scene s_;
};

namespace {

using Motion = std::function<Similarity2(double)>;

Motion fixed(double x, double y) {
  return [x, y](double) { return Similarity2{1.0, 0.0, x, y}; };
}

/// A torso that drifts and rocks about its hips: translation (ax, ay) and rotation
/// `rot_deg`, each a sinusoid with its own seeded period and phase.
Motion swaying(Rng& rng, double x, double y, double ax, double ay, double rot_deg, double period) {
  const Wave wx{rng.jitter(ax, 0.1), rng.jitter(period, 0.12), rng.uniform(0.0, kTwoPi)};
  const Wave wy{rng.jitter(ay, 0.1), rng.jitter(period * 0.61, 0.12), rng.uniform(0.0, kTwoPi)};
  const Wave wr{rng.jitter(rot_deg, 0.1) * kDeg, rng.jitter(period * 1.17, 0.12), rng.uniform(0.0, kTwoPi)};
  return [=](double t) {
    // Rotate about the hips (0, 150) in torso coordinates, then place.
    const double a = wr.at(t);
    const Similarity2 r{1.0, a, 0.0, 0.0};
    const Vec2 h = r.apply({0, 150});
    return Similarity2{1.0, a, x + wx.at(t) - h.x, y + wy.at(t) + 150.0 - h.y};
  };
}

Scene upper_body(const SceneOptions& o, bool sway) {
  SceneBuilder b(sway ? "sway" : "upper-body", o);
  const int torso = b.add_link("torso", torso_shapes());
  b.add_arm(torso, "l_upper", "l_fore", "l_shoulder", "l_elbow", -1.0, 146.0, 112.0);
  b.add_arm(torso, "r_upper", "r_fore", "r_shoulder", "r_elbow", +1.0, 133.0, 101.0);
  if (sway)
    b.set_root(torso, swaying(b.rng(), 320.0, 290.0, 25.0, 3.0, 3.0, 120.0));
  else
    b.set_root(torso, fixed(320.0, 290.0));
  return b.finish(sway ? std::vector<std::string>{} : std::vector<std::string>{"torso"}, {0, 1, 3, 2, 4});
}

Scene one_arm(const SceneOptions& o, bool zoom) {
  SceneBuilder b(zoom ? "zoom" : "arm", o);
  const int torso = b.add_link("torso", torso_shapes());
  b.add_arm(torso, "upper", "fore", "shoulder", "elbow", -1.0, 140.0, 106.0);
  if (zoom) {
    b.set_root(torso, fixed(270.0, 290.0));
    Rng& r = b.rng();
    const Wave z{r.jitter(0.2, 0.05), r.jitter(150.0, 0.1), r.uniform(0.0, kTwoPi)};
    const Wave px{r.jitter(18.0, 0.1), r.jitter(170.0, 0.1), r.uniform(0.0, kTwoPi)};
    const Wave py{r.jitter(10.0, 0.1), r.jitter(125.0, 0.1), r.uniform(0.0, kTwoPi)};
    // Zoom about the design centre, then pan.
    b.set_camera([=](double t) {
      const double s = 1.0 + z.at(t);
      return Similarity2{s, 0.0, 319.5 * (1 - s) + px.at(t), 239.5 * (1 - s) + py.at(t)};
    });
    return b.finish({"torso"}, {0, 1, 2});
  }
  b.set_root(torso, swaying(b.rng(), 275.0, 290.0, 14.0, 6.0, 4.0, 130.0));
  return b.finish({}, {0, 1, 2});
}

Scene walker_leg(const SceneOptions& o) {
  SceneBuilder b("walker-leg", o);
  Rng& r = b.rng();
  Texture shoe = random_clothing(r, 0, r.uniform());
  shoe.base = hsv(r.uniform(0.0, 0.12), r.uniform(0.2, 0.5), r.uniform(0.12, 0.25));
  shoe.second = shoe.base;
  const int thigh = b.add_link("thigh", {ellipse({0, 8}, 27, 24), capsule({0, 0}, {0, 105}, 21)});
  const int shin = b.add_link("shin", {capsule({0, 0}, {0, 100}, 15), capsule({0, 104}, {30, 110}, 10, 1)}, shoe);
  if (o.same_sleeve) b.share_cloth(thigh, shin);
  const double gait = r.jitter(52.0, 0.08), phase = r.uniform(0.0, kTwoPi);
  const double swing = r.jitter(20.0, 0.1) * kDeg, x0 = r.jitter(-190.0, 0.05), speed = r.jitter(2.6, 0.08);
  const double recede = r.jitter(150.0, 0.05);
  // Walking right and away: depth grows linearly, image scale is 1 / depth (about
  // 1.0 -> 0.6 over 100 frames), positions converge on a horizon at y = 110.
  b.set_root(thigh, [=](double t) {
    const double s = 1.0 / (1.0 + t / recede);
    const double bob = 3.0 * std::sin(2.0 * kTwoPi * t / gait + 2.0 * phase);
    return Similarity2{s, swing * std::sin(kTwoPi * t / gait + phase), 320.0 + (x0 + speed * t) * s,
                       110.0 + (60.0 + bob) * s};
  });
  // The knee flexes one way only: 5..37 degrees, lagging the hip swing.
  const double flex = r.jitter(16.0, 0.1);
  b.add_joint("knee", thigh, shin, {0, 105}, {0, 0}, (5.0 + flex) * kDeg, {Wave{flex * kDeg, gait, phase + 2.0}});
  return b.finish({}, {0, 1});
}

}  // namespace

const std::vector<std::string>& Scene::names() {
  static const std::vector<std::string> n{"upper-body", "walker-leg", "arm", "sway", "zoom"};
  return n;
}

Scene Scene::build(const std::string& name, const SceneOptions& options) {
  if (name == "upper-body") return upper_body(options, false);
  if (name == "sway") return upper_body(options, true);
  if (name == "arm") return one_arm(options, false);
  if (name == "zoom") return one_arm(options, true);
  if (name == "walker-leg") return walker_leg(options);
  std::string valid;
  for (const auto& n : names()) valid += (valid.empty() ? "" : ", ") + n;
  throw std::invalid_argument("unknown scene '" + name + "' (valid: " + valid + ")");
}

}  // namespace mn::synth
