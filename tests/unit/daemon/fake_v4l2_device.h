// SPDX-License-Identifier: Apache-2.0
// A scripted V4L2 capture device for the capture's unit tests: the ioctls a mmap
// streaming camera answers (QUERYCAP, ENUM_FMT, S_FMT, G/S_PARM, REQBUFS, QUERYBUF,
// QBUF, DQBUF, STREAMON/OFF), with buffers in plain memory, and a script that says
// what each poll + DQBUF meets: a frame (with a flag, a short bytesused, a sequence
// gap, a timestamp of another clock), EINTR, EAGAIN, EIO, a timeout, or ENODEV (the
// camera unplugged: open fails until replug()). The device's state is kept in a
// FakeCamera the test holds, so it can look at it while the capture owns the Device.
#pragma once

#include <linux/videodev2.h>

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

#include "v4l2/v4l2_device.h"

namespace mn::daemon::v4l2::testing {

struct Step {
  enum Kind { kFrame, kEintr, kEagain, kEio, kEnodev, kTimeout, kPollEintr } kind = kFrame;
  std::uint32_t flags = 0;        // added to the buffer's flags (V4L2_BUF_FLAG_ERROR)
  std::int64_t bytesused = -1;    // -1: a whole frame (sizeimage)
  std::uint32_t skip = 0;         // sequence numbers the driver skips before this frame
  std::int64_t ts_offset_us = 0;  // the buffer's timestamp minus the clock's now
  bool eio_dequeues = false;      // kEio: the driver did dequeue a buffer and says which
};

struct FakeCamera {
  // What the device is.
  std::vector<std::uint32_t> formats = {V4L2_PIX_FMT_YUYV, V4L2_PIX_FMT_MJPEG, V4L2_PIX_FMT_NV12, V4L2_PIX_FMT_GREY};
  std::uint32_t capabilities = V4L2_CAP_VIDEO_CAPTURE | V4L2_CAP_STREAMING;
  int answer_width = 0, answer_height = 0;  // the size S_FMT answers (0: what was asked)
  std::uint32_t row_padding = 0;            // bytes added to each row's minimum
  std::uint32_t substitute_format = 0;      // S_FMT answers with this format instead
  int max_buffers = 8;                      // REQBUFS gives at most this many
  int enomem_above = 0;                     // REQBUFS for more than this fails with ENOMEM (0: never)
  bool timeperframe = true;                 // G_PARM says the rate can be set
  std::uint32_t timestamp_flags = V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC;
  int open_error = 0;   // open fails with this errno (0: it opens)
  int qbuf_errors = 0;  // the next this many QBUFs while streaming fail with EIO (a failed queue)

  std::deque<Step> script;
  std::int64_t now_us = 1000000000;  // the clock the capture reads (fake time)

  // What happened to it.
  bool plugged = true, is_open = false, gone = false;
  int opens = 0, failed_opens = 0, streamons = 0, streamoffs = 0, qbufs = 0;
  std::vector<std::int64_t> open_times_us;  // every open attempt, successful or not
  bool streaming = false;
  std::uint32_t width = 0, height = 0, bytesperline = 0, sizeimage = 0, fourcc = 0;
  std::uint32_t fps_num = 1, fps_den = 30;
  std::vector<std::vector<std::uint8_t>> buffers;
  std::deque<std::uint32_t> queued;  // indices with the driver, in order
  int mapped = 0;
  std::uint32_t sequence = 0;

  void unplug() { plugged = false, gone = true; }
  void replug() { plugged = true; }
  void frames(int n) {
    for (int i = 0; i < n; ++i) script.push_back(Step{});
  }
};

std::unique_ptr<Device> make_fake_device(FakeCamera* camera);

}  // namespace mn::daemon::v4l2::testing
