// SPDX-License-Identifier: Apache-2.0
// The Highway targets a test run must have exercised, named in MN_EXPECT_HWY_TARGETS
// (space-separated, as hwy::TargetName spells them: "NEON SVE SVE2"). The arm64 tests
// under qemu set it (tools/test-aarch64.sh), so that a CPU model or a build without one of
// those targets fails rather than quietly testing fewer. Unset: no expectation.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <sstream>
#include <string>

namespace mn::test {

// `exercised`: the targets run, each preceded by a space (" NEON SVE").
inline void expect_exercised_targets(const std::string& exercised) {
  const char* want = std::getenv("MN_EXPECT_HWY_TARGETS");
  if (want == nullptr) return;
  const std::string have = exercised + " ";
  std::istringstream words(want);
  for (std::string w; words >> w;) {
    EXPECT_NE(have.find(" " + w + " "), std::string::npos) << w << " not exercised; exercised:" << exercised;
  }
}

}  // namespace mn::test
