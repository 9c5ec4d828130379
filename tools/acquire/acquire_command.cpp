// SPDX-License-Identifier: Apache-2.0
// The acquire subcommand: frames in, model.json + link textures out, and a summary.
#include "acquire/acquire_command.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "acquire/acquire.h"
#include "common/args.h"
#include "common/frame_source.h"
#include "common/progress.h"
#include "core/pixel_format.h"
#include "model/model_bundle.h"
#include "model/model_io.h"

namespace mn::tools {

acquire::FrameWindow read_window(const std::string& input, int max_frames, const Reframe& reframe) {
  auto src = FrameSource::open(input);
  acquire::FrameWindow w;
  cv::Mat bgr;
  while (w.size() < max_frames && src->next(&bgr)) {
    bgr = reframe.apply(bgr);
    cv::Mat gray(bgr.rows, bgr.cols, CV_8UC1), rgb(bgr.rows, bgr.cols, CV_8UC3);
    const Status s = convert_frame(bgr_frame_view(bgr), GrayView(gray.data, gray.cols, gray.rows, 1, gray.step),
                                   RgbView(rgb.data, rgb.cols, rgb.rows, 3, rgb.step));
    if (s != Status::kOk)
      throw std::runtime_error(input + ": frame " + std::to_string(src->index()) + ": " + status_str(s));
    w.gray.push_back(gray);
    w.rgb.push_back(rgb);
  }
  return w;
}

cv::Mat colorize_labels(const cv::Mat& labels) {
  static const cv::Vec3b kColors[] = {{90, 90, 90},   {230, 60, 60},  {60, 200, 60},  {60, 90, 230}, {230, 200, 40},
                                      {200, 60, 200}, {40, 200, 220}, {250, 140, 40}, {140, 80, 30}, {120, 160, 250}};
  cv::Mat out(labels.size(), CV_8UC3, cv::Scalar(0, 0, 0));
  for (int y = 0; y < labels.rows; ++y)
    for (int x = 0; x < labels.cols; ++x) {
      const int l = labels.at<int>(y, x);
      if (l >= 0) out.at<cv::Vec3b>(y, x) = kColors[l % 10];
    }
  return out;
}

cv::Mat draw_overlay(const cv::Mat& ref_rgb, const acquire::AcquireResult& r) {
  cv::Mat bgr, colors;
  cv::cvtColor(ref_rgb, bgr, cv::COLOR_RGB2BGR);
  cv::cvtColor(colorize_labels(r.labels), colors, cv::COLOR_RGB2BGR);
  cv::Mat out;
  cv::addWeighted(bgr, 0.55, colors, 0.45, 0.0, out);
  for (const auto& l : r.model.links)
    cv::rectangle(out, cv::Rect(l.bbox.x, l.bbox.y, l.bbox.w, l.bbox.h), cv::Scalar(255, 255, 255), 1);
  for (const auto& j : r.model.joints) {
    const cv::Point p(static_cast<int>(std::lround(j.position.x)), static_cast<int>(std::lround(j.position.y)));
    cv::circle(out, p, 6, cv::Scalar(0, 0, 0), 3);
    cv::circle(out, p, 6, cv::Scalar(0, 255, 255), 2);
  }
  return out;
}

void save_model_with_textures(const std::string& out, const Model& m, const std::vector<cv::Mat>& rgba) {
  // The library's writer (textures first, model.json last), so the CLI, the C API and the
  // daemon write the same files.
  std::string error;
  if (save_model_bundle(out, m, rgba, &error) != Status::kOk) throw std::runtime_error(error);
}

int run_acquire(int argc, char** argv) {
  const Args args(argc, argv, {"out", "layers", "ref", "frames", "crop", "size", "labels-out", "overlay-out"},
                  {"quiet", "verbose", "no-split", "no-refine"});
  args.expect_positional(1, "INPUT (a frames directory or a video file)");
  const std::string input = args.positional()[0];
  const std::string out = args.required("out");
  require_output_directory(out);
  for (const char* picture : {"labels-out", "overlay-out"})
    if (const auto p = args.value(picture)) require_output_directory(*p);
  acquire::AcquireOptions o;
  const std::string layers = args.value("layers").value_or("auto");
  if (layers != "auto") {
    o.layers = static_cast<int>(args.integer("layers", 0, 2, 16));
  }
  const int max_frames = static_cast<int>(args.integer("frames", 60, 3, 100000));
  const auto window = read_window(input, max_frames, Reframe::from_options(args));
  // --no-split: the split and the hinge pass; --no-refine: the refinement and the two
  // stages that judge limbs as it does (dropping them, adopting orphans).
  if (args.has("no-split")) o.split.enabled = o.hinges.enabled = false;
  if (args.has("no-refine")) o.refine.enabled = o.drop_limbs.enabled = o.adopt_orphans.enabled = false;
  if (args.flag("verbose")) o.trace = [](const char* line) { std::fprintf(stderr, "acquire: %s\n", line); };
  if (args.has("ref")) {
    o.reference = static_cast<int>(args.integer("ref", 0, 0, 1000000));
    if (o.reference >= window.size())
      throw UsageError("--ref " + std::to_string(o.reference) + " is outside the " + std::to_string(window.size()) +
                       " frames read");
  }
  Progress progress("acquire", 100);
  // Stage timings and the peak resident memory at each stage's end for --verbose:
  // where the time and the memory go.
  struct Stage {
    std::string name;
    double at_s;
    double peak_mib;
  };
  std::vector<Stage> stages;
  const auto start = std::chrono::steady_clock::now();
  o.progress = [&](const char* stage, double done) {
    stages.push_back(
        {stage, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), peak_rss_mib()});
    if (!args.flag("quiet")) progress.update(static_cast<long>(done * 100));
  };
  const acquire::AcquireResult r = acquire::acquire_model(window, o);
  progress.finish();
  if (const auto labels_out = args.value("labels-out"); labels_out && !r.labels.empty())
    if (!cv::imwrite(*labels_out, colorize_labels(r.labels)))
      throw std::runtime_error(*labels_out + ": cannot write the label picture");
  if (const auto overlay_out = args.value("overlay-out"); overlay_out && !r.labels.empty())
    if (!cv::imwrite(*overlay_out, draw_overlay(window.rgb[r.model.reference_frame - window.first_index], r)))
      throw std::runtime_error(*overlay_out + ": cannot write the overlay picture");
  if (args.flag("verbose")) {
    for (std::size_t i = 0; i + 1 < stages.size(); ++i)
      std::fprintf(stderr, "acquire: %-30s %.3f s, peak RSS %.0f MiB after\n", stages[i].name.c_str(),
                   stages[i + 1].at_s - stages[i].at_s, stages[i + 1].peak_mib);
    std::fprintf(stderr, "acquire: %d tracks, %d clusters, %zu links\n", r.tracks, r.clusters, r.links.size());
    for (std::size_t i = 0; i < r.links.size(); ++i)
      std::fprintf(stderr, "  link %zu: layer %d area %.0f centre (%.1f, %.1f) valid frames %ld\n", i, r.links[i].layer,
                   r.links[i].shape.area, r.links[i].shape.mean.x, r.links[i].shape.mean.y,
                   static_cast<long>(std::count(r.links[i].motion.valid.begin(), r.links[i].motion.valid.end(), true)));
    for (const auto& c : r.candidates)
      std::fprintf(
          stderr,
          "  pair %d-%d: %s at (%.1f, %.1f) d %.2f px s %.2f+%.2f log c %.2f over %d of %d frames, turning %.1f px\n",
          c.a, c.b, c.solvable ? "joint" : "unsolvable", c.position.x, c.position.y, c.coincidence_px, c.s_a, c.s_b,
          c.log_confidence, c.inlier_frames, c.frames, c.relative_motion_px);
  }
  if (!r.ok())
    throw std::runtime_error(input + ": acquisition failed: " + acquire::failure_str(r.failure) + ": " + r.reason);

  save_model_with_textures(out, r.model, r.textures);

  std::printf(
      "acquire: %d frames, reference frame %d, %d tracks in %d motion clusters, %zu links, %zu joints, %.2f s\n",
      window.size(), r.model.reference_frame, r.tracks, r.clusters, r.model.links.size(), r.model.joints.size(),
      r.seconds);
  for (const auto& j : r.model.joints)
    std::printf("  joint %d-%d at (%.1f, %.1f) confidence %.2f coincidence %.2f px\n", j.parent, j.child, j.position.x,
                j.position.y, j.confidence, j.coincidence_px);
  std::printf("acquire: model written to %s\n", out.c_str());
  return 0;
}

}  // namespace mn::tools
