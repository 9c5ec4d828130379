// SPDX-License-Identifier: Apache-2.0
// kill -9 during real saves: a child process saves two models by turns as fast as it
// can, and is killed at a random moment (seeded), many times; after every kill the
// model loads, and is one of the two whole.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <random>
#include <thread>

#include "test_files.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

constexpr int kKills = 50;

/// The child's whole life: saves a and b by turns until killed.
[[noreturn]] void SaveForever(const std::string& path, const ModelBundle& a, const ModelBundle& b) {
  for (unsigned i = 0;; ++i) {
    const ModelBundle& m = i % 2 ? b : a;
    if (save_model_bundle(path, m.model, m.textures, nullptr) != Status::kOk) _exit(3);
  }
}

TEST(BundleSaveKill, KilledSavesNeverTearTheModel) {
  const fs::path dir = testing::ScratchDir();
  const std::string path = (dir / "model.json").string();
  const ModelBundle a = testing::SmallModel(6, 1), b = testing::SmallModel(4, 2);
  ASSERT_EQ(save_model_bundle(path, a.model, a.textures, nullptr), Status::kOk);
  std::mt19937 rng(23);
  int torn = 0, left_files = 0, saw_a = 0, saw_b = 0;
  for (int kill = 0; kill < kKills; ++kill) {
    const pid_t pid = fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) SaveForever(path, a, b);
    std::this_thread::sleep_for(std::chrono::microseconds(2000 + rng() % 200000));
    ASSERT_EQ(::kill(pid, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFSIGNALED(status)) << "the child stopped by itself: " << status;
    // More files than one model's: the kill landed inside a save.
    left_files += testing::Listing(dir).size() > 1 + std::max(a.textures.size(), b.textures.size()) ? 1 : 0;
    ModelBundle now;
    std::string err;
    const bool loads = load_model_bundle(path, &now, &err) == Status::kOk;
    const bool is_a = loads && testing::SameModel(now, a), is_b = loads && testing::SameModel(now, b);
    EXPECT_TRUE(is_a || is_b) << "kill " << kill << ": " << err;
    torn += !(is_a || is_b);
    saw_a += is_a;
    saw_b += is_b;
  }
  std::cout << "[ figure ] torn saves: " << torn << " in " << kKills << " kills (model a " << saw_a << ", b " << saw_b
            << ", kills that left a save's files behind " << left_files << ")\n";
  EXPECT_EQ(torn, 0);
  EXPECT_GT(saw_a, 0);
  EXPECT_GT(saw_b, 0);
  // One more save cleans what the kills left.
  ASSERT_EQ(save_model_bundle(path, a.model, a.textures, nullptr), Status::kOk);
  EXPECT_EQ(testing::Listing(dir).size(), 1 + a.textures.size());
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mn
