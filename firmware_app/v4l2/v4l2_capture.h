// SPDX-License-Identifier: Apache-2.0
// V4L2 capture: one camera, mmap streaming, every fault a kiosk camera shows handled
// in place so that the frame loop never stops.
//
//   open      QUERYCAP (a capture device that streams), ENUM_FMT, S_FMT read back and
//             honoured (size, bytesperline, sizeimage), S_PARM for the frame rate,
//             REQBUFS for 4 buffers (fewer if the driver refuses, never under 2), mmap,
//             QBUF each, STREAMON.
//   next      poll with a timeout, then DQBUF. EINTR and EAGAIN are retried; EIO re-queues
//             the buffer; a buffer flagged V4L2_BUF_FLAG_ERROR, or with fewer bytes than
//             the format needs, is skipped and counted; a gap in `sequence` is counted as
//             dropped frames; timestamps are checked to be CLOCK_MONOTONIC (others are
//             restamped on dequeue and said once); no frame for stall_ms restarts the
//             stream, and a second stall reopens the device.
//   unplug    ENODEV closes everything; the device is reopened with back-off until it
//             returns, renegotiated to the same size and format, and frames resume
//             with the sequence running on past a gap (the tracker sees dropped frames,
//             not a new camera).
//
// Free of OpenCV and of the tracker: it needs only a v4l2::Device (v4l2_device.h).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "source.h"
#include "v4l2/v4l2_device.h"

struct v4l2_buffer;  // linux/videodev2.h, kept out of this header
struct v4l2_format;
struct v4l2_pix_format;

namespace mn::daemon::v4l2 {

struct CaptureOptions {
  std::string device = "/dev/video0";
  std::uint32_t fourcc = 0;  // V4L2_PIX_FMT_YUYV, _NV12, _GREY, _MJPEG; 0 = the first of those the device offers
  int width = 640, height = 480;
  double fps = 30;
  int buffers = 4;              // asked for; the driver may give fewer (never under 2)
  int poll_timeout_ms = 100;    // one next() waits at most about this long
  int stall_ms = 2000;          // no frame for this long: restart the stream (twice: reopen)
  int reopen_initial_ms = 100;  // unplugged: first retry after this, doubling...
  int reopen_max_ms = 2000;     // ...up to this
};

/// What the stream negotiated (read back from the driver, not what was asked for).
struct Negotiated {
  std::uint32_t fourcc = 0;
  int width = 0, height = 0;
  std::uint32_t bytesperline = 0, sizeimage = 0;
  std::uint32_t min_bytes = 0;  // bytesused a frame needs (sizeimage's planes; 1 for MJPEG)
  int buffers = 0;
  double fps = 0;  // 0 when the driver does not say
};

struct CaptureCounters {
  std::int64_t frames = 0;        // delivered
  std::int64_t dropped = 0;       // sequence gaps (frames the driver never delivered)
  std::int64_t errors = 0;        // V4L2_BUF_FLAG_ERROR buffers skipped
  std::int64_t short_frames = 0;  // bytesused below the format's size, skipped
  std::int64_t io_errors = 0;     // DQBUF EIO (the buffer re-queued)
  std::int64_t interrupted = 0;   // EINTR / EAGAIN retried
  std::int64_t stalls = 0;        // stream restarted after stall_ms without a frame
  std::int64_t reopens = 0;       // device closed and opened again (unplug, stall)
  std::int64_t restamped = 0;     // frames whose timestamp was not CLOCK_MONOTONIC
  std::int64_t out_of_order = 0;  // timestamps going back, restamped
};

class Capture {
 public:
  enum class Level { kError, kWarning, kNotice, kInfo };
  /// Where the capture says what happened (opened, lost, back, the first of a kind of
  /// fault); the daemon sends it to its log.
  using EventSink = std::function<void(Level, const std::string&)>;
  /// Time as the capture sees it: CLOCK_MONOTONIC microseconds, and a sleep (while the
  /// device is away). The tests drive a clock of their own.
  struct Clock {
    std::function<std::int64_t()> now_us;
    std::function<void(std::int64_t)> sleep_us;
  };

  Capture(std::unique_ptr<Device> device, CaptureOptions options, EventSink events = {}, Clock clock = {});
  ~Capture();
  Capture(const Capture&) = delete;
  Capture& operator=(const Capture&) = delete;

