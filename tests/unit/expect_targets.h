// SPDX-License-Identifier: Apache-2.0
// The Highway targets a test run must have exercised, named in MN_EXPECT_HWY_TARGETS
// (space-separated, as hwy::TargetName spells them: "NEON SVE SVE2"). The arm64 tests
// under qemu set it (tools/test-aarch64.sh), so that a CPU model or a build without one of
// those targets fails rather than quietly testing fewer. Unset: no expectation.
// Also: the targets without fused multiply-adds, and the check that the others agree
// bit for bit.
#pragma once

#include <gtest/gtest.h>
#include <hwy/targets.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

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

// The Highway targets that multiply and add apart: their results are held only to a
// kernel's reference, not to the other targets' bits.
inline std::int64_t unfused_targets() {
  std::int64_t unfused = HWY_SSSE3 | HWY_SSE4 | HWY_EMU128 | HWY_SCALAR | HWY_WASM | HWY_WASM_EMU256;
#ifdef HWY_SSE2  // a target of Highway 1.1 and later
  unfused |= HWY_SSE2;
#endif
#if HWY_ARCH_ARM_V7
  unfused |= HWY_NEON;
#endif
  return unfused;
}

// Runs outputs(target), a kernel's results as raw bits, on every target with fused
// multiply-adds this CPU runs, and expects each to give the first one's bits exactly.
// Prints and records the targets compared; leaves the targets as it found them.
template <class Outputs>
void expect_same_bits_on_fma_targets(const Outputs& outputs) {
  std::vector<std::uint64_t> first;
  std::string first_name, compared;
  for (std::int64_t t : hwy::SupportedAndGeneratedTargets()) {
    if (t & unfused_targets()) continue;
    hwy::SetSupportedTargetsForTest(t);
    const std::vector<std::uint64_t> out = outputs(t);
    compared += std::string(" ") + hwy::TargetName(t);
    if (first_name.empty()) {
      first = out;
      first_name = hwy::TargetName(t);
      continue;
    }
    EXPECT_EQ(out.size(), first.size()) << hwy::TargetName(t) << " vs " << first_name;
    for (std::size_t i = 0; i < out.size() && i < first.size(); ++i)
      if (out[i] != first[i]) {
        ADD_FAILURE() << hwy::TargetName(t) << " vs " << first_name << " at output " << i;
        break;
      }
  }
  hwy::SetSupportedTargetsForTest(0);
  std::printf("[ targets  ] compared bit for bit:%s\n", compared.c_str());
  ::testing::Test::RecordProperty("compared", compared);
}

}  // namespace mn::test
