// SPDX-License-Identifier: Apache-2.0
// The public header alone: status strings and version identity.
#include <marionette/marionette.h>

#include <gtest/gtest.h>

#include <cstring>
#include <set>
#include <string>

TEST(Api, EveryStatusHasADistinctName) {
  std::set<std::string> names;
  for (int s = 0; s < MN_STATUS_COUNT; ++s) {
    const char* n = mn_status_str(static_cast<mn_status>(s));
    ASSERT_NE(n, nullptr);
    EXPECT_STRNE(n, "unknown status") << s;
    names.insert(n);
  }
  EXPECT_EQ(names.size(), static_cast<std::size_t>(MN_STATUS_COUNT));
  EXPECT_STREQ(mn_status_str(MN_OK), "ok");
  EXPECT_STREQ(mn_status_str(MN_ERROR_TRUNCATED_FRAME), "truncated frame");
}

TEST(Api, OutOfRangeStatusIsUnknownNotACrash) {
  EXPECT_STREQ(mn_status_str(MN_STATUS_COUNT), "unknown status");
  EXPECT_STREQ(mn_status_str(static_cast<mn_status>(-1)), "unknown status");
  EXPECT_STREQ(mn_status_str(static_cast<mn_status>(1000)), "unknown status");
}

TEST(Api, VersionMatchesTheHeaders) {
  int api = 0;
  EXPECT_STREQ(mn_version(&api), MN_VERSION_STRING);
  EXPECT_EQ(api, MN_API_VERSION);
  EXPECT_STREQ(mn_version(nullptr), MN_VERSION_STRING);
}

// ---------------------------------------------------------------- the tracker handle

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

