// SPDX-License-Identifier: Apache-2.0
// V4L2 capture over the scripted device (fake_v4l2_device.h): negotiation read back and
// honoured, buffer counts, and every fault a kiosk camera shows injected on demand: EINTR,
// EAGAIN, EIO, V4L2_BUF_FLAG_ERROR, sequence gaps, timestamps of another clock, a short
// bytesused, a stall, and an unplug (ENODEV) with reopening under back-off. The real
// kernel driver (vivid) is tested in tests/vivid.
#include "v4l2/v4l2_capture.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fake_v4l2_device.h"

namespace mn::daemon::v4l2 {
namespace {

using testing::FakeCamera;
using testing::Step;

struct Rig {
  FakeCamera cam;
  std::vector<std::string> events;
  std::unique_ptr<Capture> capture;

  explicit Rig(CaptureOptions s = {}) { make(std::move(s)); }
  void make(CaptureOptions s) {
    Capture::Clock clock{[this] { return cam.now_us; }, [this](std::int64_t us) { cam.now_us += us; }};
    capture = std::make_unique<Capture>(
        make_fake_device(&cam), std::move(s), [this](Capture::Level, const std::string& t) { events.push_back(t); },
        clock);
  }
  bool open() {
    std::string why;
    const bool ok = capture->open(&why);
    last_why = why;
    return ok;
  }
  // Calls next() until a frame comes or `calls` run out; the number of calls taken, or -1.
  int next_frame(CapturedFrame* f, int calls = 20) {
    for (int i = 1; i <= calls; ++i)
      if (capture->next(f, &last_why) == Source::Next::kFrame) return i;
    return -1;
  }
  bool said(const std::string& part) const {
    for (const std::string& e : events)
      if (e.find(part) != std::string::npos) return true;
    return false;
  }
  std::string last_why;
};

CaptureOptions settings(std::uint32_t fourcc = V4L2_PIX_FMT_YUYV, int w = 640, int h = 480) {
  CaptureOptions s;
  s.device = "/dev/video7";
  s.fourcc = fourcc;
  s.width = w;
  s.height = h;
  return s;
}

TEST(V4l2Capture, NegotiatesAndHonoursWhatTheDriverAnswers) {
  Rig r(settings());
  r.cam.row_padding = 64;  // the driver pads rows: its bytesperline must be the stride used
  ASSERT_TRUE(r.open()) << r.last_why;
  const Negotiated& n = r.capture->negotiated();
  EXPECT_EQ(n.fourcc, V4L2_PIX_FMT_YUYV);
  EXPECT_EQ(n.width, 640);
  EXPECT_EQ(n.height, 480);
  EXPECT_EQ(n.bytesperline, 640u * 2 + 64);
  EXPECT_EQ(n.sizeimage, (640u * 2 + 64) * 480);
  EXPECT_EQ(n.buffers, 4);
  EXPECT_DOUBLE_EQ(n.fps, 30.0);
  EXPECT_EQ(r.cam.mapped, 4);
  EXPECT_EQ(r.cam.queued.size(), 4u);
  EXPECT_EQ(r.cam.streamons, 1);
  EXPECT_TRUE(r.said("streaming YUYV 640x480, bytesperline 1344"));

  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_EQ(r.next_frame(&f), 1);
  EXPECT_EQ(f.format, MN_PIXEL_YUYV);
  EXPECT_EQ(f.width, 640);
  EXPECT_EQ(f.stride_bytes, 1344);
  EXPECT_EQ(f.size_bytes, n.sizeimage);
  EXPECT_EQ(f.sequence, 0);
  EXPECT_EQ(f.data[0], 0);  // the fake fills a buffer with its sequence number
}

TEST(V4l2Capture, AsksForTheFrameRateAndReadsItBack) {
  CaptureOptions s = settings();
  s.fps = 15;
  Rig r(s);
  ASSERT_TRUE(r.open());
  EXPECT_DOUBLE_EQ(r.capture->negotiated().fps, 15.0);
  Rig fixed(settings());
  fixed.cam.timeperframe = false;  // the driver's rate is fixed: it is read, not set
  fixed.cam.fps_den = 25;
  ASSERT_TRUE(fixed.open());
  EXPECT_DOUBLE_EQ(fixed.capture->negotiated().fps, 25.0);
}

TEST(V4l2Capture, TakesTheSizeTheDriverGives) {
  Rig r(settings(V4L2_PIX_FMT_GREY));
  r.cam.answer_width = 320;
  r.cam.answer_height = 240;
  ASSERT_TRUE(r.open());
  EXPECT_EQ(r.capture->negotiated().width, 320);
  EXPECT_EQ(r.capture->negotiated().height, 240);
  EXPECT_TRUE(r.said("the driver gave 320x240"));
  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.format, MN_PIXEL_GREY);
  EXPECT_EQ(f.width, 320);
  EXPECT_EQ(f.stride_bytes, 320);
}

TEST(V4l2Capture, ChoosesTheFirstFormatItTakesWhenAuto) {
  Rig r(settings(0));
  r.cam.formats = {V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_GREY, V4L2_PIX_FMT_NV12};
  ASSERT_TRUE(r.open());
  EXPECT_EQ(r.capture->negotiated().fourcc, V4L2_PIX_FMT_NV12);  // YUYV absent: NV12 before GREY, MJPEG
  Rig mjpeg(settings(0));
  mjpeg.cam.formats = {V4L2_PIX_FMT_MJPEG};
  ASSERT_TRUE(mjpeg.open());
  EXPECT_EQ(mjpeg.capture->negotiated().fourcc, V4L2_PIX_FMT_MJPEG);
}

TEST(V4l2Capture, RefusesWhatItCannotUseSayingWhy) {
  Rig none(settings(0));
  none.cam.formats = {V4L2_PIX_FMT_RGB24, V4L2_PIX_FMT_H264};
  EXPECT_FALSE(none.open());
  EXPECT_NE(none.last_why.find("offers none of YUYV, NV12, GREY, MJPEG (it offers RGB3, H264)"), std::string::npos)
      << none.last_why;
  EXPECT_FALSE(none.cam.is_open);  // closed again

  Rig absent(settings(V4L2_PIX_FMT_NV12));
  absent.cam.formats = {V4L2_PIX_FMT_YUYV};
  EXPECT_FALSE(absent.open());
  EXPECT_NE(absent.last_why.find("does not offer NV12 (it offers YUYV)"), std::string::npos) << absent.last_why;

  Rig swapped(settings(V4L2_PIX_FMT_YUYV));
  swapped.cam.substitute_format = V4L2_PIX_FMT_MJPEG;
  EXPECT_FALSE(swapped.open());
  EXPECT_NE(swapped.last_why.find("asked for YUYV, the driver gave MJPG"), std::string::npos) << swapped.last_why;

  Rig output(settings());
  output.cam.capabilities = V4L2_CAP_VIDEO_OUTPUT | V4L2_CAP_STREAMING;
  EXPECT_FALSE(output.open());
  EXPECT_NE(output.last_why.find("not a streaming video capture device"), std::string::npos);

  Rig missing(settings());
  missing.cam.open_error = ENOENT;
  EXPECT_FALSE(missing.open());
  EXPECT_NE(missing.last_why.find("/dev/video7: No such file or directory (is the camera plugged in?)"),
            std::string::npos);
  Rig denied(settings());
  denied.cam.open_error = EACCES;
  EXPECT_FALSE(denied.open());
  EXPECT_NE(denied.last_why.find("video group"), std::string::npos);
}

TEST(V4l2Capture, TakesFewerBuffersWhenRefusedButNeverUnderTwo) {
  Rig three(settings());
  three.cam.max_buffers = 3;
  ASSERT_TRUE(three.open());
  EXPECT_EQ(three.capture->negotiated().buffers, 3);

  Rig enomem(settings());
  enomem.cam.enomem_above = 2;  // REQBUFS(4) and (3) fail with ENOMEM: 2 are taken
  ASSERT_TRUE(enomem.open());
  EXPECT_EQ(enomem.capture->negotiated().buffers, 2);

  Rig one(settings());
  one.cam.max_buffers = 1;
  EXPECT_FALSE(one.open());
  EXPECT_NE(one.last_why.find("the driver gives 1 buffers; streaming needs 2"), std::string::npos) << one.last_why;
  EXPECT_EQ(one.cam.mapped, 0);
  EXPECT_FALSE(one.cam.is_open);
}

TEST(V4l2Capture, GivesEachBufferBackOnTheNextCall) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(3);
  CapturedFrame f;
  ASSERT_EQ(r.next_frame(&f), 1);
  EXPECT_EQ(r.cam.queued.size(), 3u);  // the caller holds one
  ASSERT_EQ(r.next_frame(&f), 1);
  EXPECT_EQ(r.cam.queued.size(), 3u);  // the first went back before the second was taken
  EXPECT_EQ(f.sequence, 1);
}

