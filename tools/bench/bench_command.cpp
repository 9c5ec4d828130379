// SPDX-License-Identifier: Apache-2.0
// The bench subcommand. Keys are only printed for what this build measures; absent
// keys mean "not measured yet", never a made-up value (docs/design.md, "Bench keys").
//   convert_speedup_vs_scalar  Highway frame conversion vs its scalar reference (Google
//                              Benchmark, 640x480 YUYV / NV12 / BGR24, geometric mean)
//   warp_kernels_speedup_vs_scalar
//                              the motion-estimation kernels (E-step residual row, Huber
//                              cost, Gauss-Newton sums, mean-field sweep) in Highway vs
//                              their scalar references, 640x480 frame, geometric mean
//   kernel_speedup_vs_opencv   the tracker's template cost (Eq. 24, kernels::template_costs)
//                              vs the same cost composed from OpenCV calls (warpAffine,
//                              subtract, multiply, sum), both one core, in this run: a
//                              640x480 frame, the upper-body model's 5 link templates
//                              (elliptic alpha in a 300x300 and four 40x110 boxes), 200
//                              perturbed poses each; OpenCV time / Highway time
//   acquire_s                  wall time of acquire_model on the upper-body window
//                              (60 frames, 640x480, N_F = 4), one thread: the fastest of 3 runs
//   acquire_peak_mib           how far the first run raised the process's peak resident
//                              memory (the 60 input frames it is given are not included)
//   track_fps                  frames a second tracking that window's acquired model
//                              from its reference frame through frame 159 of the same sequence (640x480,
//                              the tracker's default particle count), one thread
//   track_p99_ms               the 99th percentile of those frames' tracking times
//   allocs_per_frame           operator new calls per tracked frame (after a 5-frame
//                              warm-up); absent in sanitizer builds, which keep their allocator
#include "bench/bench_command.h"

#include <benchmark/benchmark.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <vector>

#include "acquire/acquire.h"
#include "acquire/acquire_command.h"
#include "common/alloc_counter.h"
#include "common/args.h"
#include "common/progress.h"
#include "core/pixel_format.h"
#include "kernels/template_cost.h"
#include "kernels/warp_kernels.h"
#include "synth/synth_command.h"
#include "track/from_textures.h"

