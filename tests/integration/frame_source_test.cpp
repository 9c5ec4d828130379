// SPDX-License-Identifier: Apache-2.0
// Recorded input: sorted frames, and clear errors for an empty directory, an
// unreadable frame and frames of different sizes.
#include "common/frame_source.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <opencv2/imgcodecs.hpp>

#include "cli_runner.h"

namespace mn::tools {
namespace {
using mn::testing::TempDir;

void WriteFrame(const std::string& path, int w, int h, int value) {
  cv::imwrite(path, cv::Mat(h, w, CV_8UC3, cv::Scalar(value, value, value)));
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(FrameSource, ReadsADirectoryInSortedOrder) {
  TempDir d("frames");
  WriteFrame(d / "0002.png", 8, 6, 30);
  WriteFrame(d / "0000.png", 8, 6, 10);
  WriteFrame(d / "0001.jpg", 8, 6, 20);
  std::ofstream(d / "notes.txt") << "not a frame";
  auto src = FrameSource::open(d.path());
  EXPECT_EQ(src->count(), 3);
  cv::Mat m;
  for (int want : {10, 20, 30}) {
    ASSERT_TRUE(src->next(&m));
    EXPECT_NEAR(m.at<cv::Vec3b>(0, 0)[0], want, 2);
    EXPECT_EQ(m.type(), CV_8UC3);
  }
  EXPECT_EQ(src->index(), 2);
  EXPECT_FALSE(src->next(&m));
}

TEST(FrameSource, FindsTheFramesFolderOfAGeneratedSequence) {
  TempDir d("seq");
  std::filesystem::create_directory(d / "frames");
  WriteFrame(d / "frames/0000.png", 4, 4, 0);
  EXPECT_EQ(FrameSource::open(d.path())->count(), 1);
}

TEST(FrameSource, EmptyDirectoryIsAClearError) {
  TempDir d("empty");
  const std::string e = ErrorOf([&] { FrameSource::open(d.path()); });
  EXPECT_NE(e.find(d.path()), std::string::npos) << e;
  EXPECT_NE(e.find("no *.png or *.jpg frames"), std::string::npos) << e;
}

TEST(FrameSource, UnreadableFrameIsNamed) {
  TempDir d("bad");
  WriteFrame(d / "0000.png", 8, 6, 0);
  std::ofstream(d / "0001.png") << "\x89PNG but truncated";
  auto src = FrameSource::open(d.path());
  cv::Mat m;
  ASSERT_TRUE(src->next(&m));
  const std::string e = ErrorOf([&] { src->next(&m); });
  EXPECT_NE(e.find("0001.png: cannot decode image"), std::string::npos) << e;
}

TEST(FrameSource, FrameOfAnotherSizeIsNamed) {
  TempDir d("size");
  WriteFrame(d / "0000.png", 8, 6, 0);
  WriteFrame(d / "0001.png", 9, 6, 0);
  auto src = FrameSource::open(d.path());
  cv::Mat m;
  ASSERT_TRUE(src->next(&m));
  const std::string e = ErrorOf([&] { src->next(&m); });
  EXPECT_NE(e.find("0001.png: frame is 9x6 but the first frame is 8x6"), std::string::npos) << e;
}

TEST(FrameSource, MissingPathAndNonVideoFile) {
  EXPECT_NE(ErrorOf([] { FrameSource::open("/no/such/input"); }).find("no such file"), std::string::npos);
  TempDir d("nv");
  std::ofstream(d / "clip.mp4") << "not a video";
  EXPECT_NE(ErrorOf([&] { FrameSource::open(d / "clip.mp4"); }).find("clip.mp4"), std::string::npos);
}

}  // namespace
}  // namespace mn::tools