TEST(V4l2Capture, CountsSequenceGapsAsDroppedAndRunsOn) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(2);
  r.cam.script.push_back(Step{Step::kFrame, 0, -1, 3});  // the driver skipped 3 frames
  r.cam.frames(1);
  std::vector<std::int64_t> seen;
  CapturedFrame f;
  for (int i = 0; i < 4; ++i) {
    ASSERT_GT(r.next_frame(&f), 0);
    seen.push_back(f.sequence);
  }
  EXPECT_EQ(seen, (std::vector<std::int64_t>{0, 1, 5, 6}));
  EXPECT_EQ(r.capture->counters().dropped, 3);
  EXPECT_EQ(r.capture->counters().frames, 4);
}

TEST(V4l2Capture, SkipsErrorFlaggedAndShortBuffersAndCountsThem) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(1);
  r.cam.script.push_back(Step{Step::kFrame, V4L2_BUF_FLAG_ERROR});
  r.cam.script.push_back(Step{Step::kFrame, 0, 1000});  // 1000 bytes of a 614400-byte frame
  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_EQ(r.next_frame(&f), 1);
  EXPECT_EQ(f.sequence, 0);
  ASSERT_EQ(r.next_frame(&f), 3);  // two skipped, then a frame
  EXPECT_EQ(f.sequence, 3);        // the skipped ones leave a gap the tracker sees
  EXPECT_EQ(r.capture->counters().errors, 1);
  EXPECT_EQ(r.capture->counters().short_frames, 1);
  EXPECT_EQ(r.capture->counters().dropped, 0);  // the driver dropped nothing
  EXPECT_EQ(r.cam.queued.size(), 3u);           // the skipped buffers went back
  EXPECT_TRUE(r.said("V4L2_BUF_FLAG_ERROR is skipped"));
  EXPECT_TRUE(r.said("a frame of 1000 bytes (a YUYV frame needs 614400)"));
}