namespace mn::tools {
namespace {

// Keeps each benchmark's real time per iteration (ns) instead of printing it.
class CollectingReporter : public benchmark::BenchmarkReporter {
 public:
  bool ReportContext(const Context&) override { return true; }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (!r.error_occurred && r.run_type == Run::RT_Iteration)
        ns[r.run_name.function_name] = r.GetAdjustedRealTime() * (r.time_unit == benchmark::kNanosecond    ? 1.0
                                                                  : r.time_unit == benchmark::kMicrosecond ? 1e3
                                                                  : r.time_unit == benchmark::kMillisecond ? 1e6
                                                                                                           : 1e9);
  }
  std::map<std::string, double> ns;
};

// Runs the registered benchmarks, each NAME as NAME/hwy and NAME/reference, and returns
// the geometric mean over names of reference time / Highway time, both measured now.
double run_and_compare(const std::vector<std::string>& names) {
  CollectingReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::ClearRegisteredBenchmarks();
  double log_sum = 0.0;
  for (const std::string& n : names) log_sum += std::log(rep.ns.at(n + "/reference") / rep.ns.at(n + "/hwy"));
  return std::exp(log_sum / static_cast<double>(names.size()));
}

struct Frame {
  PixelFormat format;
  std::vector<std::uint8_t> bytes;
  std::ptrdiff_t stride;
};

Frame make_frame(PixelFormat f, int w, int h) {
  const std::ptrdiff_t stride = f == PixelFormat::kYuyv ? 2 * w : f == PixelFormat::kNv12 ? w : 3 * w;
  Frame fr{f, std::vector<std::uint8_t>(frame_bytes_needed(f, w, h, stride)), stride};
  cv::Mat noise(1, static_cast<int>(fr.bytes.size()), CV_8U, fr.bytes.data());
  cv::randu(noise, 0, 256);
  return fr;
}

// Geometric mean over formats of reference time / Highway time, both measured now.
double convert_speedup() {
  const int w = 640, h = 480;
  static std::vector<std::uint8_t> gray(w * h), rgb(w * h * 3);
  std::vector<Frame> frames = {make_frame(PixelFormat::kYuyv, w, h), make_frame(PixelFormat::kNv12, w, h),
                               make_frame(PixelFormat::kBgr24, w, h)};
  for (const Frame& f : frames) {
    for (bool simd : {true, false}) {
      const std::string name = std::string(pixel_format_str(f.format)) + (simd ? "/hwy" : "/reference");
      benchmark::RegisterBenchmark(name.c_str(), [&f, simd](benchmark::State& st) {
        FrameView v{f.format, f.bytes.data(), w, h, f.stride, nullptr, 0, f.bytes.size()};
        const GrayView g = GrayView::packed(gray.data(), w, h);
        const RgbView c = RgbView::packed(rgb.data(), w, h, 3);
        for (auto _ : st) {
          const Status s = simd ? convert_frame(v, g, c) : convert_frame_reference(v, g, c);
          benchmark::DoNotOptimize(s);
          benchmark::ClobberMemory();
        }
      })->MinTime(0.2);
    }
  }
  std::vector<std::string> names;
  for (const Frame& f : frames) names.push_back(pixel_format_str(f.format));
  return run_and_compare(names);
}

struct AcquireFigures {
  double seconds = 0.0, peak_mib = 0.0;
  int joints = 0;
  // Tracking the acquired model on: frames per second, p99 latency, allocations a frame (-1: not counted).
  double track_fps = 0.0, track_p99_ms = 0.0, allocs_per_frame = -1.0;
  int tracked = 0;
};

// Tracks `m` from its reference frame through the window and on through `rest`, timing
// each frame; the figures go into *f.
void bench_track(const acquire::AcquireResult& r, const acquire::FrameWindow& window, const std::vector<cv::Mat>& rest,
                 AcquireFigures* f) {
  std::string why;
  auto tracker = track::tracker_for(r.model, r.textures, track::TrackerOptions{}, &why);
  if (!tracker) throw std::runtime_error("bench: cannot track the acquired model: " + why);
  std::vector<const cv::Mat*> frames;
  for (int i = r.model.reference_frame - window.first_index; i < window.size(); ++i) frames.push_back(&window.gray[i]);
  for (const cv::Mat& g : rest) frames.push_back(&g);
  std::vector<double> ms;
  ms.reserve(frames.size());  // no allocation of the bench's own inside the counted frames
  const int warm_up = 5;
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const cv::Mat& g = *frames[i];
    if (static_cast<int>(i) == warm_up && alloc_counting_available()) alloc_count_start();
    const auto t0 = std::chrono::steady_clock::now();
    tracker->track(g.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(g.step), static_cast<int>(i), 0);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  alloc_count_stop();
  if (alloc_counting_available() && static_cast<int>(frames.size()) > warm_up)
    f->allocs_per_frame = static_cast<double>(alloc_count()) / static_cast<double>(frames.size() - warm_up);
  double total = 0;
  for (double v : ms) total += v;
  f->tracked = static_cast<int>(ms.size());
  f->track_fps = 1e3 * static_cast<double>(ms.size()) / total;
  std::sort(ms.begin(), ms.end());
  f->track_p99_ms = ms[std::min(ms.size() - 1, static_cast<std::size_t>(0.99 * static_cast<double>(ms.size())))];
}

AcquireFigures bench_acquire() {
  char dir_template[] = "/tmp/mn_bench_XXXXXX";
  if (!mkdtemp(dir_template)) throw std::runtime_error("bench: cannot make a temporary directory");
  const std::string dir = dir_template;
  // Render in a child process, so that rendering's memory does not raise this one's peak.
  const pid_t pid = fork();
  if (pid == 0) {
    // The child's report lines would land in the middle of --json output.
    if (std::freopen("/dev/null", "w", stdout) == nullptr) _exit(1);
    try {
      SynthOptions o;
      o.scene = "upper-body";
      o.out_dir = dir;
      o.frames = 160;  // 60 to acquire from, all 160 to track
      write_sequence(o);
      _exit(0);
    } catch (...) {
      _exit(1);
    }
  }
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) throw std::runtime_error("bench: rendering upper-body failed");
  const acquire::FrameWindow window = read_window(dir, 60);
  const double before = peak_rss_mib();
  AcquireFigures f;
  acquire::AcquireResult r;
  // The fastest of kAcquireRuns: on a shared machine one run's wall time swings by a
  // third with what else the host runs; the peak is the first run's rise (the later
  // runs reuse what it freed).
  constexpr int kAcquireRuns = 3;
  for (int run = 0; run < kAcquireRuns; ++run) {
    const auto t0 = std::chrono::steady_clock::now();
    r = acquire::acquire_model(window, acquire::AcquireOptions{});
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    f.seconds = run == 0 ? s : std::min(f.seconds, s);
    if (run == 0) f.peak_mib = peak_rss_mib() - before;
  }
  f.joints = static_cast<int>(r.model.joints.size());
  if (r.ok()) {
    const acquire::FrameWindow all = read_window(dir, 160);
    bench_track(r, window, {all.gray.begin() + window.size(), all.gray.end()}, &f);
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  return f;
}
// Geometric mean over the four motion-estimation kernels of reference time / Highway
// time, on what the EM gives them: a 640x480 frame, a 12,000-pixel support (the link
// motion cap), a full row, 13 labels.
double warp_kernels_speedup() {
  const int w = 640, h = 480;
  static cv::Mat image(h, w, CV_32F), gx(h, w, CV_32F), gy(h, w, CV_32F);
  cv::randu(image, 0.0f, 255.0f);
  cv::randu(gx, -20.0f, 20.0f);
  cv::randu(gy, -20.0f, 20.0f);
  auto plane = [](const cv::Mat& m) {
    return kernels::PlaneF{m.ptr<float>(), m.cols, m.rows, static_cast<std::ptrdiff_t>(m.step1())};
  };
  static std::vector<float> x, y, value, weight, row(w), out(w);
  cv::RNG rng(5);
  x.clear();
  y.clear();
  value.clear();
  weight.clear();
  for (int i = 0; i < 12000; ++i) {
    x.push_back(static_cast<float>(rng.uniform(0.0, w - 1.0)));
    y.push_back(static_cast<float>(rng.uniform(0.0, h - 1.0)));
    value.push_back(static_cast<float>(rng.uniform(0.0, 255.0)));
    weight.push_back(1.0f);
  }
  for (float& v : row) v = static_cast<float>(rng.uniform(0.0, 255.0));
  const kernels::Support support{x.data(), y.data(), value.data(), weight.data(), x.size()};
  const kernels::AffineF m{1.01f, 0.02f, -0.02f, 0.99f, 1.5f, -0.7f};
  constexpr int kLabels = 13;
  static std::vector<cv::Mat> ll(kLabels), q(kLabels);
  static std::vector<std::vector<float>> rows(kLabels, std::vector<float>(w));
  static std::vector<const float*> llp(kLabels), qp(kLabels);
  static std::vector<float*> np(kLabels);
  for (int k = 0; k < kLabels; ++k) {
    ll[k].create(h, w, CV_32F);
    q[k].create(h, w, CV_32F);
    cv::randu(ll[k], -40.0f, 0.0f);
    cv::randu(q[k], 0.0f, 1.0f);
    llp[k] = ll[k].ptr<float>();
    qp[k] = q[k].ptr<float>();
    np[k] = rows[k].data();
  }
  const kernels::LabelPlanes labels{llp.data(), qp.data(), np.data(), kLabels, w, h, w};
  const kernels::PlaneF pi = plane(image), px = plane(gx), py = plane(gy);
  const char* names[] = {"loglik_row", "huber_cost", "gauss_newton", "mean_field_row"};
  for (int kind = 0; kind < 4; ++kind)
    for (bool simd : {true, false}) {
      const std::string name = std::string(names[kind]) + (simd ? "/hwy" : "/reference");
      benchmark::RegisterBenchmark(name.c_str(), [=](benchmark::State& st) {
        for (auto _ : st) {
          switch (kind) {
            case 0:
              for (int r = 0; r < 16; ++r)
                (simd ? kernels::gaussian_loglik_row : kernels::gaussian_loglik_row_reference)(
                    row.data(), 30 * r, w, pi, m, -2.5f, 0.02f, -5.5f, out.data());
              break;
            case 1:
              benchmark::DoNotOptimize(
                  (simd ? kernels::huber_cost : kernels::huber_cost_reference)(support, pi, m, 6.0f));
              break;
            case 2: {
              kernels::NormalEquations ne;
              (simd ? kernels::gauss_newton_sums : kernels::gauss_newton_sums_reference)(support, pi, px, py, m, 6.0f,
                                                                                         &ne);
              benchmark::DoNotOptimize(ne);
              break;
            }
            default:
              for (int r = 0; r < 16; ++r)
                (simd ? kernels::mean_field_row : kernels::mean_field_row_reference)(labels, 30 * r, 1.2f);
          }
          benchmark::ClobberMemory();
        }
      })->MinTime(0.2);
    }
  return run_and_compare({std::begin(names), std::end(names)});
}

// One link for the template-cost benchmark: its box, in both the kernel's layout (the
// Support of the pixels with alpha > 0) and OpenCV's (the whole box as Mats), and its
// candidate poses (box coordinates to frame coordinates) in both forms.
struct BenchLink {
  cv::Mat tmpl, alpha;  // box-sized, CV_32F
  double alpha_sum = 0.0;
  std::vector<float> x, y, value, weight;
  std::vector<kernels::AffineF> poses;
  std::vector<cv::Mat> warps;  // 2x3 CV_64F, the same maps as `poses`
  kernels::Support support() const { return {x.data(), y.data(), value.data(), weight.data(), x.size()}; }
};

// The upper-body model's links as the tracker sees them: a torso box and four limb
// boxes placed on a smooth frame, each template cut from the frame where the box lies,
// alpha an ellipse inscribed in the box (1 inside, falling to 0 at its rim), and 200
// near-rigid perturbations of that placement (+-3 degrees, +-3% scale, +-4 px).
std::vector<BenchLink> make_bench_links(const cv::Mat& frame, int particles) {
  struct Box {
    int x, y, w, h;
  };
  const Box boxes[] = {
      {170, 90, 300, 300}, {110, 100, 40, 110}, {490, 100, 40, 110}, {100, 220, 40, 110}, {500, 220, 40, 110}};
  cv::RNG rng(7);
  std::vector<BenchLink> links;
  for (const Box& b : boxes) {
    BenchLink l;
    frame(cv::Rect(b.x, b.y, b.w, b.h)).copyTo(l.tmpl);
    l.alpha.create(b.h, b.w, CV_32F);
    const float cx = 0.5f * (b.w - 1), cy = 0.5f * (b.h - 1);
    for (int y = 0; y < b.h; ++y)
      for (int x = 0; x < b.w; ++x) {
        const float ex = (x - cx) / (0.5f * b.w), ey = (y - cy) / (0.5f * b.h);
        const float a = std::min(1.0f, std::max(0.0f, 4.0f * (1.0f - ex * ex - ey * ey)));
        l.alpha.at<float>(y, x) = a;
        if (a > 0.0f) {
          l.x.push_back(static_cast<float>(x));
          l.y.push_back(static_cast<float>(y));
          l.value.push_back(l.tmpl.at<float>(y, x));
          l.weight.push_back(a);
          l.alpha_sum += a;
        }
      }
    for (int k = 0; k < particles; ++k) {
      const double angle = rng.uniform(-3.0, 3.0) * CV_PI / 180.0, scale = 1.0 + rng.uniform(-0.03, 0.03);
      const double c = scale * std::cos(angle), s = scale * std::sin(angle);
      // Rotate and scale about the box centre, then move the box to its place plus a shift.
      const double tx = b.x + cx + rng.uniform(-4.0, 4.0) - (c * cx - s * cy);
      const double ty = b.y + cy + rng.uniform(-4.0, 4.0) - (s * cx + c * cy);
      l.poses.push_back({static_cast<float>(c), static_cast<float>(-s), static_cast<float>(s), static_cast<float>(c),
                         static_cast<float>(tx), static_cast<float>(ty)});
      l.warps.push_back((cv::Mat_<double>(2, 3) << c, -s, tx, s, c, ty));
    }
    links.push_back(std::move(l));
  }
  return links;
}

// Eq. 24's cost of one pose from OpenCV calls: the frame pulled back onto the box, the
// squared difference, weighted by alpha, summed. The scratch Mats keep their buffers
// from call to call, so OpenCV does not allocate in the loop either.
struct OpenCvScratch {
  cv::Mat patch, diff, sq, weighted;
};
double opencv_template_cost(const cv::Mat& frame, const BenchLink& l, const cv::Mat& warp, float outside_value,
                            OpenCvScratch& s) {
  cv::warpAffine(frame, s.patch, warp, l.tmpl.size(), cv::INTER_LINEAR | cv::WARP_INVERSE_MAP, cv::BORDER_CONSTANT,
                 cv::Scalar(outside_value));
  cv::subtract(l.tmpl, s.patch, s.diff);
  cv::multiply(s.diff, s.diff, s.sq);
  cv::multiply(s.sq, l.alpha, s.weighted);
  return cv::sum(s.weighted)[0] / l.alpha_sum;
}

struct TemplateCostFigures {
  double speedup = 0.0, hwy_ns_per_pose = 0.0, opencv_ns_per_pose = 0.0;
  double largest_difference = 0.0;  // between the two costs, relative to the mean cost
};

// template_costs vs the OpenCV composition on the same frame, templates and poses, both
// measured now on one core (run_bench sets OpenCV to one thread).
TemplateCostFigures template_cost_speedup() {
  const int w = 640, h = 480, particles = 200;
  static cv::Mat frame;
  cv::Mat noise(h, w, CV_32F);
  cv::RNG(11).fill(noise, cv::RNG::UNIFORM, 0.0, 255.0);
  cv::GaussianBlur(noise, frame, cv::Size(0, 0), 2.0);
  cv::normalize(frame, frame, 0.0, 255.0, cv::NORM_MINMAX);
  static std::vector<BenchLink> links;
  links = make_bench_links(frame, particles);
  const kernels::PlaneF plane{frame.ptr<float>(), w, h, static_cast<std::ptrdiff_t>(frame.step1())};
  constexpr float kOutside = 255.0f;
  static std::vector<float> costs(particles);
  static OpenCvScratch scratch;

  // The two must compute the same thing (up to OpenCV's 1/32-pixel interpolation).
  TemplateCostFigures f;
  double cost_sum = 0.0;
  std::size_t poses = 0;
  for (const BenchLink& l : links) {
    kernels::template_costs(l.support(), plane, l.poses.data(), l.poses.size(), kOutside, costs.data());
    for (std::size_t k = 0; k < l.poses.size(); ++k) {
      const double reference = opencv_template_cost(frame, l, l.warps[k], kOutside, scratch);
      f.largest_difference = std::max(f.largest_difference, std::fabs(reference - costs[k]));
      cost_sum += reference;
    }
    poses += l.poses.size();
  }
  f.largest_difference /= cost_sum / static_cast<double>(poses);

  benchmark::RegisterBenchmark("template_cost/hwy", [plane](benchmark::State& st) {
    for (auto _ : st) {
      for (const BenchLink& l : links)
        kernels::template_costs(l.support(), plane, l.poses.data(), l.poses.size(), kOutside, costs.data());
      benchmark::DoNotOptimize(costs.data());
      benchmark::ClobberMemory();
    }
  })->MinTime(0.3);
  benchmark::RegisterBenchmark("template_cost/opencv", [](benchmark::State& st) {
    for (auto _ : st) {
      for (const BenchLink& l : links)
        for (std::size_t k = 0; k < l.poses.size(); ++k)
          costs[k] = static_cast<float>(opencv_template_cost(frame, l, l.warps[k], kOutside, scratch));
      benchmark::DoNotOptimize(costs.data());
      benchmark::ClobberMemory();
    }
  })->MinTime(0.3);
  CollectingReporter rep;
  benchmark::RunSpecifiedBenchmarks(&rep);
  benchmark::ClearRegisteredBenchmarks();
  f.hwy_ns_per_pose = rep.ns.at("template_cost/hwy") / static_cast<double>(poses);
  f.opencv_ns_per_pose = rep.ns.at("template_cost/opencv") / static_cast<double>(poses);
  f.speedup = f.opencv_ns_per_pose / f.hwy_ns_per_pose;
  return f;
}

}  // namespace