namespace {

constexpr int kW = 64, kH = 48;

mn_config SmallConfig() {
  mn_config c;
  mn_config_init(&c);
  c.width = kW;
  c.height = kH;
  c.window_frames = 12;
  c.ring_frames = 8;
  c.message_queue_bytes = 64 * 1024;
  return c;
}

mn_frame Grey(const std::vector<uint8_t>& px, int64_t seq) {
  mn_frame f{};
  f.struct_size = sizeof f;
  f.format = MN_PIXEL_GREY;
  f.data = px.data();
  f.size_bytes = px.size();
  f.width = kW;
  f.height = kH;
  f.stride_bytes = kW;
  f.sequence = seq;
  f.timestamp_us = seq * 33333;
  return f;
}

std::vector<std::string> Drain(mn_tracker* t) {
  std::vector<std::string> out;
  char buf[8192];
  size_t n = 0;
  while (mn_tracker_next_message(t, buf, sizeof buf, &n) == MN_OK) out.emplace_back(buf, n);
  return out;
}

struct Tracker {
  mn_tracker* t = nullptr;
  explicit Tracker(const mn_config& c) { EXPECT_EQ(mn_tracker_create(&c, nullptr, 0, &t), MN_OK); }
  ~Tracker() { mn_tracker_destroy(t); }
};

std::string TempDir(const char* name) {
  const std::string d =
      (std::filesystem::temp_directory_path() / ("mn_api_" + std::to_string(getpid()) + "_" + name)).string();
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

}  // namespace

TEST(ApiTracker, ConfigIsCheckedBeforeAnythingIsAllocated) {
  size_t bytes = 0;
  mn_config c = SmallConfig();
  ASSERT_EQ(mn_memory_required(&c, &bytes), MN_OK);
  EXPECT_GT(bytes, static_cast<size_t>(kW * kH * (12 + 8))) << "the window's and the ring's frames are in the arena";
  mn_config bad = c;
  bad.width = 0;
  EXPECT_EQ(mn_memory_required(&bad, &bytes), MN_ERROR_INVALID_ARGUMENT);
  bad = c;
  bad.width = 63;  // 4:2:x formats need even sizes
  EXPECT_EQ(mn_memory_required(&bad, &bytes), MN_ERROR_INVALID_ARGUMENT);
  bad = c;
  bad.api_version = MN_API_VERSION + 1;
  EXPECT_EQ(mn_memory_required(&bad, &bytes), MN_ERROR_VERSION_MISMATCH);
  bad = c;
  bad.struct_size = 8;
  EXPECT_EQ(mn_memory_required(&bad, &bytes), MN_ERROR_VERSION_MISMATCH);
  EXPECT_EQ(mn_memory_required(nullptr, &bytes), MN_ERROR_INVALID_ARGUMENT);
  mn_tracker* t = reinterpret_cast<mn_tracker*>(1);
  EXPECT_EQ(mn_tracker_create(&bad, nullptr, 0, &t), MN_ERROR_VERSION_MISMATCH);
  EXPECT_EQ(t, nullptr) << "*out is NULL on failure";
}

// The kiosk board's budget is 48 MiB for the arena and the code. At 640x480 with the
// defaults the arena holds the calibration window in gray with one colour frame, the
// ring, the frame being pushed and the message queue; it must not grow past the bound.
TEST(ApiTracker, TheDefaultArenaAt640x480StaysWithinTheKioskBudget) {
  mn_config c;
  mn_config_init(&c);
  c.width = 640;
  c.height = 480;
  size_t bytes = 0;
  ASSERT_EQ(mn_memory_required(&c, &bytes), MN_OK);
  EXPECT_LE(bytes, static_cast<size_t>(47.5 * 1048576)) << bytes / 1048576.0 << " MiB";
}

TEST(ApiTracker, RunsInTheCallersArenaAndRefusesOneTooSmall) {
  mn_config c = SmallConfig();
  size_t bytes = 0;
  ASSERT_EQ(mn_memory_required(&c, &bytes), MN_OK);
  std::vector<unsigned char> arena(bytes);
  mn_tracker* t = nullptr;
  EXPECT_EQ(mn_tracker_create(&c, arena.data(), bytes / 2, &t), MN_ERROR_OUT_OF_MEMORY);
  EXPECT_EQ(t, nullptr);
  ASSERT_EQ(mn_tracker_create(&c, arena.data(), bytes, &t), MN_OK);
  mn_status_info st{};
  st.struct_size = sizeof st;
  ASSERT_EQ(mn_tracker_status(t, &st), MN_OK);
  EXPECT_EQ(st.arena_bytes, bytes);
  EXPECT_LE(st.arena_used, bytes);
  EXPECT_GT(st.arena_used, bytes / 2) << "the frame memory is carved at create";
  const std::vector<uint8_t> px(kW * kH, 90);
  for (int f = 0; f < 5; ++f) {
    const mn_frame frame = Grey(px, f);
    EXPECT_EQ(mn_tracker_push_frame(t, &frame), MN_OK);
  }
  mn_tracker_destroy(t);
}

TEST(ApiTracker, RefusesFramesItCannotTakeWithTheirOwnStatusAndGoesOn) {
  Tracker tr(SmallConfig());
  const std::vector<uint8_t> px(kW * kH * 3, 90);
  mn_frame f = Grey(px, 0);
  ASSERT_EQ(mn_tracker_push_frame(tr.t, &f), MN_OK);
  f = Grey(px, 1);
  f.size_bytes = kW * 10;  // a short read from the camera
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_ERROR_TRUNCATED_FRAME);
  f = Grey(px, 1);
  f.width = kW / 2;
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_ERROR_SIZE_MISMATCH);
  f = Grey(px, 1);
  f.format = static_cast<mn_pixel_format>(42);
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_ERROR_UNSUPPORTED_FORMAT);
  f = Grey(px, 1);
  f.format = MN_PIXEL_MJPEG;  // 90s are no JPEG
  const mn_status mjpeg = mn_tracker_push_frame(tr.t, &f);
  EXPECT_TRUE(mjpeg == MN_ERROR_CORRUPT_DATA || mjpeg == MN_ERROR_TRUNCATED_FRAME) << mn_status_str(mjpeg);
  f = Grey(px, 1);
  f.data = nullptr;
  EXPECT_NE(mn_tracker_push_frame(tr.t, &f), MN_OK);
  f = Grey(px, 1);
  f.struct_size = 4;
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_ERROR_VERSION_MISMATCH);
  EXPECT_EQ(mn_tracker_push_frame(tr.t, nullptr), MN_ERROR_INVALID_ARGUMENT);
  f = Grey(px, 1);
  EXPECT_EQ(mn_tracker_push_frame(nullptr, &f), MN_ERROR_INVALID_ARGUMENT);
  // Every format the header names is taken, with its own layout.
  int64_t seq = 2;
  for (mn_pixel_format fmt : {MN_PIXEL_GREY, MN_PIXEL_YUYV, MN_PIXEL_NV12, MN_PIXEL_RGB24, MN_PIXEL_BGR24}) {
    f = Grey(px, seq++);
    f.format = fmt;
    f.stride_bytes = fmt == MN_PIXEL_YUYV ? 2 * kW : (fmt == MN_PIXEL_RGB24 || fmt == MN_PIXEL_BGR24) ? 3 * kW : kW;
    EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_OK) << fmt;
  }
  mn_status_info st{};
  st.struct_size = sizeof st;
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_EQ(st.frames_pushed, 6);
  EXPECT_GE(st.frames_rejected, 5);
  EXPECT_EQ(st.frames_dropped, 0) << "refused frames were seen, not dropped";
  f = Grey(px, 3);  // a sequence that goes back
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &f), MN_ERROR_INVALID_ARGUMENT);
  EXPECT_EQ(st.state, MN_STATE_CALIBRATING);
}

