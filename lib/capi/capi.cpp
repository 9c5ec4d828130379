// SPDX-License-Identifier: Apache-2.0
// The C boundary: maps the C API (include/marionette/marionette.h) onto the pipeline.
// Every entry point checks its handle and arguments, takes the handle's lock and
// catches everything, so no exception crosses into C.
#include "marionette/marionette.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <exception>
#include <mutex>
#include <new>
#include <string>
#include <thread>
#include <vector>

#include "core/arena.h"
#include "core/message_ring.h"
#include "core/mjpeg.h"
#include "core/status.h"
#include "model/model_bundle.h"
#include "pipeline/pipeline.h"

static_assert(static_cast<int>(mn::Status::kCount) == MN_STATUS_COUNT, "mn_status and mn::Status must match 1:1");
static_assert(static_cast<int>(mn::Status::kTruncatedFrame) == MN_ERROR_TRUNCATED_FRAME, "status order");
static_assert(static_cast<int>(mn::Status::kCorruptData) == MN_ERROR_CORRUPT_DATA, "status order");
static_assert(static_cast<int>(mn::Status::kInternal) == MN_ERROR_INTERNAL, "status order");
static_assert(MN_MAX_LINKS == mn::track::kMaxLinks, "mn_pose holds every link a model can have");

namespace {

constexpr std::size_t kDefaultQueueBytes = std::size_t{1} << 20;
constexpr std::size_t kArenaSlack = 4096;  // alignment of each carved piece

// The first members every struct_size must cover: an older caller's struct may be
// shorter than ours, never shorter than the members the first API version had.
constexpr std::size_t kConfigV1 = offsetof(mn_config, message_queue_bytes) + sizeof(std::size_t);

bool config_ok(const mn_config* c) {
  return c->width > 0 && c->height > 0 && c->width % 2 == 0 && c->height % 2 == 0 && c->width <= 8192 &&
         c->height <= 8192 && c->window_frames >= 9 && c->window_frames <= 10000 && c->ring_frames >= 1 &&
         c->ring_frames <= 100000 && c->catch_up_per_frame >= 0 && c->catch_up_per_frame <= 1000 && c->particles >= 2 &&
         c->particles <= 100000 && c->recalibrate_after_lost >= 0 &&
         (c->ring_policy == MN_RING_DROP_OLDEST || c->ring_policy == MN_RING_BLOCK) && c->message_queue_bytes >= 4096 &&
         c->message_queue_bytes <= (std::size_t{1} << 30);
}

mn::pipeline::PipelineOptions pipeline_options(const mn_config& c) {
  mn::pipeline::PipelineOptions p;
  p.window_frames = c.window_frames;
  p.recalibrate_after_lost = c.recalibrate_after_lost;
  p.smooth = c.smooth != 0;
  p.tracker.particles = c.particles;
  p.background_acquisition = true;
  p.ring_frames = c.ring_frames;
  p.ring_block = c.ring_policy == MN_RING_BLOCK;
  p.catch_up_per_frame = c.catch_up_per_frame;
  return p;
}

mn_status to_c(mn::Status s) { return static_cast<mn_status>(s); }

void copy_reason(const std::string& text, char* out, std::size_t capacity) {
  if (!out || capacity == 0) return;
  const std::size_t n = std::min(text.size(), capacity - 1);
  std::memcpy(out, text.data(), n);
  out[n] = '\0';
}

}  // namespace

struct mn_tracker {
  std::mutex mu;
  std::mutex save_mu;  // one save at a time: two of one model path would mix their files
  mn_config config{};
  std::unique_ptr<mn::Arena> arena;
  mn::MessageRing queue;
  mn_message_fn callback = nullptr;
  void* callback_user = nullptr;
  mn::MjpegDecoder mjpeg;
  std::unique_ptr<mn::pipeline::Pipeline> pipeline;

  void deliver(const char* line, std::size_t length) {
    if (callback)
      callback(callback_user, line, length);
    else
      queue.push(line, length);
  }
};

namespace {

// Runs `body` with the handle locked; any exception becomes MN_ERROR_INTERNAL.
template <typename F>
mn_status guarded(mn_tracker* t, F&& body) {
  if (!t) return MN_ERROR_INVALID_ARGUMENT;
  try {
    std::lock_guard<std::mutex> lock(t->mu);
    return body();
  } catch (const std::bad_alloc&) {
    return MN_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return MN_ERROR_INTERNAL;
  }
}

}  // namespace

