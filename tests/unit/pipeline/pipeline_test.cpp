// SPDX-License-Identifier: Apache-2.0
// The pipeline's state machine on windows that cannot give a model, and on frames it
// must refuse: it says why, keeps calibrating, and never stops taking frames.
#include "pipeline/pipeline.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace mn::pipeline {
namespace {

using json = nlohmann::json;

struct Recorder {
  std::vector<json> lines;
  MessageSink sink() {
    return [this](const char* data, std::size_t n) {
      ASSERT_GT(n, 0u);
      ASSERT_EQ(data[n - 1], '\n');
      lines.push_back(json::parse(std::string(data, n)));
    };
  }
};

FrameView Grey(const std::vector<std::uint8_t>& px, int w, int h) {
  FrameView v;
  v.format = PixelFormat::kGrey;
  v.data = px.data();
  v.width = w;
  v.height = h;
  v.stride_bytes = w;
  v.size_bytes = px.size();
  return v;
}

// Frames of fresh noise: everything "moves", yet nothing can be tracked, so a window
// of them reaches acquisition and fails there.
std::vector<std::uint8_t> Noise(int w, int h, unsigned seed) {
  std::vector<std::uint8_t> px(static_cast<std::size_t>(w * h));
  unsigned x = seed * 2654435761u + 1;
  for (auto& p : px) {
    x = x * 1664525u + 1013904223u;
    p = static_cast<std::uint8_t>(x >> 24);
  }
  return px;
}

TEST(Pipeline, AStillWindowAsksTheUserToMoveWithoutAcquiring) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  Pipeline p(cfg, rec.sink());
  const std::vector<std::uint8_t> still(64 * 48, 90);  // the same flat frame, again and again
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(p.push(Grey(still, 64, 48), f, f * 33333));
  int acquiring = 0, nothing_moved = 0, asked_to_move = 0;
  for (const json& l : rec.lines) {
    if (l.value("state", "") == "acquiring") ++acquiring;
    const std::string reason = l.value("reason", "");
    nothing_moved += reason.rfind("nothing moved", 0) == 0;
    asked_to_move += reason == "raise both arms and move your elbows";
  }
  EXPECT_EQ(acquiring, 0) << "a still window is not worth an acquisition";
  EXPECT_EQ(nothing_moved, 2) << "30 frames are two full windows of 12";
  EXPECT_GE(asked_to_move, 2) << "the progress messages ask for motion";
}

TEST(Pipeline, AWindowThatGivesNoModelSaysWhyAndCalibratesAgain) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  Pipeline p(cfg, rec.sink());
  for (int f = 0; f < 30; ++f) ASSERT_TRUE(p.push(Grey(Noise(64, 48, f), 64, 48), f, f * 33333));
  ASSERT_FALSE(rec.lines.empty());
  EXPECT_EQ(rec.lines[0]["type"], "hello");
  EXPECT_EQ(rec.lines[0]["width"], 64);
  int acquiring = 0, reasons = 0;
  for (const json& l : rec.lines) {
    EXPECT_NE(l["type"], "pose") << "no model, so no pose";
    if (l["type"] == "state" && l["state"] == "acquiring") ++acquiring;
    if (l["type"] == "state" && l["state"] == "calibrating" && l.contains("reason")) {
      ++reasons;
      EXPECT_FALSE(l["reason"].get<std::string>().empty());
    }
  }
  EXPECT_EQ(acquiring, 2) << "30 frames are two full windows of 12";
  EXPECT_EQ(reasons, 2) << "each failed window says why";
  EXPECT_EQ(p.state(), State::kCalibrating);
  EXPECT_EQ(p.model(), nullptr);
}

