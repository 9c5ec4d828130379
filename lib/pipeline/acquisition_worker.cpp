// SPDX-License-Identifier: Apache-2.0
// Learning a model and catching its tracker up through the window (see acquisition_worker.h).
#include "pipeline/acquisition_worker.h"

#include <chrono>
#include <exception>

#include "core/resident_heap.h"
#include "track/from_textures.h"

namespace mn::pipeline {
namespace {
struct Cancelled {};
}  // namespace

AcquisitionResult run_acquisition(const AcquisitionJob& job) {
  const auto t0 = std::chrono::steady_clock::now();
  AcquisitionResult r;
  try {
    acquire::FrameWindow w;
    w.first_index = job.window.front()->frame;
    for (const FrameSlot* s : job.window) w.gray.push_back(s->gray);
    w.rgb.resize(job.window.size());  // empty but at the reference frame: no stage reads them
    w.rgb[static_cast<std::size_t>(acquire::reference_position(job.acquire, w.size()))] = job.reference_rgb;
    acquire::AcquireOptions options = job.acquire;
    if (job.cancel) {
      // Acquisition reports each stage as it starts: the place to stop when asked to.
      options.progress = [&job, user = job.acquire.progress](const char* stage, double done) {
        if (job.cancel->load()) throw Cancelled{};
        if (user) user(stage, done);
      };
    }
    acquire::AcquireResult a = acquire::acquire_model(w, options);
    if (!a.ok()) {
      r.why = a.reason.empty() ? "acquisition found no model" : a.reason;
    } else {
      r.tracker = track::tracker_for(a.model, a.textures, job.tracker, &r.why);
      if (r.tracker) {
        r.why.clear();
        r.model = std::move(a.model);
        r.textures = std::move(a.textures);
        // Catch up through the window: backward from the reference frame, then forward
        // from it again, so that every window frame gets a pose; they go out in frame order.
        const int n = static_cast<int>(job.window.size());
        const int ref = r.model.reference_frame - w.first_index;
        r.window_poses.resize(static_cast<std::size_t>(n));
        auto track_at = [&](int i) {
          const FrameSlot& s = *job.window[static_cast<std::size_t>(i)];
          return r.tracker->track(s.gray.ptr<std::uint8_t>(), static_cast<std::ptrdiff_t>(s.gray.step), s.frame,
                                  s.t_us);
        };
        track_at(ref);
        for (int i = ref - 1; i >= 0; --i) r.window_poses[static_cast<std::size_t>(i)] = track_at(i);
        r.tracker->reset();
        for (int i = ref; i < n; ++i) r.window_poses[static_cast<std::size_t>(i)] = track_at(i);
      }
    }
  } catch (const Cancelled&) {
    r = AcquisitionResult{};
    r.why = "acquisition cancelled";
  } catch (const std::exception& e) {
    // The stages throw only on inputs they cannot take; the stream goes on regardless.
    r = AcquisitionResult{};
    r.why = std::string("acquisition failed: ") + e.what();
  } catch (...) {
    r = AcquisitionResult{};
    r.why = "acquisition failed";
  }
  if (!r.tracker && r.why.empty()) r.why = "acquisition found no model";
  // Acquisition's pyramids and planes are freed by now; a process that keeps freed
  // memory mapped for them (core/resident_heap.h) would otherwise hold their peak while it tracks.
  release_freed_memory();
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

AcquisitionWorker::AcquisitionWorker() : thread_([this] { loop(); }) {}

AcquisitionWorker::~AcquisitionWorker() {
  cancel_ = true;
  {
    std::lock_guard<std::mutex> lock(mu_);
    quit_ = true;
  }
  cv_.notify_all();
  thread_.join();
}

void AcquisitionWorker::start(AcquisitionJob job) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    job_ = std::move(job);
    cancel_ = false;
    has_job_ = true;
    finished_ = false;
  }
  cv_.notify_all();
}

bool AcquisitionWorker::busy() const {
  std::lock_guard<std::mutex> lock(mu_);
  return has_job_;
}

bool AcquisitionWorker::finished() const {
  std::lock_guard<std::mutex> lock(mu_);
  return has_job_ && finished_;
}

AcquisitionResult AcquisitionWorker::take() {
  std::unique_lock<std::mutex> lock(mu_);
  cv_.wait(lock, [&] { return !has_job_ || finished_; });
  AcquisitionResult r = std::move(result_);
  result_ = AcquisitionResult{};
  has_job_ = finished_ = false;
  return r;
}

void AcquisitionWorker::loop() {
  std::unique_lock<std::mutex> lock(mu_);
  for (;;) {
    cv_.wait(lock, [&] { return quit_ || (has_job_ && !finished_); });
    if (quit_) return;
    AcquisitionJob job = job_;
    job.cancel = &cancel_;
    lock.unlock();
    AcquisitionResult r = run_acquisition(job);
    lock.lock();
    result_ = std::move(r);
    finished_ = true;
    cv_.notify_all();
  }
}

}  // namespace mn::pipeline
