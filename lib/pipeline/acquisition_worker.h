// SPDX-License-Identifier: Apache-2.0
// Learning a model from a calibration window, and catching its tracker up through that
// window, as one job: run inline (`marionette replay`, where frames wait for it) or on
// a worker thread of its own while frames keep arriving (the C API and the daemon,
// docs/design.md, "Data flows one way": "ACQUIRING (model being built off the capture
// thread)").
//
// The job reads the window's slots and nothing else the pipeline touches, so the
// capture thread can fill the ring meanwhile; it hands back the tracker, positioned
// after the window's last frame, with one pose for each window frame.
#pragma once

#include <atomic>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "acquire/acquire.h"
#include "pipeline/frame_slots.h"
#include "track/tracker.h"

namespace mn::pipeline {

struct AcquisitionJob {
  std::vector<const FrameSlot*> window;  // consecutive frames, oldest first, gray
  // The colour of window[acquire::reference_position(acquire, window.size())]: the one
  // frame acquisition reads in colour (frame_slots.h).
  cv::Mat reference_rgb;
  acquire::AcquireOptions acquire;
  track::TrackerOptions tracker;
  const std::atomic<bool>* cancel = nullptr;  // when set, the job stops at the next stage
};

struct AcquisitionResult {
  std::string why;  // empty when a model came out and its tracker was built
  Model model;
  std::vector<cv::Mat> textures;  // CV_8UC4 RGBA, one per link
  std::unique_ptr<track::Tracker> tracker;
  std::vector<track::Pose> window_poses;  // one per window frame, in frame order
  double seconds = 0;
  bool ok() const { return why.empty() && tracker != nullptr; }
};

/// Runs the job on the calling thread. Never throws: a stage's exception becomes `why`.
AcquisitionResult run_acquisition(const AcquisitionJob& job);

/// One worker thread, one job at a time.
class AcquisitionWorker {
 public:
  AcquisitionWorker();
  ~AcquisitionWorker();  // cancels a running job and waits for it (one stage at most)
  AcquisitionWorker(const AcquisitionWorker&) = delete;
  AcquisitionWorker& operator=(const AcquisitionWorker&) = delete;

  /// Starts `job`; the worker must be idle (not busy()).
  void start(AcquisitionJob job);
  bool busy() const;
  /// Whether the running job has finished (its result is ready for take()).
  bool finished() const;
  /// Waits for the running job and returns its result; the worker is idle again.
  AcquisitionResult take();
  /// Asks a running job to stop at its next stage; its result then says "cancelled".
  void cancel() { cancel_ = true; }

 private:
  void loop();
  mutable std::mutex mu_;
  std::condition_variable cv_;
  bool has_job_ = false, finished_ = false, quit_ = false;
  std::atomic<bool> cancel_{false};
  AcquisitionJob job_;
  AcquisitionResult result_;
  std::thread thread_;
};

}  // namespace mn::pipeline
