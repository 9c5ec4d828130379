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
  for (const char* key :
       {"convert_speedup_vs_scalar", "warp_kernels_speedup_vs_scalar", "acquire_s", "acquire_peak_mib"}) {
    ASSERT_TRUE(j.contains(key)) << key;
    const double v = j[key].get<double>();
    EXPECT_TRUE(std::isfinite(v) && v > 0.0) << key << " = " << v;
  }
  // Keys of later stages stay absent until they are measured.
  EXPECT_FALSE(j.contains("track_fps"));
}

}  // namespace
}  // namespace mn::testing
