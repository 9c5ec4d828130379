// SPDX-License-Identifier: Apache-2.0
// The overlay subcommand: frames and a pose stream in, the same frames with the
// tracked model drawn on them out (see overlay_command.h).
#include "overlay/overlay_command.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "common/args.h"
#include "common/frame_source.h"
#include "common/progress.h"
#include "model/model_io.h"

namespace mn::tools {
namespace fs = std::filesystem;

namespace {

// Distinct BGR colours, one per link id (modulo their count).
cv::Scalar link_colour(int id) {
  static const cv::Scalar kColours[] = {{60, 60, 230},  {60, 200, 60},   {230, 90, 60},   {40, 200, 230},
                                        {200, 60, 200}, {220, 200, 40},  {40, 140, 250},  {250, 160, 120},
                                        {30, 80, 140},  {160, 250, 160}, {180, 180, 180}, {120, 40, 250}};
  constexpr int n = sizeof kColours / sizeof kColours[0];
  return kColours[((id % n) + n) % n];
}

// Drawing sizes for a 480-line frame, grown with larger frames so they stay visible.
struct Style {
  explicit Style(const cv::Mat& img) : k(std::max(1.0, std::min(img.cols, img.rows) / 480.0)) {}
  double k;
  int radius() const { return static_cast<int>(std::lround(5 * k)); }
  int line() const { return static_cast<int>(std::lround(2 * k)); }
  double font() const { return 0.5 * k; }
};

// A pose coordinate as a pixel; false for one too far outside any frame to draw
// (a diverged tracker), which also keeps the int conversion defined.
bool to_pixel(double x, double y, cv::Point* p) {
  constexpr double kFar = 1e6;
  if (!(std::fabs(x) < kFar && std::fabs(y) < kFar)) return false;
  *p = cv::Point(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  return true;
}
bool to_pixel(Vec2 v, cv::Point* p) { return to_pixel(v.x, v.y, p); }

// Text that reads on any background: a dark outline under the colour.
void outlined_text(cv::Mat* img, const std::string& text, cv::Point at, const cv::Scalar& colour, const Style& s) {
  cv::putText(*img, text, at, cv::FONT_HERSHEY_SIMPLEX, s.font(), cv::Scalar(0, 0, 0), 3 * s.line() / 2 + 1,
              cv::LINE_AA);
  cv::putText(*img, text, at, cv::FONT_HERSHEY_SIMPLEX, s.font(), colour, std::max(1, s.line() / 2), cv::LINE_AA);
}

// White text on a black box in the top-left corner: the frame's caption.
void caption(cv::Mat* img, const std::string& text) {
  const Style s(*img);
  const int pad = static_cast<int>(std::lround(4 * s.k));
  int baseline = 0;
  const cv::Size size = cv::getTextSize(text, cv::FONT_HERSHEY_SIMPLEX, s.font(), 1, &baseline);
  cv::rectangle(*img, cv::Rect(0, 0, size.width + 2 * pad, size.height + baseline + 2 * pad), cv::Scalar(0, 0, 0),
                cv::FILLED);
  cv::putText(*img, text, cv::Point(pad, pad + size.height), cv::FONT_HERSHEY_SIMPLEX, s.font(),
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
}

// The reference box of `link` carried by its pose: the similarity that takes the
// reference centroid to (x, y), rotated by angle and scaled by scale about it.
void draw_link_box(const ModelLink& link, const PoseLink& pose, const Style& s, cv::Mat* img) {
  const double c = std::cos(pose.angle) * pose.scale, n = std::sin(pose.angle) * pose.scale;
  const double x0 = link.bbox.x, y0 = link.bbox.y, x1 = x0 + link.bbox.w, y1 = y0 + link.bbox.h;
  const Vec2 corners[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
  std::vector<cv::Point> polygon;
  for (const Vec2& corner : corners) {
    const Vec2 d = corner - link.centroid;
    cv::Point p;
    if (!to_pixel(pose.x + c * d.x - n * d.y, pose.y + n * d.x + c * d.y, &p)) return;
    polygon.push_back(p);
  }
  cv::polylines(*img, polygon, true, link_colour(link.id), std::max(1, s.line() / 2), cv::LINE_AA);
}

void draw_segment(Vec2 a, Vec2 b, const cv::Scalar& colour, const Style& s, cv::Mat* img) {
  cv::Point pa, pb;
  if (to_pixel(a, &pa) && to_pixel(b, &pb)) cv::line(*img, pa, pb, colour, s.line(), cv::LINE_AA);
}

// The kinematic chain as the joints describe it: a joint (P -> C) connects to every
// joint hanging from C and to C's tip; a root link's centre connects to its joints.
void draw_chain(const PoseRecord& pose, const Style& s, cv::Mat* img) {
  for (const PoseJoint& j : pose.joints) {
    for (const PoseJoint& k : pose.joints)
      if (k.parent == j.child) draw_segment(j.position, k.position, link_colour(j.child), s, img);
    for (const PoseTip& t : pose.tips)
      if (t.link == j.child) draw_segment(j.position, t.position, link_colour(j.child), s, img);
    const bool parent_is_root =
        std::none_of(pose.joints.begin(), pose.joints.end(), [&](const PoseJoint& k) { return k.child == j.parent; });
    if (!parent_is_root) continue;
    for (const PoseLink& l : pose.links)
      if (l.id == j.parent) draw_segment({l.x, l.y}, j.position, link_colour(l.id), s, img);
  }
}

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// Where the drawn frames go: a video writer or a directory of NNNN.png.
using FrameSink = std::function<void(const cv::Mat& bgr, int index)>;

FrameSink open_output(const std::string& out, cv::Size size, double fps) {
  const std::string ext = lowercase(fs::path(out).extension().string());
  if (ext == ".avi" || ext == ".mp4" || ext == ".mkv") {
    // MJPG is what OpenCV's own AVI writer (and Matroska) always take; MP4 wants MPEG-4 Part 2.
    const bool mp4 = ext == ".mp4";
    const int fourcc = mp4 ? cv::VideoWriter::fourcc('m', 'p', '4', 'v') : cv::VideoWriter::fourcc('M', 'J', 'P', 'G');
    require_output_directory(out);
    // OpenCV logs every backend it tried on failure; the one line below says it all.
    const auto log_level = cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_SILENT);
    auto writer = std::make_shared<cv::VideoWriter>(out, fourcc, fps, size, true);
    cv::utils::logging::setLogLevel(log_level);
    if (!writer->isOpened())
      throw std::runtime_error(out + ": this OpenCV cannot write " + (mp4 ? "mp4v" : "MJPG") +
                               " video; give an OUT without a video extension to write PNG frames");
    return [writer](const cv::Mat& bgr, int) { writer->write(bgr); };
  }
  std::error_code ec;
  fs::create_directories(out, ec);
  if (!fs::is_directory(out))
    throw std::runtime_error(out + ": cannot create the output directory" + (ec ? ": " + ec.message() : ""));
  return [out](const cv::Mat& bgr, int index) {
    char name[32];
    std::snprintf(name, sizeof name, "/%04d.png", index);
    if (!cv::imwrite(out + name, bgr)) throw std::runtime_error(out + name + ": cannot write the frame");
  };
}

std::string pose_caption(const PoseRecord& pose) {
  std::string text = "frame " + std::to_string(pose.frame) + "  " + (pose.state.empty() ? "pose" : pose.state);
  if (pose.confidence) {
    char confidence[32];
    std::snprintf(confidence, sizeof confidence, "  confidence %.2f", *pose.confidence);
    text += confidence;
  }
  return text;
}

}  // namespace

void draw_pose(const PoseRecord& pose, const Model* model, cv::Mat* bgr) {
  const Style s(*bgr);
  // Back to front: boxes, chain, centres, joints and tips on top.
  if (model)
    for (const PoseLink& l : pose.links)
      if (const ModelLink* link = model->find_link(l.id)) draw_link_box(*link, l, s, bgr);
  draw_chain(pose, s, bgr);
  for (const PoseLink& l : pose.links) {
    cv::Point c;
    if (!to_pixel(l.x, l.y, &c)) continue;
    cv::drawMarker(*bgr, c, link_colour(l.id), cv::MARKER_CROSS, 3 * s.radius(), s.line());
    outlined_text(bgr, std::to_string(l.id), c + cv::Point(s.radius(), -s.radius()), link_colour(l.id), s);
  }
  for (const PoseJoint& j : pose.joints) {
    cv::Point p;
    if (!to_pixel(j.position, &p)) continue;
    cv::circle(*bgr, p, s.radius(), link_colour(j.child), cv::FILLED, cv::LINE_AA);
    cv::circle(*bgr, p, s.radius(), cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  for (const PoseTip& t : pose.tips) {
    cv::Point p;
    if (!to_pixel(t.position, &p)) continue;
    const cv::Rect square(p - cv::Point(s.radius(), s.radius()), cv::Size(2 * s.radius() + 1, 2 * s.radius() + 1));
    cv::rectangle(*bgr, square, link_colour(t.link), cv::FILLED);
    cv::rectangle(*bgr, square, cv::Scalar(0, 0, 0), 1);
  }
  caption(bgr, pose_caption(pose));
}

void draw_no_pose(cv::Mat* bgr) { caption(bgr, "no pose"); }

int run_overlay(int argc, char** argv) {
  const Args args(argc, argv, {"poses", "out", "model", "fps", "crop", "size"}, {"quiet"});
  args.expect_positional(1, "INPUT (a frames directory or a video file)");
  const std::string input = args.positional()[0];
  const std::string poses_path = args.required("poses");
  const std::string out = args.required("out");
  const double fps = args.real("fps", 30.0, 0.1, 1000.0);

  std::vector<PoseRecord> poses;
  std::string error;
  if (load_pose_log(poses_path, &poses, &error) != Status::kOk) throw std::runtime_error(error);
  Model model;
  const auto model_path = args.value("model");
  if (model_path && load_model(*model_path, &model, &error) != Status::kOk) throw std::runtime_error(error);
  // A frame with two poses (a stream that repeated one) shows the later.
  std::unordered_map<int, const PoseRecord*> pose_of_frame;
  int last_pose_frame = -1;
  for (const PoseRecord& p : poses) {
    pose_of_frame[p.frame] = &p;
    last_pose_frame = std::max(last_pose_frame, p.frame);
  }

  // The frames as they were tracked: reframed as for track and acquire.
  const Reframe reframe = Reframe::from_options(args);
  auto source = FrameSource::open(input);
  const FrameSink sink = open_output(out, reframe.framed({source->width(), source->height()}), fps);
  // A video's length is not known up front: the last posed frame stands in for it.
  const long total = source->count() > 0 ? source->count() : std::max(1, last_pose_frame + 1);
  Progress progress("overlay", total);
  int frames = 0, drawn = 0;
  cv::Mat bgr;
  while (source->next(&bgr)) {
    bgr = reframe.apply(bgr);
    const auto it = pose_of_frame.find(source->index());
    if (it != pose_of_frame.end()) {
      draw_pose(*it->second, model_path ? &model : nullptr, &bgr);
      ++drawn;
    } else {
      draw_no_pose(&bgr);
    }
    sink(bgr, source->index());
    frames = source->index() + 1;
    if (!args.flag("quiet")) progress.update(std::min<long>(frames, total));
  }
  progress.finish();

  // Poses past the end are the input's problem or the wrong file's: said, not fatal.
  int past_end = 0;
  const PoseRecord* first_past_end = nullptr;
  for (const PoseRecord& p : poses)
    if (p.frame >= frames && past_end++ == 0) first_past_end = &p;
  if (first_past_end)
    std::fprintf(stderr,
                 "marionette overlay: %s: %d pose%s for frames past the end of %s (%d frames), the first at line %d "
                 "(frame %d); skipped\n",
                 poses_path.c_str(), past_end, past_end == 1 ? " is" : "s are", input.c_str(), frames,
                 first_past_end->line, first_past_end->frame);
  std::printf("overlay: %d frames, %d with a pose, written to %s\n", frames, drawn, out.c_str());
  return 0;
}

}  // namespace mn::tools