TEST(ApiTracker, QueuesMessagesInOrderForPollingAndSaysWhenABufferIsTooSmall) {
  Tracker tr(SmallConfig());
  const std::vector<uint8_t> px(kW * kH, 90);
  for (int f = 0; f < 10; ++f) {
    const mn_frame frame = Grey(px, f);
    ASSERT_EQ(mn_tracker_push_frame(tr.t, &frame), MN_OK);
  }
  char small[8];
  size_t n = 0;
  ASSERT_EQ(mn_tracker_next_message(tr.t, small, sizeof small, &n), MN_ERROR_BUFFER_TOO_SMALL);
  EXPECT_GT(n, sizeof small) << "the length needed";
  const std::vector<std::string> lines = Drain(tr.t);
  ASSERT_GE(lines.size(), 2u);
  EXPECT_EQ(lines[0].rfind("{\"type\":\"hello\"", 0), 0u) << "the message is still first: " << lines[0];
  EXPECT_NE(lines[1].find("\"calibrating\""), std::string::npos) << lines[1];
  for (const std::string& l : lines) EXPECT_EQ(l.back(), '\n');
  EXPECT_EQ(mn_tracker_next_message(tr.t, small, sizeof small, &n), MN_ERROR_NO_DATA);
  mn_pose pose{};
  pose.struct_size = sizeof pose;
  EXPECT_EQ(mn_tracker_latest_pose(tr.t, &pose), MN_ERROR_NO_DATA) << "no model, no pose";
}

TEST(ApiTracker, AFullPollingQueueLosesItsOldestMessagesAndCountsThem) {
  mn_config c = SmallConfig();
  c.message_queue_bytes = 4096;
  Tracker tr(c);
  const std::vector<uint8_t> px(kW * kH, 90);
  // Flat frames: windows that fail, each saying why. Waiting for each one's answer
  // (finish) makes every window give its messages.
  for (int f = 0; f < 400; ++f) {
    const mn_frame frame = Grey(px, f);
    ASSERT_EQ(mn_tracker_push_frame(tr.t, &frame), MN_OK);
    if (f % 12 == 11) {
      ASSERT_EQ(mn_tracker_finish(tr.t), MN_OK);
    }
  }
  mn_status_info st{};
  st.struct_size = sizeof st;
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_GT(st.messages_dropped, 0);
  const std::vector<std::string> lines = Drain(tr.t);
  ASSERT_FALSE(lines.empty());
  EXPECT_EQ(lines[0].find("\"hello\""), std::string::npos) << "the oldest went first";
}