TEST(V4l2Capture, AnMjpegFrameOfAnySizeButNoneIsTaken) {
  Rig r(settings(V4L2_PIX_FMT_MJPEG));
  ASSERT_TRUE(r.open());
  r.cam.script.push_back(Step{Step::kFrame, 0, 0});     // empty: skipped
  r.cam.script.push_back(Step{Step::kFrame, 0, 5000});  // a small JPEG: taken
  CapturedFrame f;
  ASSERT_EQ(r.next_frame(&f), 2);
  EXPECT_EQ(f.format, MN_PIXEL_MJPEG);
  EXPECT_EQ(f.size_bytes, 5000u);
  EXPECT_EQ(r.capture->counters().short_frames, 1);
}

TEST(V4l2Capture, Nv12GivesTheChromaPlaneAfterTheLumaRows) {
  Rig r(settings(V4L2_PIX_FMT_NV12, 320, 240));
  r.cam.row_padding = 32;
  ASSERT_TRUE(r.open());
  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.format, MN_PIXEL_NV12);
  EXPECT_EQ(f.uv_data, f.data + 352 * 240);
  EXPECT_EQ(f.uv_stride_bytes, 352);
}

TEST(V4l2Capture, RetriesEintrAndEagain) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.script = {Step{Step::kPollEintr}, Step{Step::kEintr}, Step{Step::kEagain}, Step{}};
  CapturedFrame f;
  EXPECT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(r.capture->counters().frames, 1);
  EXPECT_GE(r.capture->counters().interrupted, 3);
  EXPECT_EQ(r.cam.opens, 1);  // none of them reopens anything
  EXPECT_EQ(r.cam.streamons, 1);
}

