// SPDX-License-Identifier: Apache-2.0
// The bench subcommand. Keys are only printed for what this build measures; absent
// keys mean "not measured yet", never a made-up value (DESIGN.md).
//   convert_speedup_vs_scalar  Highway frame conversion vs its scalar reference (Google
//                              Benchmark, 640x480 YUYV / NV12 / BGR24, geometric mean)
//   warp_kernels_speedup_vs_scalar
//                              the motion-estimation kernels (E-step residual row, Huber
//                              cost, Gauss-Newton sums, mean-field sweep) in Highway vs
//                              their scalar references, 640x480 frame, geometric mean
//   acquire_s                  wall time of acquire_model on the upper-body window
//                              (60 frames, 640x480, N_F = 4), one thread
//   acquire_peak_mib           how far that raised the process's peak resident memory
//                              (the 60 input frames it is given are not included)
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
#include <stdexcept>
#include <vector>

#include "acquire/acquire.h"
#include "acquire/acquire_command.h"
#include "common/args.h"
#include "common/progress.h"
#include "core/pixel_format.h"
#include "kernels/warp_kernels.h"
#include "synth/synth_command.h"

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
};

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
  const auto t0 = std::chrono::steady_clock::now();
  const acquire::AcquireResult r = acquire::acquire_model(window, acquire::AcquireOptions{});
  AcquireFigures f;
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  f.peak_mib = peak_rss_mib() - before;
  f.joints = static_cast<int>(r.model.joints.size());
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
  const AcquireFigures acq = bench_acquire();
  if (args.flag("json")) {
    nlohmann::ordered_json j;
    j["convert_speedup_vs_scalar"] = speedup;
    j["warp_kernels_speedup_vs_scalar"] = warp_speedup;
    j["acquire_s"] = acq.seconds;
    j["acquire_peak_mib"] = acq.peak_mib;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("convert_speedup_vs_scalar  %.2f x  (Highway vs scalar reference, 640x480 YUYV/NV12/BGR24)\n", speedup);
    std::printf("warp_kernels_speedup_vs_scalar %.2f x  (E-step row, Huber cost, Gauss-Newton sums, mean field)\n",
                warp_speedup);
    std::printf("acquire_s                  %.2f s  (upper-body, 60 frames 640x480, one thread; %d joints)\n",
                acq.seconds, acq.joints);
    std::printf("acquire_peak_mib           %.1f MiB (rise of peak RSS during acquisition)\n", acq.peak_mib);
  }
  return 0;
}

}  // namespace mn::tools