TEST(Pipeline, RefusesFramesItCannotTakeAndGoesOn) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  Pipeline p(cfg, rec.sink());
  const std::vector<std::uint8_t> frame(64 * 48, 90), small(32 * 24, 90);
  ASSERT_TRUE(p.push(Grey(frame, 64, 48), 0, 0));
  std::string why;
  EXPECT_FALSE(p.push(Grey(small, 32, 24), 1, 1, &why));
  EXPECT_NE(why.find("32x24"), std::string::npos) << why;
  FrameView truncated = Grey(frame, 64, 48);
  truncated.size_bytes = 64 * 10;  // a short read from the camera
  EXPECT_FALSE(p.push(truncated, 1, 1, &why));
  EXPECT_FALSE(why.empty());
  EXPECT_TRUE(p.push(Grey(frame, 64, 48), 2, 2)) << "a good frame after bad ones is taken";
  EXPECT_EQ(p.counters().frames_dropped, 0) << "the refused frame 1 was seen, not dropped";
  EXPECT_FALSE(p.push(Grey(frame, 64, 48), 2, 3, &why)) << "a sequence that does not grow";
  EXPECT_NE(why.find("does not follow"), std::string::npos) << why;
  EXPECT_EQ(p.state(), State::kCalibrating);
}

TEST(Pipeline, TheWindowIsNeverShorterThanAcquisitionNeeds) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 3;  // acquisition needs 2 N_F + 1 = 9
  Pipeline p(cfg, rec.sink());
  for (int f = 0; f < 8; ++f) p.push(Grey(Noise(64, 48, f), 64, 48), f, f);
  // (value(): reading a missing key through a const json is undefined.)
  for (const json& l : rec.lines) EXPECT_NE(l.value("state", ""), "acquiring") << "acquired from fewer than 9 frames";
  p.push(Grey(Noise(64, 48, 8), 64, 48), 8, 8);
  ASSERT_GE(rec.lines.size(), 2u);
  EXPECT_EQ(rec.lines[rec.lines.size() - 2].value("state", ""), "acquiring");
}

}  // namespace
}  // namespace mn::pipeline

namespace mn::pipeline {
namespace {

// With acquisition on the worker, frames that arrive meanwhile go into the ring; a full
// ring drops its oldest (live camera) and counts them, and the window's slots are never
// touched while the worker reads them.
TEST(PipelineBackground, FramesArrivingDuringAcquisitionFillTheRingAndItsOverflowIsCounted) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  cfg.background_acquisition = true;
  cfg.ring_frames = 4;
  Pipeline p(cfg, rec.sink());
  for (int f = 0; f < 12; ++f) ASSERT_TRUE(p.push(Grey(Noise(64, 48, f), 64, 48), f, f));
  EXPECT_EQ(p.state(), State::kAcquiring);
  EXPECT_EQ(p.ring_free(), 4);
  // Whatever the worker's speed, pushing more than the ring holds either drops or, once
  // the (failing) acquisition is back, starts a new window: never both unaccounted.
  for (int f = 12; f < 30; ++f) ASSERT_TRUE(p.push(Grey(Noise(64, 48, f), 64, 48), f, f));
  p.finish();
  EXPECT_EQ(p.counters().frames_pushed, 30);
  EXPECT_EQ(p.state(), State::kCalibrating) << "a window of noise gives no model";
  EXPECT_EQ(p.model(), nullptr);
}

TEST(PipelineBackground, RecalibratingDuringAcquisitionAbandonsItsResult) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  cfg.background_acquisition = true;
  Pipeline p(cfg, rec.sink());
  for (int f = 0; f < 12; ++f) ASSERT_TRUE(p.push(Grey(Noise(64, 48, f), 64, 48), f, f));
  ASSERT_EQ(p.state(), State::kAcquiring);
  p.recalibrate("asked");
  EXPECT_EQ(p.state(), State::kCalibrating);
  EXPECT_EQ(p.reason(), "asked");
  p.finish();  // the abandoned job ends; its answer is not used
  const std::size_t lines_before = rec.lines.size();
  const std::vector<std::uint8_t> still(64 * 48, 90);
  for (int f = 12; f < 20; ++f) ASSERT_TRUE(p.push(Grey(still, 64, 48), f, f));
  EXPECT_EQ(p.state(), State::kCalibrating);
  for (std::size_t i = lines_before; i < rec.lines.size(); ++i) {
    const std::string reason = rec.lines[i].value("reason", "");
    EXPECT_TRUE(reason.empty() || reason == "raise both arms and move your elbows")
        << "the abandoned window's failure is not reported: " << reason;
  }
}