TEST(V4l2Capture, EioRequeuesTheBufferAndManyInARowRestartTheStream) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  Step eio{Step::kEio};
  eio.eio_dequeues = true;  // the driver took a buffer off the queue and said which
  r.cam.script = {eio, Step{}};
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(r.capture->counters().io_errors, 1);
  EXPECT_EQ(r.cam.queued.size(), 3u);  // the EIO buffer is back with the driver (one held by us)
  EXPECT_EQ(r.cam.streamons, 1);

  for (int i = 0; i < 8; ++i) r.cam.script.push_back(Step{Step::kEio});
  r.cam.frames(1);
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(r.capture->counters().io_errors, 9);
  EXPECT_EQ(r.cam.streamons, 2);  // restarted once, not reopened
  EXPECT_EQ(r.cam.opens, 1);
  EXPECT_EQ(r.cam.queued.size(), 3u);
}

TEST(V4l2Capture, AQueueThatFailsOnQbufRestartsTheStreamNotTheDevice) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  r.cam.qbuf_errors = 1;  // as vivid's inject_fatal_streaming_error: the held buffer's QBUF fails
  r.cam.frames(1);
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(r.capture->counters().io_errors, 1);
  EXPECT_EQ(r.cam.streamons, 2);  // restarted
  EXPECT_EQ(r.cam.opens, 1);      // not reopened
  EXPECT_EQ(r.capture->counters().reopens, 0);
  EXPECT_TRUE(r.said("VIDIOC_QBUF: input/output error (the driver's queue failed): restarting the stream"));
}

TEST(V4l2Capture, KeepsMonotonicTimestampsAndRestampsOthers) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(2);
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  const std::int64_t t0 = f.timestamp_us;
  EXPECT_EQ(t0, 1000000000);  // the driver's stamp, kept
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.timestamp_us - t0, 33333);
  EXPECT_EQ(r.capture->counters().restamped, 0);

  // A stamp far from CLOCK_MONOTONIC's now (a driver on the realtime clock): restamped.
  r.cam.script.push_back(Step{Step::kFrame, 0, -1, 0, 1700000000LL * 1000000});
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.timestamp_us, r.cam.now_us);
  EXPECT_EQ(r.capture->counters().restamped, 1);
  EXPECT_TRUE(r.said("far from CLOCK_MONOTONIC"));

  // One going back in time: moved on so that timestamps only grow.
  const std::int64_t before = f.timestamp_us;
  r.cam.script.push_back(Step{Step::kFrame, 0, -1, 0, -900000});
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_GT(f.timestamp_us, before);
  EXPECT_EQ(r.capture->counters().out_of_order, 1);

  Rig copy(settings());
  copy.cam.timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_COPY;  // not a capture time at all
  ASSERT_TRUE(copy.open());
  copy.cam.frames(1);
  ASSERT_GT(copy.next_frame(&f), 0);
  EXPECT_EQ(copy.capture->counters().restamped, 1);
  EXPECT_TRUE(copy.said("not CLOCK_MONOTONIC"));
}

TEST(V4l2Capture, UnplugClosesEverythingAndReopensWithBackOffUntilItIsBack) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(2);
  r.cam.script.push_back(Step{Step::kEnodev});
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.sequence, 1);
  EXPECT_EQ(r.capture->next(&f, &r.last_why), Source::Next::kRetry);
  EXPECT_FALSE(r.capture->streaming());
  EXPECT_FALSE(r.cam.is_open);
  EXPECT_EQ(r.cam.mapped, 0);
  EXPECT_TRUE(r.said("the device is gone (ENODEV"));

  // Away for 6 s: each call waits at most poll_timeout (100 ms), attempts back off.
  const std::int64_t lost_at = r.cam.now_us;
  int calls = 0;
  while (r.cam.now_us - lost_at < 6000000) {
    EXPECT_EQ(r.capture->next(&f, &r.last_why), Source::Next::kRetry);
    ++calls;
  }
  EXPECT_GE(calls, 55);  // the frame loop keeps turning (signals, watchdog) while away
  std::vector<std::int64_t> gaps;
  const std::vector<std::int64_t>& t = r.cam.open_times_us;
  for (std::size_t i = 2; i < t.size(); ++i) gaps.push_back((t[i] - t[i - 1]) / 1000);
  // open #1 at start, #2 at once when lost, then 100, 200, 400, 800, 1600, 2000 ms apart
  ASSERT_EQ(gaps.size(), 6u);
  EXPECT_EQ(gaps[0], 100);
  EXPECT_EQ(gaps[1], 200);
  EXPECT_EQ(gaps[2], 400);
  EXPECT_EQ(gaps[3], 800);
  EXPECT_EQ(gaps[4], 1600);
  EXPECT_EQ(gaps[5], 2000);  // the cap
  EXPECT_TRUE(r.said("not back yet"));

  r.cam.replug();
  r.cam.frames(2);
  ASSERT_GT(r.next_frame(&f, 40), 0);
  EXPECT_TRUE(r.capture->streaming());
  EXPECT_EQ(r.capture->counters().reopens, 1);
  EXPECT_EQ(f.sequence, 3);  // runs on past a gap: the tracker sees dropped frames, not a new camera
  EXPECT_TRUE(r.said("back after"));
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.sequence, 4);
}