int run_bench(int argc, char** argv) {
  const Args args(argc, argv, {}, {"json"});
  args.expect_positional(0, "");
  cv::setNumThreads(1);  // every figure is for one core
  int bargc = 1;
  char prog[] = "marionette-bench";
  char* bargv[] = {prog, nullptr};
  benchmark::Initialize(&bargc, bargv);

  const double speedup = convert_speedup();
  const double warp_speedup = warp_kernels_speedup();
  const TemplateCostFigures tc = template_cost_speedup();
  const AcquireFigures acq = bench_acquire();
  if (args.flag("json")) {
    nlohmann::ordered_json j;
    j["convert_speedup_vs_scalar"] = speedup;
    j["warp_kernels_speedup_vs_scalar"] = warp_speedup;
    j["kernel_speedup_vs_opencv"] = tc.speedup;
    j["acquire_s"] = acq.seconds;
    j["acquire_peak_mib"] = acq.peak_mib;
    if (acq.tracked > 0) {
      j["track_fps"] = acq.track_fps;
      j["track_p99_ms"] = acq.track_p99_ms;
      if (acq.allocs_per_frame >= 0) j["allocs_per_frame"] = acq.allocs_per_frame;
    }
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("convert_speedup_vs_scalar  %.2f x  (Highway vs scalar reference, 640x480 YUYV/NV12/BGR24)\n", speedup);
    std::printf("warp_kernels_speedup_vs_scalar %.2f x  (E-step row, Huber cost, Gauss-Newton sums, mean field)\n",
                warp_speedup);
    std::printf(
        "kernel_speedup_vs_opencv   %.2f x  (template cost, 5 links x 200 poses, 640x480: %.1f vs %.1f us a pose; "
        "costs agree to %.1e of the mean)\n",
        tc.speedup, 1e-3 * tc.hwy_ns_per_pose, 1e-3 * tc.opencv_ns_per_pose, tc.largest_difference);
    std::printf("acquire_s                  %.2f s  (upper-body, 60 frames 640x480, one thread; %d joints)\n",
                acq.seconds, acq.joints);
    std::printf("acquire_peak_mib           %.1f MiB (rise of peak RSS during acquisition)\n", acq.peak_mib);
    if (acq.tracked > 0) {
      // The yardstick: MediaPipe Pose needs about 24 ms a frame at 640x480 on this kind of machine.
      std::printf(
          "track_fps                  %.0f frames/s (the acquired model, %d frames, one thread; %.1fx "
          "MediaPipe Pose's ~24 ms)\n",
          acq.track_fps, acq.tracked, acq.track_fps * 0.024);
      std::printf("track_p99_ms               %.2f ms\n", acq.track_p99_ms);
      if (acq.allocs_per_frame >= 0)
        std::printf("allocs_per_frame           %.2f (operator new calls a tracked frame)\n", acq.allocs_per_frame);
    }
  }
  return 0;
}

}  // namespace mn::tools
