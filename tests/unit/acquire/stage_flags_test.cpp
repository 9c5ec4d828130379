// SPDX-License-Identifier: Apache-2.0
// Each stage that can be switched off is switched off by its own `enabled` flag and by
// nothing else (acquire.cpp, kStages): with the flag cleared that stage alone is missing
// from the stages that ran, up to the point where the result may differ.
#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <string>
#include <vector>

#include "acquire/acquire.h"
#include "turning_disc.h"

namespace mn::acquire {
namespace {

struct Switch {
  const char* stage;
  std::function<void(AcquireOptions*)> off;
};

const Switch kSwitches[] = {
    {"split links", [](AcquireOptions* o) { o->split.enabled = false; }},
    {"refine supports", [](AcquireOptions* o) { o->refine.enabled = false; }},
    {"merge explained", [](AcquireOptions* o) { o->merge_explained.enabled = false; }},
    {"hinge split", [](AcquireOptions* o) { o->hinges.enabled = false; }},
    {"drop limbs", [](AcquireOptions* o) { o->drop_limbs.enabled = false; }},
    {"rewalk motions", [](AcquireOptions* o) { o->rewalk.enabled = false; }},
    {"similarity joints", [](AcquireOptions* o) { o->similarity_joints.enabled = false; }},
    {"pinned joints", [](AcquireOptions* o) { o->pinned_joints.enabled = false; }},
    {"adopt orphans", [](AcquireOptions* o) { o->adopt_orphans.enabled = false; }},
};

std::vector<std::string> Before(const std::vector<std::string>& stages, const std::string& name) {
  return {stages.begin(), std::find(stages.begin(), stages.end(), name)};
}

TEST(StageFlags, EachFlagSwitchesOffItsOwnStageAlone) {
  const FrameWindow w = TurningDisc();
  const AcquireResult all = acquire_model(w, AcquireOptions{});
  ASSERT_GE(all.stages.size(), 10u) << "the window must get past the link stages: " << all.reason;
  EXPECT_EQ(all.stages.front(), "check window");
  int covered = 0;
  for (const Switch& s : kSwitches) {
    const bool ran = std::find(all.stages.begin(), all.stages.end(), s.stage) != all.stages.end();
    if (!ran) continue;  // acquisition stopped before it on this window
    ++covered;
    AcquireOptions o;
    s.off(&o);
    const AcquireResult r = acquire_model(w, o);
    EXPECT_EQ(std::count(r.stages.begin(), r.stages.end(), s.stage), 0) << s.stage << " ran while switched off";
    // Every stage before it ran as with the defaults; the next one ran too, since a
    // switched-off stage is skipped, not a stop.
    const std::vector<std::string> before_it = Before(all.stages, s.stage);
    const std::size_t before = before_it.size();
    ASSERT_GE(r.stages.size(), before) << s.stage;
    EXPECT_EQ(std::vector<std::string>(r.stages.begin(), r.stages.begin() + before), before_it) << s.stage;
    const auto at = std::find(all.stages.begin(), all.stages.end(), s.stage);
    if (at + 1 != all.stages.end()) {
      ASSERT_GT(r.stages.size(), before) << s.stage << " switched off stopped acquisition";
      EXPECT_EQ(r.stages[before], *(at + 1)) << s.stage;
    }
  }
  EXPECT_GE(covered, 5) << "too few switchable stages reached on this window to test";
}

}  // namespace
}  // namespace mn::acquire