namespace {

// Waits, without holding the handle (so that status, messages, recalibrate go on),
// while `busy` says so.
template <typename F>
mn_status wait_unlocked(mn_tracker* t, F&& busy) {
  for (;;) {
    bool wait = false;
    const mn_status s = guarded(t, [&]() -> mn_status {
      wait = busy(*t->pipeline);
      return MN_OK;
    });
    if (s != MN_OK || !wait) return s;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

}  // namespace

extern "C" {

const char* mn_status_str(mn_status status) {
  if (static_cast<int>(status) < 0 || status >= MN_STATUS_COUNT) return "unknown status";
  return mn::status_str(static_cast<mn::Status>(status));
}

const char* mn_version(int* api_version) {
  if (api_version) *api_version = MN_API_VERSION;
  return MN_VERSION_STRING;
}

const char* mn_state_str(mn_state state) {
  static_assert(MN_STATE_LOST == static_cast<int>(mn::pipeline::State::kLost), "mn_state and State match 1:1");
  if (state < MN_STATE_CALIBRATING || state > MN_STATE_LOST) return "unknown";
  return mn::pipeline::state_str(static_cast<mn::pipeline::State>(state));
}

void mn_config_init(mn_config* c) {
  if (!c) return;
  std::memset(c, 0, sizeof(*c));
  c->struct_size = sizeof(mn_config);
  c->api_version = MN_API_VERSION;
  const mn::pipeline::PipelineOptions d;
  c->window_frames = d.window_frames;
  c->ring_frames = d.ring_frames;
  c->ring_policy = MN_RING_DROP_OLDEST;
  c->catch_up_per_frame = d.catch_up_per_frame;
  c->particles = d.tracker.particles;
  c->recalibrate_after_lost = d.recalibrate_after_lost;
  c->smooth = 1;
  c->message_queue_bytes = kDefaultQueueBytes;
}

mn_status mn_memory_required(const mn_config* c, size_t* bytes) {
  if (!c || !bytes) return MN_ERROR_INVALID_ARGUMENT;
  if (c->struct_size < kConfigV1 || c->api_version != MN_API_VERSION) return MN_ERROR_VERSION_MISMATCH;
  if (!config_ok(c)) return MN_ERROR_INVALID_ARGUMENT;
  try {
    *bytes = mn::pipeline::Pipeline::memory_required(pipeline_options(*c), c->width, c->height) +
             c->message_queue_bytes + kArenaSlack;
    return MN_OK;
  } catch (...) {
    return MN_ERROR_INTERNAL;
  }
}

mn_status mn_tracker_create(const mn_config* c, void* arena, size_t arena_bytes, mn_tracker** out) {
  if (!out) return MN_ERROR_INVALID_ARGUMENT;
  *out = nullptr;
  std::size_t need = 0;
  if (const mn_status s = mn_memory_required(c, &need); s != MN_OK) return s;
  if ((arena == nullptr) != (arena_bytes == 0)) return MN_ERROR_INVALID_ARGUMENT;
  if (arena && arena_bytes < need) return MN_ERROR_OUT_OF_MEMORY;
  try {
    std::unique_ptr<mn_tracker> t(new (std::nothrow) mn_tracker());
    if (!t) return MN_ERROR_OUT_OF_MEMORY;
    std::memcpy(&t->config, c, std::min(sizeof(mn_config), c->struct_size));
    t->config.struct_size = sizeof(mn_config);
    t->arena = arena ? std::make_unique<mn::Arena>(arena, arena_bytes) : std::make_unique<mn::Arena>(need);
    if (!t->arena->valid()) return MN_ERROR_OUT_OF_MEMORY;
    char* q = static_cast<char*>(t->arena->allocate(c->message_queue_bytes, 64));
    if (!q) return MN_ERROR_OUT_OF_MEMORY;
    t->queue.attach(q, c->message_queue_bytes);
    mn_tracker* raw = t.get();
    t->pipeline = std::make_unique<mn::pipeline::Pipeline>(
        pipeline_options(*c), [raw](const char* line, std::size_t n) { raw->deliver(line, n); }, t->arena.get());
    if (!t->pipeline->reserve(c->width, c->height, nullptr)) return MN_ERROR_OUT_OF_MEMORY;
    *out = t.release();
    return MN_OK;
  } catch (const std::bad_alloc&) {
    return MN_ERROR_OUT_OF_MEMORY;
  } catch (...) {
    return MN_ERROR_INTERNAL;
  }
}

void mn_tracker_destroy(mn_tracker* t) {
  if (!t) return;
  try {
    t->pipeline.reset();  // joins the worker
  } catch (...) {
  }
  delete t;
}

mn_status mn_tracker_push_frame(mn_tracker* t, const mn_frame* f) {
  if (!f || f->struct_size < sizeof(mn_frame)) return f ? MN_ERROR_VERSION_MISMATCH : MN_ERROR_INVALID_ARGUMENT;
  if (t && t->config.ring_policy == MN_RING_BLOCK) {
    const mn_status s =
        wait_unlocked(t, [](const mn::pipeline::Pipeline& p) { return p.learning() && p.ring_free() == 0; });
    if (s != MN_OK) return s;
  }
  return guarded(t, [&]() -> mn_status {
    mn::pipeline::Pipeline& p = *t->pipeline;
    const int frame = static_cast<int>(f->sequence);
    if (f->width != t->config.width || f->height != t->config.height) {
      p.note_rejected(mn::Status::kSizeMismatch, frame);
      return MN_ERROR_SIZE_MISMATCH;
    }
    // A C caller may put any int in the enum: read it as one (loading an out-of-range
    // value as mn_pixel_format would itself be undefined behaviour).
    int format = 0;
    static_assert(sizeof(format) == sizeof(f->format), "mn_pixel_format is int-sized");
    std::memcpy(&format, &f->format, sizeof format);
    if (format == MN_PIXEL_MJPEG) {
      const cv::Mat& g = p.current_gray();
      const cv::Mat& c = p.current_rgb();
      // A decoded frame is only taken whole: the decoder writes nothing on failure.
      const mn::Status s = t->mjpeg.decode(
          f->data, f->size_bytes, mn::GrayView(g.data, g.cols, g.rows, 1, static_cast<std::ptrdiff_t>(g.step)),
          mn::RgbView(c.data, c.cols, c.rows, 3, static_cast<std::ptrdiff_t>(c.step)), nullptr);
      if (s != mn::Status::kOk) {
        p.note_rejected(s, frame);
        return to_c(s);
      }
      p.push_converted(frame, f->timestamp_us);
      return MN_OK;
    }
    if (format < MN_PIXEL_GREY || format > MN_PIXEL_BGR24) {
      p.note_rejected(mn::Status::kUnsupportedFormat, frame);
      return MN_ERROR_UNSUPPORTED_FORMAT;
    }
    mn::FrameView v;
    v.format = static_cast<mn::PixelFormat>(format);
    v.data = f->data;
    v.width = f->width;
    v.height = f->height;
    v.stride_bytes = f->stride_bytes;
    v.uv_data = f->uv_data;
    v.uv_stride_bytes = f->uv_stride_bytes;
    v.size_bytes = f->size_bytes;
    if (p.push(v, frame, f->timestamp_us)) return MN_OK;
    return to_c(p.last_rejection());
  });
}

mn_status mn_tracker_status(mn_tracker* t, mn_status_info* out) {
  if (!out) return MN_ERROR_INVALID_ARGUMENT;
  if (out->struct_size < sizeof(mn_status_info)) return MN_ERROR_VERSION_MISMATCH;
  return guarded(t, [&]() -> mn_status {
    const mn::pipeline::Pipeline& p = *t->pipeline;
    const std::size_t size = out->struct_size;
    std::memset(out, 0, sizeof(*out));
    out->struct_size = size;
    out->state = static_cast<mn_state>(p.state());
    out->progress = p.state() == mn::pipeline::State::kCalibrating ? p.progress() : -1.0;
    copy_reason(p.reason(), out->reason, sizeof(out->reason));
    out->model_id = p.model_id();
    out->frames_pushed = p.counters().frames_pushed;
    out->frames_rejected = p.counters().frames_rejected;
    out->frames_dropped = p.counters().frames_dropped;
    out->poses_emitted = p.counters().poses;
    out->messages_dropped = t->queue.dropped();
    out->arena_bytes = t->arena->capacity();
    out->arena_used = t->arena->used();
    out->ring_free = p.ring_free();
    out->learning = p.learning() ? 1 : 0;
    return MN_OK;
  });
}

mn_status mn_tracker_set_message_callback(mn_tracker* t, mn_message_fn fn, void* user) {
  return guarded(t, [&]() -> mn_status {
    t->callback = fn;
    t->callback_user = user;
    return MN_OK;
  });
}

mn_status mn_tracker_next_message(mn_tracker* t, char* buf, size_t capacity, size_t* length) {
  if (!length || (!buf && capacity > 0)) return MN_ERROR_INVALID_ARGUMENT;
  return guarded(t, [&]() -> mn_status {
    if (t->queue.empty()) return MN_ERROR_NO_DATA;
    const std::size_t n = t->queue.front_length();
    *length = n;
    if (capacity < n + 1) return MN_ERROR_BUFFER_TOO_SMALL;
    t->queue.pop(buf);
    buf[n] = '\0';
    return MN_OK;
  });
}

mn_status mn_tracker_latest_pose(mn_tracker* t, mn_pose* out) {
  if (!out) return MN_ERROR_INVALID_ARGUMENT;
  if (out->struct_size < sizeof(mn_pose)) return MN_ERROR_VERSION_MISMATCH;
  return guarded(t, [&]() -> mn_status {
    const mn::track::Pose* p = t->pipeline->latest_pose();
    if (!p) return MN_ERROR_NO_DATA;
    const std::size_t size = out->struct_size;
    std::memset(out, 0, sizeof(*out));
    out->struct_size = size;
    out->seq = t->pipeline->poses_sent() - 1;
    out->sequence = p->frame;
    out->timestamp_us = p->t_us;
    out->model_id = t->pipeline->model_id();
    out->state = p->state == mn::track::TrackState::kLost ? MN_STATE_LOST : MN_STATE_TRACKING;
    out->confidence = p->confidence;
    out->link_count = p->n_links;
    out->joint_count = p->n_joints;
    out->tip_count = p->n_tips;
    for (int i = 0; i < p->n_links; ++i)
      out->links[i] = {p->links[i].id, p->links[i].x, p->links[i].y, p->links[i].angle, p->links[i].scale};
    for (int i = 0; i < p->n_joints; ++i)
      out->joints[i] = {p->joints[i].parent, p->joints[i].child, p->joints[i].position.x, p->joints[i].position.y};
    for (int i = 0; i < p->n_tips; ++i) out->tips[i] = {p->tips[i].link, p->tips[i].position.x, p->tips[i].position.y};
    return MN_OK;
  });
}

mn_status mn_tracker_load_model(mn_tracker* t, const char* path, char* why, size_t why_capacity) {
  if (!path) return MN_ERROR_INVALID_ARGUMENT;
  // The file is read and checked before the lock: frames keep flowing meanwhile.
  mn::ModelBundle bundle;
  std::string error;
  try {
    const mn::Status s = mn::load_model_bundle(path, &bundle, &error);
    if (s != mn::Status::kOk) {
      copy_reason(error, why, why_capacity);
      return to_c(s);
    }
  } catch (...) {
    copy_reason(std::string(path) + ": cannot be loaded", why, why_capacity);
    return MN_ERROR_INTERNAL;
  }
  return guarded(t, [&]() -> mn_status {
    if (!t->pipeline->load_model(bundle.model, bundle.textures, &error)) {
      copy_reason(std::string(path) + ": " + error, why, why_capacity);
      return MN_ERROR_CORRUPT_DATA;
    }
    return MN_OK;
  });
}

mn_status mn_tracker_save_model(mn_tracker* t, const char* path, char* why, size_t why_capacity) {
  if (!path) return MN_ERROR_INVALID_ARGUMENT;
  // The model is copied under the lock and written outside it: the fsyncs of a save take
  // tens of milliseconds, which frames should not wait for. (The textures are shared,
  // not copied: a model's textures never change, a new model brings new ones.)
  mn::Model model;
  std::vector<cv::Mat> textures;
  const mn_status got = guarded(t, [&]() -> mn_status {
    const mn::Model* m = t->pipeline->model();
    if (!m) return MN_ERROR_NO_DATA;
    model = *m;
    textures = t->pipeline->textures();
    return MN_OK;
  });
  if (got == MN_ERROR_NO_DATA) copy_reason("no model has been learnt or loaded yet", why, why_capacity);
  if (got != MN_OK) return got;
  try {
    std::lock_guard<std::mutex> one_save(t->save_mu);
    std::string error;
    const mn::Status s = mn::save_model_bundle(path, model, textures, &error);
    if (s != mn::Status::kOk) copy_reason(error, why, why_capacity);
    return to_c(s);
  } catch (...) {
    copy_reason(std::string(path) + ": cannot be saved", why, why_capacity);
    return MN_ERROR_INTERNAL;
  }
}

mn_status mn_tracker_finish(mn_tracker* t) {
  if (const mn_status s = wait_unlocked(t, [](const mn::pipeline::Pipeline& p) { return p.learning(); }); s != MN_OK)
    return s;
  return guarded(t, [&]() -> mn_status {
    t->pipeline->finish();
    return MN_OK;
  });
}

mn_status mn_tracker_set_smoothing(mn_tracker* t, int enabled) {
  return guarded(t, [&]() -> mn_status {
    t->pipeline->set_smoothing(enabled != 0);
    return MN_OK;
  });
}

mn_status mn_tracker_recalibrate(mn_tracker* t) {
  return guarded(t, [&]() -> mn_status {
    t->pipeline->recalibrate("recalibration requested");
    return MN_OK;
  });
}

}  // extern "C"
