/* SPDX-License-Identifier: Apache-2.0 */
/*
 * marionette.h: the C API of Marionette, the one public header.
 *
 * Marionette learns an articulated model of a person from video alone and tracks
 * it. This header is C99 and C++ clean. Every function returns or reports an
 * mn_status; no C++ exception, abort() or exit() crosses it.
 *
 * The handle is an mn_tracker: push camera frames into it and read back its state,
 * its progress and poses. Behind it runs the pipeline of docs/design.md, "Data flows
 * one way":
 *
 *   CALIBRATING  collecting the calibration exercise (progress 0..1, a reason to show)
 *   ACQUIRING    the model is being learnt on the tracker's own worker thread; frames
 *                keep being accepted, into a ring of fixed size
 *   TRACKING     poses for every frame, the ring's frames first (catch-up), then live
 *   LOST         the user is lost; the tracker searches around the last good pose and,
 *                when the user stays lost, calibrates again
 *
 * Memory: everything the per-frame path needs is sized from the config at create time
 * in one arena whose size mn_memory_required() reports; the caller may provide it. The
 * model-learning step runs on its worker thread with its own bounded heap (`marionette
 * bench` reports its peak as acquire_peak_mib), and a new model's tracker buffers are
 * allocated once when the model arrives. After that, pushing a raw frame (every format
 * but MJPEG, whose decoder allocates inside libjpeg) and emitting its pose allocate
 * nothing. An application that learns models does so faster if, before it starts any
 * thread, it has glibc keep freed memory mapped (mallopt M_MMAP_THRESHOLD and
 * M_TRIM_THRESHOLD, as marionetted and the marionette CLI do), since the learning step
 * otherwise page-faults its pyramids and planes in afresh each time it allocates them.
 * When a model is learnt the library hands the heap's free memory back to the system
 * (malloc_trim), whichever the settings.
 *
 * Messages: the library formats every state change, model and pose as one line of the
 * pose stream (docs/design.md, "Pose stream": JSON, '\n'-terminated). They are delivered in
 * order, either to a callback or, when none is set, queued for mn_tracker_next_message().
 *
 * Threads: every function on one handle may be called from any thread; calls on one
 * handle are serialised by the handle (one waits for the other). The message callback
 * runs on the thread that called mn_tracker_push_frame() (or the model, recalibrate
 * call that produced the message), inside that call, never on the worker.
 */
#ifndef MARIONETTE_MARIONETTE_H_
#define MARIONETTE_MARIONETTE_H_

#include <stddef.h>
#include <stdint.h>

#include "marionette/export.h"
#include "marionette/version.h"

