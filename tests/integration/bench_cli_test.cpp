// SPDX-License-Identifier: Apache-2.0
// `marionette bench --json` prints one object whose keys are figures measured in the run
// (positive and finite), and nothing else on stdout. No timing is asserted here: speed
// goals are read off the benchmark, not enforced by a timed test.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_runner.h"

namespace mn::testing {
namespace {

TEST(BenchCli, JsonHoldsMeasuredFiguresOnly) {
  const RunResult r = run_marionette({"bench", "--json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);  // throws if anything else was printed
  for (const char* key : {"convert_speedup_vs_scalar", "warp_kernels_speedup_vs_scalar", "kernel_speedup_vs_opencv",
                          "acquire_s", "acquire_peak_mib", "track_fps", "track_p99_ms"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    const double v = j[key].get<double>();
    EXPECT_TRUE(std::isfinite(v) && v > 0.0) << key << " = " << v;
  }
  // The tracker's frame loop allocates nothing: the bench's own count says so too.
  ASSERT_TRUE(j.contains("allocs_per_frame"));
  EXPECT_EQ(j["allocs_per_frame"].get<double>(), 0.0);
  // Keys of later stages stay absent until they are measured.
  for (const auto& [key, value] : j.items())
    EXPECT_TRUE(key == "convert_speedup_vs_scalar" || key == "warp_kernels_speedup_vs_scalar" ||
                key == "kernel_speedup_vs_opencv" || key == "acquire_s" || key == "acquire_peak_mib" ||
                key == "track_fps" || key == "track_p99_ms" || key == "allocs_per_frame")
        << "unexpected key " << key;
}

}  // namespace
}  // namespace mn::testing
