// SPDX-License-Identifier: Apache-2.0
// save_model_bundle stopped after each of its steps, in turn, through the fault hook:
// as a crash (every file left as it is) and as a failure (the save's own clean-up).
// After each stop the model loads whole, old or new; a failure before the rename
// leaves the folder exactly as it was; the next save leaves nothing stale behind.
#include <gtest/gtest.h>

#include "test_files.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

struct HookState {
  int stop_at = -1;  // the call to stop at; -1 never
  int calls = 0;
  bool committed = false;  // the rename happened before the stop
  SaveFault fault = SaveFault::kCrash;
};

SaveFault Hook(SaveStep step, std::size_t, void* user) {
  auto* h = static_cast<HookState*>(user);
  if (step == SaveStep::kModelRenamed) h->committed = true;
  return h->calls++ == h->stop_at ? h->fault : SaveFault::kNone;
}

class BundleSaveFaults : public ::testing::TestWithParam<SaveFault> {
 protected:
  void SetUp() override {
    dir = testing::ScratchDir();
    path = (dir / "model.json").string();
  }
  void TearDown() override {
    set_save_fault_hook(nullptr, nullptr);
    fs::remove_all(dir);
  }
  Status Save(const ModelBundle& b) { return save_model_bundle(path, b.model, b.textures, &err); }
  ModelBundle Load() {
    ModelBundle b;
    EXPECT_EQ(load_model_bundle(path, &b, &err), Status::kOk) << err;
    return b;
  }
  fs::path dir;
  std::string path, err;
  ModelBundle old_model = testing::SmallModel(3, 1), new_model = testing::SmallModel(4, 2);
};

TEST_P(BundleSaveFaults, EveryStepLeavesOneModelWhole) {
  // How many steps a save over an older model has (textures, syncs, clean-up).
  HookState count;
  set_save_fault_hook(Hook, &count);
  ASSERT_EQ(Save(old_model), Status::kOk) << err;
  count.calls = 0;
  ASSERT_EQ(Save(new_model), Status::kOk) << err;
  const int steps = count.calls;  // four textures, three syncs and renames, three old files removed
  ASSERT_EQ(steps, 4 + 4 + 3);
  int whole_old = 0, whole_new = 0;
  for (int k = 0; k < steps; ++k) {
    SCOPED_TRACE("stopped after step " + std::to_string(k));
    fs::remove_all(dir);
    fs::create_directories(dir);
    set_save_fault_hook(nullptr, nullptr);
    ASSERT_EQ(Save(old_model), Status::kOk) << err;
    const auto before = testing::Listing(dir);
    HookState h;
    h.stop_at = k;
    h.fault = GetParam();
    set_save_fault_hook(Hook, &h);
    const Status s = Save(new_model);
    set_save_fault_hook(nullptr, nullptr);
    const ModelBundle now = Load();
    const bool is_old = testing::SameModel(now, old_model), is_new = testing::SameModel(now, new_model);
    EXPECT_TRUE(is_old || is_new);
    EXPECT_EQ(is_new, h.committed);
    whole_old += is_old;
    whole_new += is_new;
    EXPECT_EQ(s, Status::kIoError);
    if (GetParam() == SaveFault::kFail && !h.committed) {
      EXPECT_EQ(testing::Listing(dir), before) << "a failed save touched the folder";
    }
    // The next save cleans whatever the stopped one left.
    ASSERT_EQ(Save(old_model), Status::kOk) << err;
    EXPECT_TRUE(testing::SameModel(Load(), old_model));
    EXPECT_EQ(testing::Listing(dir).size(), 1 + old_model.textures.size()) << "stale files left";
  }
  std::cout << "[ figure ] " << steps << " steps stopped: old model whole " << whole_old << ", new model whole "
            << whole_new << ", torn 0\n";
}

INSTANTIATE_TEST_SUITE_P(CrashOrFailure, BundleSaveFaults, ::testing::Values(SaveFault::kCrash, SaveFault::kFail));

}  // namespace
}  // namespace mn