  /// Opens and starts streaming; false with the reason (naming the device) when the
  /// device is missing, is no streaming capture device, or offers none of our formats.
  bool open(std::string* why);

  /// The next frame, as Source::next: kFrame with *out filled (its pixels stay valid
  /// until the next call), kRetry when there is none this time (a timeout, a skipped
  /// buffer, the device gone and not yet back). Never kEnd: a camera does not end.
  Source::Next next(CapturedFrame* out, std::string* why);

  bool streaming() const;
  const Negotiated& negotiated() const { return negotiated_; }
  const CaptureCounters& counters() const { return counters_; }
  const CaptureOptions& options() const { return options_; }
  /// The counters and the negotiated format as `"capture":{...}` (NUL-terminated, cut
  /// to size), for the daemon's stats message; allocates nothing.
  void stats_json(char* buf, std::size_t size) const;

 private:
  struct Buffer;
  bool start(std::string* why);  // open + negotiate + map + stream on
  void stop();                   // stream off, unmap, close
  bool negotiate(std::string* why);
  // negotiate's steps: the format (the one asked for, or the first of ours offered),
  // S_FMT, the driver's answer checked, and the frame rate.
  bool choose_format(std::uint32_t* chosen, std::string* why);
  bool set_format(std::uint32_t chosen, v4l2_format* fmt, std::string* why);
  bool check_format(std::uint32_t chosen, const v4l2_pix_format& p, std::string* why);
  void negotiate_fps();
  bool map_buffers(std::string* why);
  int queue(int index);  // QBUF: 0 or -errno
  void lost(const std::string& what);
  bool restart_stream(std::string* why);
  // next's steps, in order. give_back, reopen and dequeue return whether next() goes on,
  // stalled and skipped whether it stops there; *why is set as next() documents.
  bool give_back(std::string* why);                // re-queues the held buffer
  bool reopen(std::string* why);                   // while away: start again when the back-off allows
  bool stalled(std::string* why);                  // no frame for stall_ms: restart, or reopen
  bool dequeue(v4l2_buffer* b, std::string* why);  // poll, DQBUF, a buffer index of ours
  void dequeue_failed(int r, const v4l2_buffer& b, std::string* why);
  std::int64_t sequence_of(std::uint32_t driver_sequence);                      // ours, counting the driver's gaps
  bool skipped(const v4l2_buffer& b, std::int64_t sequence, std::string* why);  // error-flagged or short
  std::int64_t timestamp_of(const v4l2_buffer& b);                              // CLOCK_MONOTONIC, increasing
  void deliver(const v4l2_buffer& b, std::int64_t sequence, std::int64_t ts, CapturedFrame* out);
  std::int64_t now() const { return clock_.now_us(); }
  void say(Level level, const std::string& text) const;

  std::unique_ptr<Device> device_;
  CaptureOptions options_;
  EventSink events_;
  Clock clock_;
  Negotiated negotiated_;
  CaptureCounters counters_;
  std::unique_ptr<Buffer[]> buffers_;
  std::string device_json_;  // the device path escaped for stats_json
  int buffer_count_ = 0;
  int held_ = -1;  // the buffer whose pixels the caller holds, re-queued on the next call
  bool open_ = false;
  bool ever_opened_ = false;
  std::int64_t next_reopen_us_ = 0;
  int reopen_delay_ms_ = 0;
  std::int64_t lost_since_us_ = 0;
  std::int64_t last_frame_us_ = 0;  // last buffer (good or skipped) seen, for stall detection
  bool stalled_once_ = false;
  // Sequence: the driver's restarts at 0 on each STREAMON; ours runs on.
  bool have_sequence_ = false;
  std::uint32_t last_driver_sequence_ = 0;
  std::int64_t sequence_base_ = 0;
  std::int64_t last_sequence_ = -1;
  std::int64_t last_timestamp_us_ = 0;
  int eio_in_a_row_ = 0;
  std::string last_reopen_failure_;  // said once per distinct reason while away
  bool said_restamp_ = false, said_short_ = false, said_error_ = false, said_eio_ = false;
};

/// "YUYV", "NV12", ... for a fourcc; and back (false when the name is not one we take).
std::string fourcc_name(std::uint32_t fourcc);
bool parse_capture_format(const std::string& name, std::uint32_t* fourcc);
/// The tracker's pixel format for a fourcc we take.
mn_pixel_format pixel_format_of(std::uint32_t fourcc);

}  // namespace mn::daemon::v4l2