TEST(ApiTracker, CallsTheCallbackOnThePushingThreadInsteadOfQueueing) {
  Tracker tr(SmallConfig());
  struct Seen {
    std::thread::id thread;
    int lines = 0;
    bool all_terminated = true;
  } seen;
  ASSERT_EQ(mn_tracker_set_message_callback(
                tr.t,
                [](void* user, const char* line, size_t n) {
                  auto* s = static_cast<Seen*>(user);
                  s->thread = std::this_thread::get_id();
                  ++s->lines;
                  s->all_terminated = s->all_terminated && n > 0 && line[n - 1] == '\n';
                },
                &seen),
            MN_OK);
  const std::vector<uint8_t> px(kW * kH, 90);
  for (int f = 0; f < 12; ++f) {
    const mn_frame frame = Grey(px, f);
    ASSERT_EQ(mn_tracker_push_frame(tr.t, &frame), MN_OK);
  }
  EXPECT_GE(seen.lines, 2);
  EXPECT_TRUE(seen.all_terminated);
  EXPECT_EQ(seen.thread, std::this_thread::get_id());
  EXPECT_TRUE(Drain(tr.t).empty()) << "with a callback, nothing is queued";
}

TEST(ApiTracker, KeepsTakingFramesWhileAnotherThreadReadsItsState) {
  Tracker tr(SmallConfig());
  std::atomic<bool> done{false};
  std::atomic<long> reads{0};
  std::thread reader([&] {
    mn_status_info st{};
    st.struct_size = sizeof st;
    char buf[4096];
    size_t n;
    while (!done || reads < 10) {
      if (mn_tracker_status(tr.t, &st) == MN_OK) ++reads;
      mn_tracker_next_message(tr.t, buf, sizeof buf, &n);
    }
  });
  const std::vector<uint8_t> px(kW * kH, 90);
  for (int f = 0; f < 200; ++f) {
    const mn_frame frame = Grey(px, f);
    ASSERT_EQ(mn_tracker_push_frame(tr.t, &frame), MN_OK);
  }
  done = true;
  reader.join();
  EXPECT_GT(reads.load(), 0);
}

TEST(ApiTracker, RefusesMissingCorruptAndForeignModelFilesWholeAndCarriesOn) {
  Tracker tr(SmallConfig());
  const std::string dir = TempDir("models");
  char why[256];
  EXPECT_EQ(mn_tracker_load_model(tr.t, (dir + "/none.json").c_str(), why, sizeof why), MN_ERROR_IO);
  EXPECT_NE(std::string(why).find("none.json"), std::string::npos) << why;
  std::ofstream(dir + "/cut.json") << "{\"format\":\"marionette-model\",\"version\":1,\"links\":[";
  EXPECT_EQ(mn_tracker_load_model(tr.t, (dir + "/cut.json").c_str(), why, sizeof why), MN_ERROR_CORRUPT_DATA);
  std::ofstream(dir + "/foreign.json") << "{\"format\":\"something-else\",\"version\":1}";
  EXPECT_EQ(mn_tracker_load_model(tr.t, (dir + "/foreign.json").c_str(), why, sizeof why), MN_ERROR_CORRUPT_DATA);
  EXPECT_EQ(mn_tracker_save_model(tr.t, (dir + "/out.json").c_str(), why, sizeof why), MN_ERROR_NO_DATA);
  EXPECT_FALSE(std::filesystem::exists(dir + "/out.json"));
  const std::vector<uint8_t> px(kW * kH, 90);
  const mn_frame frame = Grey(px, 0);
  EXPECT_EQ(mn_tracker_push_frame(tr.t, &frame), MN_OK) << "still taking frames";
  mn_status_info st{};
  st.struct_size = sizeof st;
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_EQ(st.model_id, 0);
  std::filesystem::remove_all(dir);
}