TEST(V4l2Capture, ACameraBackWithAnotherSizeIsNotTaken) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.script.push_back(Step{Step::kEnodev});
  CapturedFrame f;
  EXPECT_EQ(r.capture->next(&f, &r.last_why), Source::Next::kRetry);
  r.cam.answer_width = 320;
  r.cam.answer_height = 240;
  r.cam.replug();
  r.cam.frames(1);
  EXPECT_EQ(r.next_frame(&f, 30), -1);
  EXPECT_TRUE(r.said("came back as YUYV 320x240, not the YUYV 640x480 the tracker was made for"));
  r.cam.answer_width = r.cam.answer_height = 0;
  EXPECT_GT(r.next_frame(&f, 40), 0);
  EXPECT_EQ(f.width, 640);
}

TEST(V4l2Capture, AStallRestartsTheStreamThenReopens) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(1);
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  // Silence: 2 s of poll timeouts restart the stream; 2 s more reopen the device.
  for (int i = 0; i < 25; ++i) EXPECT_EQ(r.capture->next(&f, &r.last_why), Source::Next::kRetry);
  EXPECT_EQ(r.capture->counters().stalls, 1);
  EXPECT_EQ(r.cam.streamons, 2);
  EXPECT_EQ(r.cam.opens, 1);
  EXPECT_TRUE(r.said("no frame for 2000 ms: restarting the stream"));
  for (int i = 0; i < 25; ++i) r.capture->next(&f, &r.last_why);
  EXPECT_EQ(r.capture->counters().stalls, 2);
  EXPECT_EQ(r.cam.opens, 2);
  EXPECT_EQ(r.capture->counters().reopens, 1);
  r.cam.frames(1);
  ASSERT_GT(r.next_frame(&f), 0);
  EXPECT_EQ(f.sequence, 2);
}

TEST(V4l2Capture, StatsAreOneJsonObject) {
  Rig r(settings());
  ASSERT_TRUE(r.open());
  r.cam.frames(1);
  r.cam.script.push_back(Step{Step::kFrame, V4L2_BUF_FLAG_ERROR});
  CapturedFrame f;
  ASSERT_GT(r.next_frame(&f), 0);
  r.capture->next(&f, &r.last_why);
  char buf[1024];
  r.capture->stats_json(buf, sizeof buf);
  const nlohmann::json j = nlohmann::json::parse(std::string("{") + buf + "}");
  const nlohmann::json& c = j.at("capture");
  EXPECT_EQ(c.at("device"), "/dev/video7");
  EXPECT_EQ(c.at("format"), "YUYV");
  EXPECT_EQ(c.at("bytesperline"), 1280);
  EXPECT_EQ(c.at("buffers"), 4);
  EXPECT_EQ(c.at("frames"), 1);
  EXPECT_EQ(c.at("errors"), 1);
  EXPECT_EQ(c.at("streaming"), true);
}

TEST(V4l2Capture, FormatNames) {
  std::uint32_t f = 1;
  EXPECT_TRUE(parse_capture_format("auto", &f));
  EXPECT_EQ(f, 0u);
  EXPECT_TRUE(parse_capture_format("MJPEG", &f));
  EXPECT_EQ(f, static_cast<std::uint32_t>(V4L2_PIX_FMT_MJPEG));
  EXPECT_EQ(fourcc_name(V4L2_PIX_FMT_MJPEG), "MJPG");
  EXPECT_TRUE(parse_capture_format("NV12", &f));
  EXPECT_FALSE(parse_capture_format("RGB3", &f));
  EXPECT_EQ(pixel_format_of(V4L2_PIX_FMT_NV12), MN_PIXEL_NV12);
}

}  // namespace
}  // namespace mn::daemon::v4l2