TEST(PipelineBackground, ASequenceGapIsCountedAsDroppedFrames) {
  Recorder rec;
  PipelineOptions cfg;
  cfg.window_frames = 12;
  cfg.background_acquisition = true;
  Pipeline p(cfg, rec.sink());
  const std::vector<std::uint8_t> still(64 * 48, 90);
  ASSERT_TRUE(p.push(Grey(still, 64, 48), 0, 0));
  ASSERT_TRUE(p.push(Grey(still, 64, 48), 5, 5));  // frames 1-4 never came
  EXPECT_EQ(p.counters().frames_dropped, 4);
}

TEST(PipelineBackground, TheFrameMemoryComesFromTheGivenArena) {
  PipelineOptions cfg;
  cfg.window_frames = 12;
  cfg.background_acquisition = true;
  cfg.ring_frames = 6;
  const std::size_t need = Pipeline::memory_required(cfg, 64, 48);
  Arena small(need / 2);
  Recorder rec;
  Pipeline refused(cfg, rec.sink(), &small);
  std::string why;
  EXPECT_FALSE(refused.reserve(64, 48, &why));
  EXPECT_NE(why.find("arena"), std::string::npos) << why;
  EXPECT_EQ(small.used(), 0u) << "nothing half-carved";
  Arena enough(need);
  Pipeline p(cfg, rec.sink(), &enough);
  ASSERT_TRUE(p.reserve(64, 48, &why)) << why;
  EXPECT_LE(enough.used(), need);
  EXPECT_GT(enough.used(), need * 9 / 10);
}

// The frame memory at the kiosk's 640x480 with the defaults the C API and the daemon
// run (background acquisition): the window and the ring in gray, one RGB plane for the
// window's reference frame (the one frame acquisition reads in colour) and the frame
// being pushed. It was 97.9 MiB while every window frame kept its RGB too.
TEST(PipelineMemory, TheDefault640x480WindowKeepsGrayAndOneColourFrame) {
  PipelineOptions cfg;
  cfg.background_acquisition = true;
  const FrameMemory m = Pipeline::memory_breakdown(cfg, 640, 480);
  const std::size_t gray = 640 * 480, rgb = 3 * gray, slack = 128;  // each plane's alignment
  EXPECT_LE(m.window, static_cast<std::size_t>(cfg.window_frames) * (gray + slack)) << "the window keeps gray alone";
  EXPECT_LE(m.reference_rgb, rgb + slack) << "and one frame's colour";
  EXPECT_LE(m.ring, static_cast<std::size_t>(cfg.ring_frames) * (gray + slack));
  EXPECT_LE(m.current, gray + rgb + 2 * slack);
  EXPECT_EQ(m.total(), Pipeline::memory_required(cfg, 640, 480));
  EXPECT_LE(m.total(), static_cast<std::size_t>(46.1 * 1048576)) << m.total() / 1048576.0 << " MiB";
}

TEST(PipelineMemory, TheCarvedPlanesAreWhatTheBreakdownSays) {
  PipelineOptions cfg;
  cfg.window_frames = 12;
  cfg.background_acquisition = true;
  cfg.ring_frames = 5;
  const std::size_t need = Pipeline::memory_required(cfg, 64, 48);
  Arena arena(need);
  Recorder rec;
  Pipeline p(cfg, rec.sink(), &arena);
  std::string why;
  ASSERT_TRUE(p.reserve(64, 48, &why)) << why;
  EXPECT_LE(arena.used(), need);
  // One plane's alignment at most is left over per plane (12 + 5 + 1 gray, 2 RGB).
  EXPECT_GE(arena.used() + 20 * 64, need);
  EXPECT_EQ(p.ring_free(), 5);
}

}  // namespace
}  // namespace mn::pipeline
