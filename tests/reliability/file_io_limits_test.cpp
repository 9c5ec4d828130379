// SPDX-License-Identifier: Apache-2.0
// read_regular_file against what a careless or hostile system puts behind a name: a
// character device that never ends, a FIFO with no writer, a directory, /proc files
// that lie about their size, a 2 GiB sparse file, a symbolic link.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>

#include "core/file_io.h"
#include "test_files.h"

namespace mn {
namespace {

namespace fs = std::filesystem;

constexpr ReadLimits kCap{1 << 20, true};

/// The error read_regular_file gives for `path`, which it must refuse.
std::string Refusal(const std::string& path, ReadLimits limits = kCap) {
  std::vector<std::uint8_t> bytes{7};
  std::string err;
  EXPECT_EQ(read_regular_file(path, limits, &bytes, &err), Status::kIoError) << path;
  EXPECT_EQ(bytes.size(), 1u) << "nothing written on failure";
  std::cout << "[ figure ] " << err << "\n";
  return err;
}

TEST(FileIoLimits, RefusesDevicesFifosAndDirectoriesByName) {
  EXPECT_NE(Refusal("/dev/zero").find("is a character device, not a regular file"), std::string::npos);
  const fs::path dir = testing::ScratchDir();
  EXPECT_NE(Refusal(dir.string()).find("is a directory, not a regular file"), std::string::npos);
  const std::string fifo = (dir / "fifo").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(Refusal(fifo).find("is a FIFO, not a regular file"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1)) << "a FIFO with no writer blocked";
  fs::remove_all(dir);
}

TEST(FileIoLimits, RefusesFilesAboveTheCapUnread) {
  const fs::path dir = testing::ScratchDir();
  const std::string sparse = (dir / "sparse").string();
  const int fd = ::open(sparse.c_str(), O_WRONLY | O_CREAT, 0644);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::ftruncate(fd, off_t{2} << 30), 0);
  ::close(fd);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(Refusal(sparse).find("is 2147483648 bytes, more than the limit of 1048576 bytes"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(1));
  // One byte over and exactly at the cap.
  testing::WriteAll(dir / "over", std::vector<std::uint8_t>((1 << 20) + 1, 'x'));
  Refusal((dir / "over").string());
  testing::WriteAll(dir / "at", std::vector<std::uint8_t>(1 << 20, 'x'));
  std::string text, err;
  EXPECT_EQ(read_regular_file((dir / "at").string(), kCap, &text, &err), Status::kOk) << err;
  EXPECT_EQ(text.size(), std::size_t{1} << 20);
  fs::remove_all(dir);
}

TEST(FileIoLimits, ProcFilesThatLieAboutTheirSizeAreBoundedToo) {
  // /proc/self/mem is "regular" and 0 bytes long, and cannot be read from offset 0.
  EXPECT_NE(Refusal("/proc/self/mem").find("read failed"), std::string::npos);
  // /proc/self/maps says 0 bytes and holds more than a tiny cap.
  EXPECT_NE(Refusal("/proc/self/maps", {16, true}).find("holds more than the limit of 16 bytes"), std::string::npos);
}

TEST(FileIoLimits, RefusesASymbolicLinkWhenAskedTo) {
  const fs::path dir = testing::ScratchDir();
  testing::WriteAll(dir / "real", {1, 2, 3});
  fs::create_symlink(dir / "real", dir / "link");
  EXPECT_NE(Refusal((dir / "link").string(), {1 << 20, false}).find("is a symbolic link"), std::string::npos);
  std::vector<std::uint8_t> bytes;
  EXPECT_EQ(read_regular_file((dir / "link").string(), kCap, &bytes, nullptr), Status::kOk);
  EXPECT_EQ(bytes.size(), 3u);
  fs::remove_all(dir);
}

TEST(FileIoLimits, WriteNewFileNeverReplacesAFile) {
  const fs::path dir = testing::ScratchDir();
  testing::WriteAll(dir / "there", {1});
  std::string err;
  EXPECT_EQ(write_new_file((dir / "there").string(), "ab", 2, &err), Status::kIoError);
  EXPECT_EQ(testing::ReadAll(dir / "there").size(), 1u) << err;
  EXPECT_EQ(write_new_file((dir / "new").string(), "ab", 2, &err), Status::kOk) << err;
  EXPECT_EQ(testing::ReadAll(dir / "new").size(), 2u);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace mn