#ifdef __cplusplus
extern "C" {
#endif

/* The API version a caller compiled against; the library checks it at create. */
#define MN_API_VERSION 1

/* Every outcome of every call. Values are stable; new ones are added before MN_STATUS_COUNT. */
typedef enum mn_status {
  MN_OK = 0,
  MN_ERROR_INVALID_ARGUMENT,   /* a null pointer, a zero size, an unknown enum value */
  MN_ERROR_UNSUPPORTED_FORMAT, /* a pixel format or size this build cannot take */
  MN_ERROR_TRUNCATED_FRAME,    /* fewer bytes than the format and size need */
  MN_ERROR_SIZE_MISMATCH,      /* a frame whose size differs from the configured one */
  MN_ERROR_OUT_OF_MEMORY,      /* the fixed arena is exhausted, or too small for the config */
  MN_ERROR_IO,                 /* a file could not be read or written */
  MN_ERROR_CORRUPT_DATA,       /* a file or message that does not parse or fails validation */
  MN_ERROR_VERSION_MISMATCH,   /* a struct_size or api_version this library does not know */
  MN_ERROR_NO_DATA,            /* nothing to read yet (no message queued, no pose, no model) */
  MN_ERROR_BUFFER_TOO_SMALL,   /* the caller's buffer cannot hold the answer; nothing consumed */
  MN_ERROR_INTERNAL,           /* a bug: the library caught something it did not expect */
  MN_STATUS_COUNT
} mn_status;

/*
 * A short English description of `status` ("ok", "truncated frame", ...).
 * Never returns NULL: unknown values give "unknown status". The string is static:
 * do not free it. Thread-safe, never blocks.
 */
MN_EXPORT const char* mn_status_str(mn_status status);

/*
 * The library's version as "MAJOR.MINOR.PATCH" (static string, do not free), and
 * its API version in *api_version when that is not NULL. A caller can compare
 * them with MN_VERSION_STRING / MN_API_VERSION from the headers it built with.
 * Thread-safe, never blocks.
 */
MN_EXPORT const char* mn_version(int* api_version);

/* ---------------------------------------------------------------- the tracker */

typedef struct mn_tracker mn_tracker;

/* What to do with a frame pushed while the model is being learnt and the ring is full. */
typedef enum mn_ring_policy {
  MN_RING_DROP_OLDEST = 0, /* a live camera: keep the newest frames (the drops are counted) */
  MN_RING_BLOCK = 1        /* recorded input: mn_tracker_push_frame waits until there is room */
} mn_ring_policy;

/*
 * The tracker's configuration. Call mn_config_init() first, then change what you need:
 * new members are only ever added at the end, and struct_size tells the library which
 * ones the caller knows.
 */
typedef struct mn_config {
  size_t struct_size;         /* sizeof(mn_config), set by mn_config_init */
  int api_version;            /* MN_API_VERSION, set by mn_config_init */
  int width, height;          /* the camera's frame size in pixels (both required, even) */
  int window_frames;          /* the calibration window, frames (default 60; at least 9) */
  int ring_frames;            /* frames kept while the model is being learnt (default 90: 3 s at 30 fps;
                                 each costs about width x height bytes of the arena) */
  mn_ring_policy ring_policy; /* default MN_RING_DROP_OLDEST */
  int catch_up_per_frame;     /* catching up, the ring drains by this many frames a push (default 3, >= 1) */
  int particles;              /* particle filter size (default 160) */
  int recalibrate_after_lost; /* frames LOST before calibrating again (default 90; 0 = never) */
  int smooth;                 /* nonzero: One Euro smoothing of the poses (default 1) */
  size_t message_queue_bytes; /* messages kept for polling; the oldest go first (default 1 MiB) */
} mn_config;

/* Fills *config with the defaults (width and height 0: the caller sets them). */
MN_EXPORT void mn_config_init(mn_config* config);

/*
 * The size in bytes of the arena a tracker with this config needs, in *bytes. Returns
 * MN_ERROR_INVALID_ARGUMENT (a size or count out of range) or MN_ERROR_VERSION_MISMATCH
 * without touching *bytes. Thread-safe, never blocks.
 */
MN_EXPORT mn_status mn_memory_required(const mn_config* config, size_t* bytes);

/*
 * Creates a tracker in *out. `arena` is caller memory of `arena_bytes` (at least what
 * mn_memory_required reports; 64-byte alignment is best), which the caller keeps alive
 * and frees after mn_tracker_destroy; or NULL (and 0) to have the library allocate that
 * one block itself. Starts the worker thread. On failure *out is NULL.
 */
MN_EXPORT mn_status mn_tracker_create(const mn_config* config, void* arena, size_t arena_bytes, mn_tracker** out);

/* Cancels a model being learnt (it stops at its next stage, well under a second), stops the
 * worker and frees the tracker. NULL is fine. */
MN_EXPORT void mn_tracker_destroy(mn_tracker* tracker);

typedef enum mn_pixel_format {
  MN_PIXEL_GREY = 0,  /* 8-bit luma */
  MN_PIXEL_YUYV = 1,  /* packed 4:2:2 Y0 U Y1 V, BT.601 limited range */
  MN_PIXEL_NV12 = 2,  /* Y plane + interleaved UV at half resolution (uv_data, or after the Y plane) */
  MN_PIXEL_RGB24 = 3, /* packed R G B */
  MN_PIXEL_BGR24 = 4, /* packed B G R */
  MN_PIXEL_MJPEG = 5  /* one JPEG picture (stride_bytes unused) */
} mn_pixel_format;

/* One camera frame. The library copies what it keeps: the buffer is the caller's again on return. */
typedef struct mn_frame {
  size_t struct_size;        /* sizeof(mn_frame) */
  mn_pixel_format format;    /* how data is laid out */
  const uint8_t* data;       /* plane 0 */
  size_t size_bytes;         /* bytes the buffer really holds (V4L2 bytesused) */
  int width, height;         /* must equal the config's */
  ptrdiff_t stride_bytes;    /* bytes per row of plane 0 */
  const uint8_t* uv_data;    /* NV12's UV plane, or NULL when it follows plane 0 */
  ptrdiff_t uv_stride_bytes; /* its bytes per row */
  int64_t sequence;          /* the capture's frame number: one more each frame (a gap counts as dropped
                                frames and restarts a calibration window); one that does not grow is
                                refused (MN_ERROR_INVALID_ARGUMENT). Below 2^31. */
  int64_t timestamp_us;      /* capture time, CLOCK_MONOTONIC, microseconds */
} mn_frame;

/*
 * Pushes one frame. Returns MN_ERROR_TRUNCATED_FRAME, MN_ERROR_SIZE_MISMATCH,
 * MN_ERROR_UNSUPPORTED_FORMAT, MN_ERROR_CORRUPT_DATA (an undecodable MJPEG) or
 * MN_ERROR_INVALID_ARGUMENT (NULL data, a bad stride, a sequence that does not grow)
 * for a frame it cannot take: the tracker's state is then unchanged and it goes on
 * with the next. Usually returns within a frame's tracking time; while catching up
 * after a new model, it also tracks catch_up_per_frame more frames from the ring. With
 * MN_RING_BLOCK it waits while the ring is full, without holding the tracker (other
 * calls go on meanwhile). The message callback, if any, runs inside this call.
 */
MN_EXPORT mn_status mn_tracker_push_frame(mn_tracker* tracker, const mn_frame* frame);

typedef enum mn_state { MN_STATE_CALIBRATING = 0, MN_STATE_ACQUIRING, MN_STATE_TRACKING, MN_STATE_LOST } mn_state;

/* "calibrating", "acquiring", "tracking", "lost"; "unknown" otherwise. Static. */
MN_EXPORT const char* mn_state_str(mn_state state);

typedef struct mn_status_info {
  size_t struct_size;       /* sizeof(mn_status_info), set by the caller */
  mn_state state;           /* the tracker's state now (the list above) */
  double progress;          /* CALIBRATING: share of the window collected, 0..1; else -1 */
  char reason[160];         /* what to tell the user ("" when nothing), NUL-terminated */
  int model_id;             /* 0 before the first model; grows with each new one */
  int64_t frames_pushed;    /* frames taken */
  int64_t frames_rejected;  /* frames refused (bad size, truncated, ...) */
  int64_t frames_dropped;   /* frames lost: ring overflow while acquiring, sequence gaps */
  int64_t poses_emitted;    /* pose messages so far (the next pose's seq) */
  int64_t messages_dropped; /* messages the polling queue lost because nobody read them */
  size_t arena_bytes;       /* the arena's size */
  size_t arena_used;        /* of which in use */
  int ring_free;            /* frames the ring still takes before ring_policy applies; it only applies
                               while `learning` (a recording can wait while both say so, instead of
                               blocking in push) */
  int learning;             /* nonzero while a model is being learnt on the worker (ACQUIRING ends at
                               the first push after it is done) */
} mn_status_info;

/* The tracker's current state and counters. Never blocks for long (a push in progress). */
MN_EXPORT mn_status mn_tracker_status(mn_tracker* tracker, mn_status_info* out);

/*
 * Receives each message line: `line` points at `length` bytes ending in '\n' (not
 * NUL-terminated), valid only during the call. It must not call back into the same
 * tracker (that would wait for itself).
 */
typedef void (*mn_message_fn)(void* user, const char* line, size_t length);

/* Sets (or, with NULL, clears) the message callback. Messages queued for polling before it is set stay queued. */
MN_EXPORT mn_status mn_tracker_set_message_callback(mn_tracker* tracker, mn_message_fn fn, void* user);

/*
 * Takes the oldest queued message into buf (with its '\n' and a NUL after it) and its
 * length without the NUL into *length. MN_ERROR_NO_DATA when none is queued;
 * MN_ERROR_BUFFER_TOO_SMALL (with the length needed in *length) leaves it queued.
 */
MN_EXPORT mn_status mn_tracker_next_message(mn_tracker* tracker, char* buf, size_t capacity, size_t* length);

#define MN_MAX_LINKS 24

/* Image coordinates below are pixels of the current frame: x to the right, y down. */
typedef struct mn_link_pose {
  int id;       /* the model's link id */
  double x, y;  /* where the link's reference-frame centroid is now */
  double angle; /* the link axis's turn from the reference frame, radians in [-pi, pi]; positive turns
                   +x towards +y (clockwise as the image is shown) */
  double scale; /* the link axis's length relative to the reference frame: a root's zoom, a child's
                   stretch along its axis (with its parents' zoom) */
} mn_link_pose;

typedef struct mn_joint_pose {
  int parent, child; /* the link ids the joint connects */
  double x, y;       /* where the joint is now (carried by the child link) */
} mn_joint_pose;

typedef struct mn_tip_pose {
  int link;    /* a leaf link's id (a link with a parent and no children) */
  double x, y; /* its distal end now: the far end of its texture along its axis */
} mn_tip_pose;

/* One pose, as the last pose message of the pose stream carries it (same values, smoothed as sent). */
typedef struct mn_pose {
  size_t struct_size;   /* sizeof(mn_pose), set by the caller */
  int64_t seq;          /* the pose message's number: 0 for the handle's first pose, one more for each pose
                           after it, whatever the model or state (the stream's "seq") */
  int64_t sequence;     /* the mn_frame.sequence of the frame the pose belongs to (the stream's "frame") */
  int64_t timestamp_us; /* that frame's mn_frame.timestamp_us (the stream's "t_us") */
  int model_id;         /* the model tracked, as mn_status_info.model_id */
  mn_state state;       /* MN_STATE_TRACKING or MN_STATE_LOST (a LOST pose repeats the last good one) */
  double confidence;    /* 0..1: the mean over links of the share of each link's texture (weighted by its
                           alpha) that the frame matches within 25 gray levels where the tracker put the
                           link; while LOST, that of the search's best guess in this frame */
  int link_count;       /* entries used in links[], one per model link */
  int joint_count;      /* entries used in joints[], one per model joint */
  int tip_count;        /* entries used in tips[], one per leaf link */
  /* links[] has parents before children; joints[] and tips[] follow the order of their
     (child) links in links[]. */
  mn_link_pose links[MN_MAX_LINKS];
  mn_joint_pose joints[MN_MAX_LINKS];
  mn_tip_pose tips[MN_MAX_LINKS];
} mn_pose;

/* The latest pose emitted. MN_ERROR_NO_DATA before the first. */
MN_EXPORT mn_status mn_tracker_latest_pose(mn_tracker* tracker, mn_pose* out);

/*
 * Loads a model file (model.json and its link textures beside it) and starts tracking
 * it, skipping calibration (a model being learnt is abandoned). A file that is missing
 * (MN_ERROR_IO), corrupt, foreign, for another frame size or not trackable
 * (MN_ERROR_CORRUPT_DATA) is refused whole and the tracker carries on as it was; the
 * reason goes to `why` (NUL-terminated, truncated to why_capacity) when it is not NULL.
 */
MN_EXPORT mn_status mn_tracker_load_model(mn_tracker* tracker, const char* path, char* why, size_t why_capacity);

/*
 * Saves the current model (model.json at `path`, textures beside it), each file
 * written atomically (a temporary file of its own, fsync, rename), textures first, so
 * that a crash never leaves a model naming a missing texture. Frames keep flowing
 * meanwhile (the model is copied, then written); saves from several threads take
 * turns. MN_ERROR_NO_DATA when there is no model yet; MN_ERROR_IO (or
 * MN_ERROR_INVALID_ARGUMENT for a model it cannot write) with the reason in `why`.
 */
MN_EXPORT mn_status mn_tracker_save_model(mn_tracker* tracker, const char* path, char* why, size_t why_capacity);

/*
 * For the end of a recording: waits for a model being learnt (without holding the
 * tracker), then tracks every frame still waiting in the ring, so that each frame
 * pushed gets its pose (messages go out as in a push). Blocks for up to an
 * acquisition's time plus the ring's tracking time.
 */
MN_EXPORT mn_status mn_tracker_finish(mn_tracker* tracker);

/* Turns One Euro smoothing of the poses on (nonzero) or off from the next pose on. */
MN_EXPORT mn_status mn_tracker_set_smoothing(mn_tracker* tracker, int enabled);

/* Drops the model being tracked (it stays saved-able) and starts calibrating again with the next frame. */
MN_EXPORT mn_status mn_tracker_recalibrate(mn_tracker* tracker);

#ifdef __cplusplus
}
#endif

#endif /* MARIONETTE_MARIONETTE_H_ */