// A model learnt by the CLI from a generated recording: loaded, tracked, saved and
// loaded again through the C API alone.
TEST(ApiTracker, LoadsTracksAndSavesAModel) {
  const std::string dir = TempDir("roundtrip");
  const std::string bin = MN_BIN_DIR;
  const std::string synth = bin + "/marionette synth arm --out " + dir + "/rec --frames 40 --seed 1 > /dev/null 2>&1";
  const std::string acquire = bin + "/marionette acquire " + dir + "/rec --out " + dir + "/model.json > /dev/null 2>&1";
  if (!std::filesystem::exists(bin + "/marionette")) GTEST_SKIP() << "the marionette CLI is not built (tools off)";
  ASSERT_EQ(std::system(synth.c_str()), 0) << synth;
  ASSERT_EQ(std::system(acquire.c_str()), 0) << acquire;

  mn_config c;
  mn_config_init(&c);
  c.width = 64;  // not the model's size: refused, with both sizes said
  c.height = 48;
  {
    Tracker small(c);
    char why[256] = "";
    EXPECT_EQ(mn_tracker_load_model(small.t, (dir + "/model.json").c_str(), why, sizeof why), MN_ERROR_CORRUPT_DATA);
    EXPECT_NE(std::string(why).find("64x48"), std::string::npos) << why;
  }
  c.width = 640;
  c.height = 480;
  Tracker tr(c);
  char why[256] = "";
  ASSERT_EQ(mn_tracker_load_model(tr.t, (dir + "/model.json").c_str(), why, sizeof why), MN_OK) << why;
  mn_status_info st{};
  st.struct_size = sizeof st;
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_EQ(st.state, MN_STATE_TRACKING);
  EXPECT_EQ(st.model_id, 1);
  const std::vector<uint8_t> px(640 * 480, 128);
  mn_frame f{};
  f.struct_size = sizeof f;
  f.format = MN_PIXEL_GREY;
  f.data = px.data();
  f.size_bytes = px.size();
  f.width = 640;
  f.height = 480;
  f.stride_bytes = 640;
  ASSERT_EQ(mn_tracker_push_frame(tr.t, &f), MN_OK);
  mn_pose pose{};
  pose.struct_size = sizeof pose;
  ASSERT_EQ(mn_tracker_latest_pose(tr.t, &pose), MN_OK);
  EXPECT_EQ(pose.model_id, 1);
  EXPECT_GE(pose.link_count, 2);
  EXPECT_GE(pose.joint_count, 1);
  const std::vector<std::string> lines = Drain(tr.t);
  bool model_line = false, pose_line = false;
  for (const std::string& l : lines) {
    model_line = model_line || l.rfind("{\"type\":\"model\"", 0) == 0;
    pose_line = pose_line || l.rfind("{\"type\":\"pose\"", 0) == 0;
  }
  EXPECT_TRUE(model_line && pose_line);

  ASSERT_EQ(mn_tracker_save_model(tr.t, (dir + "/saved/model.json").c_str(), why, sizeof why), MN_ERROR_IO)
      << "no such directory: " << why;
  std::filesystem::create_directories(dir + "/saved");
  ASSERT_EQ(mn_tracker_save_model(tr.t, (dir + "/saved/model.json").c_str(), why, sizeof why), MN_OK) << why;
  ASSERT_EQ(mn_tracker_load_model(tr.t, (dir + "/saved/model.json").c_str(), why, sizeof why), MN_OK) << why;
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_EQ(st.model_id, 2);

  ASSERT_EQ(mn_tracker_recalibrate(tr.t), MN_OK);
  ASSERT_EQ(mn_tracker_status(tr.t, &st), MN_OK);
  EXPECT_EQ(st.state, MN_STATE_CALIBRATING);
  EXPECT_STREQ(st.reason, "recalibration requested");
  std::filesystem::remove_all(dir);
}
